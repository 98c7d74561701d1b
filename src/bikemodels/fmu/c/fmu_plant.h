/* A fixed-step plant behind the FMI co-simulation entry points (fmi3_entry.c,
 * fmi2_entry.c): any generated model, its export read from the FMU's
 * resources at instantiation, one bm_fixed_step per communication step.
 *
 * The model comes from its binding (bikemodels.fmu.binding writes it from
 * the model's manifest): the generated functions and the bm_model
 * descriptor. Everything an export chooses (parameter values, the start
 * state solved in Python, inputs' limits, step controls, lookup tables, the
 * outputs) is in resources/plant.txt (bikemodels.fmu.resources writes it),
 * so one binary, compiled at install, serves every export of a model.
 *
 * Value references (the same layout in modelDescription.xml):
 *   0                         time
 *   1 ... n_r                 inputs r
 *   then n_out                outputs
 *   then n_readings           the instruments' readings (bm_sensors.h's order; 0
 *                             without instruments, as the Whipple bicycle)
 *   then n_p                  model parameters p
 *   then 2 Float64 controls   rtol, atol
 *   then 3 Int32 controls     substeps, max_substeps, jacobian_reuse
 *   with instruments, then 9 Float64 sensor settings (speed_timeout,
 *   timer_resolution, pressure_low, pressure_high, pressure_resolution,
 *   sample_rate (0: none), accel_noise, gyro_noise, pressure_noise) and
 *   2 Int32 (teeth, seed), fixed after initialization
 *
 * The instruments (bm_sensors.c, the Python plant's) read a row at the end
 * of initialization (the start) and after each doStep, with the inputs held
 * over that step.
 *
 * All memory is allocated at instantiation; stepping and getting or setting
 * variables allocate nothing. */
#ifndef FMU_PLANT_H
#define FMU_PLANT_H

#include <stddef.h>

#include "bm_integrate.h"

/* One generated function of the model, as its manifest names it. */
typedef struct {
    const char *name;
    int size;
    bm_fn fn;
} fmu_function;

/* What a model's binding provides (one per binary). */
typedef struct {
    const char *name;         /* the generated model, e.g. braking_ebike */
    const char *source_hash;  /* of its manifest: the export must match */
    bm_model model;
    int n_functions;
    const fmu_function *functions;
} fmu_binding;

extern const fmu_binding fmu_model_binding;

/* Where an instance's errors go (the entry points adapt it to their FMI version). */
typedef void (*fmu_log)(void *env, const char *message);

typedef struct fmu_plant fmu_plant;

/* NULL on failure (logged). resources: the folder of plant.txt. */
fmu_plant *fmu_plant_new(const char *token, const char *resources, fmu_log log, void *env);
void fmu_plant_free(fmu_plant *m);

/* Each returns 0, or -1 after logging why (the instance keeps its state). */
int fmu_plant_enter_initialization(fmu_plant *m, double start_time);
int fmu_plant_exit_initialization(fmu_plant *m);
int fmu_plant_do_step(fmu_plant *m, double t, double h, double *t_reached);
int fmu_plant_terminate(fmu_plant *m);
int fmu_plant_reset(fmu_plant *m);
int fmu_plant_get_float64(fmu_plant *m, const unsigned int *vr, size_t n, double *values);
int fmu_plant_set_float64(fmu_plant *m, const unsigned int *vr, size_t n, const double *values);
int fmu_plant_get_int32(fmu_plant *m, const unsigned int *vr, size_t n, int *values);
int fmu_plant_set_int32(fmu_plant *m, const unsigned int *vr, size_t n, const int *values);

/* An error in the instance's log: for calls the FMU does not support. */
int fmu_plant_refuse(fmu_plant *m, const char *what);

#endif
