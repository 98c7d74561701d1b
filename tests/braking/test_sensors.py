"""The instruments (braking.sensors) against references that do not use them.

- IMU at rest: through the plant started at the static equilibrium (u = 0),
  the specific force turned into the level axes by the pitch (a rotation
  written here, not the module's formula) is (0, g); on a held 5 % slope
  it is the slope's components g (sin s, cos s) in road axes.
- IMU in steady braking: the x and z specific force against the run's
  deceleration signal (Newton on the tyre forces, an independent route)
  turned into frame axes, plus gravity turned the same way, on level, uphill
  and downhill roads.
- Wheel-speed sensors: the pulse count against the wheel's turn relative to
  the frame integrated from the speed columns; the derived speed against the
  true relative speed (steady: within the timer's quantisation; braking:
  within the true speed's range over the last tooth); the lock-up run: the
  last value held, then 0 after the time-out.
- Pressure sensors: every reading a code of the resolution, within half a
  code of the line pressure in range, the range's top above it.
- Sample-and-hold, noise: off by default (the same bits without them, and
  the existing columns the same bits with them); noise reproducible by
  seed; a plant stepped row by row reads what its run reads.
"""
import math

import numpy as np
import pytest

from bikemodels._native.braking_ebike import CONTROLLER
from bikemodels.braking import BrakingModel, BrakingPlant, Manoeuvre, SensorSpec, run, trapezoid
from bikemodels.braking import sensors as sensors_module
from bikemodels.braking.sensors import InstrumentRows, sensor_readings
from bikemodels.errors import ParameterError

KMH, BAR = 1 / 3.6, 1e5
SLOPE = math.atan(0.05)  # a 5 % grade, positive uphill
READINGS = list(sensors_module.UNITS)


def _model(slope=0.0, grip="good"):
    return BrakingModel.for_rider("test_rider", grip=grip, slope=slope)


def _at_rest(model):
    """A plant at the static equilibrium, not moving."""
    eq = model.static_equilibrium()
    y = np.concatenate([eq.q[model.ind_q], np.zeros(len(model.ind_u)), np.zeros(model.n_x)])
    return BrakingPlant(model, y, eq.q, sensors=SensorSpec())


def _level_axes(fx, fz, pitch):
    """Frame axes -> road axes: the frame's x is (cos p, -sin p) and its z
    (sin p, cos p) in road axes (pitch positive nose down)."""
    return fx * math.cos(pitch) + fz * math.sin(pitch), -fx * math.sin(pitch) + fz * math.cos(pitch)


def test_at_rest_on_a_level_road_the_imu_reads_g_up():
    model = _model()
    g = model.parameters.values["g"]
    plant = _at_rest(model)
    for out in (plant.outputs(), plant.step(1e-3), plant.step(1e-3)):
        horizontal, vertical = _level_axes(out["imu_fx"], out["imu_fz"], out["pitch"])
        assert abs(horizontal) < 1e-9 and abs(vertical - g) < 1e-9
        assert abs(out["imu_pitch_rate"]) < 1e-12
        # frame-fixed axes: the static pitch (0.0134 rad) shows as -g sin(pitch) along x
        assert out["imu_fx"] == pytest.approx(-g * math.sin(out["pitch"]), abs=1e-9)
        assert abs(out["pitch"]) > 0.01


def test_standing_held_on_a_slope_the_imu_reads_the_slopes_components():
    # held: no acceleration (the model's brakes cannot hold it: the pad law
    # gives no torque at standstill), at the slope's static pitch
    model = _model(SLOPE)
    g = model.parameters.values["g"]
    pitch = model.static_equilibrium().q[model.index("pitch")]
    zero = np.zeros(3)
    rows = InstrumentRows(np.arange(3.0), np.full(3, pitch), zero, zero, zero, zero, zero, zero,
                          zero, zero, zero)
    out = sensor_readings(model, SensorSpec(), rows)
    along, normal = _level_axes(out["imu_fx"], out["imu_fz"], pitch)  # road axes
    assert np.allclose(along, g * math.sin(SLOPE), rtol=0, atol=1e-12)  # 0.49 m/s^2 forward
    assert np.allclose(normal, g * math.cos(SLOPE), rtol=0, atol=1e-12)
    assert np.all(out["front_pulse_speed"] == 0) and np.all(out["front_wheel_pulses"] == 0)


