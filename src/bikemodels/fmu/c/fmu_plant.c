#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bm_sensors.h"
#include "fmu_plant.h"

enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_TERMINATED };

/* Highest substep counts a control may ask for, as Plant's constructor. */
#define MAX_SUBSTEPS 1000000

typedef struct {
    double rtol, atol;
    int substeps, max_substeps, jacobian_reuse;
} step_controls;

/* An output: scale * (sum of sign * source[index]), raised to lower if below
 * it (lower NaN: none); scale = p[scale_parameter], or 1 if that is -1. */
enum { SOURCE_Q = -1, SOURCE_U = -2, SOURCE_X = -3, SOURCE_LAM = -4 };  /* >= 0: a function */
typedef struct {
    int source, index;
    double sign;
} output_term;

typedef struct {
    int scale_parameter, first_term, n_terms;
    double lower;
} output_map;

/* The instruments (bm_sensors.h): where their row comes from. */
typedef struct {
    int function;                       /* the generated sensor output, by binding index */
    int row_x, row_z, bias_x, bias_z;   /* its slots (a row: n entries, one per speed) */
    int pitch, angle[2];                /* q, u entries: pitch, theta_F, theta_R */
    int pressure[2];                    /* r entries (front, rear) */
    int g, slope, radius;               /* parameter indices */
} sensor_map;

/* The sensor settings' value references after the step controls, in order. */
enum { SENSOR_SPEED_TIMEOUT, SENSOR_TIMER_RESOLUTION, SENSOR_PRESSURE_LOW,
       SENSOR_PRESSURE_HIGH, SENSOR_PRESSURE_RESOLUTION, SENSOR_SAMPLE_RATE,
       SENSOR_ACCEL_NOISE, SENSOR_GYRO_NOISE, SENSOR_PRESSURE_NOISE, SENSOR_N_FLOAT };
enum { SENSOR_TEETH, SENSOR_SEED, SENSOR_N_INT };
#define MAX_SEED 2147483647

struct fmu_plant {
    fmu_log log;
    void *env;
    int mode;
    const bm_model *md;
    int n, ny, n_r, n_p, n_x, n_out, n_vars;
    int n_readings;  /* the instruments' outputs after the n_out others: 0 or BM_N_READINGS */
    int vr_outputs, vr_parameters, vr_controls, vr_sensors;  /* first value references */
    char **names;  /* by value reference */
    char *text;    /* resources/plant.txt, tokenised in place (the names point into it) */
    /* the export */
    double *p_start, *r_start, *r_min, *r_max, *y0, *q0, *atol_divisor, proj_tol;
    unsigned char *structural;
    step_controls start;
    bm_table *tables;
    double *table_data;
    output_map *outputs;
    output_term *terms;
    int n_terms;
    int n_used;                 /* functions the outputs read */
    int *used, *used_offset;    /* their index in the binding, offset in used_out */
    double *used_out;
    /* the plant */
    step_controls c;
    double t;
    double *p, *p_before, *r_before, *y, *q, *ydot, *atolv, *work, *out;
    int *piv;
    bm_work *w;
    bm_problem P;
    int problem_ready;
    bm_jacobian_reuse reuse;
    bm_integration_stats stats;
    /* the instruments (n_readings > 0) */
    sensor_map sm;
    bm_sensor_settings sensors_start, sensors;
    bm_instruments instruments;
    double *sensor_out;  /* the generated sensor output */
};

static const char *status_text(int status)
{
    switch (status) {
    case BM_ERR_SINGULAR_HOLONOMIC:
        return "the holonomic constraints are singular in the dependent coordinates here";
    case BM_ERR_NO_CONVERGENCE: return "projection onto the holonomic constraints did not converge";
    case BM_ERR_SINGULAR_CONSTRAINTS: return "the constraints are singular in the dependent speeds here";
    case BM_ERR_SINGULAR_MASS: return "the reduced mass matrix is singular here";
    case BM_ERR_NOT_FINITE: return "NaN or infinity in the state or the result";
    case BM_ERR_NO_MEMORY: return "out of memory";
    default: return "error";
    }
}

static int fail(fmu_plant *m, const char *format, ...)
{
    char message[512];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof(message), format, args);
    va_end(args);
    if (m->log) m->log(m->env, message);
    return -1;
}

int fmu_plant_refuse(fmu_plant *m, const char *what)
{
    return fail(m, "%s", what);
}

/* ---- resources/plant.txt ------------------------------------------------
 * Whitespace-separated tokens in a fixed order, each section a keyword and
 * its values; doubles as the hex digits of their IEEE 754 bits (exact, and
 * read the same whatever the host's locale). bikemodels.fmu.resources
 * writes it and documents the sections. */

typedef struct {
    fmu_plant *m;
    char *cur;
    int count;  /* tokens read */
} reader;

static char *next(reader *rd)
{
    char *s = rd->cur;
    while (*s == ' ' || *s == '\n' || *s == '\t' || *s == '\r') s++;
    if (!*s) return NULL;
    char *start = s;
    while (*s && *s != ' ' && *s != '\n' && *s != '\t' && *s != '\r') s++;
    if (*s) *s++ = '\0';
    rd->cur = s;
    rd->count++;
    return start;
}

