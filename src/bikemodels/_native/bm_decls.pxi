# Declarations of the shared native machinery (bm_constrained.h), for the
# generated model shims: included before the shim defines its descriptor.

cdef extern from "bm_constrained.h" nogil:
    ctypedef void (*bm_fn)(const double *q, const double *u, const double *x,
                           const double *r, const double *p, double *out)
    ctypedef struct bm_table:
        int n
        const double *s
        const double *f
        const double *df
    ctypedef struct bm_model:
        int n, n_r, n_p, n_hol, m, n_x, n_events
        const int *dep_q
        const int *dep_u
        bm_fn eom
        bm_fn constraints
        bm_fn holonomic
        bm_fn events
        int n_lookups, n_tables
        const int *lookup_table
        bm_fn lookup_arguments
    ctypedef struct bm_work:
        int n_iq, n_iu, ny
        int *ind_q
        int *ind_u
        const bm_table *tables
    double bm_table_eval(const bm_table *t, double s, double *slope)
    const double *bm_full_inputs(bm_work *w, const double *q, const double *u,
                                 const double *x, const double *r, const double *p)
    bm_work *bm_work_new(const bm_model *model)
    void bm_work_free(bm_work *w)
    int bm_project(bm_work *w, double *q, const double *p, double tol, int maxit)
    int bm_dependent_speeds(bm_work *w, const double *q, double *u, const double *p)
    int bm_accelerations(bm_work *w, const double *q, const double *u, const double *x,
                         const double *r, const double *p, double *udot, double *lam,
                         double *xdot)
    int bm_state_derivative(bm_work *w, const double *y, const double *r, const double *p,
                            double *q_full, double *u_full, double *ydot, double *lam,
                            double tol, int maxit)


cdef extern from "bm_integrate.h" nogil:
    ctypedef struct bm_inputs:
        int n_times
        const double *times
        const double *values
    ctypedef struct bm_event:
        int kind, index, direction, terminal
        double level
    ctypedef struct bm_problem:
        double *q
        double *u
        double *lam
        double *r
        long evaluations
        const double *atol_vector
        long *limiting
        int sundials_dense
        double max_step
        double *q_rows
    ctypedef struct bm_jacobian_reuse:
        int max_calls, calls
        double gamma_h
    ctypedef struct bm_integration_stats:
        long steps, rejected, evaluations, jacobians
        long err_fails, conv_fails, newton_iters, jac_evaluations, event_evaluations
        int last_order
        int status
        double t_failed
        int n_out, n_found, terminal
        double t_stop
        char message[160]
    ctypedef struct bm_event_log:
        int capacity
        double *t
        int *which
        double *y
    int bm_problem_init(bm_problem *P, bm_work *w, const double *p, bm_inputs inputs,
                        const bm_event *events, int n_events, double *q_guess,
                        double proj_tol)
    void bm_problem_free(bm_problem *P)
    void bm_inputs_at(const bm_inputs *inputs, int n_r, double t, double *r)
    int bm_rhs(bm_problem *P, double t, const double *y, double *ydot)
    int bm_integrate_dp5(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                         double rtol, double atol, long max_steps, double *out,
                         double *y_stop, bm_event_log *log, bm_integration_stats *stats)
    int bm_integrate_cvode(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                           double rtol, double atol, long max_steps, double *out,
                           double *y_stop, bm_event_log *log, bm_integration_stats *stats)
    int bm_fixed_step(bm_problem *P, double t, double *y, double dt, int substeps,
                      int max_substeps, double rtol, const double *atol, double *work,
                      int *piv, bm_jacobian_reuse *reuse, bm_integration_stats *stats)
    ctypedef int (*bm_controller)(double t, const double *y, const double *q, const double *u,
                                  double *r, void *user) noexcept nogil
    int bm_fixed_step_loop(bm_problem *P, double *t, double *y, double dt, long n_steps,
                           int substeps, int max_substeps, double rtol, const double *atol,
                           double *work, int *piv, bm_jacobian_reuse *reuse,
                           bm_controller controller, void *user, const double *r_min,
                           const double *r_max,
                           double *y_rows, double *r_rows, long *taken, int *stopped,
                           bm_integration_stats *stats)
