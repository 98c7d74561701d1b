/* Integrating the reduced ODE y' = f(t, y) of any model, y = [q_ind, u_ind, x].
 *
 * A bm_problem binds a model workspace to its parameters, its inputs r(t)
 * (constant, or a piecewise-linear table interpolated here in C) and its
 * events (zero crossings of generated event functions, of constraint
 * multipliers, or of reduced states, each minus a level). Three integrators
 * drive it, none with Python per right-hand side:
 *
 *   bm_integrate_dp5   Dormand-Prince 5(4) with its free 4th-order dense
 *                      output (Hairer, Norsett & Wanner, Solving ODEs I,
 *                      sec. II.4-II.6; as in their DOPRI5): non-stiff.
 *   bm_integrate_cvode SUNDIALS CVODE, BDF orders 1-5, dense difference-
 *                      quotient Jacobian, root finding (bm_cvode.c): stiff.
 *   bm_fixed_step      Verwer's ROS2 (a 2-stage L-stable Rosenbrock W-method
 *                      of order 2, Verwer, Spee, Blom & Hundsdorfer, SIAM J.
 *                      Sci. Comput. 20, 1999): fixed cost per call, for
 *                      real-time plants.
 *
 * Both variable-step integrators stop at the input table's breakpoints (no
 * step straddles a kink of r(t)) and locate events on their own dense
 * output; a terminal event ends the run at the located instant. */
#ifndef BM_INTEGRATE_H
#define BM_INTEGRATE_H

#include "bm_constrained.h"

#define BM_ERR_STEP_TOO_SMALL -10
#define BM_ERR_TOO_MANY_STEPS -11
#define BM_ERR_NO_MEMORY -12
#define BM_ERR_SOLVER -13        /* CVODE failed (message in the stats) */
#define BM_ERR_INPUT_RANGE -14   /* a controller's input outside its bounds */

/* r(t): n_times == 0 holds values[0:n_r] constant; otherwise values is
 * n_times x n_r (row-major) at the strictly increasing times, interpolated
 * linearly and held at the end values outside. */
typedef struct {
    int n_times;
    const double *times;
    const double *values;
} bm_inputs;

enum { BM_EVENT_FUNCTION = 0, BM_EVENT_MULTIPLIER = 1, BM_EVENT_STATE = 2 };

/* g = value - level, value = events()[index], lam[index] or y[index].
 * direction: +1 only rising crossings count, -1 only falling, 0 both. */
typedef struct {
    int kind, index, direction, terminal;
    double level;
} bm_event;

typedef struct {
    bm_work *w;
    const double *p;
    bm_inputs inputs;
    int n_events;
    const bm_event *events;
    double proj_tol;   /* Newton tolerance of the holonomic projection */
    double *q;         /* full coordinates: warm start in, last evaluation out */
    double *u, *lam, *r, *gfun, *ydot;  /* owned scratch: last evaluation */
    long evaluations;  /* right-hand sides, including event evaluations */
    const double *atol_vector;  /* NULL, or ny absolute tolerances (CVODE) */
    long *limiting;    /* NULL, or ny counters (CVODE, profiling): at each output,
                        * the component with the largest weighted local error */
    int sundials_dense; /* CVODE: SUNDIALS' dense linear solver instead of ours
                         * (bm_cvode_dense.h), for the benchmark */
    double max_step;   /* > 0: no variable step longer (a road profile's piece) */
    double *q_rows;    /* NULL, or n_eval x n: at each output row, the full
                        * coordinates of the last right-hand side before it, a
                        * close warm start for projecting that row afterwards
                        * (rows then project independently, e.g. in threads) */
} bm_problem;

/* q_guess (n) is borrowed and updated. Returns 0 or BM_ERR_NO_MEMORY. */
int bm_problem_init(bm_problem *P, bm_work *w, const double *p, bm_inputs inputs,
                    const bm_event *events, int n_events, double *q_guess, double proj_tol);
void bm_problem_free(bm_problem *P);

void bm_inputs_at(const bm_inputs *in, int n_r, double t, double *r);
/* First breakpoint strictly after t (or +inf). */
double bm_inputs_next_break(const bm_inputs *in, double t);

int bm_rhs(bm_problem *P, double t, const double *y, double *ydot);
/* Output row `row` written: note its warm start (P->q) in P->q_rows. */
void bm_note_output_row(bm_problem *P, int row);
/* Event values at (t, y): q, u consistent with y first (and lam, by a full
 * right-hand side, only when an event watches a multiplier). Leaves q, u (and
 * lam) of the problem at y. */
int bm_event_values(bm_problem *P, double t, const double *y, double *g);

