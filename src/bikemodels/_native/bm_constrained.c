#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bm_constrained.h"
#include "bm_linalg.h"

/* Sizes known at compile time when the build defines BM_N, BM_M and BM_NHOL
 * for the model it compiles this file into (setup.py reads the manifest):
 * the small loops then unroll. Without them, sizes are read at run time. */
#if defined(BM_N) && defined(BM_M) && defined(BM_NHOL)
#define SIZE_N(md) (BM_N)
#define SIZE_M(md) (BM_M)
#define SIZE_H(md) (BM_NHOL)
#else
#define SIZE_N(md) ((md)->n)
#define SIZE_M(md) ((md)->m)
#define SIZE_H(md) ((md)->n_hol)
#endif

static int contains(const int *list, int len, int value)
{
    for (int i = 0; i < len; i++)
        if (list[i] == value) return 1;
    return 0;
}

bm_work *bm_work_new(const bm_model *model)
{
    const int n = model->n, m = model->m, h = model->n_hol, k = n + m;
    if (n - m > BM_MAX_INDEPENDENT) return NULL;
    if (n != SIZE_N(model) || m != SIZE_M(model) || h != SIZE_H(model)) return NULL;
    bm_work *w = calloc(1, sizeof(bm_work));
    if (!w) return NULL;
    w->model = model;
    w->n_iq = n - h;
    w->n_iu = n - m;
    w->ny = w->n_iq + w->n_iu + model->n_x;
    const size_t d = sizeof(double);
    w->ind_q = malloc(sizeof(int) * (size_t)(n + 1));
    w->ind_u = malloc(sizeof(int) * (size_t)(n + 1));
    w->piv = malloc(sizeof(int) * (size_t)k);
    w->piv_dep = malloc(sizeof(int) * (size_t)(m + 1));
    w->eom = malloc(d * (size_t)(n * n + n + m + model->n_x));
    w->A = malloc(d * (size_t)(m * n + 1));
    w->A_dep = malloc(d * (size_t)(m * m + 1));
    w->C = malloc(d * (size_t)(n * n));
    w->MC = malloc(d * (size_t)(n * n));
    w->red = malloc(d * (size_t)(n * n));
    w->rhs = malloc(d * (size_t)k);
    w->hol = malloc(d * (size_t)(h + h * n + 1));
    w->sq = malloc(d * (size_t)(k * k));
    w->udot = malloc(d * (size_t)n);
    w->r_full = malloc(d * (size_t)(model->n_r + 3 * model->n_lookups + 1));
    if (!w->r_full || !w->ind_q || !w->ind_u || !w->piv || !w->piv_dep || !w->eom || !w->A || !w->A_dep
        || !w->C || !w->MC || !w->red || !w->rhs || !w->hol || !w->sq || !w->udot) {
        bm_work_free(w);
        return NULL;
    }
    for (int i = 0, a = 0, b = 0; i < n; i++) {
        if (!contains(model->dep_q, h, i)) w->ind_q[a++] = i;
        if (!contains(model->dep_u, m, i)) w->ind_u[b++] = i;
    }
    return w;
}

void bm_work_free(bm_work *w)
{
    if (!w) return;
    free(w->ind_q); free(w->ind_u); free(w->piv); free(w->piv_dep); free(w->eom);
    free(w->A); free(w->A_dep); free(w->C); free(w->MC); free(w->red); free(w->rhs);
    free(w->hol); free(w->sq); free(w->udot); free(w->r_full);
    free(w);
}

