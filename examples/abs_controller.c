/* A textbook anti-lock controller for the braking plant's C loop
 * (BrakingPlant.run; prototype bm_controller in bm_integrate.h):
 * the front brake pressure rises at `rise` Pa/s while the front brake
 * slip stays below `slip_release`, falls at `fall` Pa/s once it exceeds
 * it, and holds in between until the slip is back below `slip_apply`.
 * It stops the run when the bike is slower than `v_stop`.
 *
 * Build: cc -O2 -shared -fPIC -o abs_controller.so abs_controller.c
 * (tests/braking/test_plant_controller.py builds and runs it; docs/guide/control.md
 * shows the Python side). */
typedef struct {
    int i_x, i_pitch, i_theta_F;          /* entries of u (BrakingModel.index) */
    double R0, dt;                         /* wheel radius [m], plant step [s] */
    double rise, fall, p_max;              /* Pa/s, Pa/s, Pa */
    double slip_apply, slip_release, v_stop;
    double p;                              /* the pressure held, Pa */
    int releasing;                         /* 1 while the pressure falls */
} abs_state;

int abs_control(double t, const double *y, const double *q, const double *u, double *r,
                void *user)
{
    abs_state *s = (abs_state *)user;
    (void)t; (void)y; (void)q;
    const double v = u[s->i_x];
    if (v < s->v_stop) return 1;
    const double wheel = (u[s->i_pitch] + u[s->i_theta_F]) * s->R0;
    const double slip = (v - wheel) / v;
    if (slip > s->slip_release) s->releasing = 1;
    else if (slip < s->slip_apply) s->releasing = 0;
    if (s->releasing) s->p -= s->fall * s->dt;
    else if (slip < s->slip_apply) s->p += s->rise * s->dt;
    if (s->p < 0.0) s->p = 0.0;
    if (s->p > s->p_max) s->p = s->p_max;
    r[0] = s->p;  /* front pressure; r[1] (rear) and r[2] (drive torque) keep theirs */
    return 0;
}
