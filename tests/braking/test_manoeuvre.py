"""Braking manoeuvres: nose-over, lock-up, quasi-static lift-off, oscillation, energy.

Every run starts from the solved static equilibrium rolling at the speed;
the native stiff integrator (CVODE) carries the inputs and locates the
events. Tolerances are set near what is measured (numbers in comments).
"""
import numpy as np
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, assemble, run, trapezoid
from bikemodels.tyre import GRIPS
from tests.oracles.braking_linear import state_jacobian
from tests.oracles.published_braking import number

KMH = 1 / 3.6
BAR = 1e5
REUSE = 8  # calls per Jacobian in the plant tests with reuse
PANIC = 700 * BAR  # Pa/s: the paper's "> 700 bar/s" panic braking gradient (section 4.2)


def _run(grip, speed_kmh, rate, level, hold=0.5, rider="test_rider", **kw):
    model = BrakingModel.for_rider(rider, grip=grip)
    return model, run(model, Manoeuvre(speed_kmh * KMH, trapezoid(rate, level * BAR, hold),
                                       free_roll=0.1, **kw))


@pytest.fixture(scope="module")
def nose_over():
    return _run("good", 20, 1500 * BAR, 100, hold=1.0)


def test_nose_over_run_keeps_the_loops_closed(nose_over):
    _, res = nose_over
    ev = res.events
    assert ev["rear_liftoff"] is not None and ev["nose_over"] is not None
    assert ev["rear_liftoff"]["time"] < ev["nose_over"]["time"]
    assert res.stats["ended_by"] == "nose_over"
    assert res.signals.rear_lift_height.max() > 0.2  # the bike stands on its nose
    assert res.signals.closure_residual.max() < 1e-9  # measured ~1e-13


def test_signals_from_the_integrators_warm_starts_match_the_chained_projection(nose_over):
    """The signal rows project from the integrator's q_rows (the coordinates of
    its last right-hand side before each row), not in a chain: the same
    branch of the loop closures, the same signals, whether the bike stands
    on its nose or not."""
    from bikemodels.braking import manoeuvre, signals
    model, res = nose_over
    times = res.signals.time.to_numpy()
    inputs = signals.input_function(*manoeuvre._input_table(
        Manoeuvre(20 * KMH, trapezoid(1500 * BAR, 100 * BAR, 1.0), free_roll=0.1), -0.1))
    eq = model.static_equilibrium()
    chained = signals.signal_columns(model, times, res.states, inputs, eq.q)
    for name, column in chained.items():
        np.testing.assert_allclose(res.signals[name], column, rtol=1e-9, atol=1e-9,
                                   err_msg=name)
    with pytest.raises(ValueError, match="chain takes one q_guess"):
        model.native.state_derivative(res.states[:3], model.p,
                                      q_guess=np.tile(eq.q, (3, 1)), chain=True)


def test_nose_over_event_is_where_the_com_passes_the_front_contact(nose_over):
    _, res = nose_over
    df = res.signals
    t = res.events["nose_over"]["time"]
    before = df[df.time < t - 2e-3]
    assert (before.com_behind_front_contact > 0).all()
    assert abs(df.com_behind_front_contact.iloc[-1]) < 1e-6  # the run ends at the event


def _unloading(res):
    """First sample where the rear tyre is no longer compressed (deflection
    through 0; the smooth contact law leaves ~10 N there of ~800 N): the
    quasi-static lift-off condition N_r = 0."""
    df = res.signals
    k = int(np.argmax(df.rear_lift_height.to_numpy() > 0.0))
    assert k > 0
    return df, k


@pytest.fixture(scope="module")
def slow_liftoff():
    """Slowly rising pressure (30 bar/s) on good grip from 40 km/h: the rear
    unloads quasi-statically."""
    return _run("good", 40, 30 * BAR, 200, hold=0.0, rtol=1e-7)