static int bad(reader *rd, const char *what)
{
    return fail(rd->m, "resources/plant.txt: expected %s at token %d", what, rd->count);
}

static int keyword(reader *rd, const char *word)
{
    const char *s = next(rd);
    return s && !strcmp(s, word) ? 0 : bad(rd, word);
}

static int integer(reader *rd, const char *what, int lo, int hi, int *value)
{
    const char *s = next(rd);
    char *end;
    long v = s ? strtol(s, &end, 10) : 0;
    if (!s || *end || v < lo || v > hi) return bad(rd, what);
    *value = (int)v;
    return 0;
}

static int real(reader *rd, const char *what, double *value)
{
    const char *s = next(rd);
    char *end;
    unsigned long long bits = s ? strtoull(s, &end, 16) : 0;
    if (!s || *end || strlen(s) != 16) return bad(rd, what);
    memcpy(value, &bits, sizeof(*value));
    return 0;
}

static double *reals(reader *rd, const char *word, int count)
{
    double *v = malloc(sizeof(double) * (size_t)(count + 1));
    if (!v) {
        fail(rd->m, "out of memory reading resources/plant.txt");
        return NULL;
    }
    if (!word || keyword(rd, word) == 0) {  /* (NULL: values without a keyword) */
        int k = 0;
        while (k < count && real(rd, word ? word : "a number", &v[k]) == 0) k++;
        if (k == count) return v;
    }
    free(v);
    return NULL;
}

static char *read_file(fmu_plant *m, const char *folder)
{
    const size_t len = strlen(folder);
    char *path = malloc(len + 16);
    if (!path) return NULL;
    memcpy(path, folder, len);
    path[len] = '\0';
    if (len && folder[len - 1] != '/') strcat(path, "/");
    strcat(path, "plant.txt");
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long size = -1;
    if (f && fseek(f, 0, SEEK_END) == 0) size = ftell(f);
    if (size >= 0 && fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)size + 1))) {
        if (fread(text, 1, (size_t)size, f) == (size_t)size) {
            text[size] = '\0';
        } else {
            free(text);
            text = NULL;
        }
    }
    if (!text) fail(m, "cannot read %s (the FMU's resources)", path);
    if (f) fclose(f);
    free(path);
    return text;
}

/* The source of an output term: q, u, x, lam or a generated function. */
static int term_source(fmu_plant *m, reader *rd, output_term *term)
{
    const fmu_binding *b = &fmu_model_binding;
    const char *s = next(rd);
    int size = 0;
    if (!s) return bad(rd, "an output source");
    if (!strcmp(s, "q")) { term->source = SOURCE_Q; size = m->n; }
    else if (!strcmp(s, "u")) { term->source = SOURCE_U; size = m->n; }
    else if (!strcmp(s, "x")) { term->source = SOURCE_X; size = m->n_x; }
    else if (!strcmp(s, "lam")) { term->source = SOURCE_LAM; size = m->md->m; }
    else {
        int f = 0;
        while (f < b->n_functions && strcmp(b->functions[f].name, s)) f++;
        if (f == b->n_functions) return bad(rd, "q, u, x, lam or a generated function");
        int slot = 0;
        while (slot < m->n_used && m->used[slot] != f) slot++;
        if (slot == m->n_used) m->used[m->n_used++] = f;
        term->source = slot;
        size = b->functions[f].size;
    }
    int sign = 0;
    if (integer(rd, "an output source index", 0, size - 1, &term->index) < 0
        || integer(rd, "a sign (1 or -1)", -1, 1, &sign) < 0 || sign == 0)
        return -1;
    term->sign = sign;
    return 0;
}

static int read_outputs(fmu_plant *m, reader *rd)
{
    const fmu_binding *b = &fmu_model_binding;
    int capacity = 0;
    m->outputs = calloc((size_t)m->n_out + 1, sizeof(output_map));
    m->used = calloc((size_t)b->n_functions + 1, sizeof(int));
    m->used_offset = calloc((size_t)b->n_functions + 1, sizeof(int));
    if (!m->outputs || !m->used || !m->used_offset) return fail(m, "out of memory");
    for (int k = 0; k < m->n_out; k++) {
        output_map *o = &m->outputs[k];
        if (keyword(rd, "output") < 0
            || integer(rd, "the scale parameter", -1, m->n_p - 1, &o->scale_parameter) < 0
            || real(rd, "the lower bound", &o->lower) < 0
            || integer(rd, "the number of terms", 1, 64, &o->n_terms) < 0)
            return -1;
        o->first_term = m->n_terms;
        if (m->n_terms + o->n_terms > capacity) {
            capacity = 2 * (m->n_terms + o->n_terms);
            output_term *grown = realloc(m->terms, sizeof(output_term) * (size_t)capacity);
            if (!grown) return fail(m, "out of memory");
            m->terms = grown;
        }
        for (int j = 0; j < o->n_terms; j++)
            if (term_source(m, rd, &m->terms[m->n_terms++]) < 0) return -1;
    }
    int total = 0;
    for (int slot = 0; slot < m->n_used; slot++) {
        m->used_offset[slot] = total;
        total += b->functions[m->used[slot]].size;
    }
    m->used_out = malloc(sizeof(double) * (size_t)(total + 1));
    return m->used_out ? 0 : fail(m, "out of memory");
}

