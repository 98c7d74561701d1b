"""The braking model: 5 s manoeuvres from 20 km/h, native against Python-level RHS.

Two manoeuvres of the test rider on the test bike (issue 8):
  lock-up:   worst grip, front pressure 1500 bar/s to 100 bar, held (5 s); the
             bike stands (0.05 m/s) after ~3.6 s, where the run ends
  nose-over: good grip, 700 bar/s to 100 bar, held; ends at the nose-over
             event (the combined COM passes the front contact, ~0.6 s)
Each is run (a) by our native stiff integrator (SUNDIALS CVODE BDF from C,
inputs interpolated in C, events located by the integrator) from braking.run's
start (BrakingModel.steady_rolling) and, for comparison, from the no-slip
start used before, with one atol for all states (the earlier setting) and
with braking.run's per-state atol (speeds atol / SPEED_TIME), plus its
profile (which states limit the step, CVODE's error-test and Newton
failures, Jacobians); the whole braking.run call on a new model (static
equilibrium solved in the call) and repeated on the same model (the
equilibrium is kept per parameter vector), and its signal evaluation
against the per-sample Python loop it replaced; (b) by scipy's
Radau driving our native right-hand side (one Python call per evaluation),
(c) by the same scipy Radau driving a sympy-lambdify right-hand side of the
same expressions (codegen.braking_ebike -> derive.constrained_terms), with
the constrained reduction done in numpy (Newton projection, dependent
speeds, KKT solve); (d) by the same integrator as ours, CVODE, through
scikit-sundae (SUNDIALS 7 wheels), driving (b)'s and (c)'s right-hand sides
from Python: the cost of a Python-level RHS under one integrator.
(b)-(d) are split at the input's breakpoints and
run without events (to the native run's end time), with the compared CVODE
run's per-state atol (with the scalar atol 1e-8 on the speeds, Radau from
the steady start stalls in the free roll until scipy's num_jac overflows).
The runs are checked to agree. CVODE with our row-major LU against SUNDIALS' dense
linear solver, interleaved (wall and cost per step), and where a run's time goes
(right-hand sides against the rest). Then the fixed-step plant's cost per step
(ROS2, bounded cost), with a Jacobian kept over 8 calls against one per call, and
an anti-lock controller (examples/abs_controller.c) closing the loop in the
plant's C loop against its Python twin (examples/abs_controller.py).

    .venv/bin/python -m bench.bench_braking   (after make install)
"""
from __future__ import annotations

import os
import pickle
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from bench.installed import require_installed_package

ROOT = Path(__file__).resolve().parents[1]

from bikemodels.braking import BrakingModel, Manoeuvre, run, trapezoid  # noqa: E402
from bikemodels.braking.manoeuvre import _input_table  # noqa: E402
from bikemodels.braking.signals import input_function  # noqa: E402
from bikemodels.braking.tolerances import absolute_tolerances  # noqa: E402

KMH, BAR = 1 / 3.6, 1e5
RTOL, ATOL = 1e-6, 1e-8
CASES = {
    "lock-up (worst grip)": ("worst", trapezoid(1500 * BAR, 100 * BAR, 5.0 - 100 / 1500)),
    "nose-over (good grip)": ("good", trapezoid(700 * BAR, 100 * BAR, 5.0 - 100 / 700)),
}


def banner():
    print("=" * 78)
    print("bench_braking: 5 s braking manoeuvres from 20 km/h (test rider, test bike)")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} CPUs, load average {load}; rtol {RTOL:g}, atol {ATOL:g}")
    print("=" * 78, flush=True)


# -- the lambdify baseline ----------------------------------------------------------
def symbolic():
    """Flat eom / holonomic expressions of the model in plain symbols (cached)."""
    import hashlib
    import sympy as sm
    digest = hashlib.sha256()
    for name in ("braking_ebike.py", "derive.py", "spec.py", "tyre_mf.py"):
        digest.update((ROOT / "codegen" / name).read_bytes())
    digest.update(sm.__version__.encode())
    digest.update(b"cache layout 2: r with the lookup slots, n_inputs")
    cache = Path(tempfile.gettempdir()) / f"bikemodels-bench-braking-{digest.hexdigest()[:16]}.pkl"
    if cache.exists():
        with cache.open("rb") as fh:
            return pickle.load(fh), 0.0
    start = time.perf_counter()
    from codegen import braking_ebike, derive
    spec = braking_ebike.build()
    terms = derive.constrained_terms(spec)
    syms = terms.syms
    data = {
        "q": syms.q, "u": syms.u, "x": syms.x,
        # the inputs, then each lookup's value and slope (road height under the
        # hubs; this baseline runs on the flat road: zeros)
        "r": [x.symbol for x in spec.inputs]
        + [s for lk in spec.lookups for s in (lk.value, lk.slope)],
        "n_inputs": len(spec.inputs), "p": [x.symbol for x in spec.parameters],
        "eom": list(terms.mass_matrix) + list(terms.forcing) + list(terms.constraint_bias)
        + list(terms.state_rates),
        "holonomic": list(terms.holonomic) + list(terms.holonomic.jacobian(syms.q)),
    }
    with cache.open("wb") as fh:
        pickle.dump(data, fh)
    return data, time.perf_counter() - start