def test_rear_unloads_at_g_c_over_h_of_the_com_at_that_instant(slow_liftoff):
    """Independent of the brake hardware: at the instant N_r = 0 the moment
    balance about the front contact with the COM where it is then gives
    the deceleration g c(t) / h(t); the 1 mm-clearance event follows."""
    model, res = slow_liftoff
    lift = res.events["rear_liftoff"]
    assert lift is not None and res.events["front_lockup"] is None
    df, k = _unloading(res)
    decel = df.deceleration[k]
    g = model.parameters.values["g"]
    instantaneous = g * df.com_behind_front_contact[k] / df.com_height[k]
    # measured 5.94 against 6.01 m/s^2 (-1.1 %: the pitch acceleration, the
    # wheels' spin-down and the rolling resistance the static balance leaves out)
    assert decel == pytest.approx(instantaneous, rel=0.02)
    # against the static g c / h: the fork dives (-4 %, as for a rigid rider:
    # test_quasi_static_liftoff_of_a_rigid_rider) and the passive rider slides
    # and pitches forward (the other -6 %), so the COM comes nearer the front
    # contact and the rear unloads earlier: measured 5.94 vs 6.60 m/s^2 (-10.0 %)
    static = res.summary["nose_over_deceleration_quasi_static"]
    assert 0.85 * static < decel < static
    # the paper's ~6.4 m/s^2 (section 3.1, its ref. [50]): differs by -7 %
    assert decel == pytest.approx(number("rear_liftoff_deceleration"), rel=0.10)
    # the lift-off event (rear tyre 1 mm clear) comes 0.1 s later, at a
    # higher deceleration: measured 6.20 m/s^2 at 74.4 bar
    assert lift["time"] > df.time[k]
    assert decel < lift["deceleration"] < static


def test_liftoff_pressure_calibrated_to_the_papers_80_bar_by_the_brake_hardware(slow_liftoff):
    """A calibration, not a validation: the brake hardware (data/brake.toml:
    pad mu 0.45, two 17 mm pistons per pad; r_eff 92.5 mm in the frame file)
    is not published and was chosen so that the test rider's rear lifts off
    near the paper's ~80 bar (section 4.1, its ref. [39]); mu_pad 0.40 or
    0.50 gives 83.5 or 67 bar. Measured: the 1 mm event at 74.4 bar."""
    _, res = slow_liftoff
    df, lift = res.signals, res.events["rear_liftoff"]
    k_lift = int(np.searchsorted(df.time, lift["time"]))
    assert df.front_pressure[k_lift] / BAR == pytest.approx(number("liftoff_pressure"), rel=0.10)


RIDER_SPRINGS = ("k_arm", "k_leg", "k_ankle", "k_hip", "k_spine", "k_neck", "k_shoulder",
                 "k_wrist", "k_seat", "k_seat_x")


def _rigid_rider(fork_factor):
    """The test rider's springs 1000 x stiffer (a rigid rider, as g c / h
    assumes), the fork spring ``fork_factor`` x (10: a lock-out)."""
    params = assemble("test_rider", grip="good")
    stiff = {k: 1000 * params.values[k] for k in RIDER_SPRINGS}
    stiff["k_fork"] = fork_factor * params.values["k_fork"]
    return BrakingModel(params.with_values(**stiff))


