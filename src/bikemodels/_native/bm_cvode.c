/* The stiff integrator: SUNDIALS CVODE (Hindmarsh et al., ACM TOMS 31, 2005)
 * on the reduced ODE of any model, called from C.
 *
 * BDF of variable order 1-5 (with stability limit detection) with Newton
 * iterations on a dense matrix, factored by our LU (bm_cvode_dense.h); the
 * Jacobian is CVODE's own difference quotient of our native right-hand side
 * (ny + 1 evaluations, no Python). Events are CVODE's root finding
 * (CVodeRootInit) on bm_event_values; the input table's breakpoints are stop
 * times (CVodeSetStopTime), so no step straddles a kink of r(t).
 * Written against SUNDIALS 6 and 7 (Debian's libsundials-dev is 6.4). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "bm_cvode_dense.h"
#include "bm_integrate.h"

typedef struct {
    bm_problem *P;
    int status;        /* our error code from the last failed right-hand side */
    double t_failed;
    char *message;     /* last CVODE message (stats->message) */
    /* Grazing roots. After a root return CVODE looks at g at the root and
     * just past it; an event function exactly zero at both (a tangential
     * touch, or a function resting on zero: a tyre unloading to exactly zero
     * deflection) makes it abort ("Root found at and very near t"). That
     * root has been reported: within `window` after it, an exact zero is
     * given the sign the function left it with (the crossing's direction,
     * else its last nonzero sign), so the integration steps past it. */
    double t_root, window;
    int masking;
    int *sign;         /* per event: -1, 0, +1 */
} cv_user;

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *data)
{
    cv_user *U = data;
    int status = bm_rhs(U->P, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    if (status < 0) {  /* recoverable: CVODE retries with a smaller step */
        U->status = status;
        U->t_failed = t;
        return 1;
    }
    return 0;
}

static int cv_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *data)
{
    cv_user *U = data;
    int status = bm_event_values(U->P, t, N_VGetArrayPointer(y), g);
    if (status < 0) {
        U->status = status;
        U->t_failed = t;
        return -1;
    }
    const int ne = U->P->n_events;
    if (U->masking && fabs(t - U->t_root) <= U->window) {
        for (int k = 0; k < ne; k++)
            if (g[k] == 0.0 && U->sign[k] != 0) g[k] = U->sign[k] * DBL_MIN;
    } else {
        U->masking = 0;
        for (int k = 0; k < ne; k++)
            if (g[k] != 0.0) U->sign[k] = g[k] > 0.0 ? 1 : -1;
    }
    return 0;
}

#if SUNDIALS_VERSION_MAJOR >= 7
static void cv_message(int line, const char *func, const char *file, const char *msg,
                       SUNErrCode code, void *data, SUNContext ctx)
{
    (void)line; (void)func; (void)file; (void)code; (void)ctx;
    cv_user *U = data;
    snprintf(U->message, 160, "%s", msg);
}
#else
static void cv_message(int code, const char *module, const char *function, char *msg,
                       void *data)
{
    (void)code; (void)module;
    cv_user *U = data;
    snprintf(U->message, 160, "%s: %s", function, msg);
}
#endif

/* CVODE's counters; CVodeReInit zeroes them, so they are carried across. */
typedef struct {
    long steps, err_fails, conv_fails, jacobians, newton_iters, jac_rhs, g_evals;
} cv_counts;

static void cv_add_counts(void *mem, cv_counts *c)
{
    long v = 0;
    CVodeGetNumSteps(mem, &v); c->steps += v;
    CVodeGetNumErrTestFails(mem, &v); c->err_fails += v;
    CVodeGetNumNonlinSolvConvFails(mem, &v); c->conv_fails += v;
    CVodeGetNumJacEvals(mem, &v); c->jacobians += v;
    CVodeGetNumNonlinSolvIters(mem, &v); c->newton_iters += v;
    CVodeGetNumLinRhsEvals(mem, &v); c->jac_rhs += v;
    CVodeGetNumGEvals(mem, &v); c->g_evals += v;
}

/* Rows of out at the t_eval[next...] <= t: y itself at t, else CVODE's
 * interpolant (valid over the last step), written through `row`, a vector
 * pointed at each row in turn. Returns the new next. */
static int fill_outputs(bm_problem *P, void *mem, const double *t_eval, int n_eval, int next,
                        double t, N_Vector y, N_Vector row, double *out, int n)
{
    while (next < n_eval && t_eval[next] <= t) {
        bm_note_output_row(P, next);
        if (t_eval[next] == t) {
            memcpy(out + (size_t)next * n, N_VGetArrayPointer(y), sizeof(double) * (size_t)n);
        } else {
            N_VSetArrayPointer(out + (size_t)next * n, row);
            CVodeGetDky(mem, t_eval[next], 0, row);
        }
        next++;
    }
    return next;
}