class LambdifyRHS:
    """y' of the reduced ODE from lambdified expressions, reduction in numpy."""

    def __init__(self, sym, model: BrakingModel, inputs):
        import sympy as sm
        start = time.perf_counter()
        self.eom = sm.lambdify([sym["q"], sym["u"], sym["x"], sym["r"], sym["p"]], sym["eom"],
                               modules="math", cse=True)
        self.hol = sm.lambdify([sym["q"], sym["p"]], sym["holonomic"], modules="math", cse=True)
        self.flat_road = [0.0] * (len(sym["r"]) - sym["n_inputs"])
        self.build_seconds = time.perf_counter() - start
        man = model.native.manifest
        self.n, self.m, self.nx = model.n, 6, model.n_x
        self.dep_q = man["dependent_coordinates"]
        self.ind_q, self.ind_u = model.ind_q, model.ind_u
        self.dep_u = man["dependent_speeds"]
        self.p = list(model.p)
        self.inputs = inputs
        self.q = model.rest_posture()
        self.calls = 0

    def full(self, y):
        n, niq, niu = self.n, len(self.ind_q), len(self.ind_u)
        q = self.q.copy()
        q[self.ind_q] = y[:niq]
        for _ in range(50):
            out = np.array(self.hol(q.tolist(), self.p))
            h, G = out[:self.m], out[self.m:].reshape(self.m, n)
            if np.max(np.abs(h)) < 1e-13:
                break
            q[self.dep_q] -= np.linalg.solve(G[:, self.dep_q], h)
        self.q = q
        u = np.zeros(n)
        u[self.ind_u] = y[niq:niq + niu]
        u[self.dep_u] = -np.linalg.solve(G[:, self.dep_u], G[:, self.ind_u] @ u[self.ind_u])
        return q, u, G, y[niq + niu:]

    def __call__(self, t, y):
        self.calls += 1
        n, m = self.n, self.m
        q, u, A, x = self.full(y)
        out = np.array(self.eom(q.tolist(), u.tolist(), x.tolist(),
                                self.inputs(t).tolist() + self.flat_road, self.p))
        M, F = out[:n * n].reshape(n, n), out[n * n:n * n + n]
        bias, xdot = out[n * n + n:n * n + n + m], out[n * n + n + m:]
        K = np.block([[M, -A.T], [A, np.zeros((m, m))]])
        sol = np.linalg.solve(K, np.concatenate([F, -bias]))
        return np.concatenate([u[self.ind_q], sol[:n][self.ind_u], xdot])


class NativeRHS:
    def __init__(self, model, inputs):
        self.model, self.inputs = model, inputs
        self.q = model.rest_posture()
        self.calls = 0

    def __call__(self, t, y):
        self.calls += 1
        ydot, self.q, _, _ = self.model.native.state_derivative(y, self.model.p, self.inputs(t),
                                                                self.q)
        return ydot


def forward_jacobian(rhs):
    """df/dy by forward differences through ``rhs`` (its calls are counted), as
    CVODE's dense difference quotients. scipy's own num_jac grows its
    increments without bound on columns that change nothing (the wheel
    angles, x) in steady free rolling until they overflow to NaN."""
    def jac(t, y):
        f0 = np.asarray(rhs(t, y))
        J = np.empty((y.size, y.size))
        for j in range(y.size):
            e = np.array(y, dtype=float)
            h = 1.4901161193847656e-08 * max(abs(y[j]), 1.0)
            e[j] += h
            J[:, j] = (np.asarray(rhs(t, e)) - f0) / h
        return J
    return jac


