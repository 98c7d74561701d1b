/* The instruments of a test bike (bikemodels.braking.sensors documents what
 * they read, their axes and signs): one row at a time, their memory in a
 * struct, no heap. The Python plant and runs (through the Cython module
 * bikemodels._native.sensors) and the FMU (fmu_plant.c) read through this
 * one implementation, so that every interface reads the same.
 *
 * Per row: the IMU's specific force along frame x and z and its pitch rate;
 * the pulse wheels' counts and pulse-timed speeds (pulse times interpolated
 * linearly in the wheel angle between rows, captured by a timer, the speed
 * held between pulses and 0 after the time-out); the pressure sensors
 * clipped to their range and quantised; optionally a sample-and-hold and
 * seeded Gaussian noise (xoshiro256** seeded by splitmix64, Marsaglia's polar
 * method), one draw per analog channel per sample. */
#ifndef BM_SENSORS_H
#define BM_SENSORS_H

#include <stdint.h>

/* The readings of a row, in this order (braking.sensors.UNITS). */
enum {
    BM_IMU_FX, BM_IMU_FZ, BM_IMU_PITCH_RATE, BM_FRONT_WHEEL_PULSES, BM_REAR_WHEEL_PULSES,
    BM_FRONT_PULSE_SPEED, BM_REAR_PULSE_SPEED, BM_FRONT_PRESSURE_SENSOR,
    BM_REAR_PRESSURE_SENSOR, BM_N_READINGS
};

/* The analog channels (noise, interpolation at a sample), in the order of the draws. */
enum { BM_ANALOG_FX, BM_ANALOG_FZ, BM_ANALOG_PITCH_RATE, BM_ANALOG_P_FRONT, BM_ANALOG_P_REAR,
       BM_N_ANALOG };

enum { BM_FRONT, BM_REAR };

#define BM_SENSORS_MAX_TEETH 10000
#define BM_SENSORS_MAX_SAMPLE_RATE 1e6

/* braking.sensors.SensorSpec; sample_rate 0: no sample-and-hold (every row). */
typedef struct {
    int teeth;
    double speed_timeout, timer_resolution;
    double pressure_low, pressure_high, pressure_resolution;
    double sample_rate;
    double accel_noise, gyro_noise, pressure_noise;
    uint64_t seed;
} bm_sensor_settings;

/* What the instruments see at a row: time [s], frame pitch [rad] and its
 * rate, the DAS box's kinematic acceleration along frame x and z [m/s^2],
 * the wheels' angles and rates relative to the frame (front, rear) and the
 * brake line pressures [Pa] (front, rear). */
typedef struct {
    double time, pitch, pitch_rate, acc_x, acc_z;
    double angle[2], rate[2], pressure[2];
} bm_sensor_row;

typedef struct {
    double time, angle, tooth;  /* of the last row */
    double count;               /* pulses since the first row */
    int n_kept;                 /* pulses kept (0-2): the last two, oldest first */
    double pulse[2], speed[2];  /* capture time [s]; speed from it on [rad/s], 0: none */
} bm_pulse_wheel;

typedef struct {
    bm_sensor_settings s;
    double g, slope, radius, arc;
    int started;                            /* a row has been read */
    bm_pulse_wheel wheel[2];
    double previous_time, previous[BM_N_ANALOG];  /* the last row's true analog values */
    int holding;                            /* a sample is held */
    long long held_index;                   /* its instant, k / sample_rate */
    double held[BM_N_READINGS];
    uint64_t rng[4];
    int has_spare;                          /* the polar method's second normal */
    double spare;
} bm_instruments;

/* NULL if the settings are valid, else the name of the first bad one (the
 * limits of SensorSpec). */
const char *bm_sensor_settings_check(const bm_sensor_settings *s);

/* A new run of the instruments (settings checked by the caller); g [m/s^2],
 * slope [rad], radius R0 [m]. */
void bm_instruments_init(bm_instruments *I, const bm_sensor_settings *s, double g,
                         double slope, double radius);

/* The readings (BM_N_READINGS) at the next row (times increasing). */
void bm_instruments_read(bm_instruments *I, const bm_sensor_row *row, double *readings);

/* The DAS box's kinematic acceleration along a frame axis from the model's
 * generated sensor output: the row of that axis (n entries, one per speed)
 * dotted with u', plus its bias. */
double bm_sensor_frame_acceleration(const double *row, const double *udot, int n, double bias);

#endif