static int read_tables(fmu_plant *m, reader *rd)
{
    const int n_tables = m->md->n_tables;
    m->tables = calloc((size_t)n_tables + 1, sizeof(bm_table));
    double **data = calloc((size_t)n_tables + 1, sizeof(double *));
    int status = m->tables && data ? 0 : fail(m, "out of memory");
    size_t total = 0;
    for (int k = 0; k < n_tables && status == 0; k++) {
        /* (bounds of the index that depend on k, as integer(rd, .., k, k, ..), were
         * miscompiled at -O3 by GCC 12.2: the check is apart) */
        int index = -1, knots = 0;
        status = keyword(rd, "table") < 0
                 || integer(rd, "the table index", 0, n_tables - 1, &index) < 0
                 || (index != k && bad(rd, "the tables in order") < 0)
                 || integer(rd, "the number of knots", 0, 100000000, &knots) < 0 ? -1 : 0;
        if (status == 0 && !(data[k] = reals(rd, NULL, 3 * knots))) status = -1;
        if (status == 0) {
            m->tables[k].n = knots;
            total += 3 * (size_t)knots;
        }
    }
    /* one block, freed with the instance */
    if (status == 0 && !(m->table_data = malloc(sizeof(double) * (total + 1))))
        status = fail(m, "out of memory");
    for (int k = 0, at = 0; k < n_tables && status == 0; k++) {
        const int knots = m->tables[k].n;
        double *block = m->table_data + at;
        memcpy(block, data[k], sizeof(double) * 3 * (size_t)knots);
        m->tables[k].s = block;
        m->tables[k].f = block + knots;
        m->tables[k].df = block + 2 * knots;
        at += 3 * knots;
    }
    for (int k = 0; k < n_tables && data; k++) free(data[k]);
    free(data);
    return status;
}

/* sensors FUNCTION ROW_X ROW_Z BIAS_X BIAS_Z PITCH THETA_F THETA_R R_FRONT R_REAR
 *         G SLOPE R0 TEETH SEED (9 settings) -- or nothing without instruments */
static int read_sensors(fmu_plant *m, reader *rd)
{
    const fmu_binding *b = &fmu_model_binding;
    if (!m->n_readings) return 0;
    sensor_map *sm = &m->sm;
    bm_sensor_settings *s = &m->sensors_start;
    int seed = 0;
    if (keyword(rd, "sensors") < 0) return -1;
    const char *name = next(rd);
    sm->function = 0;
    while (name && sm->function < b->n_functions && strcmp(b->functions[sm->function].name, name))
        sm->function++;
    if (!name || sm->function == b->n_functions) return bad(rd, "the sensor output's function");
    const int size = b->functions[sm->function].size;
    if (integer(rd, "row_x", 0, size - m->n, &sm->row_x) < 0
        || integer(rd, "row_z", 0, size - m->n, &sm->row_z) < 0
        || integer(rd, "bias_x", 0, size - 1, &sm->bias_x) < 0
        || integer(rd, "bias_z", 0, size - 1, &sm->bias_z) < 0
        || integer(rd, "pitch", 0, m->n - 1, &sm->pitch) < 0
        || integer(rd, "theta_F", 0, m->n - 1, &sm->angle[BM_FRONT]) < 0
        || integer(rd, "theta_R", 0, m->n - 1, &sm->angle[BM_REAR]) < 0
        || integer(rd, "the front pressure input", 0, m->n_r - 1, &sm->pressure[BM_FRONT]) < 0
        || integer(rd, "the rear pressure input", 0, m->n_r - 1, &sm->pressure[BM_REAR]) < 0
        || integer(rd, "g", 0, m->n_p - 1, &sm->g) < 0
        || integer(rd, "slope", 0, m->n_p - 1, &sm->slope) < 0
        || integer(rd, "R0", 0, m->n_p - 1, &sm->radius) < 0
        || integer(rd, "teeth", 1, BM_SENSORS_MAX_TEETH, &s->teeth) < 0
        || integer(rd, "seed", 0, MAX_SEED, &seed) < 0
        || real(rd, "speed_timeout", &s->speed_timeout) < 0
        || real(rd, "timer_resolution", &s->timer_resolution) < 0
        || real(rd, "pressure_low", &s->pressure_low) < 0
        || real(rd, "pressure_high", &s->pressure_high) < 0
        || real(rd, "pressure_resolution", &s->pressure_resolution) < 0
        || real(rd, "sample_rate", &s->sample_rate) < 0
        || real(rd, "accel_noise", &s->accel_noise) < 0
        || real(rd, "gyro_noise", &s->gyro_noise) < 0
        || real(rd, "pressure_noise", &s->pressure_noise) < 0)
        return -1;
    s->seed = (uint64_t)seed;
    const char *wrong = bm_sensor_settings_check(s);
    if (wrong) return fail(m, "resources/plant.txt: the sensor setting %s is out of range", wrong);
    m->sensor_out = malloc(sizeof(double) * (size_t)size);
    return m->sensor_out ? 0 : fail(m, "out of memory");
}