typedef struct {
    long steps, rejected, evaluations, jacobians;
    /* CVODE only (0 otherwise): error-test and Newton convergence failures,
     * Newton iterations, right-hand sides spent on difference Jacobians,
     * event-function evaluations, the order of the last step */
    long err_fails, conv_fails, newton_iters, jac_evaluations, event_evaluations;
    int last_order;
    int status;        /* 0 ok, else a BM_ERR_* code */
    double t_failed;   /* time of a failure, if any */
    int n_out;         /* rows of out written (all of t_eval unless a terminal event) */
    int n_found;       /* events recorded in the log (at most its capacity) */
    int terminal;      /* the event (index into the problem's list) that ended the run, or -1 */
    double t_stop;     /* time reached */
    char message[160]; /* solver message on BM_ERR_SOLVER */
} bm_integration_stats;

/* Event log, filled in time order: capacity entries of time, event index and
 * reduced state (ny each). */
typedef struct {
    int capacity;
    double *t;
    int *which;
    double *y;
} bm_event_log;

/* From t_eval[0] to t_eval[n_eval - 1] (increasing), y at each t_eval into
 * out (n_eval x ny); y_stop (ny) receives the final state (at a terminal
 * event: the state there; on failure: the last state reached, at t_stop,
 * with the rows before it in out). */
int bm_integrate_dp5(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                     double rtol, double atol, long max_steps, double *out, double *y_stop,
                     bm_event_log *log, bm_integration_stats *stats);

int bm_integrate_cvode(bm_problem *P, const double *y0, const double *t_eval, int n_eval,
                       double rtol, double atol, long max_steps, double *out, double *y_stop,
                       bm_event_log *log, bm_integration_stats *stats);

/* A fixed-step plant's Jacobian kept from one call to the next. ROS2 is a
 * W-method (order 2 with any matrix in W), so with error control on, an
 * older Jacobian may serve the next calls: a substep it fails is first
 * redone at the same step with a Jacobian at that state. J stays in the
 * work buffer; W's LU too, while the step it was factored for holds. */
typedef struct {
    int max_calls;   /* calls one Jacobian may serve (1: a new one each call) */
    int calls;       /* calls served by the one in the work buffer (0: none) */
    double gamma_h;  /* the gamma h its W = I - gamma h J is factored for */
} bm_jacobian_reuse;

/* Advance y (in place) from t by dt in `substeps` ROS2 steps with r held at
 * inputs(t) ... inputs(t + dt) as the problem's inputs say. One Jacobian
 * (ny + 1 right-hand sides) and one LU per call, 2 right-hand sides per
 * substep. With rtol > 0 a substep above the tolerance (atol: ny values) is
 * redone at half the step with a new Jacobian, up to max_substeps substeps
 * per call; should the model fail to evaluate a state there, the call is
 * redone without control: the cost stays bounded. A failed call leaves y
 * and the full coordinates P->q as they were. work: ny * (2 ny + 7) + n
 * doubles (n: full coordinates), piv: ny ints. reuse: NULL (a new Jacobian each call), or kept
 * by the caller with work and piv between calls (used only with rtol > 0;
 * at most one more substep per call, the one redone with a new Jacobian). */
int bm_fixed_step(bm_problem *P, double t, double *y, double dt, int substeps, int max_substeps,
                  double rtol, const double *atol, double *work, int *piv,
                  bm_jacobian_reuse *reuse, bm_integration_stats *stats);

/* A compiled controller closing the loop around the fixed-step plant (a
 * model-in-the-loop run with no Python per step): called before each step
 * with the time and the state reached (y reduced, q and u full), it writes
 * the inputs r (n_r, holding their last values) kept over the next step.
 * Returns 0 to go on, anything else to stop before that step. */
typedef int (*bm_controller)(double t, const double *y, const double *q, const double *u,
                             double *r, void *user);

/* Up to n_steps calls of bm_fixed_step of dt from t with the controller's
 * inputs: y_rows (n_steps + 1 rows of ny; the first is y at t) and r_rows
 * (n_steps rows of n_r: the inputs held over each step; on an input error,
 * the refused row too) as they are made. r_min, r_max: NULL or n_r lower
 * and upper bounds of the inputs (a brake pressure is not negative, nor
 * above the hardware's limit). *taken: the steps done.
 * Returns 0 (all steps, or the controller stopped: *stopped = 1) or the
 * failing step's error (y, t: the state before it). */
int bm_fixed_step_loop(bm_problem *P, double *t, double *y, double dt, long n_steps,
                       int substeps, int max_substeps, double rtol, const double *atol,
                       double *work, int *piv, bm_jacobian_reuse *reuse,
                       bm_controller controller, void *user, const double *r_min,
                       const double *r_max,
                       double *y_rows, double *r_rows, long *taken, int *stopped,
                       bm_integration_stats *stats);

#endif
