#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bm_integrate.h"
#include "bm_linalg.h"

/* ---- the problem: inputs, right-hand side, events ---------------------- */

int bm_problem_init(bm_problem *P, bm_work *w, const double *p, bm_inputs inputs,
                    const bm_event *events, int n_events, double *q_guess, double proj_tol)
{
    const bm_model *md = w->model;
    memset(P, 0, sizeof(*P));
    P->w = w;
    P->p = p;
    P->inputs = inputs;
    P->events = events;
    P->n_events = n_events;
    P->proj_tol = proj_tol;
    P->q = q_guess;
    /* one block: u (n), lam (m), r (n_r), gfun (n_events), ydot (ny) */
    const size_t len = (size_t)(md->n + md->m + md->n_r + md->n_events + w->ny + 1);
    P->u = calloc(len, sizeof(double));
    if (!P->u) return BM_ERR_NO_MEMORY;
    P->lam = P->u + md->n;
    P->r = P->lam + md->m;
    P->gfun = P->r + md->n_r;
    P->ydot = P->gfun + md->n_events;
    bm_inputs_at(&P->inputs, md->n_r, 0.0, P->r);
    return 0;
}

void bm_problem_free(bm_problem *P)
{
    free(P->u);
    P->u = NULL;
}

void bm_inputs_at(const bm_inputs *in, int n_r, double t, double *r)
{
    const int n = in->n_times;
    const double *T = in->times, *V = in->values;
    if (n == 0) {  /* constant */
        for (int j = 0; j < n_r; j++) r[j] = V ? V[j] : 0.0;
        return;
    }
    if (n == 1 || t <= T[0]) {
        for (int j = 0; j < n_r; j++) r[j] = V[j];
        return;
    }
    if (t >= T[n - 1]) {
        for (int j = 0; j < n_r; j++) r[j] = V[(size_t)(n - 1) * n_r + j];
        return;
    }
    int lo = 0, hi = n - 1;  /* T[lo] <= t < T[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (T[mid] <= t) lo = mid; else hi = mid;
    }
    const double s = (t - T[lo]) / (T[hi] - T[lo]);
    const double *a = V + (size_t)lo * n_r, *b = V + (size_t)hi * n_r;
    for (int j = 0; j < n_r; j++) r[j] = a[j] + s * (b[j] - a[j]);
}

double bm_inputs_next_break(const bm_inputs *in, double t)
{
    const int n = in->n_times;
    const double *T = in->times;
    if (n < 2 || t >= T[n - 1]) return INFINITY;
    if (t < T[0]) return T[0];
    int lo = 0, hi = n - 1;  /* smallest T[k] > t */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (T[mid] <= t) lo = mid; else hi = mid;
    }
    return T[hi];
}

void bm_note_output_row(bm_problem *P, int row)
{
    if (P->q_rows)
        memcpy(P->q_rows + (size_t)row * P->w->model->n, P->q,
               sizeof(double) * (size_t)P->w->model->n);
}

int bm_rhs(bm_problem *P, double t, const double *y, double *ydot)
{
    const bm_model *md = P->w->model;
    P->evaluations++;
    if (P->inputs.n_times > 0) bm_inputs_at(&P->inputs, md->n_r, t, P->r);
    return bm_state_derivative(P->w, y, P->r, P->p, P->q, P->u, ydot,
                               md->m ? P->lam : NULL, P->proj_tol, 50);
}

/* Event values from the last evaluation (q, u, lam, r current for y). */
static void events_from_last(bm_problem *P, const double *y, double *g)
{
    const bm_model *md = P->w->model;
    const double *x = y + P->w->n_iq + P->w->n_iu;
    if (md->n_events > 0 && md->events)
        md->events(P->q, P->u, md->n_x ? x : NULL,
                   bm_full_inputs(P->w, P->q, P->u, md->n_x ? x : NULL, P->r, P->p), P->p,
                   P->gfun);
    for (int k = 0; k < P->n_events; k++) {
        const bm_event *e = P->events + k;
        double v = e->kind == BM_EVENT_FUNCTION ? P->gfun[e->index]
                 : e->kind == BM_EVENT_MULTIPLIER ? P->lam[e->index] : y[e->index];
        g[k] = v - e->level;
    }
}

