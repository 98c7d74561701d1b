"""Road height profiles under the braking model: physics over bumps, bad input."""
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from bikemodels import braking
from bikemodels.braking import road as rd
from bikemodels.errors import FileFormatError, ParameterError

SPEED = 3.0  # m/s: slow against the bump (quasi-static loads)
HEIGHT, LENGTH, START = 0.02, 3.0, 2.0  # m: the bump, far longer than the wheel (0.71 m)


def _coast(model, duration):
    """Free roll (no brake) for ``duration`` s after 0.2 s: result, full q, points."""
    series = braking.PressureSeries(np.array([0.0, duration]), np.zeros(2), name="coast")
    res = braking.run(model, braking.Manoeuvre(SPEED, series))
    nat = model.native
    _, q, u, _ = nat.state_derivative(res.states, model.p, np.zeros((len(res.states), 3)),
                                      res.equilibrium.q, chain=True)
    x = np.ascontiguousarray(res.states[:, -model.n_x:])
    return res, q, u, nat.evaluate_rows("points", q, u, model.p, x=x)


@pytest.fixture(scope="module")
def flat_model():
    return braking.BrakingModel.for_rider("test_rider", grip="good")


@pytest.fixture(scope="module")
def bump_run():
    model = braking.BrakingModel.for_rider("test_rider", grip="good",
                                           road=braking.bump(HEIGHT, LENGTH, START))
    return model, *_coast(model, 2.0)


def test_zero_profile_is_bit_identical_to_no_profile(flat_model):
    zero = braking.BrakingModel.for_rider(
        "test_rider", grip="good", road=braking.RoadProfile.from_points([-1, 0, 4], [0, 0, 0]))
    e0, e1 = flat_model.static_equilibrium(), zero.static_equilibrium()
    assert np.array_equal(e0.q, e1.q)
    series = braking.trapezoid(700e5, 60e5, 0.1)
    a = braking.run(flat_model, braking.Manoeuvre(15 / 3.6, series))
    b = braking.run(zero, braking.Manoeuvre(15 / 3.6, series))
    assert np.array_equal(a.states, b.states)
    assert a.signals.equals(b.signals)


def test_raised_road_shifts_everything_up_with_the_same_loads(flat_model):
    d = 0.05
    up = braking.BrakingModel.for_rider("test_rider", grip="good",
                                        road=braking.RoadProfile.from_points([-3, 3], [d, d]))
    e0, e1 = flat_model.static_equilibrium(), up.static_equilibrium()
    i = flat_model.index
    assert e1.q[i("z")] - e0.q[i("z")] == pytest.approx(d, abs=1e-9)
    others = [k for k in range(flat_model.n) if k != i("z")]
    assert np.allclose(e1.q[others], e0.q[others], atol=1e-9)
    assert np.allclose(e1.wheel_loads, e0.wheel_loads, rtol=0, atol=1e-6)  # N
    assert e1.com_height - e0.com_height == pytest.approx(d, abs=1e-9)
    # the same dynamics shifted: the right-hand side of the shifted state
    q, u = flat_model.rolling_state(e0.q, 5.0)
    y0 = flat_model.reduced(q, u)
    y1 = y0.copy()
    y1[flat_model.state_names.index("z")] += d
    f0 = flat_model.native.state_derivative(y0, flat_model.p, [2e6, 0, 0], q)[0]
    f1 = up.native.state_derivative(y1, up.p, [2e6, 0, 0], q)[0]
    assert np.allclose(f1, f0, rtol=1e-9, atol=1e-9 * np.max(np.abs(f0)))


def test_every_integrator_sees_the_road():
    """At rest on a road raised by 5 cm: the dp5 and CVODE runs, the fixed-step
    plant and the scipy right-hand side hold the static equilibrium. A path
    that did not fill the lookups would see the road at 0: the tyres clear and
    the bike drops (2.2 cm in 50 ms, measured)."""
    d = 0.05
    model = braking.BrakingModel.for_rider(
        "test_rider", road=braking.RoadProfile.from_points([-3, 3], [d, d]))
    eq = model.static_equilibrium()
    nat, p = model.native, model.p
    y0 = model.reduced(eq.q, eq.u)
    iz = model.state_names.index("z")
    for method in ("dp5", "stiff"):
        Y, _ = nat.integrate(y0, [0.0, 0.05], p, q_guess=eq.q, method=method, rtol=1e-8,
                             atol=1e-10)
        assert abs(Y[-1, iz] - y0[iz]) < 1e-6, method
    plant = nat.plant(y0, p, q_guess=eq.q)
    for _ in range(50):
        y = plant.step(1e-3)
    assert abs(y[iz] - y0[iz]) < 1e-6
    rhs = nat.ode_function(p, q_guess=eq.q)
    assert np.max(np.abs(rhs(0.0, y0)[len(model.ind_q):len(model.ind_q) + len(model.ind_u)])) \
        < 1e-6