double bm_table_eval(const bm_table *t, double s, double *slope)
{
    const int n = t->n;
    *slope = 0.0;
    if (n <= 0) return 0.0;
    if (!(s > t->s[0])) return s == s ? t->f[0] : s;  /* NaN passes on */
    if (s >= t->s[n - 1]) return t->f[n - 1];
    int lo = 0, hi = n - 1;  /* s[lo] < s < s[hi]: bisection */
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (t->s[mid] <= s) lo = mid; else hi = mid;
    }
    const double h = t->s[hi] - t->s[lo], a = (s - t->s[lo]) / h, b = 1.0 - a;
    const double f0 = t->f[lo], f1 = t->f[hi], d0 = t->df[lo] * h, d1 = t->df[hi] * h;
    /* cubic Hermite basis on a in [0, 1] */
    *slope = (6.0 * a * b * (f1 - f0) + b * (b - 2.0 * a) * d0 + a * (a - 2.0 * b) * d1) / h;
    return b * b * ((1.0 + 2.0 * a) * f0 + a * d0) + a * a * ((1.0 + 2.0 * b) * f1 - b * d1);
}

const double *bm_full_inputs(bm_work *w, const double *q, const double *u, const double *x,
                             const double *r, const double *p)
{
    const bm_model *md = w->model;
    const int nl = md->n_lookups, n_r = md->n_r;
    if (nl == 0) return r;
    double *full = w->r_full, *args = full + n_r + 2 * nl;
    for (int i = 0; i < n_r; i++) full[i] = r[i];
    md->lookup_arguments(q, u, x, r, p, args);
    for (int k = 0; k < nl; k++) {
        double slope = 0.0, value = 0.0;
        if (w->tables) value = bm_table_eval(&w->tables[md->lookup_table[k]], args[k], &slope);
        full[n_r + 2 * k] = value;
        full[n_r + 2 * k + 1] = slope;
    }
    return full;
}