static int read_export(fmu_plant *m, reader *rd, const char *token)
{
    const fmu_binding *b = &fmu_model_binding;
    const bm_model *md = m->md;
    int version, n_tables;
    if (keyword(rd, "bikemodels-fmu-plant") < 0
        || integer(rd, "format version 2", 2, 2, &version) < 0 || keyword(rd, "token") < 0)
        return -1;
    const char *file_token = next(rd);
    if (!file_token || strcmp(file_token, token))
        return fail(m, "the instantiation token %s is not this FMU's (%s)", token,
                    file_token ? file_token : "none");
    if (keyword(rd, "model") < 0) return -1;
    const char *model = next(rd), *hash = next(rd);
    if (!model || !hash || strcmp(model, b->name) || strcmp(hash, b->source_hash))
        return fail(m, "the FMU's resources are of model %s (%s), its binary of %s (%s): "
                    "export it again", model ? model : "?", hash ? hash : "?", b->name,
                    b->source_hash);
    if (keyword(rd, "sizes") < 0 || integer(rd, "n", md->n, md->n, &m->n) < 0
        || integer(rd, "n_r", md->n_r, md->n_r, &m->n_r) < 0
        || integer(rd, "n_p", md->n_p, md->n_p, &m->n_p) < 0
        || integer(rd, "n_x", md->n_x, md->n_x, &m->n_x) < 0
        || integer(rd, "n_tables", md->n_tables, md->n_tables, &n_tables) < 0
        || integer(rd, "ny", m->w->ny, m->w->ny, &m->ny) < 0
        || integer(rd, "n_out", 0, 100000, &m->n_out) < 0
        || integer(rd, "n_readings", 0, BM_N_READINGS, &m->n_readings) < 0
        || (m->n_readings != 0 && m->n_readings != BM_N_READINGS
            && bad(rd, "0 or the instruments' readings") < 0))
        return -1;
    m->vr_outputs = 1 + m->n_r;
    m->vr_parameters = m->vr_outputs + m->n_out + m->n_readings;
    m->vr_controls = m->vr_parameters + m->n_p;
    m->vr_sensors = m->vr_controls + 5;
    m->n_vars = m->vr_sensors + (m->n_readings ? SENSOR_N_FLOAT + SENSOR_N_INT : 0);
    if (!(m->names = calloc((size_t)m->n_vars, sizeof(char *)))) return fail(m, "out of memory");
    if (keyword(rd, "names") < 0) return -1;
    for (int k = 0; k < m->n_vars; k++)
        if (!(m->names[k] = next(rd))) return bad(rd, "a variable name");
    if (!(m->p_start = reals(rd, "parameters", m->n_p))) return -1;
    if (!(m->structural = malloc((size_t)m->n_p + 1))) return fail(m, "out of memory");
    if (keyword(rd, "structural") < 0) return -1;
    for (int k = 0; k < m->n_p; k++) {
        int flag = 0;
        if (integer(rd, "0 or 1", 0, 1, &flag) < 0) return -1;
        m->structural[k] = (unsigned char)flag;
    }
    if (!(m->r_start = reals(rd, "inputs", m->n_r)) || !(m->r_min = reals(rd, "input_min", m->n_r))
        || !(m->r_max = reals(rd, "input_max", m->n_r)) || !(m->y0 = reals(rd, "state", m->ny))
        || !(m->q0 = reals(rd, "coordinates", m->n))
        || !(m->atol_divisor = reals(rd, "atol_divisor", m->ny)))
        return -1;
    step_controls *s = &m->start;
    if (keyword(rd, "projection_tolerance") < 0 || real(rd, "a tolerance", &m->proj_tol) < 0
        || keyword(rd, "controls") < 0 || real(rd, "rtol", &s->rtol) < 0
        || real(rd, "atol", &s->atol) < 0
        || integer(rd, "substeps", 1, MAX_SUBSTEPS, &s->substeps) < 0
        || integer(rd, "max_substeps", s->substeps, MAX_SUBSTEPS, &s->max_substeps) < 0
        || integer(rd, "jacobian_reuse", 1, MAX_SUBSTEPS, &s->jacobian_reuse) < 0)
        return -1;
    if (read_tables(m, rd) < 0 || read_outputs(m, rd) < 0 || read_sensors(m, rd) < 0
        || keyword(rd, "end") < 0)
        return -1;
    return 0;
}

/* ---- the plant ----------------------------------------------------------- */

static const double *states_x(const fmu_plant *m)
{
    return m->n_x ? m->y + m->w->n_iq + m->w->n_iu : NULL;
}