def scipy_run(rhs, y0, t0, t_end, cuts, atol):
    """Radau over the segments between the input's breakpoints."""
    y, steps, start = np.array(y0), 0, time.perf_counter()
    edges = [t0] + [c for c in cuts if t0 < c < t_end] + [t_end]
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (a, b), y, method="Radau", rtol=RTOL, atol=atol,
                        jac=forward_jacobian(rhs))
        if sol.status < 0:
            raise RuntimeError(sol.message)
        steps += len(sol.t) - 1
        y = sol.y[:, -1]
    return y, steps, time.perf_counter() - start


def sundae_run(rhs, y0, t0, t_end, cuts, atol):
    """The same integrator as ours, SUNDIALS CVODE (BDF, dense difference
    Jacobian), through scikit-sundae with ``rhs`` called from Python: over the
    segments between the input's breakpoints, as scipy_run."""
    from sksundae.cvode import CVODE

    def f(t, y, yp):
        yp[:] = rhs(t, y)

    y, steps, start = np.array(y0), 0, time.perf_counter()
    edges = [t0] + [c for c in cuts if t0 < c < t_end] + [t_end]
    for a, b in zip(edges[:-1], edges[1:]):
        sol = CVODE(f, method="BDF", rtol=RTOL, atol=atol, max_num_steps=1_000_000).solve(
            np.array([a, b]), y)
        if not sol.success:
            raise RuntimeError(sol.message)
        steps += len(sol.t) - 1  # two output times: every step is returned
        y = sol.y[-1]
    return y, steps, time.perf_counter() - start


def signal_loop_vs_batch(model, result, times_in, table):
    """Full q, u at the run's samples: one state_derivative per sample from
    Python (braking.run before) against one chained C loop (now)."""
    Y, times = result.states, result.signals.time.to_numpy()
    q0 = result.equilibrium.q
    R = np.column_stack([np.interp(times, times_in, table[:, j]) for j in range(3)])
    start = time.perf_counter()
    guess, q_loop = q0, np.empty((len(Y), model.n))
    for k in range(len(Y)):
        _, q_loop[k], _, _ = model.native.state_derivative(Y[k], model.p, R[k], guess)
        guess = q_loop[k]
    loop = time.perf_counter() - start
    start = time.perf_counter()
    _, q_batch, _, _ = model.native.state_derivative(Y, model.p, R, q0, chain=True)
    batch = time.perf_counter() - start
    assert np.allclose(q_loop, q_batch, rtol=0, atol=1e-12)
    print(f"  full states at {len(Y)} samples: per-sample Python loop {loop * 1e3:.1f} ms, "
          f"chained C loop {batch * 1e3:.1f} ms ({loop / batch:.0f}x)")


def cost_split(label, model, y0, q0, man, t_end, times_in, table, events, atol):
    """Where a CVODE run's wall time goes: its right-hand sides (the count
    CVODE made, times the cost of one, measured on the run's own states with
    their warm starts, interleaved with the run) and the rest (BDF, Newton,
    the LU, event functions). The rest bounds the speed with a free RHS."""
    grid = np.arange(-man.free_roll, t_end, 1e-3)
    Y, info = model.native.integrate(y0, grid, model.p, q_guess=q0, method="stiff", rtol=RTOL,
                                     atol=atol, inputs=(times_in, table), events=events)
    R = np.column_stack([np.interp(info["t"], times_in, table[:, j]) for j in range(3)])
    run_wall = per_rhs = None
    for _ in range(15):
        start = time.perf_counter()
        _, run = model.native.integrate(y0, [-man.free_roll, t_end], model.p, q_guess=q0,
                                        method="stiff", rtol=RTOL, atol=atol,
                                        inputs=(times_in, table), events=events)
        wall = time.perf_counter() - start
        run_wall = wall if run_wall is None else min(run_wall, wall)
        start = time.perf_counter()
        model.native.state_derivative(Y, model.p, R, info["q_rows"])
        cost = (time.perf_counter() - start) / len(Y)
        per_rhs = cost if per_rhs is None else min(per_rhs, cost)
    simulated = run["t_stop"] + man.free_roll
    rhs = run["evaluations"] * per_rhs
    rest = max(run_wall - rhs, 1e-12)
    print(f"{label}: of {run_wall * 1e3:.1f} ms, {run['evaluations']} right-hand sides x "
          f"{per_rhs * 1e6:.1f} us = {rhs * 1e3:.1f} ms ({rhs / run_wall:.0%}); the rest "
          f"(BDF, Newton, LU, {run['cvode']['event_evaluations']} event evaluations) "
          f"{rest * 1e3:.1f} ms, {rest / run['steps'] * 1e6:.1f} us per step: with a free "
          f"RHS at most {simulated / rest:.0f}x real time")