/* Event values need the full q and u (and r), not the accelerations: unless
 * an event watches a multiplier, project and solve the dependent speeds only
 * and skip the mass matrix and the KKT solve (most of a right-hand side). */
int bm_event_values(bm_problem *P, double t, const double *y, double *g)
{
    const bm_work *w = P->w;
    const bm_model *md = w->model;
    int need_lam = 0;
    for (int k = 0; k < P->n_events; k++)
        if (P->events[k].kind == BM_EVENT_MULTIPLIER) need_lam = 1;
    if (need_lam) {
        int status = bm_rhs(P, t, y, P->ydot);
        if (status < 0) return status;
    } else {
        if (P->inputs.n_times > 0) bm_inputs_at(&P->inputs, md->n_r, t, P->r);
        for (int i = 0; i < w->n_iq; i++) P->q[w->ind_q[i]] = y[i];
        int status = bm_project(P->w, P->q, P->p, P->proj_tol, 50);
        if (status < 0) return status;
        for (int i = 0; i < w->n_iu; i++) P->u[w->ind_u[i]] = y[w->n_iq + i];
        status = bm_dependent_speeds(P->w, P->q, P->u, P->p);
        if (status < 0) return status;
    }
    events_from_last(P, y, g);
    for (int k = 0; k < P->n_events; k++)
        if (!isfinite(g[k])) return BM_ERR_NOT_FINITE;
    return 0;
}

/* Does event k cross from g0 to g1 in its direction? */
static int crosses(const bm_event *e, double g0, double g1)
{
    int up = g0 < 0.0 && g1 >= 0.0, down = g0 > 0.0 && g1 <= 0.0;
    return e->direction > 0 ? up : e->direction < 0 ? down : (up || down);
}

/* ---- Dormand-Prince 5(4) ----------------------------------------------- */

static const double C2 = 1.0 / 5, C3 = 3.0 / 10, C4 = 4.0 / 5, C5 = 8.0 / 9;
static const double A21 = 1.0 / 5;
static const double A31 = 3.0 / 40, A32 = 9.0 / 40;
static const double A41 = 44.0 / 45, A42 = -56.0 / 15, A43 = 32.0 / 9;
static const double A51 = 19372.0 / 6561, A52 = -25360.0 / 2187, A53 = 64448.0 / 6561,
                    A54 = -212.0 / 729;
static const double A61 = 9017.0 / 3168, A62 = -355.0 / 33, A63 = 46732.0 / 5247,
                    A64 = 49.0 / 176, A65 = -5103.0 / 18656;
static const double A71 = 35.0 / 384, A73 = 500.0 / 1113, A74 = 125.0 / 192,
                    A75 = -2187.0 / 6784, A76 = 11.0 / 84;
/* Error estimate: 5th minus embedded 4th order weights. */
static const double E1 = 71.0 / 57600, E3 = -71.0 / 16695, E4 = 71.0 / 1920,
                    E5 = -17253.0 / 339200, E6 = 22.0 / 525, E7 = -1.0 / 40;
/* Dense output weights. */
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

/* Weighted RMS of a local error estimate: scale atol (or atolv[i], one per
 * entry, when not NULL) + rtol max(|y0|, |y1|). */
static double error_norm(const double *err, const double *y0, const double *y1, int n,
                         double rtol, double atol, const double *atolv)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        double scale = (atolv ? atolv[i] : atol) + rtol * fmax(fabs(y0[i]), fabs(y1[i]));
        double e = err[i] / scale;
        s += e * e;
    }
    return n ? sqrt(s / n) : 0.0;
}

/* The continuous extension of one accepted step: y(t + th h). */
typedef struct {
    int n;
    double h;
    const double *y, *k7, *r2, *r3, *r5;
} dp5_dense;

static void dense_at(const dp5_dense *d, double th, double *out)
{
    const double th1 = 1.0 - th;
    for (int i = 0; i < d->n; i++) {
        double r4 = d->r2[i] - d->h * d->k7[i] - d->r3[i];
        out[i] = d->y[i] + th * (d->r2[i] + th1 * (d->r3[i] + th * (r4 + th1 * d->r5[i])));
    }
}