/* The outputs at the current state (q, u, lam of its last evaluation). */
static void compute_outputs(fmu_plant *m)
{
    const fmu_binding *b = &fmu_model_binding;
    const double *q = m->P.q, *u = m->P.u, *x = states_x(m);
    for (int slot = 0; slot < m->n_used; slot++) {
        const double *r = bm_full_inputs(m->w, q, u, x, m->P.r, m->p);
        b->functions[m->used[slot]].fn(q, u, x, r, m->p, m->used_out + m->used_offset[slot]);
    }
    for (int k = 0; k < m->n_out; k++) {
        const output_map *o = &m->outputs[k];
        double sum = 0.0;
        for (int j = 0; j < o->n_terms; j++) {
            const output_term *tm = &m->terms[o->first_term + j];
            const double *from = tm->source == SOURCE_Q ? q : tm->source == SOURCE_U ? u
                               : tm->source == SOURCE_X ? x : tm->source == SOURCE_LAM ? m->P.lam
                               : m->used_out + m->used_offset[tm->source];
            sum += tm->sign * from[tm->index];
        }
        double v = o->scale_parameter >= 0 ? sum * m->p[o->scale_parameter] : sum;
        if (v < o->lower) v = o->lower;  /* (false for NaN: no bound, or NaN kept) */
        m->out[k] = v;
    }
}

/* The instruments' next row: the state now, the inputs held over the step
 * that ended now; their readings are the outputs after the n_out others. */
static void read_instruments(fmu_plant *m)
{
    if (!m->n_readings) return;
    const fmu_binding *b = &fmu_model_binding;
    const sensor_map *sm = &m->sm;
    const double *q = m->P.q, *u = m->P.u, *x = states_x(m), *r = m->P.r;
    /* u' (all n): the workspace's from the last evaluation, which bm_fixed_step
     * and settle() make at this state with these inputs (bm_state_derivative:
     * the arithmetic of bm_accelerations, which the Python plant calls; again
     * here it would cost ~4 % of a step) */
    const double *udot = m->w->udot;
    b->functions[sm->function].fn(q, u, x, bm_full_inputs(m->w, q, u, x, r, m->p), m->p,
                                  m->sensor_out);
    const double *so = m->sensor_out;
    bm_sensor_row row = {
        .time = m->t, .pitch = q[sm->pitch], .pitch_rate = u[sm->pitch],
        .acc_x = bm_sensor_frame_acceleration(so + sm->row_x, udot, m->n, so[sm->bias_x]),
        .acc_z = bm_sensor_frame_acceleration(so + sm->row_z, udot, m->n, so[sm->bias_z])};
    for (int side = 0; side < 2; side++) {
        row.angle[side] = q[sm->angle[side]];
        row.rate[side] = u[sm->angle[side]];
        row.pressure[side] = r[sm->pressure[side]];
    }
    bm_instruments_read(&m->instruments, &row, m->out + m->n_out);
}

/* The instruments started afresh with the settings now, and their first row. */
static void start_instruments(fmu_plant *m)
{
    if (!m->n_readings) return;
    bm_instruments_init(&m->instruments, &m->sensors, m->p[m->sm.g], m->p[m->sm.slope],
                        m->p[m->sm.radius]);
    read_instruments(m);
}

/* q, u, lam and the outputs at (t, y) with the parameters and inputs now. */
static int settle(fmu_plant *m)
{
    const int status = bm_rhs(&m->P, m->t, m->y, m->ydot);
    if (status == 0) compute_outputs(m);
    return status;
}

/* The state, variables and counters of a new instance. */
static int restart(fmu_plant *m)
{
    memcpy(m->p, m->p_start, sizeof(double) * (size_t)m->n_p);
    memcpy(m->P.r, m->r_start, sizeof(double) * (size_t)m->n_r);
    memcpy(m->y, m->y0, sizeof(double) * (size_t)m->ny);
    memcpy(m->q, m->q0, sizeof(double) * (size_t)m->n);
    m->c = m->start;
    m->t = 0.0;
    m->mode = MODE_INSTANTIATED;
    memset(&m->stats, 0, sizeof(m->stats));
    m->reuse.max_calls = m->c.jacobian_reuse;
    m->reuse.calls = 0;
    m->reuse.gamma_h = 0.0;
    m->sensors = m->sensors_start;
    const int status = settle(m);
    if (status == 0) start_instruments(m);
    return status < 0 ? fail(m, "the exported start state does not evaluate: %s",
                             status_text(status)) : 0;
}

fmu_plant *fmu_plant_new(const char *token, const char *resources, fmu_log log, void *env)
{
    fmu_plant *m = calloc(1, sizeof(fmu_plant));
    if (!m) return NULL;
    m->log = log;
    m->env = env;
    m->md = &fmu_model_binding.model;
    reader rd = {m, NULL, 0};
    int ok = token && resources;
    if (!ok) fail(m, "no instantiation token or resource folder given");
    if (ok && !(m->w = bm_work_new(m->md))) {
        fail(m, "cannot allocate the model's workspace");
        ok = 0;
    }
    if (ok && !(m->text = read_file(m, resources))) ok = 0;
    rd.cur = m->text;
    if (ok) ok = read_export(m, &rd, token) == 0;
    if (ok) {
        const size_t ny = (size_t)m->ny;
        m->w->tables = m->tables;
        m->p = malloc(sizeof(double) * ((size_t)m->n_p + 1));
        m->p_before = malloc(sizeof(double) * ((size_t)m->n_p + 1));
        m->r_before = malloc(sizeof(double) * ((size_t)m->n_r + 1));
        m->y = malloc(sizeof(double) * (ny + 1));
        m->q = malloc(sizeof(double) * ((size_t)m->n + 1));
        m->ydot = malloc(sizeof(double) * (ny + 1));
        m->atolv = malloc(sizeof(double) * (ny + 1));
        m->work = malloc(sizeof(double) * (ny * (2 * ny + 7) + (size_t)m->n));  /* bm_fixed_step's */
        m->out = malloc(sizeof(double) * ((size_t)(m->n_out + m->n_readings) + 1));
        m->piv = malloc(sizeof(int) * (ny + 1));
        ok = m->p && m->p_before && m->r_before && m->y && m->q && m->ydot && m->atolv
             && m->work && m->out && m->piv;
        if (!ok) fail(m, "out of memory");
    }
    if (ok) {
        bm_inputs constant = {0, NULL, NULL};
        ok = bm_problem_init(&m->P, m->w, m->p, constant, NULL, 0, m->q, m->proj_tol) == 0;
        m->problem_ready = ok;
        if (!ok) fail(m, "out of memory");
    }
    if (ok) ok = restart(m) == 0;
    if (!ok) {
        fmu_plant_free(m);
        return NULL;
    }
    return m;
}