@pytest.mark.parametrize("slope", [0.0, SLOPE, -SLOPE], ids=["level", "uphill", "downhill"])
def test_in_steady_braking_the_specific_force_is_minus_the_deceleration_plus_gravity(slope):
    model = _model(slope)
    g = model.parameters.values["g"]
    s = run(model, Manoeuvre(30 * KMH, trapezoid(400 * BAR, 40 * BAR, 2.5),
                             free_roll=0.1)).signals
    # the pressure held since 0.1 s; by 1.5 s the rider and fork have settled
    steady = (s.time > 1.5) & (s.time < 2.0) & (s.vehicle_speed > 1.0)
    assert steady.sum() > 400
    d, p = s.deceleration[steady], s.pitch[steady]
    # the box moves with the centre of mass: (-d, 0) in road axes, in frame axes
    fx = -d * np.cos(p) + g * np.sin(slope - p)
    fz = -d * np.sin(p) + g * np.cos(slope - p)
    # measured 0.0049 and 0.0006 m/s^2; gravity's share along x is ~0.4 m/s^2
    assert np.max(np.abs(s.imu_fx[steady] - fx)) < 0.01
    assert np.max(np.abs(s.imu_fz[steady] - fz)) < 0.002
    # the kinematic acceleration stays what it was: the specific force minus gravity's share
    assert np.allclose(s.sensor_acceleration[steady], s.imu_fx[steady] - g * np.sin(slope - p),
                       rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def braking_run():
    return run(_model(), Manoeuvre(20 * KMH, trapezoid(400 * BAR, 40 * BAR, 2.0),
                                   free_roll=0.2)).signals


def _relative_speed(s, wheel):
    """The wheel's speed relative to the frame (the pickup's), times R0."""
    R0 = _model().parameters.values["R0"]
    return s[f"{wheel}_wheel_speed"] - s.pitch_rate * R0


@pytest.mark.parametrize("wheel", ["front", "rear"])
def test_the_pulse_count_follows_the_wheels_turn(braking_run, wheel):
    s = braking_run
    R0 = _model().parameters.values["R0"]
    v = _relative_speed(s, wheel).to_numpy()
    t = s.time.to_numpy()
    turned = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))]) / R0
    teeth = turned / (2 * math.pi / sensors_module.DEFAULT_TEETH)
    counts = s[f"{wheel}_wheel_pulses"].to_numpy()
    assert counts[-1] > 80  # 96 at 36 teeth
    assert np.all(np.abs(counts - teeth) <= 1.0 + 1e-6)


@pytest.mark.parametrize("wheel", ["front", "rear"])
def test_the_pulse_speed_is_the_speed_over_the_last_tooth(braking_run, wheel):
    s = braking_run
    spec = SensorSpec()
    R0 = _model().parameters.values["R0"]
    true = _relative_speed(s, wheel).to_numpy()
    reading = s[f"{wheel}_pulse_speed"].to_numpy()
    t = s.time.to_numpy()
    fresh = reading > 0
    assert fresh.sum() > 0.9 * len(t)
    # the mean over the last tooth lies within the true speed's range over
    # that tooth and the hold since its end (at most the time-out), give or
    # take the timer's quantisation: one tick in the time between pulses
    for k in np.flatnonzero(fresh):
        interval = 2 * math.pi / spec.teeth * R0 / reading[k]
        window = (t >= t[k] - interval - spec.speed_timeout - 1e-3) & (t <= t[k])
        low, high = true[window].min(), true[window].max()
        quantum = spec.timer_resolution / interval
        assert low * (1 - quantum) - 1e-9 <= reading[k] <= high * (1 + quantum) + 1e-9, t[k]
    # free rolling, nearly steady (the rolling resistance: 0.06 m/s^2): the
    # reading within the quantisation and the speed's change over two teeth
    rolling = t < 0
    interval = 2 * math.pi / spec.teeth * R0 / true[rolling]
    error = np.abs(reading[rolling] / true[rolling] - 1)
    assert np.all(error <= spec.timer_resolution / interval + 0.07 * 2 * interval / true[rolling])
    assert np.median(error) < 3e-4


