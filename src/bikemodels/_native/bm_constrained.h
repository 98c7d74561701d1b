/* Constrained multibody equations, solved numerically for any generated model.
 *
 *     M(q) u' = F(q, u, r) + A(q)^T lam,     A(q) u = 0,     h(q) = 0,     q' = u
 *
 * plus first-order states x' = g(q, u, x, r) (tyre transient slip,
 * hydraulics...; M and F may depend on x, the constraints may not).
 *
 * The first n_hol rows of A are dh/dq. Coordinate partitioning: the
 * dependent coordinates (one per holonomic constraint) follow from h(q) = 0
 * by Newton, the dependent speeds (one per constraint row) from A u = 0, and
 * the accelerations from the reduced equations: with u' = C a + d, where
 * C spans the null space of A (C_ind = I, C_dep = -A_dep^-1 A_ind) and
 * d_dep = -A_dep^-1 (dA/dt) u,
 *
 *     (C^T M C) a = C^T (F - M d),      A_dep^T lam = (M u' - F)_dep
 *
 * which is the KKT system [M A^T; A 0] solved by partitioning: one small LU
 * of A_dep (shared with the dependent speeds) and one of C^T M C.
 *
 * Everything here is model independent; a model is a bm_model of function
 * pointers into its generated C. */
#ifndef BM_CONSTRAINED_H
#define BM_CONSTRAINED_H

/* Most independent speeds a model may have (sizes a stack buffer). */
#define BM_MAX_INDEPENDENT 64

/* Every generated function: (q, u, x, r, p) -> out. x may be NULL when n_x == 0. */
typedef void (*bm_fn)(const double *q, const double *u, const double *x, const double *r,
                      const double *p, double *out);

/* A user table f(s) for state-dependent lookups (a road height profile):
 * n knots s (strictly increasing) with values f and slopes df, interpolated
 * by cubic Hermite pieces (value and slope continuous) and held flat at the
 * end values outside [s_0, s_n-1] (slope 0 there: the end slopes should be 0
 * for a continuous slope). n == 0: f = 0. Read only: tables are shared. */
typedef struct {
    int n;
    const double *s, *f, *df;
} bm_table;

/* f and df/ds of a table at s. */
double bm_table_eval(const bm_table *t, double s, double *slope);

typedef struct {
    int n;              /* coordinates = speeds (q' = u) */
    int n_r, n_p;       /* inputs, parameters */
    int n_hol;          /* holonomic constraints: the first rows of A */
    int m;              /* all constraint rows */
    int n_x;            /* first-order states */
    int n_events;       /* generated event functions (0: events may be NULL) */
    const int *dep_q;   /* n_hol dependent coordinate indices */
    const int *dep_u;   /* m dependent speed indices */
    bm_fn eom;          /* out: M (n*n), F (n), (dA/dt) u (m), x' (n_x) */
    bm_fn constraints;  /* out: A (m*n) */
    bm_fn holonomic;    /* out: h (n_hol), dh/dq (n_hol*n) */
    bm_fn events;       /* out: event function values (n_events) */
    /* Table lookups (0, NULL for most models): the generated functions read
     * lookup k's value and slope in r[n_r + 2k], r[n_r + 2k + 1], at the
     * argument lookup_arguments()[k] in table lookup_table[k]. */
    int n_lookups, n_tables;
    const int *lookup_table;
    bm_fn lookup_arguments;  /* out: n_lookups arguments */
} bm_model;

typedef struct {
    const bm_model *model;
    int n_iq, n_iu;     /* independent coordinates and speeds */
    int ny;             /* reduced state size n_iq + n_iu + n_x */
    int *ind_q, *ind_u; /* their indices */
    int *piv, *piv_dep;
    double *eom, *A, *A_dep, *C, *MC, *red, *rhs, *hol, *sq, *udot;
    const bm_table *tables;  /* n_tables tables (borrowed, read only), or NULL: all 0 */
    double *r_full;          /* inputs, then looked-up values and slopes, then arguments */
} bm_work;

/* Error codes (negative returns). */
#define BM_ERR_SINGULAR_HOLONOMIC -1   /* dh/dq_dep singular: no projection */
#define BM_ERR_NO_CONVERGENCE -2       /* Newton did not reach the tolerance */
#define BM_ERR_SINGULAR_CONSTRAINTS -3 /* A_dep singular: dependent speeds undefined */
#define BM_ERR_SINGULAR_MASS -4        /* reduced mass matrix C^T M C singular */
#define BM_ERR_NOT_FINITE -5           /* NaN or inf in the state or the result */

bm_work *bm_work_new(const bm_model *model);
void bm_work_free(bm_work *w);

/* The input array the generated functions read: r itself for a model
 * without lookups, else a copy of r (n_r) followed by every lookup's value
 * and slope at (q, u, x, r, p), in the workspace (valid until the next call). */
const double *bm_full_inputs(bm_work *w, const double *q, const double *u, const double *x,
                             const double *r, const double *p);

/* Newton on h(q) = 0 for the dependent coordinates of q (in place).
 * Returns the iterations used (>= 0) or an error code. */
int bm_project(bm_work *w, double *q, const double *p, double tol, int maxit);

/* Fill the dependent entries of u from its independent entries. */
int bm_dependent_speeds(bm_work *w, const double *q, double *u, const double *p);

/* Accelerations u' (n), multipliers lam (m, or NULL) and state rates x'
 * (n_x, or NULL) for a consistent (q, u) and states x. */
int bm_accelerations(bm_work *w, const double *q, const double *u, const double *x,
                     const double *r, const double *p, double *udot, double *lam,
                     double *xdot);

/* Reduced ODE y' = f(y): y = [q_independent, u_independent, x]. q_full holds a
 * guess for the dependent coordinates on entry (warm start) and the full
 * coordinates on exit; u_full, lam receive the full speeds and multipliers. */
int bm_state_derivative(bm_work *w, const double *y, const double *r, const double *p,
                        double *q_full, double *u_full, double *ydot, double *lam,
                        double tol, int maxit);

#endif