def test_slow_roll_over_a_bump(bump_run):
    model, res, q, u, pts = bump_run
    t = res.signals.time.to_numpy()
    rear_z, front_z = pts[:, 3], pts[:, 5]
    # each hub rises by the bump height (quasi-static: the tyre and fork give
    # a few % under the crest's load change; measured 0.5 % and 1 %)
    assert front_z.max() - front_z[0] == pytest.approx(HEIGHT, rel=0.05)
    assert rear_z.max() - rear_z[0] == pytest.approx(HEIGHT, rel=0.05)
    # ... at the bump's crest, the rear after the front by wheelbase / speed
    k_f, k_r = np.argmax(front_z), np.argmax(rear_z)
    assert pts[k_f, 4] == pytest.approx(START + LENGTH / 2, abs=0.02)
    assert pts[k_r, 2] == pytest.approx(START + LENGTH / 2, abs=0.02)
    speed = res.signals.vehicle_speed.to_numpy()[k_f:k_r + 1].mean()
    assert t[k_r] - t[k_f] == pytest.approx(res.equilibrium.wheelbase / speed, rel=0.02)
    # the front load dips over the convex crest and peaks in the concave foot:
    # quasi-statically by m_front z'' with |z''| = (HEIGHT / 2) (2 pi v / LENGTH)^2
    front = res.signals.front_load.to_numpy()
    static = res.equilibrium.wheel_loads[1]
    phase = (pts[:, 4] - START) / LENGTH
    crest, foot = (phase > 0.25) & (phase < 0.75), ((phase > 0) & (phase < 0.25)) | (
        (phase > 0.75) & (phase < 1))
    swing = static / 9.81 * HEIGHT / 2 * (2 * math.pi * SPEED / LENGTH) ** 2  # ~19 N
    assert static - front[crest].min() > 0.5 * swing
    assert front[foot].max() - static > 0.5 * swing
    assert res.signals.closure_residual.max() < 1e-9


def test_tyre_forces_on_a_bump_are_the_gradient_of_the_energy(bump_run):
    """The road is fixed, so it does no work: with the speeds zero every
    generalised force left (gravity, springs, the tyres' normal forces on the
    bump's slope) is -dE/dq. A normal force along road z alone would miss the
    -slope Fz component along x."""
    model, res, q_run, _, pts = bump_run
    nat, n = model.native, model.n
    # the rear hub on the bump's steepest part
    k = np.argmin(np.abs(pts[:, 2] - (START + LENGTH / 4)))
    q = q_run[k]
    zero = np.zeros(n)
    x = np.zeros(model.n_x)
    forcing = nat.evaluate("eom", q=q, u=zero, x=x, p=model.p)[n * n:n * n + n]
    grad = np.empty(n)
    for j in range(n):
        step = 1e-6
        qp, qm = q.copy(), q.copy()
        qp[j] += step
        qm[j] -= step
        grad[j] = (nat.evaluate("energy", q=qp, u=zero, x=x, p=model.p)[0]
                   - nat.evaluate("energy", q=qm, u=zero, x=x, p=model.p)[0]) / (2 * step)
    # x, z, pitch: the bike's position on the road. Measured differences 1e-7,
    # 8e-6, 6e-6 N (the smooth floor of the contact forces, e_force^2 / (4 Fz),
    # is not part of the potential; nor in the fork and saddle stops, so those
    # coordinates are left out); the -slope Fz along x is 17 N here.
    i = model.index
    watch = [i("x"), i("z"), i("pitch")]
    assert np.allclose(forcing[watch], -grad[watch], rtol=0, atol=1e-4)
    slope = model.road.at(pts[k, 2])[1]
    assert slope * res.equilibrium.wheel_loads[0] > 15