/* Root of event k in (0, 1] of the step by the Illinois method on the dense
 * output; each trial evaluates the full state there. Returns th or < 0. */
static double locate(bm_problem *P, const dp5_dense *d, int k, double g0, double g1,
                     double t, double *ytmp, double *gtmp, int *status)
{
    double a = 0.0, b = 1.0, ga = g0, gb = g1;
    int side = 0;
    const double xtol = 4e-16 * (fabs(t) + fabs(d->h)) / fabs(d->h) + 1e-15;
    for (int it = 0; it < 100 && b - a > xtol; it++) {
        double c = (ga * b - gb * a) / (ga - gb);  /* regula falsi */
        if (!(c > a && c < b)) c = 0.5 * (a + b);
        dense_at(d, c, ytmp);
        if ((*status = bm_event_values(P, t + c * d->h, ytmp, gtmp)) < 0) return -1.0;
        double gc = gtmp[k];
        if ((gc < 0.0) == (gb < 0.0) && gc != 0.0) {  /* root in [a, c] */
            b = c; gb = gc;
            if (side == -1) ga *= 0.5;  /* Illinois: halve the stale end */
            side = -1;
        } else if (gc == 0.0) {
            return c;
        } else {                        /* root in [c, b] */
            a = c; ga = gc;
            if (side == +1) gb *= 0.5;
            side = +1;
        }
    }
    return b;  /* the end past the crossing */
}