static int all_finite(const double *x, int len)
{
    for (int i = 0; i < len; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

int bm_project(bm_work *w, double *q, const double *p, double tol, int maxit)
{
    const bm_model *md = w->model;
    const int n = SIZE_N(md), h = SIZE_H(md);
    if (h == 0) return 0;
    if (!all_finite(q, n)) return BM_ERR_NOT_FINITE;
    for (int it = 0; it <= maxit; it++) {
        md->holonomic(q, NULL, NULL, NULL, p, w->hol);
        if (!all_finite(w->hol, h + h * n)) return BM_ERR_NOT_FINITE;  /* fmax drops NaN */
        double worst = 0.0;
        for (int i = 0; i < h; i++)
            if (fabs(w->hol[i]) > worst) worst = fabs(w->hol[i]);
        if (worst <= tol) return it;
        if (it == maxit) break;
        /* Newton step on the dependent coordinates: (dh/dq_dep) dq = -h. */
        for (int i = 0; i < h; i++) {
            w->rhs[i] = -w->hol[i];
            for (int j = 0; j < h; j++) w->sq[i * h + j] = w->hol[h + i * n + md->dep_q[j]];
        }
        if (bm_lu_factor(w->sq, w->piv, h)) return BM_ERR_SINGULAR_HOLONOMIC;
        bm_lu_solve(w->sq, w->piv, h, w->rhs);
        for (int j = 0; j < h; j++) q[md->dep_q[j]] += w->rhs[j];
    }
    return BM_ERR_NO_CONVERGENCE;
}

/* A(q) into w->A and the LU of its dependent columns into w->A_dep. */
static int factor_constraints(bm_work *w, const double *q, const double *p)
{
    const bm_model *md = w->model;
    const int n = SIZE_N(md), m = SIZE_M(md);
    md->constraints(q, NULL, NULL, NULL, p, w->A);
    if (!all_finite(w->A, m * n)) return BM_ERR_NOT_FINITE;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) w->A_dep[i * m + j] = w->A[i * n + md->dep_u[j]];
    if (bm_lu_factor(w->A_dep, w->piv_dep, m)) return BM_ERR_SINGULAR_CONSTRAINTS;
    return 0;
}

static void solve_dependent_speeds(bm_work *w, double *u)
{
    const bm_model *md = w->model;
    const int n = SIZE_N(md), m = SIZE_M(md);
    for (int i = 0; i < m; i++) {  /* A_dep u_dep = -A_ind u_ind */
        double s = 0.0;
        for (int j = 0; j < n - m; j++) s += w->A[i * n + w->ind_u[j]] * u[w->ind_u[j]];
        w->rhs[i] = -s;
    }
    bm_lu_solve(w->A_dep, w->piv_dep, m, w->rhs);
    for (int j = 0; j < m; j++) u[md->dep_u[j]] = w->rhs[j];
}

int bm_dependent_speeds(bm_work *w, const double *q, double *u, const double *p)
{
    int status = factor_constraints(w, q, p);
    if (status < 0) return status;
    solve_dependent_speeds(w, u);
    return all_finite(u, SIZE_N(w->model)) ? 0 : BM_ERR_NOT_FINITE;
}

/* Accelerations with w->A and w->A_dep current for this q.
 *
 * Null-space form: u' = C s + d with C = [I; X] (independent rows I,
 * dependent rows X = -A_dep^-1 A_ind) and d the particular solution
 * (dependent rows -A_dep^-1 (dA/dt) u), s from the reduced system
 * (C^T M C) s = C^T (F - M d). The products are taken block by block on
 * the independent / dependent partition of M,
 *     C^T M C = M_ii + Z + Z^T + X^T (M_dd X),  Z = M_id X,
 * never multiplying the identity rows of C (a third of the arithmetic of
 * forming M C in full), with the ni + 1 solves with A_dep done together.
 * This solve was the largest share of a braking-model right-hand side;
 * bench/bench_braking.py measures the whole call. */
static int partitioned_accelerations(bm_work *w, const double *q, const double *u,
                                     const double *x, const double *r, const double *p,
                                     double *udot, double *lam)
{
    const bm_model *md = w->model;
    const int n = SIZE_N(md), m = SIZE_M(md), ni = n - m, nr = ni + 1;
    const int *restrict dep = md->dep_u, *restrict ind = w->ind_u;
    md->eom(q, u, x, bm_full_inputs(w, q, u, x, r, p), p, w->eom);
    const double *restrict M = w->eom, *restrict F = w->eom + n * n,
                 *restrict bias = w->eom + n * n + n;
    const double *restrict A = w->A;
    /* X (m x nr, row-major): columns -A[:, ind_k] then -(dA/dt) u, solved
     * with A_dep: the dependent rows of C's columns, then those of d. */
    double *restrict X = w->sq;
    for (int i = 0; i < m; i++) {
        for (int k = 0; k < ni; k++) X[i * nr + k] = -A[i * n + ind[k]];
        X[i * nr + ni] = -bias[i];
    }
    bm_lu_solve_columns(w->A_dep, w->piv_dep, m, X, nr);

    /* Blocks of M: M_id (ni x m) and M_dd (m x m), row-major; then Z. */
    double *restrict Mid = w->C, *restrict Mdd = w->C + ni * m,
           *restrict Z = w->C + n * m;
    for (int a = 0; a < ni; a++)
        for (int i = 0; i < m; i++) Mid[a * m + i] = M[ind[a] * n + dep[i]];
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) Mdd[i * m + j] = M[dep[i] * n + dep[j]];
    /* Y = M_dd X (m x nr); g_d = F_dep - M_dd d. */
    double *restrict Y = w->MC, *restrict gd = w->rhs;
    for (int i = 0; i < m; i++) {
        double *yi = Y + i * nr;
        for (int k = 0; k < nr; k++) yi[k] = 0.0;
        for (int j = 0; j < m; j++) {
            const double f = Mdd[i * m + j], *xj = X + j * nr;
            for (int k = 0; k < nr; k++) yi[k] += f * xj[k];
        }
        gd[i] = F[dep[i]] - yi[ni];
    }
    /* Z = M_id X (ni x ni, the C columns only); s = C^T (F - M d). */
    double s[BM_MAX_INDEPENDENT];
    for (int a = 0; a < ni; a++) {
        double *za = Z + a * ni, acc = F[ind[a]];
        for (int b = 0; b < ni; b++) za[b] = 0.0;
        for (int i = 0; i < m; i++) {
            const double f = Mid[a * m + i], *xi = X + i * nr;
            for (int b = 0; b < ni; b++) za[b] += f * xi[b];
            acc += xi[a] * gd[i] - f * xi[ni];
        }
        s[a] = acc;
    }
    /* R = M_ii + Z + Z^T + X^T Y (symmetric). */
    double *restrict R = w->red;
    for (int a = 0; a < ni; a++) {
        double *ra = R + a * ni;
        for (int b = 0; b < ni; b++)
            ra[b] = M[ind[a] * n + ind[b]] + Z[a * ni + b] + Z[b * ni + a];
    }
    for (int i = 0; i < m; i++) {
        const double *xi = X + i * nr, *yi = Y + i * nr;
        for (int a = 0; a < ni; a++) {
            const double f = xi[a];
            double *ra = R + a * ni;
            for (int b = 0; b < ni; b++) ra[b] += f * yi[b];
        }
    }
    if (bm_lu_factor(R, w->piv, ni)) return BM_ERR_SINGULAR_MASS;
    bm_lu_solve(R, w->piv, ni, s);
    for (int a = 0; a < ni; a++) udot[ind[a]] = s[a];
    for (int i = 0; i < m; i++) {
        const double *xi = X + i * nr;
        double acc = xi[ni];
        for (int a = 0; a < ni; a++) acc += xi[a] * s[a];
        udot[dep[i]] = acc;
    }
    if (lam) {  /* A_dep^T lam = (M u' - F)_dep */
        for (int i = 0; i < m; i++) {
            const double *row = M + dep[i] * n;
            double v = -F[dep[i]];
            for (int j = 0; j < n; j++) v += row[j] * udot[j];
            lam[i] = v;
        }
        bm_lu_solve_transposed(w->A_dep, w->piv_dep, m, lam);
        if (!all_finite(lam, m)) return BM_ERR_NOT_FINITE;
    }
    return all_finite(udot, n) ? 0 : BM_ERR_NOT_FINITE;
}