def linear_solver_rows(label, model, y0, q0, man, t_end, times_in, table, events, atol):
    """CVODE's Newton systems by our row-major LU (bm_cvode_dense.c) against
    SUNDIALS' SUNLinSol_Dense, interleaved. The step sequences differ by
    rounding, so the cost per step is reported beside the wall time."""
    best, info = {}, {}
    for _ in range(15):
        for solver in ("ours", "sundials"):
            start = time.perf_counter()
            _, info[solver] = model.native.integrate(
                y0, [-man.free_roll, t_end], model.p, q_guess=q0, method="stiff", rtol=RTOL,
                atol=atol, inputs=(times_in, table), events=events, linear_solver=solver)
            wall = time.perf_counter() - start
            best[solver] = min(best.get(solver, wall), wall)
    per_step = {k: best[k] / info[k]["steps"] for k in best}
    print(f"{label}: CVODE linear solver, ours {best['ours'] * 1e3:.1f} ms "
          f"({info['ours']['steps']} steps, {per_step['ours'] * 1e6:.1f} us/step) vs SUNDIALS "
          f"dense {best['sundials'] * 1e3:.1f} ms ({info['sundials']['steps']} steps, "
          f"{per_step['sundials'] * 1e6:.1f} us/step): {best['sundials'] / best['ours']:.2f}x "
          f"the wall, {per_step['sundials'] / per_step['ours']:.2f}x per step")


def plant_run(model, dt, substeps, rtol, reuse):
    """The plant through the lock-up input for 0.5 s: (wall per step, slowest
    step, steps, stats, outputs)."""
    plant = model.plant(20 * KMH, substeps=substeps, rtol=rtol, jacobian_reuse=reuse)
    n = int(round(0.5 / dt))
    start = time.perf_counter()
    worst = 0.0
    for k in range(n):
        tic = time.perf_counter()
        plant.native_plant.step(dt, [min(k * dt * 1500 * BAR, 100 * BAR), 0.0, 0.0])
        worst = max(worst, time.perf_counter() - tic)
    wall = (time.perf_counter() - start) / n
    return wall, worst, n, plant.native_plant.stats, plant.outputs()