void fmu_plant_free(fmu_plant *m)
{
    if (!m) return;
    if (m->problem_ready) bm_problem_free(&m->P);
    bm_work_free(m->w);
    free(m->names); free(m->text);
    free(m->p_start); free(m->r_start); free(m->r_min); free(m->r_max); free(m->y0); free(m->q0);
    free(m->atol_divisor); free(m->structural); free(m->tables); free(m->table_data);
    free(m->outputs); free(m->terms); free(m->used); free(m->used_offset); free(m->used_out);
    free(m->p); free(m->p_before); free(m->r_before); free(m->y); free(m->q); free(m->ydot);
    free(m->atolv); free(m->work); free(m->out); free(m->piv);
    free(m->sensor_out);
    free(m);
}

int fmu_plant_enter_initialization(fmu_plant *m, double start_time)
{
    if (m->mode != MODE_INSTANTIATED)
        return fail(m, "enterInitializationMode: only after instantiation or reset");
    if (!isfinite(start_time)) return fail(m, "startTime = %g: must be finite", start_time);
    m->t = start_time;
    m->mode = MODE_INITIALIZATION;
    return 0;
}

int fmu_plant_exit_initialization(fmu_plant *m)
{
    if (m->mode != MODE_INITIALIZATION)
        return fail(m, "exitInitializationMode: only in initialization mode");
    if (m->c.max_substeps < m->c.substeps)
        return fail(m, "max_substeps = %d: must be at least substeps = %d", m->c.max_substeps,
                    m->c.substeps);
    for (int i = 0; i < m->ny; i++) m->atolv[i] = m->c.atol / m->atol_divisor[i];
    if (m->n_readings && bm_sensor_settings_check(&m->sensors))  /* (each checked when set) */
        return fail(m, "pressure_low = %g, pressure_high = %g: the sensors' range must have "
                    "pressure_low < pressure_high", m->sensors.pressure_low,
                    m->sensors.pressure_high);
    m->reuse.max_calls = m->c.jacobian_reuse;
    m->reuse.calls = 0;
    const int status = settle(m);
    if (status < 0)
        return fail(m, "the start state does not evaluate with these parameters and inputs: %s",
                    status_text(status));
    start_instruments(m);  /* their first row: the start */
    m->mode = MODE_STEP;
    return 0;
}

int fmu_plant_do_step(fmu_plant *m, double t, double h, double *t_reached)
{
    *t_reached = m->t;
    if (m->mode != MODE_STEP) return fail(m, "doStep: only in step mode (after initialization)");
    if (!(h > 0.0 && isfinite(h)))
        return fail(m, "communicationStepSize h = %g: must be positive and finite", h);
    if (!isfinite(t)) return fail(m, "currentCommunicationPoint = %g: must be finite", t);
    const int status = bm_fixed_step(&m->P, t, m->y, h, m->c.substeps, m->c.max_substeps,
                                     m->c.rtol, m->atolv, m->work, m->piv, &m->reuse, &m->stats);
    if (status < 0) {  /* y and q are as before the step; the outputs too */
        char held[256] = "";
        for (int j = 0, at = 0; j < m->n_r && at < (int)sizeof(held); j++)
            at += snprintf(held + at, sizeof(held) - (size_t)at, "%s%s = %g", j ? ", " : "",
                           m->names[1 + j], m->P.r[j]);
        return fail(m, "the step from t = %.17g s by h = %g s failed (%s) with inputs %s; "
                    "the state stays at t = %.17g s", t, h, status_text(status), held, m->t);
    }
    m->t = t + h;
    compute_outputs(m);
    read_instruments(m);
    *t_reached = m->t;
    return 0;
}

int fmu_plant_terminate(fmu_plant *m)
{
    if (m->mode != MODE_STEP && m->mode != MODE_INITIALIZATION)
        return fail(m, "terminate: only in initialization or step mode");
    m->mode = MODE_TERMINATED;
    return 0;
}

int fmu_plant_reset(fmu_plant *m)
{
    return restart(m);
}