def _dive_prediction(model):
    """Quasi-static lift-off deceleration of a rigid bike and rider on its
    springs, by hand: all the weight moved onto the front (fork along its
    axis, tyres vertical) pitches the body nose down by (dz_r - dz_f) / L,
    moving the COM forward by h dpitch and down; then the moment balance
    about the front contact with the wheels' spin-down inertia and the
    front tyre's rolling resistance moment: a = (W c' + My) / (m h' + I/R)."""
    eq, v = model.static_equilibrium(), model._pv
    weight = eq.total_mass * v["g"]
    rear, front = eq.wheel_loads
    axis = np.array([v["D_x"] - v["C_x"], v["D_z"] - v["C_z"]])
    axis /= np.linalg.norm(axis)
    dz_front = -(weight - front) * (axis[1] ** 2 / v["k_fork"] + 1 / v["k_tyre"])
    dz_rear = rear / v["k_tyre"]
    length, c, h = eq.wheelbase, eq.com_to_front_contact, eq.com_height
    dpitch = (dz_rear - dz_front) / length
    c_lift = c - h * dpitch
    h_lift = h + dz_rear * c / length + dz_front * (1 - c / length)
    my = v["QSY1_F"] * v["R0"] * weight  # on the front tyre
    spin = (v["I_wheel_R"] + v["I_wheel_F"]) / v["R0"]
    return (weight * c_lift + my) / (eq.total_mass * h_lift + spin)


@pytest.mark.parametrize("fork_factor", [1, 10])
def test_quasi_static_liftoff_of_a_rigid_rider(fork_factor):
    # g c / h is the rigid-body result: with the rider rigid and the fork
    # locked out (10 x its spring) the rear unloads within 5 % of it
    # (measured -2.2 %); on the open fork the dive brings the COM 3.6 cm
    # forward and it comes 5.2 % early. Both follow the hand formula of the
    # dive, wheel spin-down and rolling resistance (measured -0.7 %, -0.4 %);
    # without the dive term that formula is 5 % (open fork) off.
    model = _rigid_rider(fork_factor)
    res = run(model, Manoeuvre(40 * KMH, trapezoid(30 * BAR, 200 * BAR, 0.0), free_roll=0.1,
                               rtol=1e-7))
    df, k = _unloading(res)
    static = res.summary["nose_over_deceleration_quasi_static"]
    if fork_factor == 10:
        assert df.deceleration[k] == pytest.approx(static, rel=0.05)
    else:
        assert 0.92 * static < df.deceleration[k] < 0.96 * static
    assert df.deceleration[k] == pytest.approx(_dive_prediction(model), rel=0.012)


def test_worst_grip_locks_the_front_wheel_good_grip_lifts_the_rear():
    _, worst = _run("worst", 20, PANIC, 100)
    lock = worst.events["front_lockup"]
    assert lock is not None and worst.events["rear_liftoff"] is None
    assert worst.signals.front_brake_slip.max() > 0.98
    _, good = _run("good", 20, PANIC, 100)
    assert good.events["front_lockup"] is None
    assert good.events["rear_liftoff"] is not None


@pytest.mark.parametrize("grip", ["normal", "bad"])
def test_grip_above_the_nose_over_deceleration_lifts_instead_of_locking(grip):
    # the paper (4.3, its ref. [54]): the front wheel locks only where the
    # road's friction gives less deceleration than nose-over needs, mu g <
    # g c / h (c / h = 0.673 here); dry concrete (mu 1.09) and wet asphalt
    # (0.80) lie above it, wet cobblestone (0.38) below
    model, res = _run(grip, 20, PANIC, 100)
    ratio = res.summary["com_to_front_contact"] / res.summary["com_height"]
    assert GRIPS[grip].mu_adhesion > ratio > GRIPS["worst"].mu_adhesion
    assert res.events["front_lockup"] is None
    assert res.events["rear_liftoff"] is not None and res.events["nose_over"] is not None


def test_validation_speeds_lock_sooner_when_slower():
    # the paper (section 4.3): at lower speed the front wheel stops sooner
    times = []
    for kmh in (10, 15, 20, 25):
        _, res = _run("worst", kmh, PANIC, 100, hold=0.3)
        times.append(res.events["front_lockup"]["time"])
    assert np.all(np.diff(times) > 0), times  # measured 59, 66, 73, 78 ms


