#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bm_constrained.h"
#include "bm_linalg.h"

static int contains(const int *list, int len, int value)
{
    for (int i = 0; i < len; i++)
        if (list[i] == value) return 1;
    return 0;
}

bm_work *bm_work_new(const bm_model *model)
{
    const int n = model->n, m = model->m, h = model->n_hol, k = n + m;
    bm_work *w = calloc(1, sizeof(bm_work));
    if (!w) return NULL;
    w->model = model;
    w->n_iq = n - h;
    w->n_iu = n - m;
    w->ind_q = malloc(sizeof(int) * (size_t)(n + 1));
    w->ind_u = malloc(sizeof(int) * (size_t)(n + 1));
    w->piv = malloc(sizeof(int) * (size_t)k);
    w->eom = malloc(sizeof(double) * (size_t)(n * n + n + m));
    w->A = malloc(sizeof(double) * (size_t)(m * n));
    w->kkt = malloc(sizeof(double) * (size_t)(k * k));
    w->rhs = malloc(sizeof(double) * (size_t)k);
    w->hol = malloc(sizeof(double) * (size_t)(h + h * n));
    w->sq = malloc(sizeof(double) * (size_t)(k * k));
    if (!w->ind_q || !w->ind_u || !w->piv || !w->eom || !w->A || !w->kkt || !w->rhs
        || !w->hol || !w->sq) {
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
    free(w->ind_q); free(w->ind_u); free(w->piv); free(w->eom); free(w->A);
    free(w->kkt); free(w->rhs); free(w->hol); free(w->sq);
    free(w);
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
    const int n = md->n, h = md->n_hol;
    if (h == 0) return 0;
    if (!all_finite(q, n)) return BM_ERR_NOT_FINITE;
    for (int it = 0; it <= maxit; it++) {
        md->holonomic(q, NULL, NULL, p, w->hol);
        if (!all_finite(w->hol, h + h * n)) return BM_ERR_NOT_FINITE;  /* fmax drops NaN */
        double worst = 0.0;
        for (int i = 0; i < h; i++) worst = fmax(worst, fabs(w->hol[i]));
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

int bm_dependent_speeds(bm_work *w, const double *q, double *u, const double *p)
{
    const bm_model *md = w->model;
    const int n = md->n, m = md->m;
    md->constraints(q, NULL, NULL, p, w->A);
    /* A_dep u_dep = -A_ind u_ind */
    for (int i = 0; i < m; i++) {
        double s = 0.0;
        for (int j = 0; j < w->n_iu; j++) s += w->A[i * n + w->ind_u[j]] * u[w->ind_u[j]];
        w->rhs[i] = -s;
        for (int j = 0; j < m; j++) w->sq[i * m + j] = w->A[i * n + md->dep_u[j]];
    }
    if (bm_lu_factor(w->sq, w->piv, m)) return BM_ERR_SINGULAR_CONSTRAINTS;
    bm_lu_solve(w->sq, w->piv, m, w->rhs);
    for (int j = 0; j < m; j++) u[md->dep_u[j]] = w->rhs[j];
    return all_finite(u, n) ? 0 : BM_ERR_NOT_FINITE;
}

int bm_accelerations(bm_work *w, const double *q, const double *u, const double *r,
                     const double *p, double *udot, double *lam)
{
    const bm_model *md = w->model;
    const int n = md->n, m = md->m, k = n + m;
    md->eom(q, u, r, p, w->eom);
    md->constraints(q, NULL, NULL, p, w->A);
    const double *M = w->eom, *F = w->eom + n * n, *bias = w->eom + n * n + n;
    double *K = w->kkt;
    for (int i = 0; i < n; i++) {
        memcpy(K + i * k, M + i * n, sizeof(double) * (size_t)n);
        for (int j = 0; j < m; j++) K[i * k + n + j] = w->A[j * n + i];
        w->rhs[i] = F[i];
    }
    for (int i = 0; i < m; i++) {
        memcpy(K + (n + i) * k, w->A + i * n, sizeof(double) * (size_t)n);
        memset(K + (n + i) * k + n, 0, sizeof(double) * (size_t)m);
        w->rhs[n + i] = -bias[i];
    }
    if (bm_lu_factor(K, w->piv, k)) return BM_ERR_SINGULAR_KKT;
    bm_lu_solve(K, w->piv, k, w->rhs);
    memcpy(udot, w->rhs, sizeof(double) * (size_t)n);
    if (lam)
        for (int j = 0; j < m; j++) lam[j] = -w->rhs[n + j];
    return all_finite(w->rhs, k) ? 0 : BM_ERR_NOT_FINITE;
}

int bm_state_derivative(bm_work *w, const double *y, const double *r, const double *p,
                        double *q_full, double *u_full, double *ydot, double *lam,
                        double tol, int maxit)
{
    const bm_model *md = w->model;
    const int n_iq = w->n_iq, n_iu = w->n_iu;
    for (int i = 0; i < n_iq; i++) q_full[w->ind_q[i]] = y[i];
    int status = bm_project(w, q_full, p, tol, maxit);
    if (status < 0) return status;
    for (int i = 0; i < n_iu; i++) u_full[w->ind_u[i]] = y[n_iq + i];
    status = bm_dependent_speeds(w, q_full, u_full, p);
    if (status < 0) return status;
    /* u' goes into the workspace tail: rhs is reused by the solves. */
    double *udot = w->sq;
    status = bm_accelerations(w, q_full, u_full, r, p, udot, lam);
    if (status < 0) return status;
    for (int i = 0; i < n_iq; i++) ydot[i] = u_full[w->ind_q[i]];
    for (int i = 0; i < n_iu; i++) ydot[n_iq + i] = udot[w->ind_u[i]];
    return 0;
}