/* ---- variables ------------------------------------------------------------ */

enum { KIND_TIME, KIND_INPUT, KIND_OUTPUT, KIND_PARAMETER, KIND_FLOAT_CONTROL, KIND_INT_CONTROL,
       KIND_FLOAT_SENSOR, KIND_INT_SENSOR, KIND_NONE };

static int kind_of(const fmu_plant *m, unsigned int vr, int *index)
{
    const long v = (long)vr;
    if (v == 0) { *index = 0; return KIND_TIME; }
    if (v < m->vr_outputs) { *index = (int)v - 1; return KIND_INPUT; }
    if (v < m->vr_parameters) { *index = (int)v - m->vr_outputs; return KIND_OUTPUT; }
    if (v < m->vr_controls) { *index = (int)v - m->vr_parameters; return KIND_PARAMETER; }
    if (v < m->vr_controls + 2) { *index = (int)v - m->vr_controls; return KIND_FLOAT_CONTROL; }
    if (v < m->vr_sensors) { *index = (int)v - m->vr_controls - 2; return KIND_INT_CONTROL; }
    if (v < m->vr_sensors + SENSOR_N_FLOAT && v < m->n_vars) {
        *index = (int)v - m->vr_sensors;
        return KIND_FLOAT_SENSOR;
    }
    if (v < m->n_vars) { *index = (int)v - m->vr_sensors - SENSOR_N_FLOAT; return KIND_INT_SENSOR; }
    return KIND_NONE;
}

/* The sensor setting of a value reference's index (KIND_FLOAT_SENSOR). */
static double *float_sensor(bm_sensor_settings *s, int i)
{
    double *const fields[SENSOR_N_FLOAT] = {
        &s->speed_timeout, &s->timer_resolution, &s->pressure_low, &s->pressure_high,
        &s->pressure_resolution, &s->sample_rate, &s->accel_noise, &s->gyro_noise,
        &s->pressure_noise};
    return fields[i];
}

int fmu_plant_get_float64(fmu_plant *m, const unsigned int *vr, size_t n, double *values)
{
    for (size_t k = 0; k < n; k++) {
        int i;
        switch (kind_of(m, vr[k], &i)) {
        case KIND_TIME: values[k] = m->t; break;
        case KIND_INPUT: values[k] = m->P.r[i]; break;
        case KIND_OUTPUT: values[k] = m->out[i]; break;
        case KIND_PARAMETER: values[k] = m->p[i]; break;
        case KIND_FLOAT_CONTROL: values[k] = i == 0 ? m->c.rtol : m->c.atol; break;
        case KIND_FLOAT_SENSOR: values[k] = *float_sensor(&m->sensors, i); break;
        default: return fail(m, "getFloat64: no Float64 variable has value reference %u", vr[k]);
        }
    }
    return 0;
}

int fmu_plant_get_int32(fmu_plant *m, const unsigned int *vr, size_t n, int *values)
{
    for (size_t k = 0; k < n; k++) {
        int i;
        const int kind = kind_of(m, vr[k], &i);
        if (kind == KIND_INT_SENSOR)
            values[k] = i == SENSOR_TEETH ? m->sensors.teeth : (int)m->sensors.seed;
        else if (kind == KIND_INT_CONTROL)
            values[k] = i == 0 ? m->c.substeps : i == 1 ? m->c.max_substeps : m->c.jacobian_reuse;
        else
            return fail(m, "getInt32: no Int32 variable has value reference %u", vr[k]);
    }
    return 0;
}

/* Why v cannot be the sensor setting i (KIND_FLOAT_SENSOR), or NULL: the
 * limits of bm_sensor_settings_check but the range's order (checked at
 * exitInitializationMode, both ends being set one after the other). */
static const char *sensor_refusal(fmu_plant *m, int i, double v)
{
    bm_sensor_settings s = m->sensors;
    *float_sensor(&s, i) = v;
    s.pressure_low = 0.0;
    s.pressure_high = 1.0;
    if (!bm_sensor_settings_check(&s)) return NULL;
    switch (i) {
    case SENSOR_SAMPLE_RATE: return "must be 0 (every step) or positive, at most 1e6 Hz";
    case SENSOR_ACCEL_NOISE: case SENSOR_GYRO_NOISE: case SENSOR_PRESSURE_NOISE:
        return "must be at least 0 (0: no noise)";
    default: return "must be positive";
    }
}

