"""The instruments of bm_sensors.c for Python: bikemodels.braking.sensors reads
through them, row by row in C, so that its readings are the FMU's (the same
C, the same noise generator)."""
import numpy as np

from libc.stdint cimport uint64_t


cdef extern from "bm_sensors.h":
    enum: BM_N_READINGS
    ctypedef struct bm_sensor_settings:
        int teeth
        double speed_timeout, timer_resolution
        double pressure_low, pressure_high, pressure_resolution
        double sample_rate
        double accel_noise, gyro_noise, pressure_noise
        uint64_t seed
    ctypedef struct bm_sensor_row:
        double time, pitch, pitch_rate, acc_x, acc_z
        double angle[2]
        double rate[2]
        double pressure[2]
    ctypedef struct bm_instruments:
        pass
    const char *bm_sensor_settings_check(const bm_sensor_settings *s)
    void bm_instruments_init(bm_instruments *I, const bm_sensor_settings *s, double g,
                             double slope, double radius)
    void bm_instruments_read(bm_instruments *I, const bm_sensor_row *row,
                             double *readings) nogil

#: The readings of a row, in bm_sensors.h's order.
READINGS = ("imu_fx", "imu_fz", "imu_pitch_rate", "front_wheel_pulses", "rear_wheel_pulses",
            "front_pulse_speed", "rear_pulse_speed", "front_pressure_sensor",
            "rear_pressure_sensor")
assert len(READINGS) == BM_N_READINGS


cdef class Instruments:
    """One run of the instruments: settings as SensorSpec's (sample_rate 0:
    none), g [m/s^2], slope [rad], the wheel radius R0 [m]."""

    cdef bm_instruments state

    def __init__(self, int teeth, double speed_timeout, double timer_resolution,
                 double pressure_low, double pressure_high, double pressure_resolution,
                 double sample_rate, double accel_noise, double gyro_noise,
                 double pressure_noise, uint64_t seed, double g, double slope, double radius):
        cdef bm_sensor_settings s
        s.teeth = teeth
        s.speed_timeout, s.timer_resolution = speed_timeout, timer_resolution
        s.pressure_low, s.pressure_high = pressure_low, pressure_high
        s.pressure_resolution, s.sample_rate = pressure_resolution, sample_rate
        s.accel_noise, s.gyro_noise, s.pressure_noise = accel_noise, gyro_noise, pressure_noise
        s.seed = seed
        cdef const char *bad = bm_sensor_settings_check(&s)
        if bad != NULL:
            raise ValueError(f"sensor setting {bad.decode()} out of range")
        bm_instruments_init(&self.state, &s, g, slope, radius)

    def read(self, time, pitch, pitch_rate, acc_x, acc_z, angle_front, angle_rear, rate_front,
             rate_rear, p_front, p_rear):
        """The readings at rows (arrays of one length): an (N, BM_N_READINGS) array."""
        columns = [_column(c) for c in (time, pitch, pitch_rate, acc_x, acc_z, angle_front,
                                        angle_rear, rate_front, rate_rear, p_front, p_rear)]
        if len({len(c) for c in columns}) != 1:
            raise ValueError("the instruments' columns differ in length")
        cdef const double[::1] t = columns[0], th = columns[1], w = columns[2]
        cdef const double[::1] ax = columns[3], az = columns[4]
        cdef const double[::1] af = columns[5], ar = columns[6]
        cdef const double[::1] rf = columns[7], rr = columns[8]
        cdef const double[::1] pf = columns[9], pr = columns[10]
        cdef Py_ssize_t n = t.shape[0], i
        out = np.empty((n, BM_N_READINGS))
        cdef double[:, ::1] o = out
        cdef bm_sensor_row row
        with nogil:
            for i in range(n):
                row.time, row.pitch, row.pitch_rate = t[i], th[i], w[i]
                row.acc_x, row.acc_z = ax[i], az[i]
                row.angle[0], row.angle[1], row.rate[0], row.rate[1] = af[i], ar[i], rf[i], rr[i]
                row.pressure[0], row.pressure[1] = pf[i], pr[i]
                bm_instruments_read(&self.state, &row, &o[i, 0])
        return out

    def read_row(self, double time, double pitch, double pitch_rate, double acc_x,
                 double acc_z, double angle_front, double angle_rear, double rate_front,
                 double rate_rear, double p_front, double p_rear):
        """The readings at one row: a tuple in READINGS' order (the plant's step)."""
        cdef bm_sensor_row row
        cdef double o[BM_N_READINGS]
        row.time, row.pitch, row.pitch_rate, row.acc_x, row.acc_z = (time, pitch, pitch_rate,
                                                                      acc_x, acc_z)
        row.angle[0], row.angle[1], row.rate[0], row.rate[1] = (angle_front, angle_rear,
                                                                rate_front, rate_rear)
        row.pressure[0], row.pressure[1] = p_front, p_rear
        bm_instruments_read(&self.state, &row, o)
        return (o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8])


def _column(values):
    return np.ascontiguousarray(values, dtype=float).reshape(-1)