/* x' sits after M, F and (dA/dt) u in the eom output. */
static int copy_state_rates(const bm_work *w, double *xdot)
{
    const bm_model *md = w->model;
    const int n = SIZE_N(md), n_x = md->n_x;
    const double *g = w->eom + n * n + n + SIZE_M(md);
    for (int i = 0; i < n_x; i++) xdot[i] = g[i];
    return all_finite(xdot, n_x) ? 0 : BM_ERR_NOT_FINITE;
}

int bm_accelerations(bm_work *w, const double *q, const double *u, const double *x,
                     const double *r, const double *p, double *udot, double *lam,
                     double *xdot)
{
    int status = factor_constraints(w, q, p);
    if (status < 0) return status;
    status = partitioned_accelerations(w, q, u, x, r, p, udot, lam);
    if (status < 0 || !xdot) return status;
    return copy_state_rates(w, xdot);
}

int bm_state_derivative(bm_work *w, const double *y, const double *r, const double *p,
                        double *q_full, double *u_full, double *ydot, double *lam,
                        double tol, int maxit)
{
    const int n_iq = w->n_iq, n_iu = w->n_iu;
    for (int i = 0; i < n_iq; i++) q_full[w->ind_q[i]] = y[i];
    int status = bm_project(w, q_full, p, tol, maxit);
    if (status < 0) return status;
    status = factor_constraints(w, q_full, p);
    if (status < 0) return status;
    for (int i = 0; i < n_iu; i++) u_full[w->ind_u[i]] = y[n_iq + i];
    solve_dependent_speeds(w, u_full);
    const double *x = y + n_iq + n_iu;
    status = partitioned_accelerations(w, q_full, u_full, x, r, p, w->udot, lam);
    if (status < 0) return status;
    for (int i = 0; i < n_iq; i++) ydot[i] = u_full[w->ind_q[i]];
    for (int i = 0; i < n_iu; i++) ydot[n_iq + i] = w->udot[w->ind_u[i]];
    return copy_state_rates(w, ydot + n_iq + n_iu);
}