/* Why v cannot become the value of variable vr now, or NULL if it can. */
static const char *refusal(fmu_plant *m, unsigned int vr, double v, char *why, size_t len)
{
    int i;
    const int kind = kind_of(m, vr, &i), before_step = m->mode == MODE_INSTANTIATED
                                                      || m->mode == MODE_INITIALIZATION;
    const char *name = kind == KIND_NONE ? "?" : m->names[vr];
    if (m->mode == MODE_TERMINATED) {
        snprintf(why, len, "%s: the instance is terminated (reset it first)", name);
    } else if (kind == KIND_TIME || kind == KIND_OUTPUT) {
        snprintf(why, len, "%s cannot be set (it is %s)", name,
                 kind == KIND_TIME ? "the time" : "an output");
    } else if (!isfinite(v)) {
        snprintf(why, len, "%s = %g: must be finite", name, v);
    } else if (kind == KIND_INPUT && v < m->r_min[i]) {
        snprintf(why, len, "%s = %g: below its minimum %g", name, v, m->r_min[i]);
    } else if (kind == KIND_INPUT && v > m->r_max[i]) {
        snprintf(why, len, "%s = %g: above its maximum %g", name, v, m->r_max[i]);
    } else if (kind == KIND_PARAMETER && m->structural[i] && v != m->p_start[i]) {
        snprintf(why, len, "%s = %g: a structural parameter, fixed at its exported %.17g (the "
                 "start state was solved for it): export the FMU again to change it", name, v,
                 m->p_start[i]);
    } else if (kind == KIND_FLOAT_CONTROL && !before_step) {
        snprintf(why, len, "%s: a step control, fixed after initialization", name);
    } else if (kind == KIND_FLOAT_SENSOR && !before_step) {
        snprintf(why, len, "%s: a sensor setting, fixed after initialization", name);
    } else if (kind == KIND_FLOAT_SENSOR && sensor_refusal(m, i, v)) {
        snprintf(why, len, "%s = %g: %s", name, v, sensor_refusal(m, i, v));
    } else if (kind == KIND_FLOAT_CONTROL && (i == 0 ? v < 0.0 : v <= 0.0)) {
        snprintf(why, len, "%s = %g: must be %s", name, v, i == 0 ? "at least 0" : "positive");
    } else {
        return NULL;
    }
    return why;
}

int fmu_plant_set_float64(fmu_plant *m, const unsigned int *vr, size_t n, const double *values)
{
    char why[400];
    for (size_t k = 0; k < n; k++) {  /* all or none */
        int i;
        const int kind = kind_of(m, vr[k], &i);
        if (kind == KIND_INT_CONTROL || kind == KIND_INT_SENSOR || kind == KIND_NONE)
            return fail(m, "setFloat64: no Float64 variable has value reference %u", vr[k]);
        if (refusal(m, vr[k], values[k], why, sizeof(why))) return fail(m, "%s", why);
    }
    memcpy(m->p_before, m->p, sizeof(double) * (size_t)m->n_p);
    memcpy(m->r_before, m->P.r, sizeof(double) * (size_t)m->n_r);
    int parameters_changed = 0;
    for (size_t k = 0; k < n; k++) {
        int i;
        switch (kind_of(m, vr[k], &i)) {
        case KIND_INPUT: m->P.r[i] = values[k]; break;
        case KIND_PARAMETER:
            parameters_changed |= m->p[i] != values[k];
            m->p[i] = values[k];
            break;
        case KIND_FLOAT_CONTROL:
            if (i == 0) m->c.rtol = values[k]; else m->c.atol = values[k];
            break;
        case KIND_FLOAT_SENSOR: *float_sensor(&m->sensors, i) = values[k]; break;
        default: break;
        }
    }
    if (parameters_changed && m->mode == MODE_STEP) {
        /* the model changed under the state: a kept Jacobian is of the old
         * one, and q, u, lam and the outputs follow the new parameters */
        m->reuse.calls = 0;
        const int status = settle(m);
        if (status < 0) {
            memcpy(m->p, m->p_before, sizeof(double) * (size_t)m->n_p);
            memcpy(m->P.r, m->r_before, sizeof(double) * (size_t)m->n_r);
            settle(m);
            return fail(m, "setFloat64: the state does not evaluate with the new parameters "
                        "(%s); they are not set", status_text(status));
        }
    }
    return 0;
}

int fmu_plant_set_int32(fmu_plant *m, const unsigned int *vr, size_t n, const int *values)
{
    for (size_t k = 0; k < n; k++) {
        int i;
        const int kind = kind_of(m, vr[k], &i);
        if (kind != KIND_INT_CONTROL && kind != KIND_INT_SENSOR)
            return fail(m, "setInt32: no Int32 variable has value reference %u", vr[k]);
        const char *name = m->names[vr[k]];
        const int low = kind == KIND_INT_SENSOR && i == SENSOR_SEED ? 0 : 1;
        const int high = kind == KIND_INT_CONTROL ? MAX_SUBSTEPS
                         : i == SENSOR_TEETH ? BM_SENSORS_MAX_TEETH : MAX_SEED;
        if (m->mode != MODE_INSTANTIATED && m->mode != MODE_INITIALIZATION)
            return fail(m, "%s: a %s, fixed after initialization", name,
                        kind == KIND_INT_CONTROL ? "step control" : "sensor setting");
        if (values[k] < low || values[k] > high)
            return fail(m, "%s = %d: must be from %d to %d", name, values[k], low, high);
    }
    for (size_t k = 0; k < n; k++) {
        int i = 0;
        if (kind_of(m, vr[k], &i) == KIND_INT_SENSOR) {
            if (i == SENSOR_TEETH) m->sensors.teeth = values[k];
            else m->sensors.seed = (uint64_t)values[k];
        } else if (i == 0) m->c.substeps = values[k];
        else if (i == 1) m->c.max_substeps = values[k];
        else m->c.jacobian_reuse = values[k];
    }
    return 0;
}