int bm_integrate_dp5(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                     double rtol, double atol, long max_steps, double *out, double *y_stop,
                     bm_event_log *log, bm_integration_stats *stats)
{
    const int n = P->w->ny, ne = P->n_events;
    memset(stats, 0, sizeof(*stats));
    stats->terminal = -1;
    double *buf = malloc(sizeof(double) * (size_t)(n * 15 + 4 * ne + 4 + P->w->model->n));
    if (!buf) return stats->status = BM_ERR_NO_MEMORY;
    double *y = buf, *k1 = y + n, *k2 = k1 + n, *k3 = k2 + n, *k4 = k3 + n, *k5 = k4 + n,
           *k6 = k5 + n, *k7 = k6 + n, *yt = k7 + n, *ynew = yt + n, *err = ynew + n,
           *r2 = err + n, *r3 = r2 + n, *r5 = r3 + n, *ytmp = r5 + n;
    double *g_old = ytmp + n, *g_new = g_old + ne + 1, *gtmp = g_new + ne + 1,
           *th_root = gtmp + ne + 1, *q_save = th_root + ne + 1;
    int status = 0, next = 0;
    double t = t_eval[0], t_end = t_eval[n_eval - 1];
    P->evaluations = 0;
    memcpy(y, y0, sizeof(double) * (size_t)n);
    memcpy(out, y, sizeof(double) * (size_t)n);
    next = 1;
    if ((status = bm_rhs(P, t, y, k1)) < 0) goto fail;
    bm_note_output_row(P, 0);
    if (ne > 0) events_from_last(P, y, g_old);

    /* Initial step (Hairer's heuristic): h ~ 0.01 |y| / |y'|, then refined. */
    double d0 = 0, d1 = 0;
    for (int i = 0; i < n; i++) {
        double sc = atol + rtol * fabs(y[i]);
        d0 += (y[i] / sc) * (y[i] / sc);
        d1 += (k1[i] / sc) * (k1[i] / sc);
    }
    d0 = sqrt(d0 / n); d1 = sqrt(d1 / n);
    double h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h = fmin(h, t_end - t);
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * k1[i];
    if ((status = bm_rhs(P, t + h, yt, k2)) < 0) goto fail;
    double d2 = 0;
    for (int i = 0; i < n; i++) {
        double sc = atol + rtol * fabs(y[i]);
        d2 += ((k2[i] - k1[i]) / sc) * ((k2[i] - k1[i]) / sc);
    }
    d2 = sqrt(d2 / n) / h;
    double h1 = (fmax(d1, d2) <= 1e-15) ? fmax(1e-6, h * 1e-3) : pow(0.01 / fmax(d1, d2), 0.2);
    h = fmin(fmin(100 * h, h1), t_end - t);

    int rejected_last = 0;
    while (t < t_end) {
        if (stats->steps + stats->rejected >= max_steps) { status = BM_ERR_TOO_MANY_STEPS; goto fail; }
        if (h < 1e-14 * fmax(1.0, fabs(t))) { status = BM_ERR_STEP_TOO_SMALL; goto fail; }
        /* never straddle the end or a kink of the inputs */
        const double t_lim = fmin(t_end, bm_inputs_next_break(&P->inputs, t));
        int clipped = 0;
        if (P->max_step > 0.0 && h > P->max_step) h = P->max_step;
        if (t + h > t_lim) { h = t_lim - t; clipped = 1; }
        memcpy(q_save, P->q, sizeof(double) * (size_t)P->w->model->n);
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * A21 * k1[i];
        if ((status = bm_rhs(P, t + C2 * h, yt, k2)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        if ((status = bm_rhs(P, t + C3 * h, yt, k3)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        if ((status = bm_rhs(P, t + C4 * h, yt, k4)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        if ((status = bm_rhs(P, t + C5 * h, yt, k5)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                                + A65 * k5[i]);
        if ((status = bm_rhs(P, t + h, yt, k6)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++)
            ynew[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i]
                                  + A76 * k6[i]);
        const double t_new = clipped ? t_lim : t + h;
        if ((status = bm_rhs(P, t_new, ynew, k7)) < 0) goto stage_failed;
        for (int i = 0; i < n; i++)
            err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i]
                          + E7 * k7[i]);
        double e = error_norm(err, y, ynew, n, rtol, atol, NULL);
        if (!isfinite(e)) e = 1e10;
        if (0) {
        stage_failed:  /* a trial stage left the model's domain: a smaller step */
            memcpy(P->q, q_save, sizeof(double) * (size_t)P->w->model->n);
            if (h < 4e-14 * fmax(1.0, fabs(t))) goto fail;
            stats->rejected++;
            h *= 0.25;
            rejected_last = 1;
            continue;
        }
        if (e > 1.0) {  /* reject: shrink, never by more than 5x */
            stats->rejected++;
            h *= fmax(0.2, 0.9 * pow(e, -0.2));
            rejected_last = 1;
            continue;
        }
        /* Accept. k7 left q, u, lam of ynew in the problem: events there. */
        if (ne > 0) events_from_last(P, ynew, g_new);
        for (int i = 0; i < n; i++) {
            double dy = ynew[i] - y[i];
            r2[i] = dy;
            r3[i] = h * k1[i] - dy;
            r5[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i]
                         + D7 * k7[i]);
        }
        dp5_dense dense = {n, h, y, k7, r2, r3, r5};
        double t_cut = t_new;  /* a terminal event moves the end of this step */
        if (ne > 0) {
            /* every crossing of this step, located, then logged in time order */
            int n_cross = 0;
            for (int k = 0; k < ne; k++) {
                th_root[k] = -1.0;
                if (!crosses(P->events + k, g_old[k], g_new[k])) continue;
                th_root[k] = locate(P, &dense, k, g_old[k], g_new[k], t, ytmp, gtmp, &status);
                if (status < 0) goto fail;
                n_cross++;
            }
            while (n_cross-- > 0) {
                int first = -1;
                for (int k = 0; k < ne; k++)
                    if (th_root[k] >= 0.0 && (first < 0 || th_root[k] < th_root[first])) first = k;
                const double t_ev = t + th_root[first] * h;
                th_root[first] = -1.0;
                if (log && stats->n_found < log->capacity) {
                    int slot = stats->n_found++;
                    log->t[slot] = t_ev;
                    log->which[slot] = first;
                    dense_at(&dense, (t_ev - t) / h, log->y + (size_t)slot * n);
                }
                if (P->events[first].terminal) {
                    stats->terminal = first;
                    t_cut = t_ev;
                    break;
                }
            }
        }
        while (next < n_eval && t_eval[next] <= t_cut) {
            dense_at(&dense, (t_eval[next] - t) / h, out + (size_t)next * n);
            bm_note_output_row(P, next);
            next++;
        }
        stats->steps++;
        if (t_cut < t_new) {  /* terminal event: state there, and stop */
            dense_at(&dense, (t_cut - t) / h, y_stop);
            stats->n_out = next;
            stats->t_stop = t_cut;
            stats->evaluations = P->evaluations;
            /* leave q, u, lam of the problem at the stopping state */
            if ((status = bm_rhs(P, t_cut, y_stop, ytmp)) < 0) goto fail;
            stats->evaluations = P->evaluations;
            free(buf);
            return 0;
        }
        t = t_new;
        memcpy(y, ynew, sizeof(double) * (size_t)n);
        memcpy(k1, k7, sizeof(double) * (size_t)n);  /* first same as last */
        if (ne > 0) memcpy(g_old, g_new, sizeof(double) * (size_t)ne);
        double factor = fmin(5.0, fmax(0.2, 0.9 * pow(fmax(e, 1e-10), -0.2)));
        if (rejected_last) factor = fmin(1.0, factor);  /* no growth right after a reject */
        rejected_last = 0;
        h *= factor;
    }
    while (next < n_eval) {  /* t_end itself */
        memcpy(out + (size_t)next * n, y, sizeof(double) * (size_t)n);
        bm_note_output_row(P, next);
        next++;
    }
    memcpy(y_stop, y, sizeof(double) * (size_t)n);
    stats->n_out = next;
    stats->t_stop = t;
    stats->evaluations = P->evaluations;
    free(buf);
    return 0;
fail:  /* the last accepted state is the stopping state */
    memcpy(y_stop, y, sizeof(double) * (size_t)n);
    stats->evaluations = P->evaluations;
    stats->status = status;
    stats->t_failed = t;
    stats->t_stop = t;
    stats->n_out = next;
    free(buf);
    return status;
}

/* ---- fixed step: ROS2 ----------------------------------------------------
 * W = I - gamma h J,  W k1 = f(t, y),  W k2 = f(t + h, y + h k1) - 2 k1,
 * y+ = y + h (3/2 k1 + 1/2 k2),  gamma = 1 + 1/sqrt(2). Order 2 for any W
 * (a W-method), so one Jacobian serves several substeps.
 *
 * Error control (rtol > 0): the embedded linearly implicit Euler y + h k1
 * gives the estimate h (k1 + k2) / 2 (Verwer et al. 1999, sec. 2). A
 * substep whose weighted RMS estimate exceeds 1 is redone at half the step
 * with a fresh Jacobian at the current state: a Jacobian taken where a
 * stiff law saturates (the brake's atan just off lock) does not see the
 * stiffness the step runs into, and the linearly implicit step can then
 * settle into a spurious cycle. Halving stops at max_substeps substeps per
 * call, so the cost stays bounded; substeps accepted above the tolerance
 * there are counted in stats->err_fails. With a Jacobian kept from an
 * earlier call (bm_jacobian_reuse), a failed substep is first redone at the
 * same step with a Jacobian at its start, and only then halved. */

/* J = df/dy by forward differences, column by column. */
static int fixed_step_jacobian(bm_problem *P, double t, double *y, const double *f0, double *fj,
                               double *J, bm_integration_stats *stats)
{
    const int n = P->w->ny;
    for (int j = 0; j < n; j++) {
        const double yj = y[j], dj = 1.4901161193847656e-08 * fmax(fabs(yj), 1.0);
        y[j] = yj + dj;
        const int status = bm_rhs(P, t, y, fj);
        y[j] = yj;
        if (status < 0) return status;
        for (int i = 0; i < n; i++) J[(size_t)i * n + j] = (fj[i] - f0[i]) / dj;
    }
    stats->jacobians++;
    return 0;
}

/* W = I - gamma h J, LU-factored in place. */
static int fixed_step_matrix(int n, const double *J, double gamma_h, double *W, int *piv)
{
    for (size_t k = 0; k < (size_t)n * n; k++) W[k] = -gamma_h * J[k];
    for (int i = 0; i < n; i++) W[(size_t)i * n + i] += 1.0;
    return bm_lu_factor(W, piv, n) ? BM_ERR_SINGULAR_MASS : 0;
}

/* J at (ts, y) and W for gamma h; noted in reuse (NULL: not kept). */
static int fresh_jacobian(bm_problem *P, double ts, double *y, const double *f0, double *fj,
                          double *J, double gamma_h, double *W, int *piv,
                          bm_jacobian_reuse *reuse, bm_integration_stats *stats)
{
    const int n = P->w->ny;
    if (reuse) reuse->calls = 0;  /* J is being overwritten */
    int status = fixed_step_jacobian(P, ts, y, f0, fj, J, stats);
    if (status == 0) status = fixed_step_matrix(n, J, gamma_h, W, piv);
    if (status == 0 && reuse) {
        reuse->calls = 1;
        reuse->gamma_h = gamma_h;
    }
    return status;
}

static int fixed_step_run(bm_problem *P, double t, double *y, double dt, int substeps,
                          int max_substeps, double rtol, const double *atol, double *work,
                          int *piv, bm_jacobian_reuse *reuse, bm_integration_stats *stats)
{
    const int n = P->w->ny;
    const double gamma = 1.0 + 1.0 / sqrt(2.0);
    double *J = work, *W = J + (size_t)n * n, *f0 = W + (size_t)n * n, *k1 = f0 + n,
           *k2 = k1 + n, *yt = k2 + n, *fj = yt + n;
    double h = dt / substeps, ts = t;
    int status, done = 0, left = substeps;  /* substeps taken, substeps of size h to go */
    const long evals0 = P->evaluations;
    if (rtol <= 0.0 && reuse) {  /* an old Jacobian only under error control */
        reuse->calls = 0;
        reuse = NULL;
    }
    /* kept: the Jacobian in use is from an earlier call */
    int kept = reuse && reuse->calls > 0 && reuse->calls < reuse->max_calls;
    if ((status = bm_rhs(P, t, y, f0)) < 0) goto fail;
    if (kept) {
        reuse->calls++;
        if (reuse->gamma_h != gamma * h) {
            if ((status = fixed_step_matrix(n, J, gamma * h, W, piv)) < 0) goto fail;
            reuse->gamma_h = gamma * h;
        }
    } else if ((status = fresh_jacobian(P, t, y, f0, fj, J, gamma * h, W, piv, reuse,
                                        stats)) < 0) {
        goto fail;
    }
    while (left > 0) {
        const int can_halve = rtol > 0.0 && done + 2 * left <= max_substeps;
        memcpy(k1, f0, sizeof(double) * (size_t)n);
        bm_lu_solve(W, piv, n, k1);
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * k1[i];
        status = bm_rhs(P, ts + h, yt, k2);
        /* a trial state the model cannot evaluate (no projection, NaN) is a
         * step too long, as in CVODE's recoverable failures, while halving is left */
        if (status < 0 && !((can_halve || kept) && status >= BM_ERR_NOT_FINITE)) goto fail;
        if (status >= 0) {
            for (int i = 0; i < n; i++) k2[i] -= 2.0 * k1[i];
            bm_lu_solve(W, piv, n, k2);
        }
        if (status >= 0 && rtol > 0.0)  /* the estimate, in yt (the trial state is spent) */
            for (int i = 0; i < n; i++) yt[i] = 0.5 * h * (k1[i] + k2[i]);
        if (status < 0 || (rtol > 0.0 && error_norm(yt, y, y, n, rtol, 0.0, atol) > 1.0)) {
            if (kept) {  /* first the same step with a Jacobian at this state */
                kept = 0;
                stats->rejected++;
                status = fresh_jacobian(P, ts, y, f0, fj, J, gamma * h, W, piv, reuse, stats);
                if (status < 0 && status != BM_ERR_SINGULAR_MASS) goto fail;
                if (status == 0) continue;
            }
            if (can_halve) {  /* redo at h / 2 with a Jacobian at this state */
                do {  /* (a singular W = I - gamma h J at this h: halve again) */
                    h *= 0.5;
                    left *= 2;
                    stats->rejected++;
                    status = fresh_jacobian(P, ts, y, f0, fj, J, gamma * h, W, piv, reuse,
                                            stats);
                } while (status == BM_ERR_SINGULAR_MASS && done + 2 * left <= max_substeps);
                if (status < 0) goto fail;
                continue;
            }
            if (status < 0) goto fail;
            stats->err_fails++;  /* at the bound: accepted above the tolerance */
        }
        for (int i = 0; i < n; i++) y[i] += h * (1.5 * k1[i] + 0.5 * k2[i]);
        ts += h;
        done++;
        left--;
        stats->steps++;
        /* f at the new state: the next substep's k1, or q, u, lam at the end */
        if ((status = bm_rhs(P, left ? ts : t + dt, y, f0)) < 0) goto fail;
    }
    stats->evaluations += P->evaluations - evals0;
    return 0;
fail:
    if (reuse) reuse->calls = 0;  /* J or W may be half made */
    stats->evaluations += P->evaluations - evals0;
    stats->status = status;
    stats->t_failed = ts;
    return status;
}

int bm_fixed_step(bm_problem *P, double t, double *y, double dt, int substeps, int max_substeps,
                  double rtol, const double *atol, double *work, int *piv,
                  bm_jacobian_reuse *reuse, bm_integration_stats *stats)
{
    const int n = P->w->ny, n_q = P->w->model->n;
    const size_t y_bytes = sizeof(double) * (size_t)n, q_bytes = sizeof(double) * (size_t)n_q;
    double *saved = work + (size_t)n * (2 * n + 6), *saved_q = saved + n;
    memcpy(saved, y, y_bytes);  /* the state before the call, kept should it fail */
    memcpy(saved_q, P->q, q_bytes);
    int status = fixed_step_run(P, t, y, dt, substeps, max_substeps, rtol, atol, work, piv,
                                reuse, stats);
    if (status < 0 && rtol > 0.0 && status >= BM_ERR_NOT_FINITE) {
        /* Halved to the bound and still a state the model cannot evaluate
         * (short steps with a Jacobian that misleads them, as through a
         * relaxation jump): the call again without control, whose L-stable
         * long substeps damp what they cannot resolve. Never worse than the
         * uncontrolled plant. (rtol 0: J is new, the kept one dropped.) */
        memcpy(y, saved, y_bytes);
        stats->status = 0;
        stats->err_fails++;
        status = fixed_step_run(P, t, y, dt, substeps, max_substeps, 0.0, atol, work, piv, reuse,
                                stats);
    }
    if (status < 0) {  /* the plant keeps the state it had before the failed call */
        memcpy(y, saved, y_bytes);
        memcpy(P->q, saved_q, q_bytes);
    }
    return status;
}

int bm_fixed_step_loop(bm_problem *P, double *t, double *y, double dt, long n_steps,
                       int substeps, int max_substeps, double rtol, const double *atol,
                       double *work, int *piv, bm_jacobian_reuse *reuse,
                       bm_controller controller, void *user, const double *r_min,
                       const double *r_max,
                       double *y_rows, double *r_rows, long *taken, int *stopped,
                       bm_integration_stats *stats)
{
    const int n = P->w->ny, n_r = P->w->model->n_r;
    const size_t y_bytes = sizeof(double) * (size_t)n;
    int status = 0;
    *taken = 0;
    *stopped = 0;
    memcpy(y_rows, y, y_bytes);
    for (long k = 0; k < n_steps; k++) {
        if (controller(*t, y, P->q, P->u, P->r, user)) {
            *stopped = 1;
            break;
        }
        memcpy(r_rows + (size_t)k * n_r, P->r, sizeof(double) * (size_t)n_r);
        for (int j = 0; j < n_r; j++) {  /* no NaN into the model, nor a refused value */
            if (!isfinite(P->r[j])) status = BM_ERR_NOT_FINITE;
            else if (r_min && P->r[j] < r_min[j]) status = BM_ERR_INPUT_RANGE;
            else if (r_max && P->r[j] > r_max[j]) status = BM_ERR_INPUT_RANGE;
        }
        if (status < 0) {
            stats->status = status;
            stats->t_failed = *t;
            break;
        }
        status = bm_fixed_step(P, *t, y, dt, substeps, max_substeps, rtol, atol, work, piv,
                               reuse, stats);
        if (status < 0) break;  /* y, q: as before the failed step */
        *t += dt;
        memcpy(y_rows + (size_t)(k + 1) * n, y, y_bytes);
        *taken = k + 1;
    }
    return status;
}
