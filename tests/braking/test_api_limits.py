"""The braking API under bad values: one ParameterError naming the argument,
the same limits as the CLI (braking.limits, inputs.py), no NaN passed on."""
import math

import numpy as np
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, assemble, bump, run, trapezoid
from bikemodels.braking import inputs, limits, parameters, riders, road
from bikemodels.braking.riders import rider as shipped_rider
from bikemodels.errors import ParameterError

KMH, BAR = 1 / 3.6, 1e5


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="good")


@pytest.fixture(scope="module")
def plant(model):
    return model.plant(20 * KMH)


@pytest.mark.parametrize("speed", [0, 0.0, -5, 100, 20.01, math.nan, math.inf, "5", None])
def test_plant_start_speed_as_the_cli(model, speed):
    with pytest.raises(ParameterError) as err:
        model.plant(speed)
    assert err.value.parameter == "speed"


@pytest.mark.parametrize("kwargs, name", [
    ({"p_front": 1e12}, "p_front"),  # was: "braking" to 13.8 m/s in 1 ms
    ({"p_front": 500.01 * BAR}, "p_front"),
    ({"p_rear": math.nan}, "p_rear"),
    ({"p_front": -1.0}, "p_front"),
    ({"p_front": "80e5"}, "p_front"),
    ({"T_drive": math.nan}, "T_drive"),
    ({"T_drive": 1e300}, "T_drive"),  # was: "reduced mass matrix is singular"
    ({"T_drive": -1e4}, "T_drive"),
    ({"dt": 1e9}, "dt"),  # was: "reduced mass matrix is singular"
    ({"dt": 0.05}, "dt"),  # fails at once: above limits.MAX_PLANT_STEP
    ({"dt": 0.0}, "dt"),
    ({"dt": math.nan}, "dt"),
    ({"dt": 1e-300}, "dt"),
])
def test_plant_step_refuses_naming_the_argument(plant, kwargs, name):
    t, y = plant.t, plant.native_plant.y
    args = {"dt": 1e-3, **kwargs}
    with pytest.raises(ParameterError) as err:
        plant.step(**args)
    assert err.value.parameter == name
    assert plant.t == t and np.array_equal(plant.native_plant.y, y)  # nothing changed


def test_plant_accepts_its_limits(model):
    from bikemodels.braking.inputs import MAX_PRESSURE
    p = model.plant(limits.MAX_SPEED)
    out = p.step(limits.MIN_PLANT_STEP, p_front=MAX_PRESSURE, p_rear=MAX_PRESSURE,
                 T_drive=limits.MAX_DRIVE_TORQUE)
    assert math.isfinite(out["vehicle_speed"])


def test_a_controller_above_the_pressure_limit_is_named(model):
    from bikemodels._native.braking_ebike import CONTROLLER
    plant = model.plant(20 * KMH)

    def flood(t, y, q, u, r, user):
        r[0] = 1e15 if t > 0.0025 else 10 * BAR  # was: "projection did not converge"
        return 0

    callback = CONTROLLER(flood)
    with pytest.raises(ParameterError, match="p_front.*above its upper bound 5e"):
        plant.run(1e-3, 10, callback)
    assert plant.t == pytest.approx(0.003) and np.all(np.isfinite(plant.native_plant.y))


def test_a_controller_above_the_torque_limit_is_named(model):
    from bikemodels._native.braking_ebike import CONTROLLER
    plant = model.plant(20 * KMH)

    def spin(t, y, q, u, r, user):
        r[2] = 1e300
        return 0

    with pytest.raises(ParameterError, match="T_drive.*above its upper bound 500"):
        plant.run(1e-3, 10, CONTROLLER(spin))


@pytest.mark.parametrize("kwargs, name", [
    ({"sample_rate": 0}, "sample_rate"), ({"sample_rate": -5}, "sample_rate"),
    ({"sample_rate": math.nan}, "sample_rate"), ({"sample_rate": 1e12}, "sample_rate"),
    ({"after": 1e300}, "after"), ({"free_roll": math.inf}, "free_roll"),
    ({"drive_torque": math.nan}, "drive_torque"), ({"stop_speed": -1}, "stop_speed"),
    ({"rtol": 0}, "rtol"), ({"atol": math.nan}, "atol"), ({"speed": "5"}, "speed"),
])
def test_manoeuvre_settings_are_named(kwargs, name):
    args = {"speed": 20 * KMH, "pressure": trapezoid(700 * BAR, 50 * BAR, 0.2), **kwargs}
    with pytest.raises(ParameterError) as err:
        Manoeuvre(**args)
    assert err.value.parameter == name


