#include <math.h>

#include "bm_sensors.h"

static const double PI = 3.141592653589793;  /* math.pi (M_PI is not C99) */

/* ---- the noise: xoshiro256** (Blackman & Vigna 2018), seeded by splitmix64 ---- */

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t next_u64(uint64_t *s)
{
    const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

/* Uniform on (-1, 1): 53 random bits. */
static double symmetric_uniform(uint64_t *s)
{
    return 2.0 * ((double)(next_u64(s) >> 11) * 0x1.0p-53) - 1.0;
}

/* A standard normal: Marsaglia's polar method, two per accepted pair. */
static double normal(bm_instruments *I)
{
    if (I->has_spare) {
        I->has_spare = 0;
        return I->spare;
    }
    double u, v, r2;
    do {
        u = symmetric_uniform(I->rng);
        v = symmetric_uniform(I->rng);
        r2 = u * u + v * v;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double f = sqrt(-2.0 * log(r2) / r2);
    I->spare = v * f;
    I->has_spare = 1;
    return u * f;
}

/* ---- settings ---- */

static int positive(double v, double high, int zero)
{
    return isfinite(v) && v <= high && (zero ? v >= 0.0 : v > 0.0);
}

const char *bm_sensor_settings_check(const bm_sensor_settings *s)
{
    if (s->teeth < 1 || s->teeth > BM_SENSORS_MAX_TEETH) return "teeth";
    if (!positive(s->speed_timeout, INFINITY, 0)) return "speed_timeout";
    if (!positive(s->timer_resolution, INFINITY, 0)) return "timer_resolution";
    if (!(isfinite(s->pressure_low) && isfinite(s->pressure_high)
          && s->pressure_low < s->pressure_high)) return "pressure_range";
    if (!positive(s->pressure_resolution, INFINITY, 0)) return "pressure_resolution";
    if (!positive(s->sample_rate, BM_SENSORS_MAX_SAMPLE_RATE, 1)) return "sample_rate";
    if (!positive(s->accel_noise, INFINITY, 1)) return "accel_noise";
    if (!positive(s->gyro_noise, INFINITY, 1)) return "gyro_noise";
    if (!positive(s->pressure_noise, INFINITY, 1)) return "pressure_noise";
    return 0;
}

void bm_instruments_init(bm_instruments *I, const bm_sensor_settings *s, double g,
                         double slope, double radius)
{
    const bm_instruments fresh = {0};
    *I = fresh;
    I->s = *s;
    I->g = g;
    I->slope = slope;
    I->radius = radius;
    I->arc = 2 * PI / s->teeth;
    uint64_t x = s->seed;
    for (int k = 0; k < 4; k++) I->rng[k] = splitmix64(&x);
}

/* ---- the pulse wheels ---- */

/* A pulse at time t, captured by the timer; its speed from the interval to
 * the last pulse (a pulse a tick at least; the first pulse: none). */
static void add_pulse(bm_pulse_wheel *w, double t, double arc, double tick)
{
    const double captured = floor(t / tick) * tick;
    double speed = 0.0;
    if (w->n_kept) {
        const double ticks = fmax(rint((captured - w->pulse[w->n_kept - 1]) / tick), 1.0);
        speed = arc / (ticks * tick);
    }
    if (w->n_kept == 2) {
        w->pulse[0] = w->pulse[1];
        w->speed[0] = w->speed[1];
        w->n_kept = 1;
    }
    w->pulse[w->n_kept] = captured;
    w->speed[w->n_kept] = speed;
    w->n_kept++;
}

/* Before the first row: the wheel turning steadily at rate0, so that the
 * first row already reads a speed. */
static void start_wheel(bm_pulse_wheel *w, double t0, double angle0, double rate0, double arc,
                        double tick)
{
    w->time = t0;
    w->angle = angle0;
    w->tooth = floor(angle0 / arc);
    if (rate0 == 0.0) return;
    const double tooth = w->tooth + (rate0 > 0.0 ? 0.0 : 1.0);
    const double passed = t0 - (angle0 - tooth * arc) / rate0;  /* when that tooth passed */
    add_pulse(w, passed - arc / fabs(rate0), arc, tick);
    add_pulse(w, passed - 0.0, arc, tick);
}

/* The last pulse at or before `query` so far (pulse times increase). */
typedef struct {
    int found;
    double pulse, speed;
} pulse_seen;

static void see_kept(const bm_pulse_wheel *w, double query, pulse_seen *seen)
{
    seen->found = 0;
    for (int k = 0; k < w->n_kept; k++)
        if (w->pulse[k] <= query) {
            seen->found = 1;
            seen->pulse = w->pulse[k];
            seen->speed = w->speed[k];
        }
}

/* The pulses between the last row and this one (time t, angle a), each
 * boundary crossed in the order the wheel reaches it; `seen`: the last pulse
 * at or before the query time. */
static void advance_wheel(bm_pulse_wheel *w, double t, double a, double arc, double tick,
                          double query, pulse_seen *seen)
{
    see_kept(w, query, seen);
    const double k = floor(a / arc), crossed = fabs(k - w->tooth);
    if (crossed > 0.0) {
        const double step = k > w->tooth ? 1.0 : -1.0, first = w->tooth + (step > 0.0);
        for (double j = 0.0; j < crossed; j += 1.0) {
            const double level = (first + j * step) * arc;
            add_pulse(w, w->time + (level - w->angle) / (a - w->angle) * (t - w->time), arc,
                      tick);
            if (w->pulse[w->n_kept - 1] <= query) {
                seen->found = 1;
                seen->pulse = w->pulse[w->n_kept - 1];
                seen->speed = w->speed[w->n_kept - 1];
            }
        }
        w->count += crossed;
    }
    w->time = t;
    w->angle = a;
    w->tooth = k;
}

/* ---- the readings ---- */

static double pressure_reading(const bm_sensor_settings *s, double p)
{
    const double low = s->pressure_low, high = s->pressure_high, res = s->pressure_resolution;
    const double code = rint((fmin(fmax(p, low), high) - low) / res);
    return low + fmin(code, floor((high - low) / res)) * res;
}

/* A sample of the analog values at its time: noise, then the pressure
 * sensors' range and resolution; the pulse speeds from the pulses seen. */
static void sample(bm_instruments *I, const double *analog, const pulse_seen *seen,
                   double at, double *out)
{
    const bm_sensor_settings *s = &I->s;
    double v[BM_N_ANALOG];
    for (int c = 0; c < BM_N_ANALOG; c++) v[c] = analog[c];
    if (s->accel_noise > 0.0 || s->gyro_noise > 0.0 || s->pressure_noise > 0.0) {
        const double sigma[BM_N_ANALOG] = {s->accel_noise, s->accel_noise, s->gyro_noise,
                                           s->pressure_noise, s->pressure_noise};
        for (int c = 0; c < BM_N_ANALOG; c++) v[c] += normal(I) * sigma[c];
    }
    out[BM_IMU_FX] = v[BM_ANALOG_FX];
    out[BM_IMU_FZ] = v[BM_ANALOG_FZ];
    out[BM_IMU_PITCH_RATE] = v[BM_ANALOG_PITCH_RATE];
    out[BM_FRONT_PRESSURE_SENSOR] = pressure_reading(s, v[BM_ANALOG_P_FRONT]);
    out[BM_REAR_PRESSURE_SENSOR] = pressure_reading(s, v[BM_ANALOG_P_REAR]);
    for (int side = 0; side < 2; side++) {
        const pulse_seen *p = &seen[side];
        const int fresh = p->found && at - p->pulse <= s->speed_timeout;
        out[side == BM_FRONT ? BM_FRONT_PULSE_SPEED : BM_REAR_PULSE_SPEED] =
            (fresh ? p->speed : 0.0) * I->radius;
    }
}

void bm_instruments_read(bm_instruments *I, const bm_sensor_row *row, double *readings)
{
    const bm_sensor_settings *s = &I->s;
    const double t = row->time, lean = I->slope - row->pitch;  /* gravity's angle to the frame */
    const double analog[BM_N_ANALOG] = {
        row->acc_x + I->g * sin(lean), row->acc_z + I->g * cos(lean), row->pitch_rate,
        row->pressure[BM_FRONT], row->pressure[BM_REAR]};
    if (!I->started)
        for (int side = 0; side < 2; side++)
            start_wheel(&I->wheel[side], t, row->angle[side], row->rate[side], I->arc,
                        s->timer_resolution);
    /* a sample at k / sample_rate, the last instant at or before the row (a
     * row on an instant up to roundoff samples it), if it is new */
    const int holding = s->sample_rate > 0.0;
    long long index = 0;
    int fresh_sample = !holding;
    double at = t;
    if (holding) {
        index = (long long)floor(t * s->sample_rate + 1e-9);
        fresh_sample = !I->holding || index > I->held_index;
        at = (double)index / s->sample_rate;
    }
    pulse_seen seen[2];
    for (int side = 0; side < 2; side++)
        advance_wheel(&I->wheel[side], t, row->angle[side], I->arc, s->timer_resolution, at,
                      &seen[side]);
    if (!holding) {
        sample(I, analog, seen, t, readings);
    } else {
        if (fresh_sample) {
            /* the analog values at the instant: linear between the last row and this */
            const double t_prev = I->started ? I->previous_time : t, span = t - t_prev;
            const double w = fmin(fmax(span > 0.0 ? (at - t_prev) / span : 1.0, 0.0), 1.0);
            double between[BM_N_ANALOG];
            for (int c = 0; c < BM_N_ANALOG; c++)
                between[c] = (1 - w) * (I->started ? I->previous[c] : analog[c]) + w * analog[c];
            sample(I, between, seen, at, I->held);
            I->held_index = index;
            I->holding = 1;
        }
        for (int k = 0; k < BM_N_READINGS; k++) readings[k] = I->held[k];
    }
    readings[BM_FRONT_WHEEL_PULSES] = I->wheel[BM_FRONT].count;
    readings[BM_REAR_WHEEL_PULSES] = I->wheel[BM_REAR].count;
    I->started = 1;
    I->previous_time = t;
    for (int c = 0; c < BM_N_ANALOG; c++) I->previous[c] = analog[c];
}

double bm_sensor_frame_acceleration(const double *row, const double *udot, int n, double bias)
{
    double sum = 0.0;
    for (int j = 0; j < n; j++) sum += row[j] * udot[j];
    return sum + bias;
}