def test_bike_and_rider_oscillation_frequency():
    # a pressure step (40 bar) on good grip at 25 km/h: the pitch rate rings
    model, res = _run("good", 25, 1e5 * BAR, 40, hold=1.0, sample_rate=2000)
    df = res.signals
    w = df[(df.time > 0) & (df.time < 1.0)]
    t, s = w.time.to_numpy(), w.pitch_rate.to_numpy()
    d = s - np.polyval(np.polyfit(t, s, 3), t)
    f = np.fft.rfftfreq(8 * len(d), t[1] - t[0])
    amplitude = np.abs(np.fft.rfft(d * np.hanning(len(d)), 8 * len(d)))
    band = (f > 5) & (f < 40)  # above the rider's 2-4 Hz modes
    measured = f[band][np.argmax(amplitude[band])]
    # the linearised bike pitch/bounce mode at the same state (finite differences)
    eq = model.static_equilibrium()
    q, u = model.rolling_state(eq.q, 25 * KMH)
    lam = np.linalg.eigvals(state_jacobian(model, model.reduced(q, u), q))
    freqs = np.abs(lam.imag[(lam.imag > 0)]) / (2 * np.pi)
    nearest = freqs[np.argmin(np.abs(freqs - measured))]
    assert measured == pytest.approx(nearest, rel=0.1)  # measured 14.0 Hz vs 14.1 Hz mode
    # differs from the paper's ~10 Hz (+40 %, the validation table in
    # tests/data/published/braking.md): ours is the bike pitching on its tyres
    # at 14 Hz (the rider's modes sit at 2-4 Hz; test_model_modes.py); a bound
    # of a factor 1.5 either way
    assert number("oscillation_frequency") / 1.5 < measured < 1.5 * number("oscillation_frequency")


def _conservative():
    params = assemble("test_rider", grip="good")
    off = {k: 0.0 for k in params.values if k.startswith("c_")}
    off.update(LMUX=0.0, QSY1=0.0)  # no slip forces, no rolling resistance
    return BrakingModel(params.with_values(**off)), params


def _energy_drift(model, rtol):
    eq = model.static_equilibrium()
    q, u = model.rolling_state(eq.q, 5.0)
    names = [model.speed_names[i] for i in model.ind_u]
    ui = u[model.ind_u].copy()
    ui[names.index("u_z")], ui[names.index("u_pitch")], ui[names.index("u_spine")] = 0.3, 0.5, 0.5
    u = model.full_speeds(q, ui)
    y0 = model.reduced(q, u)
    Y, info = model.native.integrate(y0, np.linspace(0, 2, 201), model.p, q_guess=q,
                                     method="stiff", rtol=rtol, atol=rtol * 1e-2, r=[0, 0, 0])
    energy = []
    for y in Y:
        _, qk, uk, _ = model.native.state_derivative(y, model.p, np.zeros(3), q)
        energy.append(model.energy(qk, uk, y[-model.n_x:]))
    energy = np.array(energy)
    return np.max(np.abs(energy - energy[0])), energy


def test_energy_is_conserved_without_brake_dampers_and_slip_forces():
    model, params = _conservative()
    drift6, energy = _energy_drift(model, 1e-6)
    drift8, _ = _energy_drift(model, 1e-8)
    scale = energy[0]  # ~3200 J
    assert drift8 < 1e-6 * scale  # measured 1.2e-7
    assert drift8 < drift6  # tightening the tolerance reduces the drift (3.7e-7 -> 1.2e-7)
    # the same run with the fork damper on loses energy: the check can fail
    damped = BrakingModel(params.with_values(**{k: 0.0 for k in params.values
                                                if k.startswith("c_") and k != "c_fork"},
                                             LMUX=0.0, QSY1=0.0))
    drift, energy = _energy_drift(damped, 1e-6)
    assert energy[-1] < energy[0] - 1.0