def test_run_refuses_an_unknown_method(model):
    with pytest.raises(ParameterError, match="unknown integrator 'bogus'") as err:
        run(model, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 50 * BAR, 0.2)), method="bogus")
    assert err.value.parameter == "method"


def test_numpy_numbers_are_numbers():
    series = trapezoid(np.int64(700 * BAR), np.float32(50 * BAR), np.int64(1))
    assert series.front.max() == pytest.approx(50 * BAR)
    assert bump(np.float64(0.03), np.int64(2), np.int64(3)).z.max() == pytest.approx(0.03)


@pytest.mark.parametrize("args, name", [
    ((0.03, 2, 1e300), "position"),  # was: "x must be strictly increasing"
    ((0.03, 1e300, 0), "length"),
])
def test_bump_beyond_the_road_extent(args, name):
    with pytest.raises(ParameterError) as err:
        bump(*args)
    assert err.value.parameter == name


@pytest.mark.parametrize("kwargs, name", [
    ({"frame": 123}, "frame"), ({"rider": 5}, "rider"), ({"rider": ["test_rider"]}, "rider"),
    ({"g": math.nan}, "g"), ({"slope": 2.0}, "slope"), ({"passive": 5}, "passive"),
])
def test_for_rider_names_a_bad_argument(kwargs, name):
    with pytest.raises(ParameterError) as err:
        BrakingModel.for_rider(**kwargs)
    assert err.value.parameter == name


@pytest.mark.parametrize("change", [{"hand_angle": math.nan}, {"saddle_height": math.nan},
                                    {"pelvis_angle": 1e308}, {"saddle_height": 1e300},
                                    {"head_angle": "up"}, {"name": 5}, {"sex": ["male"]}])
def test_rider_values_are_checked(change):
    with pytest.raises(ParameterError) as err:
        shipped_rider("test_rider").with_(**change)
    assert err.value.parameter == next(iter(change))


@pytest.mark.parametrize("key, value", [("R0", 1000.0), ("m_frame", 1e-300), ("k_fork", 1e-300),
                                        ("fork_travel", 1e-12), ("r_brake_F", 100.0),
                                        ("k_arm", 1e300), ("k_arm", 1e-300), ("mu_pad", math.nan), ("g", -9.81)])
def test_with_values_applies_the_limits(key, value):
    params = assemble("test_rider")
    with pytest.raises(ParameterError) as err:
        params.with_values(**{key: value})
    assert err.value.parameter == key


def test_shipped_data_lie_inside_the_limits():
    from bikemodels.braking.riders import rider_names
    params = assemble("test_rider")
    for table in ("frame", "passive_rider", "model"):
        for key, value in params.values.items():
            if limits.limits_of(table, key):
                assert limits.out_of_range(table, key, value) is None, key
    for name in rider_names():
        r = shipped_rider(name)
        for key in limits.LIMITS["rider"]:
            value = getattr(r, key)
            assert value is None or limits.out_of_range("rider", key, value) is None, (name, key)


@pytest.mark.parametrize("steps", [0, 10**30, 2.5, "10", True])
def test_plant_run_steps_are_checked(plant, steps):
    from bikemodels._native.braking_ebike import CONTROLLER
    with pytest.raises(ParameterError) as err:
        plant.run(1e-3, steps, CONTROLLER(lambda *args: 1))
    assert err.value.parameter == "steps"


@pytest.mark.parametrize("call, name", [
    (lambda: inputs.read_pressure_csv(123), "path"),  # an int: an open file descriptor
    (lambda: riders.load_rider(None), "path"),
    (lambda: parameters.load_frame(5), "path"),
    (lambda: inputs.pressure_input(5), "pressure"),
    (lambda: road.road_input(5), "road"),
    (lambda: trapezoid(700 * BAR, 50 * BAR, 0.2, release="x"), "release"),
    (lambda: trapezoid(700 * BAR, 50 * BAR, 0.2, rear_level=math.nan), "rear_level"),
    (lambda: BrakingModel.for_rider(grip=["good"]), "grip"),
    (lambda: Manoeuvre(5.0, trapezoid(700 * BAR, 50 * BAR, 0.2), accelerate="yes"),
     "accelerate"),
])
def test_wrong_types_are_named(call, name):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.parameter == name