int bm_integrate_cvode(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                       double rtol, double atol, long max_steps, double *out, double *y_stop,
                       bm_event_log *log, bm_integration_stats *stats)
{
    const int n = P->w->ny, ne = P->n_events;
    memset(stats, 0, sizeof(*stats));
    stats->terminal = -1;
    cv_user U = {P, 0, 0.0, stats->message, 0.0, 0.0, 0, NULL};
    SUNContext ctx = NULL;
    N_Vector y = NULL, row = NULL, ele = NULL, ewt = NULL, atolv = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    void *mem = NULL;
    int status = 0, next = 1, *dirs = NULL, *found = NULL;
    double t = t_eval[0], t_end = t_eval[n_eval - 1];
    cv_counts carried = {0, 0, 0, 0, 0, 0, 0};
    P->evaluations = 0;
    memcpy(out, y0, sizeof(double) * (size_t)n);
    bm_note_output_row(P, 0);  /* the caller's guess */

#if SUNDIALS_VERSION_MAJOR >= 7
    if (SUNContext_Create(SUN_COMM_NULL, &ctx)) { status = BM_ERR_NO_MEMORY; goto done; }
    SUNContext_ClearErrHandlers(ctx);
    SUNContext_PushErrHandler(ctx, cv_message, &U);
#else
    if (SUNContext_Create(NULL, &ctx)) { status = BM_ERR_NO_MEMORY; goto done; }
#endif
    y = N_VNew_Serial(n, ctx);
    row = N_VMake_Serial(n, out, ctx);  /* a view of one output row (no data of its own) */
    A = SUNDenseMatrix(n, n, ctx);
    mem = CVodeCreate(CV_BDF, ctx);
    if (!y || !row || !A || !mem) { status = BM_ERR_NO_MEMORY; goto done; }
#if SUNDIALS_VERSION_MAJOR < 7
    CVodeSetErrHandlerFn(mem, cv_message, &U);
#endif
    memcpy(N_VGetArrayPointer(y), y0, sizeof(double) * (size_t)n);
    if (CVodeInit(mem, cv_rhs, t, y) || CVodeSetUserData(mem, &U)) {
        status = BM_ERR_SOLVER;
        goto done;
    }
    if (P->atol_vector) {  /* per-component absolute tolerances */
        atolv = N_VNew_Serial(n, ctx);
        if (!atolv) { status = BM_ERR_NO_MEMORY; goto done; }
        memcpy(N_VGetArrayPointer(atolv), P->atol_vector, sizeof(double) * (size_t)n);
        if (CVodeSVtolerances(mem, rtol, atolv)) { status = BM_ERR_SOLVER; goto done; }
    } else if (CVodeSStolerances(mem, rtol, atol)) {
        status = BM_ERR_SOLVER;
        goto done;
    }
    if (P->limiting) {
        ele = N_VNew_Serial(n, ctx);
        ewt = N_VNew_Serial(n, ctx);
        if (!ele || !ewt) { status = BM_ERR_NO_MEMORY; goto done; }
    }
    LS = P->sundials_dense ? SUNLinSol_Dense(y, A, ctx) : bm_dense_solver(n, ctx);
    if (!LS || CVodeSetLinearSolver(mem, LS, A)) { status = BM_ERR_SOLVER; goto done; }
    CVodeSetMaxNumSteps(mem, max_steps);
    if (P->max_step > 0.0) CVodeSetMaxStep(mem, P->max_step);
    /* BDF stability limit detection (CVODE user guide, CVodeSetStabLimDet): BDF
     * orders 3-5 are not stable near the imaginary axis, and a lightly damped
     * mode (the braking model's wheel-spin / tyre-slip modes, 50-60 Hz at
     * damping ratios down to 0.02) otherwise costs error-test failures and
     * order changes. Measured in bench/bench_braking.py: 17 % fewer steps in
     * the lock-up run, 2 % in the nose-over run, same end states. */
    CVodeSetStabLimDet(mem, SUNTRUE);
    if (ne > 0) {
        dirs = calloc((size_t)ne * 3, sizeof(int));
        if (!dirs) { status = BM_ERR_NO_MEMORY; goto done; }
        found = dirs + ne;
        U.sign = found + ne;
        for (int k = 0; k < ne; k++) dirs[k] = P->events[k].direction;
        if (CVodeRootInit(mem, ne, cv_roots) || CVodeSetRootDirection(mem, dirs)) {
            status = BM_ERR_SOLVER;
            goto done;
        }
    }

    while (next < n_eval) {
        const double tout = t_eval[next];
        const double stop = fmin(t_end, bm_inputs_next_break(&P->inputs, t));
        CVodeSetStopTime(mem, stop);
        /* One step a call, the output rows interpolated here: in CV_NORMAL
         * mode each output time is a return with a root check of its own
         * (an event evaluation per sample: ~40 % more of them in the braking
         * run at 1 kHz output), and the step sequence is the same. */
        const int before = next;
        int flag = CVode(mem, tout, y, &t, CV_ONE_STEP);
        long steps = 0;
        CVodeGetNumSteps(mem, &steps);
        steps += carried.steps;
        if (flag == CV_ROOT_RETURN || flag == CV_SUCCESS || flag == CV_TSTOP_RETURN)
            next = fill_outputs(P, mem, t_eval, n_eval, next, t, y, row, out, n);
        if (P->limiting && steps > 0 && ele && (next > before || flag == CV_ROOT_RETURN)) {
            CVodeGetEstLocalErrors(mem, ele);
            CVodeGetErrWeights(mem, ewt);
            const double *e = N_VGetArrayPointer(ele), *wt = N_VGetArrayPointer(ewt);
            int worst = 0;
            for (int i = 1; i < n; i++)
                if (fabs(e[i] * wt[i]) > fabs(e[worst] * wt[worst])) worst = i;
            P->limiting[worst]++;
        }
        if (flag == CV_ROOT_RETURN) {
            CVodeGetRootInfo(mem, found);
            double h_last = 0.0, h_next = 0.0;
            CVodeGetLastStep(mem, &h_last);
            CVodeGetCurrentStep(mem, &h_next);
            /* CVODE's look past the root is 100 units of roundoff of |t| + |h| */
            U.t_root = t;
            U.window = 1e3 * DBL_EPSILON * (fabs(t) + fmax(fabs(h_last), fabs(h_next)));
            U.masking = 1;
            for (int k = 0; k < ne; k++)
                if (found[k]) U.sign[k] = found[k];
            int terminal = -1;
            for (int k = 0; k < ne; k++) {
                if (!found[k]) continue;
                if (log && stats->n_found < log->capacity) {
                    int slot = stats->n_found++;
                    log->t[slot] = t;
                    log->which[slot] = k;
                    memcpy(log->y + (size_t)slot * n, N_VGetArrayPointer(y),
                           sizeof(double) * (size_t)n);
                }
                if (P->events[k].terminal && terminal < 0) terminal = k;
            }
            if (terminal >= 0) {
                stats->terminal = terminal;
                break;
            }
        } else if (flag == CV_SUCCESS || flag == CV_TSTOP_RETURN) {
            /* At a breakpoint of the inputs r(t) has a kink: restart the
             * method there (order 1, a fresh initial step) rather than carry
             * the multistep history across it. Carried across a kink, a step
             * sized for the smooth stretch before it can take CVODE's Newton
             * iteration to a wrong solution that passes the error test (seen:
             * the braking model at 25 km/h, started in steady rolling, whose
             * first braking step was ~10 ms long, left the road). CVODE user
             * guide, "Reinitialization": the recommended treatment of a
             * discontinuity at a known time. */
            if (flag == CV_TSTOP_RETURN && t == stop && stop < t_end && next < n_eval) {
                cv_add_counts(mem, &carried);
                if (CVodeReInit(mem, t, y)) { status = BM_ERR_SOLVER; break; }
            }
        } else {
            status = U.status < 0 && flag == CV_REPTD_RHSFUNC_ERR ? U.status
                   : flag == CV_TOO_MUCH_WORK ? BM_ERR_TOO_MANY_STEPS
                   : flag == CV_TOO_CLOSE || flag == CV_TOO_MUCH_ACC ? BM_ERR_STEP_TOO_SMALL
                   : U.status < 0 && flag == CV_RTFUNC_FAIL ? U.status
                   : BM_ERR_SOLVER;
            stats->t_failed = t;
            break;
        }
        if (steps >= max_steps && next < n_eval) {
            status = BM_ERR_TOO_MANY_STEPS;
            stats->t_failed = t;
            break;
        }
    }
    memcpy(y_stop, N_VGetArrayPointer(y), sizeof(double) * (size_t)n);
    stats->n_out = next;
    stats->t_stop = t;
    if (status == 0) {  /* leave q, u, lam of the problem at the final state */
        int s = bm_rhs(P, t, y_stop, P->ydot);
        if (s < 0) status = s;
    }

done:
    if (mem) {
        cv_counts c = carried;
        cv_add_counts(mem, &c);
        stats->steps = c.steps;
        stats->rejected = c.err_fails + c.conv_fails;
        stats->err_fails = c.err_fails;
        stats->conv_fails = c.conv_fails;
        stats->jacobians = c.jacobians;
        stats->newton_iters = c.newton_iters;
        stats->jac_evaluations = c.jac_rhs;
        stats->event_evaluations = c.g_evals;
        int order = 0;
        CVodeGetLastOrder(mem, &order); stats->last_order = order;
    }
    stats->evaluations = P->evaluations;
    stats->status = status;
    if (status < 0 && stats->t_failed == 0.0) stats->t_failed = t;
    free(dirs);
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (row) N_VDestroy(row);
    if (ele) N_VDestroy(ele);
    if (ewt) N_VDestroy(ewt);
    if (atolv) N_VDestroy(atolv);
    if (ctx) SUNContext_Free(&ctx);
    return status;
}