@pytest.mark.parametrize("speed", [SPEED - 0.01, SPEED, SPEED + 0.01])
def test_energy_is_conserved_over_a_bump_without_dissipation(speed):
    """Dampers, rolling resistance and tyre slip off (grip ~0: Fx ~ 0): the
    fixed road does no work, so the energy stays while the bike climbs the
    bump and comes down (mgh ~ 20 J exchanged). A normal force along road z
    alone would be off by ~Fz h = 16 J at the crest. Three speeds: without a
    step limit on the road (model.road_max_step) CVODE stepped from the long
    steady roll straight onto the bump and, at one of these speeds or
    another as the code changed, failed its corrector or blew up (5e5 J)."""
    base = braking.assemble("test_rider", grip="good")
    off = {k: 0.0 for k in base.values if k.startswith("c_")}
    params = base.with_values(**off, QSY1=0.0, LMUX=1e-9)
    model = braking.BrakingModel(params, road=braking.bump(HEIGHT, LENGTH, START))
    series = braking.PressureSeries(np.array([0.0, 2.0]), np.zeros(2), name="coast")
    sig = braking.run(model, braking.Manoeuvre(speed, series, rtol=1e-9, atol=1e-11)).signals
    rise = sig.com_height.max() - sig.com_height.min()
    assert rise > 0.7 * HEIGHT  # both wheels went over it (measured 0.78 HEIGHT)
    # measured 8e-5 J: the smooth force floors (e_force) and the tolerances
    assert np.max(np.abs(sig.energy - sig.energy.iloc[0])) < 1e-3


def test_native_interpolant_matches_the_profile_and_is_smooth():
    profile = braking.bump(HEIGHT, LENGTH, START)
    model = braking.BrakingModel.for_rider("test_rider", road=profile)
    s = np.linspace(START - 0.5, START + LENGTH + 0.5, 2001)
    f, df = model.native.table_values("road", s)
    phase = np.clip((s - START) / LENGTH, 0, 1) * 2 * math.pi
    # cubic Hermite with exact slopes on 64 pieces: error (dx^4 / 384) max|z^(4)|
    # = 1.2e-7 of the height (measured 1.2e-7), slope error measured 1.6e-7
    assert np.allclose(f, HEIGHT * (1 - np.cos(phase)) / 2, rtol=0, atol=2e-7 * HEIGHT)
    assert np.allclose(df, HEIGHT * math.pi / LENGTH * np.sin(phase), rtol=0, atol=5e-7)
    assert np.allclose((f, df), profile.at(s), atol=1e-15)  # the Python copy agrees
    # PCHIP through points: continuous slope, no overshoot, flat outside
    pts = braking.RoadProfile.from_points([0, 1, 2, 3], [0, 0.05, 0.05, 0])
    z, dz = pts.at(np.linspace(-1, 4, 5001))
    assert z.max() <= 0.05 + 1e-15 and z.min() >= 0 and np.max(np.abs(np.diff(dz))) < 1e-3


def test_a_run_must_start_on_level_road():
    # steady rolling (the body at rest relative to the road) does not exist on
    # a slope: a 10 % ramp under the wheels is refused with the road named,
    # the same gradient as the slope parameter runs, a bump ahead runs
    ramp = braking.RoadProfile.from_points([-5, 15], [0.5, -1.5])
    model = braking.BrakingModel.for_rider("test_rider", grip="good", road=ramp)
    manoeuvre = braking.Manoeuvre(20 / 3.6, braking.trapezoid(300e5, 40e5, 0.2))
    with pytest.raises(ParameterError, match="'road'.*level under both wheels.*rear hub"):
        braking.run(model, manoeuvre)
    with pytest.raises(ParameterError, match="'road'"):
        model.plant(20 / 3.6)
    tilted = braking.BrakingModel.for_rider("test_rider", grip="good", slope=math.atan(-0.1))
    assert braking.run(tilted, manoeuvre).stats["simulated_time"] > 0.2


