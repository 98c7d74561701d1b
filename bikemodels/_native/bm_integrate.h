/* A compiled adaptive integrator for the reduced ODE of any model: the
 * Dormand-Prince 5(4) pair with its free 4th-order dense output (Hairer,
 * Norsett & Wanner, Solving ODEs I, sec. II.4-II.6; as in their DOPRI5). */
#ifndef BM_INTEGRATE_H
#define BM_INTEGRATE_H

#include "bm_constrained.h"

typedef struct {
    long steps, rejected, evaluations;
    int status;        /* 0 ok, else a BM_ERR_* code or BM_ERR_INTEGRATION_* */
    double t_failed;   /* time of a failed right-hand side, if any */
} bm_integration_stats;

#define BM_ERR_STEP_TOO_SMALL -10
#define BM_ERR_TOO_MANY_STEPS -11

/* Integrate y' = f(y) from t_eval[0] to t_eval[n_eval - 1] (increasing),
 * writing y at each t_eval into out (n_eval x ny, row-major). q_full is the
 * warm start of the dependent coordinates and is updated. */
int bm_integrate(bm_work *w, const double *y0, const double *t_eval, int n_eval,
                 const double *r, const double *p, double *q_full, double rtol,
                 double atol, long max_steps, double proj_tol, double *out,
                 bm_integration_stats *stats);

#endif