def test_a_locked_wheel_reads_its_last_value_then_zero_after_the_time_out():
    spec = SensorSpec()
    res = run(_model(grip="worst"), Manoeuvre(20 * KMH, trapezoid(1500 * BAR, 100 * BAR, 1.0)))
    s = res.signals
    assert res.events["front_lockup"] is not None
    t, counts = s.time.to_numpy(), s.front_wheel_pulses.to_numpy()
    reading = s.front_pulse_speed.to_numpy()
    last = np.flatnonzero(np.diff(counts))[-1] + 1  # the row after the last pulse
    assert t[-1] > t[last] + 2 * spec.speed_timeout  # the run goes on with the wheel locked
    held = (t >= t[last]) & (t < t[last - 1] + spec.speed_timeout)
    gone = t > t[last] + spec.speed_timeout
    assert held.sum() > 50 and reading[last] > 0
    assert np.all(reading[held] == reading[last])
    assert np.all(reading[gone] == 0.0)
    assert np.all(s.vehicle_speed[gone] > 0.5)  # while the bike still moves


def test_pressure_readings_are_codes_of_the_resolution_clipped_to_the_range():
    spec = SensorSpec(pressure_range=(0.0, 50 * BAR), pressure_resolution=0.1 * BAR)
    plant = _model().plant(20 * KMH, sensors=spec)
    for p in (0.0, 12.345 * BAR, 49.96 * BAR, 50 * BAR, 80 * BAR, 300 * BAR):
        out = plant.step(1e-3, p_front=p, p_rear=p / 2)
        for line, value in (("front", p), ("rear", p / 2)):
            reading = out[f"{line}_pressure_sensor"]
            code = reading / (0.1 * BAR)
            assert abs(code - round(code)) < 1e-9
            assert abs(reading - min(value, 50 * BAR)) <= 0.05 * BAR + 1e-6
    assert out["front_pressure_sensor"] == pytest.approx(50 * BAR)  # clipped: the top
    default = _model().plant(20 * KMH, sensors=SensorSpec()).step(
        1e-3, p_front=12.345 * BAR)["front_pressure_sensor"]
    assert abs(default - 12.345 * BAR) <= sensors_module.DEFAULT_PRESSURE_RESOLUTION / 2


@pytest.fixture(scope="module")
def runs():
    model = _model()
    series = trapezoid(700 * BAR, 60 * BAR, 0.8)

    def one(sensors=None):
        kwargs = {} if sensors is None else {"sensors": sensors}
        return run(model, Manoeuvre(20 * KMH, series, **kwargs)).signals
    return one


def test_noise_and_hold_are_off_by_default_and_leave_the_other_columns_alone(runs):
    plain = runs()
    explicit = runs(SensorSpec(seed=7, accel_noise=0.0))
    assert list(explicit.columns) == list(plain.columns)
    for column in plain.columns:
        assert np.array_equal(plain[column], explicit[column], equal_nan=True), column
    noisy = runs(SensorSpec(sample_rate=200.0, accel_noise=0.5, gyro_noise=0.01,
                            pressure_noise=0.5 * BAR, seed=1))
    for column in plain.columns:
        if column not in READINGS:
            assert np.array_equal(plain[column], noisy[column], equal_nan=True), column
    # with the defaults the IMU reads the exact values: no hold, no noise
    assert np.array_equal(plain.imu_pitch_rate, plain.pitch_rate)


def test_a_coarse_timer_quantises_the_pulse_speed(runs):
    # a 1 kHz capture timer: every reading is one tooth over a whole number of ticks
    tick = 1e-3
    s = runs(SensorSpec(timer_resolution=tick))
    R0 = _model().parameters.values["R0"]
    reading = s.front_pulse_speed[s.front_pulse_speed > 0]
    ticks = 2 * math.pi / sensors_module.DEFAULT_TEETH * R0 / (reading * tick)
    assert np.allclose(ticks, np.round(ticks), rtol=0, atol=1e-6)
    assert len(np.unique(np.round(ticks))) > 5