def test_braking_on_a_ramp_profile_is_braking_on_the_same_gradient():
    # a level run-in, then a 5 % downhill ramp as a road profile, against the
    # flat road with gravity tilted by the same gradient: in steady braking
    # the same normal loads and brake force. The tyre's Fx along the profile's
    # tangent makes them equal; along the road's x it would put Fx sin(theta)
    # (16 N here, 2 % of the front load) into the normal direction.
    slope = -0.05
    x = np.r_[-5.0, 0.0, 2.0, np.arange(5.0, 31.0, 1.0)]
    z = np.where(x <= 2.0, 0.0, slope * (x - 3.5))
    ramp = braking.BrakingModel.for_rider("test_rider", grip="good",
                                          road=braking.RoadProfile.from_points(x, z))
    tilted = braking.BrakingModel.for_rider("test_rider", grip="good", slope=math.atan(slope))
    manoeuvre = braking.Manoeuvre(30 / 3.6, braking.trapezoid(300e5, 30e5, 1.2), free_roll=1.0)
    means = []
    for model, normal in ((ramp, math.sqrt(1 + slope ** 2)), (tilted, 1.0)):
        df = braking.run(model, manoeuvre).signals
        held = df[(df.time > 0.6) & (df.time < 1.0)]  # both wheels on the ramp, settled
        # the ramp's Fz is the factor of its normal (-slope, 1): times its length
        means.append(np.array([held.front_load.mean() * normal, held.rear_load.mean() * normal,
                               held.front_fx.mean(), held.fork_deflection.mean()]))
    # measured 2.8e-4, -4.9e-4, 1.2e-3, 3.5e-4
    assert np.allclose(means[0], means[1], rtol=2e-3, atol=0)


def test_one_model_shared_by_threads_gives_identical_results(bump_run):
    model, res, *_ = bump_run
    rows = res.states[::5]
    r = np.zeros((len(rows), 3))
    one = model.native.state_derivative(rows, model.p, r, res.equilibrium.q)
    with ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(lambda _: model.native.state_derivative(
            rows, model.p, r, res.equilibrium.q), range(4)))
    for other in runs:
        assert all(np.array_equal(a, b) for a, b in zip(one, other))


def test_csv_profile_in_m_and_mm(tmp_path):
    a = tmp_path / "a.csv"
    a.write_text("# a ramp up and down\nx [m],z [m]\n0,0\n1,0.02\n2,0.02\n3,0\n")
    b = tmp_path / "b.csv"
    b.write_text("z [mm],x [mm]\n0,0\n20,1000\n20,2000\n0,3000\n")
    pa, pb = rd.read_road_csv(a), rd.read_road_csv(b)
    assert np.allclose(pa.x, pb.x) and np.allclose(pa.z, pb.z) and np.allclose(pa.slope, pb.slope)


@pytest.mark.parametrize("text, message", [
    ("x [m],z [m]\n0,0\n2,0.01\n1,0\n", ":4: x is not strictly increasing"),
    ("x [m],z [m]\n0,0\n1,nan\n", ":3: not finite"),
    ("x [m],height [m]\n0,0\n1,0\n", ":1: unknown column 'height'"),
    ("x [m],z [in]\n0,0\n1,0\n", ":1: unknown unit [in] of z"),
    ("x [m]\n0\n1\n", ":1: missing column 'z [m]'"),
    ("x [m],z [m]\n0,0\n1,0.01\n1.1,0.2\n5,0.2\n", ":4: slope"),
    ("x [m],z [m]\n0,0\n", "needs at least two points"),
])
def test_bad_csv_names_the_file_and_line(tmp_path, text, message):
    path = tmp_path / "road.csv"
    path.write_text(text)
    with pytest.raises(FileFormatError, match=None) as info:
        rd.read_road_csv(path)
    assert message in str(info.value) and "road.csv" in str(info.value)
    assert "\n" not in str(info.value)


def test_bad_profiles_and_bumps():
    with pytest.raises(ParameterError, match="strictly increasing"):
        braking.RoadProfile.from_points([0, 2, 1], [0, 0, 0])
    with pytest.raises(ParameterError, match="finite"):
        braking.RoadProfile.from_points([0, 1], [0, float("nan")])
    with pytest.raises(ParameterError, match="at most"):
        braking.RoadProfile.from_points(np.arange(rd.MAX_POINTS + 1.0), np.zeros(rd.MAX_POINTS + 1))
    with pytest.raises(ParameterError, match="steeper than 0.2"):
        braking.RoadProfile.from_points([0, 0.1], [0, 0.05])
    with pytest.raises(ParameterError, match="'length'.*at least 0.785 m long"):
        braking.bump(0.05, 0.5, 1.0)
    with pytest.raises(ParameterError, match="'length'"):
        braking.bump(0.05, -1.0, 1.0)
    with pytest.raises(ParameterError, match="'road'"):
        braking.BrakingModel.for_rider("test_rider", road="bump:0.1,2,3")
