"""Issue 7, item 1: the native model layer is thread-safe and checks what it is given.

One Whipple shared by several Python threads gives exactly the serial
result (each native call has its own workspace while the GIL is released);
every entry point refuses wrong shapes, sizes, dtypes and complex input with
a clear error and accepts read-only and non-contiguous arrays.
"""
import threading

import numpy as np
import pytest

from bikemodels.errors import ParameterError
from bikemodels.whipple import Whipple

ROWS = 100_000


@pytest.fixture(scope="module")
def bike():
    return Whipple().with_crowns(rear=0.2, front=0.05)


@pytest.fixture(scope="module")
def state(bike):
    q, u = bike.upright_state(4.0, roll=0.05, steer=0.02, roll_rate=0.3)
    return q, u, bike.reduced_state(q, u)


def _in_threads(jobs):
    """Run the callables at once, one thread each; their results in order."""
    results = [None] * len(jobs)
    errors = []
    barrier = threading.Barrier(len(jobs))

    def run(k):
        try:
            barrier.wait()
            results[k] = jobs[k]()
        except Exception as exc:  # reported below, never swallowed
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    return results


def test_shared_model_state_derivative_from_threads(bike, state):
    q, _, y = state
    rng = np.random.default_rng(11)
    batches = [y + 1e-2 * rng.standard_normal((ROWS, len(y))) for _ in range(3)]
    serial = [bike.native.state_derivative(b, bike.p, q_guess=q) for b in batches]
    threaded = _in_threads([lambda b=b: bike.native.state_derivative(b, bike.p, q_guess=q)
                            for b in batches])
    for s, t in zip(serial, threaded):
        assert all(np.array_equal(a, b) for a, b in zip(s, t))


def test_shared_model_solve_and_simulate_from_threads(bike, state):
    q, u, y = state
    _, Q, U, _ = bike.native.state_derivative(
        y + 1e-2 * np.random.default_rng(5).standard_normal((20_000, len(y))), bike.p, q_guess=q)
    serial_solve = bike.solve(Q, U)
    starts = [dict(speed=4.0, roll=0.01 * k, roll_rate=0.2) for k in range(3)]
    serial_sims = [bike.simulate(1.0, **s).y for s in starts]
    jobs = [lambda: bike.solve(Q, U)] * 2 + [lambda s=s: bike.simulate(1.0, **s).y
                                             for s in starts]
    results = _in_threads(jobs)
    for udot_lam in results[:2]:
        assert all(np.array_equal(a, b) for a, b in zip(udot_lam, serial_solve))
    for sim_y, want in zip(results[2:], serial_sims):
        assert np.array_equal(sim_y, want)


def _entry_points(bike, state):
    """name -> callable(q, u, y, p) for every native entry point of the model."""
    native = bike.native
    return {
        "evaluate": lambda q, u, y, p: native.evaluate("eom", q, u, None, p),
        "evaluate_rows": lambda q, u, y, p: native.evaluate_rows("energy", q, u, p),
        "project": lambda q, u, y, p: native.project(q, p),
        "dependent_speeds": lambda q, u, y, p: native.dependent_speeds(q, u, p),
        "accelerations": lambda q, u, y, p: native.accelerations(q, u, p),
        "state_derivative": lambda q, u, y, p: native.state_derivative(y, p, q_guess=q),
        "integrate": lambda q, u, y, p: native.integrate(y, [0.0, 0.01], p, q_guess=q)[0],
        "integrate_stiff": lambda q, u, y, p: native.integrate(y, [0.0, 0.01], p, q_guess=q,
                                                               method="stiff")[0],
        "ode_function": lambda q, u, y, p: native.ode_function(p, q_guess=q)(0.0, y),
        "plant": lambda q, u, y, p: native.plant(y, p, q_guess=q).step(1e-3),
    }


ENTRY_POINTS = ["evaluate", "evaluate_rows", "project", "dependent_speeds", "accelerations",
                "state_derivative", "integrate", "integrate_stiff", "ode_function", "plant"]


def _args(bike, state):
    q, u, y = state
    return {"q": q, "u": u, "y": y, "p": bike.p}


def _call(bike, state, name, **override):
    args = {**_args(bike, state), **override}
    return _entry_points(bike, state)[name](args["q"], args["u"], args["y"], args["p"])


def _used(name):
    """Which of q, u, y, p an entry point reads from its arrays."""
    return {"evaluate": "qup", "evaluate_rows": "qup", "project": "qp",
            "dependent_speeds": "qup", "accelerations": "qup", "state_derivative": "yp",
            "integrate": "yp", "integrate_stiff": "yp", "ode_function": "yp",
            "plant": "yp"}[name]


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_wrong_sizes_are_refused(bike, state, name):
    for key in _used(name):
        value = _args(bike, state)[key]
        for bad in (value[:-1], np.concatenate([value, [0.0]]), np.zeros((2, 2, len(value)))):
            with pytest.raises(ValueError, match="must have shape"):
                _call(bike, state, name, **{key: bad})


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_complex_and_non_numbers_are_refused(bike, state, name):
    for key in _used(name):
        value = _args(bike, state)[key]
        with pytest.raises(ParameterError, match="complex"):
            _call(bike, state, name, **{key: value + 0.5j})
        with pytest.raises(ParameterError, match="real numbers"):
            _call(bike, state, name, **{key: np.array(["a"] * len(value))})


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_read_only_and_strided_arrays_are_accepted(bike, state, name):
    want = _call(bike, state, name)
    for key in _used(name):
        value = _args(bike, state)[key]
        read_only = value.copy()
        read_only.setflags(write=False)
        broadcast = np.broadcast_to(value, (3, len(value)))[1]  # read-only view
        strided = np.repeat(value, 2)[::2]  # non-contiguous
        for arr in (read_only, broadcast, strided):
            got = _call(bike, state, name, **{key: arr})
            pairs = zip(got, want) if isinstance(want, tuple) else [(got, want)]
            assert all(np.array_equal(a, b) for a, b in pairs)


def test_one_ode_function_from_threads_refuses_or_answers_as_alone(bike, state):
    """An OdeFunction's Newton warm start is one integration's state: four
    threads calling one are each refused (ConcurrentUseError) or given the
    value a lone call gives; its counter counts the calls that ran."""
    from bikemodels.errors import ConcurrentUseError

    q, _, y = state
    rng = np.random.default_rng(5)
    ys = y + 1e-3 * rng.standard_normal((400, len(y)))
    alone = np.array([bike.native.ode_function(bike.p, q_guess=q)(0.0, row) for row in ys])
    shared = bike.native.ode_function(bike.p, q_guess=q)
    ran = []

    def job():
        out = []
        for k, row in enumerate(ys):
            try:
                out.append((k, shared(0.0, row)))
            except ConcurrentUseError:
                pass
        return out

    for part in _in_threads([job] * 4):
        ran += part
    assert shared.calls == len(ran) > 0
    worst = max(np.max(np.abs(value - alone[k])) for k, value in ran)
    assert worst < 1e-9  # the warm start differs, the projection converges to 1e-13