def test_native_and_scipy_radau_agree():
    model = BrakingModel.for_rider("test_rider", grip="worst")
    man = Manoeuvre(20 * KMH, trapezoid(1500 * BAR, 100 * BAR, 0.2), free_roll=0.05)
    a = run(model, man)
    b = run(model, man, method="Radau")
    assert a.events["front_lockup"]["time"] == pytest.approx(b.events["front_lockup"]["time"],
                                                             abs=1e-4)
    assert a.signals.vehicle_speed.iloc[-1] == pytest.approx(b.signals.vehicle_speed.iloc[-1],
                                                             abs=1e-3)


@pytest.fixture(scope="module")
def locking_reference():
    model = BrakingModel.for_rider("test_rider", grip="worst")
    ref = run(model, Manoeuvre(20 * KMH, trapezoid(1500 * BAR, 100 * BAR, 1.0), free_roll=1e-3,
                               rtol=1e-8, atol=1e-10))
    s = ref.signals
    return model, s.iloc[int(np.argmin(np.abs(s.time - 0.5)))]


def _locking_plant(model, dt, substeps, reuse):
    plant = model.plant(20 * KMH, substeps=substeps, jacobian_reuse=reuse)
    for k in range(int(round(0.5 / dt))):
        out = plant.step(dt, p_front=min(k * dt * 1500 * BAR, 100 * BAR))
    return plant, out


@pytest.mark.parametrize("reuse", [1, REUSE])
@pytest.mark.parametrize("dt, substeps", [(1e-3, 2), (5e-4, 1), (2e-3, 1)])
def test_fixed_step_plant_follows_the_variable_step_run(locking_reference, dt, substeps, reuse):
    model, ref = locking_reference
    plant, out = _locking_plant(model, dt, substeps, reuse)
    # ROS2 with its step control against CVODE at rtol 1e-8: measured 0.8-3.3e-4
    # relative, the same with Jacobians kept for up to 8 calls
    assert out["vehicle_speed"] == pytest.approx(ref.vehicle_speed, rel=1e-3)
    if reuse > 1:  # a Jacobian serves several calls: measured 0.25-0.54 x as many
        fresh, _ = _locking_plant(model, dt, substeps, 1)
        assert plant.native_plant.stats["jacobians"] < 0.7 * fresh.native_plant.stats["jacobians"]
    assert abs(out["front_wheel_speed"] - ref.front_wheel_speed) < 0.01  # both locked
    assert out["front_load"] == pytest.approx(ref.front_load, rel=0.02)
    with pytest.raises(Exception, match="p_front must be non-negative"):
        plant.step(dt, p_front=-1.0)


def test_fixed_step_plant_without_step_control_can_cycle_off_lock(locking_reference):
    # why the plant controls its substeps: at 0.5 ms without control, the
    # Jacobian taken where the brake's atan law saturates misses its stiffness
    # and the locked front wheel settles into a spurious 2-cycle near 0.3 m/s
    model, ref = locking_reference
    plant = model.plant(20 * KMH, rtol=0.0)
    dt = 5e-4
    for k in range(1000):
        out = plant.step(dt, p_front=min(k * dt * 1500 * BAR, 100 * BAR))
    assert out["front_wheel_speed"] > 0.1 > 10 * ref.front_wheel_speed
    with pytest.raises(Exception, match="max_substeps"):
        model.plant(20 * KMH, substeps=4, max_substeps=2)


def test_accelerating_phase_reaches_the_speed_then_rolls_freely():
    model = BrakingModel.for_rider("test_rider", grip="normal")
    res = run(model, Manoeuvre(10 * KMH, trapezoid(300 * BAR, 50 * BAR, 0.3), accelerate=True))
    # 40 N m on the rear wheel: about m a R = 130 kg x 0.87 m/s^2 x 0.353 m
    assert 2.5 < res.stats["accelerating_time"] < 5.0  # measured 3.45 s
    start = res.signals[res.signals.time <= 0]
    assert start.vehicle_speed.iloc[0] == pytest.approx(10 * KMH, rel=1e-3)
    assert (start.front_pressure == 0).all()