def test_noise_is_reproducible_by_seed_and_of_the_stated_size(runs):
    plain = runs()
    a = runs(SensorSpec(accel_noise=0.5, gyro_noise=0.01, pressure_noise=0.5 * BAR, seed=3))
    b = runs(SensorSpec(accel_noise=0.5, gyro_noise=0.01, pressure_noise=0.5 * BAR, seed=3))
    c = runs(SensorSpec(accel_noise=0.5, gyro_noise=0.01, pressure_noise=0.5 * BAR, seed=4))
    for column in READINGS:
        assert np.array_equal(a[column], b[column]), column
    assert not np.array_equal(a.imu_fx, c.imu_fx)
    for column, sigma in (("imu_fx", 0.5), ("imu_fz", 0.5), ("imu_pitch_rate", 0.01)):
        error = a[column] - plain[column]
        assert abs(error.std() / sigma - 1) < 0.1 and abs(error.mean()) < 4 * sigma / math.sqrt(
            len(error)), column
    # the wheel-speed sensors are digital: no noise
    assert np.array_equal(a.front_pulse_speed, plain.front_pulse_speed)


def test_the_sample_and_hold_reads_the_last_sample(runs):
    plain = runs()
    held = runs(SensorSpec(sample_rate=100.0))  # rows at 1 kHz
    t = plain.time.to_numpy()
    instants = np.abs(t * 100 - np.round(t * 100)) < 1e-6  # rows on a sample instant
    assert instants.sum() > 50
    for column in READINGS:
        if column.endswith("_pulses"):  # a counter, not sampled
            assert np.array_equal(held[column], plain[column])
            continue
        values = held[column].to_numpy()
        assert np.allclose(values[instants], plain[column][instants], rtol=0, atol=1e-9), column
        # between instants the value of the last one
        last = np.maximum.accumulate(np.where(instants, np.arange(len(t)), 0))
        after = np.arange(len(t)) >= np.flatnonzero(instants)[0]
        assert np.array_equal(values[after], values[last][after]), column


def test_a_plant_stepped_row_by_row_reads_what_its_run_reads():
    spec = SensorSpec(sample_rate=250.0, accel_noise=0.2, pressure_noise=0.2 * BAR, seed=11)
    model = _model()

    def pressure(t):
        return min(700 * BAR * max(t, 0.0), 50 * BAR)

    stepped = model.plant(20 * KMH, sensors=spec)
    rows = [stepped.outputs()]
    for k in range(400):
        rows.append(stepped.step(1e-3, p_front=pressure(k * 1e-3)))

    def control(t, y, q, u, r, user):
        r[0], r[1], r[2] = pressure(t), 0.0, 0.0
        return 0

    callback = CONTROLLER(control)
    ran = model.plant(20 * KMH, sensors=spec).run(1e-3, 400, callback)
    assert len(ran) == len(rows)
    # the plant's own outputs differ between the two loops at ~1e-9 relative
    # (rear_load, measured), the IMU's with them; the draws and holds must match
    for column in READINGS:
        assert np.allclose([r[column] for r in rows], ran[column], rtol=0, atol=1e-6), column
    assert np.ptp(ran.front_pressure_sensor) > 40 * BAR


@pytest.mark.parametrize("settings, name", [
    ({"teeth": 0}, "teeth"), ({"teeth": 2.5}, "teeth"), ({"speed_timeout": 0.0}, "speed_timeout"),
    ({"pressure_range": (1.0, 1.0)}, "pressure_range"),
    ({"pressure_resolution": -1.0}, "pressure_resolution"),
    ({"sample_rate": math.inf}, "sample_rate"), ({"accel_noise": -0.1}, "accel_noise"),
    ({"seed": -1}, "seed"), ({"typo": 1}, "sensors"),
])
def test_bad_settings_are_refused_naming_them(settings, name):
    with pytest.raises(ParameterError, match=name):
        SensorSpec.from_dict(settings)


def test_a_plant_without_sensors_gives_the_model_outputs_alone():
    """Instruments are opt-in for the plant (their readings cost more than the
    step): without them the outputs are the model's, equal to a plant with
    them on every shared key."""
    model = _model()
    bare, read = model.plant(20 * KMH), model.plant(20 * KMH, sensors=SensorSpec())
    for _ in range(5):
        a, b = bare.step(1e-3, p_front=40 * BAR), read.step(1e-3, p_front=40 * BAR)
    assert not any(key in a for key in sensors_module.UNITS)
    assert set(a) < set(b) and all(a[key] == b[key] for key in a)