def controller_loop_rows(model):
    """The anti-lock controller of examples/abs_controller.c closing the loop
    (1 ms steps, 20 km/h to 0.5 m/s on worst grip): compiled and called by
    the plant's C loop (BrakingPlant.run) against the same controller in
    Python stepping the plant (plant.step), interleaved, the best of 3."""
    import ctypes
    import importlib.util
    from bikemodels._native.braking_ebike import CONTROLLER
    spec = importlib.util.spec_from_file_location("abs_controller",
                                                  ROOT / "examples" / "abs_controller.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    with tempfile.TemporaryDirectory() as tmp:
        control = example.build(tmp, CONTROLLER)

        def in_c():
            plant, s = model.plant(20 * KMH), example.settings(model, 1e-3)
            start = time.perf_counter()
            df = plant.run(1e-3, 10_000, control, ctypes.pointer(s))
            return time.perf_counter() - start, len(df) - 1

        def in_python():
            plant, s = model.plant(20 * KMH), example.settings(model, 1e-3)
            steps, start = 0, time.perf_counter()
            while (p := example.python_control(s, plant.native_plant.u)) is not None:
                plant.native_plant.step(1e-3, [p, 0.0, 0.0])
                steps += 1
            return time.perf_counter() - start, steps

        best = {}
        for _ in range(3):
            for name, f in (("C loop (BrakingPlant.run)", in_c), ("Python loop (step)", in_python)):
                wall, steps = f()
                if name not in best or wall < best[name][0]:
                    best[name] = (wall, steps)
    for name, (wall, steps) in best.items():
        print(f"anti-lock controller in the loop, {name}: {steps} steps of 1 ms in "
              f"{wall * 1e3:.0f} ms, {wall / steps * 1e6:.0f} us per step "
              f"({steps * 1e-3 / wall:.1f} x real time)")


def main():
    require_installed_package()
    banner()
    sym, seconds = symbolic()
    print(f"symbolic terms: {'derived in %.0f s' % seconds if seconds else 'cached'}")
    rows = []
    for label, (grip, series) in CASES.items():
        model = BrakingModel.for_rider("test_rider", grip=grip)
        man = Manoeuvre(20 * KMH, series, free_roll=0.1, rtol=RTOL, atol=ATOL)
        # (a) native: time the integration alone (the equilibrium and the
        # output signals are the same work for every integrator)
        eq = model.static_equilibrium()
        # braking.run's start: steady rolling (slips balancing the rolling
        # resistance); the earlier no-slip start (kappa' = 0) for comparison
        y0, q0, _ = model.steady_rolling(eq.q, man.speed)
        q_ns, u_ns = model.rolling_state(eq.q, man.speed)
        times_in, table = _input_table(man, -man.free_roll)
        # the run's terminal events: nose-over, and standing still (the
        # lock-up run on worst grip stops before its input ends)
        events = [model.native.event("function", "nose_over", direction=1, terminal=True,
                                     name="nose_over"),
                  model.native.event("state", "u_x", level=man.stop_speed, direction=-1,
                                     terminal=True, name="standstill")]
        t_end = series.duration
        per_state = absolute_tolerances(model, ATOL)
        for rtol, atol, what, start_y in (
                (RTOL, per_state, "per-state atol, no-slip start", model.reduced(q_ns, u_ns)),
                (1e-4, 1e-6, "one atol", y0), (RTOL, ATOL, "one atol", y0),
                (RTOL, per_state, "per-state atol", y0)):  # the compared run last
            best = None
            for _ in range(15):  # the machine is shared: the best of many
                start = time.perf_counter()
                Y, info = model.native.integrate(start_y, [-man.free_roll, t_end], model.p,
                                                 q_guess=q0, method="stiff", rtol=rtol,
                                                 atol=atol, inputs=(times_in, table),
                                                 events=events)
                wall = time.perf_counter() - start
                best = wall if best is None else min(best, wall)
            t_stop = float(info["t_stop"])
            y_native = np.asarray(info["y_stop"])
            simulated = t_stop + man.free_roll
            rows.append((label, f"ours: CVODE in C, rtol {rtol:g}, {what}", best, simulated,
                         info["evaluations"], info["steps"]))
        linear_solver_rows(label, model, y0, q0, man, t_end, times_in, table, events, per_state)
        cost_split(label, model, y0, q0, man, t_end, times_in, table, events, per_state)
        _, prof = model.native.integrate(y0, np.arange(-man.free_roll, t_stop, 1e-3), model.p,
                                         q_guess=q0, method="stiff", rtol=RTOL, atol=per_state,
                                         inputs=(times_in, table), events=events, profile=True)
        limiting = sorted(zip(prof["limiting"], model.state_names), reverse=True)[:4]
        cv = prof["cvode"]
        print(f"{label}: CVODE rtol {RTOL:g} per-state atol: {info['steps']} steps, "
              f"{cv['err_fails']} error-test and {cv['conv_fails']} Newton failures, "
              f"{info['jacobians']} Jacobians ({cv['jac_evaluations']} RHS), "
              f"{cv['newton_iters']} Newton iterations; step limited by "
              + ", ".join(f"{name} {count / max(1, prof['limiting'].sum()):.0%}"
                          for count, name in limiting))
        walls = []
        for _ in range(3):  # a new model each time: the equilibrium is solved in the call
            first = run(BrakingModel.for_rider("test_rider", grip=grip), man)
            walls.append(first.stats["wall_time"])
        # its own simulated time: run() also stops at standstill
        rows.append((label, "ours: braking.run, new model (+ equilibrium)", min(walls),
                     first.stats["simulated_time"], first.stats["rhs_evaluations"],
                     first.stats["steps"]))
        walls = []
        for _ in range(9):
            full = run(model, man)  # the whole API call; equilibrium kept per parameters
            walls.append(full.stats["wall_time"])
        rows.append((label, "ours: braking.run (+ start, signals, events)", min(walls),
                     full.stats["simulated_time"], full.stats["rhs_evaluations"],
                     full.stats["steps"]))
        signal_loop_vs_batch(model, full, times_in, table)

        inputs = input_function(times_in, table)
        native_rhs = NativeRHS(model, inputs)
        lam_rhs = LambdifyRHS(sym, model, inputs)
        a, b = native_rhs(0.0, y0), lam_rhs(0.0, y0)
        assert np.allclose(a, b, rtol=1e-8, atol=1e-8), np.max(np.abs(a - b))
        y_nat, steps, wall = scipy_run(native_rhs, y0, -man.free_roll, t_stop, times_in,
                                       per_state)
        rows.append((label, "scipy Radau + native RHS", wall, simulated, native_rhs.calls, steps))
        y_lam, steps, wall = scipy_run(lam_rhs, y0, -man.free_roll, t_stop, times_in,
                                       per_state)
        rows.append((label, "scipy Radau + lambdify RHS (math, cse)", wall, simulated,
                     lam_rhs.calls, steps))
        native_rhs, lam_rhs = NativeRHS(model, inputs), LambdifyRHS(sym, model, inputs)
        y_snat, steps, wall = sundae_run(native_rhs, y0, -man.free_roll, t_stop, times_in,
                                         per_state)
        rows.append((label, "CVODE (scikit-sundae) + native RHS from Python", wall, simulated,
                     native_rhs.calls, steps))
        y_slam, steps, wall = sundae_run(lam_rhs, y0, -man.free_roll, t_stop, times_in,
                                         per_state)
        rows.append((label, "CVODE (scikit-sundae) + lambdify RHS (math, cse)", wall,
                     simulated, lam_rhs.calls, steps))
        i_ux = model.state_names.index("u_x")
        ends = {"native CVODE": y_native, "Radau+native": y_nat, "Radau+lambdify": y_lam,
                "sundae+native": y_snat, "sundae+lambdify": y_slam}
        print(f"{label}: end speed " + ", ".join(f"{k} {v[i_ux]:.5f}" for k, v in ends.items())
              + f" m/s (simulated {simulated:.3f} s, ended by "
              f"{info['termination']['name'] if info['termination'] else 'input end'})")
        assert all(abs(v[i_ux] - y_native[i_ux]) < 1e-3 for v in ends.values())
    print()
    print(f"{'manoeuvre':24s} {'integrator / RHS':60s} {'wall [s]':>9s} {'x real time':>12s} "
          f"{'RHS evals':>10s} {'steps':>7s}")
    base = {}
    for label, what, wall, simulated, evals, steps in rows:
        base.setdefault(label, wall)
        print(f"{label:24s} {what:60s} {wall:9.4f} {simulated / wall:12.1f} {evals:10d} "
              f"{steps:7d}")
    print()
    # fixed-step plant
    model = BrakingModel.for_rider("test_rider", grip="worst")
    # rtol 0: no step control, a fixed cost (at 0.5 ms it cycles off lock);
    # 1e-3: the default, substeps redone at half size up to 16 per call;
    # Jacobians kept for up to 8 calls (the default) against one per call,
    # interleaved, the best of 3 each
    for dt, substeps, rtol, reuses in ((1e-3, 1, 1e-3, (8, 1)), (1e-3, 1, 0.0, (1,)),
                                       (1e-3, 2, 0.0, (1,)), (5e-4, 1, 1e-3, (8, 1)),
                                       (5e-4, 1, 0.0, (1,)), (2e-3, 1, 1e-3, (8, 1))):
        best = {}
        for _ in range(3):
            for reuse in reuses:
                row = plant_run(model, dt, substeps, rtol, reuse)
                if reuse not in best or row[0] < best[reuse][0]:
                    best[reuse] = row
        for reuse in reuses:
            wall, worst, n, st, out = best[reuse]
            print(f"fixed-step plant (ROS2, dt {dt * 1e3:g} ms, {substeps} substep(s), "
                  f"rtol {rtol:g}{f', Jacobian kept {reuse} calls' if rtol else ''}): "
                  f"{wall * 1e6:.0f} us per step, slowest {worst * 1e6:.0f} us "
                  f"({dt / wall:.1f} x real time; {st['steps'] / n:.2f} substeps, "
                  f"{st['jacobians'] / n:.2f} Jacobians, {st['evaluations'] / n:.1f} RHS per "
                  f"step); at 0.5 s: speed {out['vehicle_speed']:.6f} m/s, front wheel "
                  f"{out['front_wheel_speed']:.4f} m/s")
    controller_loop_rows(model)
    ref = run(model, Manoeuvre(20 * KMH, trapezoid(1500 * BAR, 100 * BAR, 1.0), free_roll=1e-3,
                               rtol=1e-8, atol=1e-10))
    s = ref.signals
    k = int(np.argmin(np.abs(s.time - 0.5)))
    print(f"variable-step reference (CVODE, rtol 1e-8) at 0.5 s: speed "
          f"{s.vehicle_speed[k]:.4f} m/s, front wheel {s.front_wheel_speed[k]:.4f} m/s")


if __name__ == "__main__":
    main()