@pytest.mark.parametrize("time, front", [(["a", "b"], [0, 1]), ([0, 1], None),
                                         ([0, None], [0, 1])])
def test_pressure_series_of_non_numbers(time, front):
    with pytest.raises(ParameterError):
        inputs.PressureSeries(time, front)


@pytest.mark.parametrize("speed", [math.nan, 1e300, -1.0])
def test_static_equilibrium_rolling_speed_is_checked(model, speed):
    with pytest.raises(ParameterError) as err:
        model.static_equilibrium(speed=speed)
    assert err.value.parameter == "speed"


@pytest.mark.parametrize("kwargs, name", [({"substeps": 2**40}, "substeps"),
                                          ({"substeps": "2"}, "substeps"),
                                          ({"max_substeps": 1.5}, "max_substeps"),
                                          ({"jacobian_reuse": 0}, "jacobian_reuse")])
def test_plant_settings_are_named(model, kwargs, name):
    with pytest.raises(ParameterError) as err:
        model.plant(20 * KMH, **kwargs)
    assert err.value.parameter == name


def test_the_plant_clock_and_settings_are_read_only(plant):
    native = plant.native_plant
    for attribute, value in (("t", math.nan), ("substeps", 0), ("max_substeps", 0),
                             ("rtol", math.nan)):
        with pytest.raises(AttributeError):
            setattr(native, attribute, value)


def test_scaling_a_frame_to_a_nan_size_is_refused():
    with pytest.raises(ParameterError) as err:
        parameters.load_frame().scaled_to(math.nan)
    assert err.value.parameter == "frame_size"


def test_a_step_too_long_for_its_inputs_says_so(model):
    """A step of 12-20 ms at 400-500 bar from rolling fails at once; the
    message points at the step, not only at the projection, and the plant
    keeps its state. Which of these steps fails is a matter of where the
    halved substeps land (measured: 20 ms at 500 bar failed, then passed
    after a 1-ulp change of the tyre's relaxation rate), so the first
    failing one of them is checked."""
    from bikemodels.braking.inputs import MAX_PRESSURE
    from bikemodels.errors import BikemodelsError
    for dt in (limits.MAX_PLANT_STEP, 0.018, 0.015, 0.012):
        for pressure in (MAX_PRESSURE, 0.8 * MAX_PRESSURE):
            plant = model.plant(20 * KMH)
            y = plant.native_plant.y
            try:
                plant.step(dt, p_front=pressure)
            except BikemodelsError as exc:
                assert "a shorter dt or a larger max_substeps" in str(exc)
                assert plant.t == 0.0 and np.array_equal(plant.native_plant.y, y)
                return
    pytest.fail("no step of 12-20 ms at 400-500 bar failed")


@pytest.mark.parametrize("pressures, name", [
    ((math.nan, 0.0), "p_front"), ((0.0, [0.0, math.inf]), "p_rear"),
    ((-1.0, 0.0), "p_front"), ((0.0, 1e12), "p_rear"),
])
def test_brake_torques_refuse_pressures_the_plant_refuses(model, pressures, name):
    eq = model.static_equilibrium()
    q, u = np.vstack([eq.q, eq.q]), np.vstack([eq.u, eq.u])
    with pytest.raises(ParameterError) as err:
        model.brake_torques(q, u, *pressures)
    assert err.value.parameter == name


def test_brake_torques_at_the_limits_are_finite_and_grow_with_pressure(model):
    eq = model.static_equilibrium(speed=5.0)
    front, rear = model.brake_torques(np.vstack([eq.q] * 3), np.vstack([eq.u] * 3),
                                      [0.0, 50 * BAR, inputs.MAX_PRESSURE], 0.0)
    assert np.all(np.isfinite(front)) and np.all(rear == rear[0])
    assert front[0] < front[1] < front[2]
