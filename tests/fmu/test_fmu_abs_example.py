"""examples/fmu_abs_controller.py: the anti-lock controller around the braking
FMU (stepped by FMPy) on the four grips, controlled against uncontrolled.

Its controlled stops are the runs of the C controller loop (BrakingPlant.run
with the compiled abs_controller.c), row for row. The physics: with the front
brake alone the bike noses over exactly where the grip can decelerate it
beyond the quasi-static tip-over limit (peak adhesion mu above c/h: the
good, normal and bad grips), with or without the controller, whose slip
thresholds the front tyre never needs to reach to lift the rear; where it
cannot (worst grip) the uncontrolled wheel locks and the controller keeps it
turning and stops the bike shorter.
"""
import ctypes
import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from bikemodels._native.braking_ebike import CONTROLLER
from bikemodels.braking import BrakingModel
from bikemodels.tyre import GRIPS
from tests.fmu.test_runs import plant_outputs
from tests.paths import ROOT

EXAMPLES = ROOT / "examples"


def load(name):
    """An example module by path; examples/ on sys.path while it loads (the
    script imports abs_controller beside it, as it does when run)."""
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(EXAMPLES))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(EXAMPLES))
    return module


example = load("fmu_abs_controller")
controller = load("abs_controller")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return example.compare(tmp_path_factory.mktemp("fmu_abs_example"))


@pytest.fixture(scope="module")
def abs_control(tmp_path_factory):
    return controller.build(tmp_path_factory.mktemp("abs"), CONTROLLER)


@pytest.fixture(scope="module")
def models():
    return {grip: BrakingModel.for_rider("test_rider", grip=grip) for grip in example.GRIPS}


def test_the_example_covers_the_four_grips():
    assert set(example.GRIPS) == set(GRIPS)


@pytest.mark.parametrize("grip", example.GRIPS)
def test_the_controlled_stop_is_the_c_controller_loop(results, models, abs_control, grip):
    model, run = models[grip], results[grip]["controlled"]
    rows = len(run["time"])
    # the C loop stops itself where the controller did; a nose-over is cut as the example cuts it
    steps = rows if run["end"] == "stopped" else rows - 1
    c_loop = model.plant(example.SPEED).run(
        example.DT, steps, abs_control, ctypes.pointer(controller.settings(model, example.DT)))
    assert len(c_loop) == rows > 1000
    assert np.array_equal(run["p_front"], c_loop.p_front, equal_nan=True)
    names = plant_outputs(model.plant(example.SPEED).outputs())
    assert set(names) <= set(run)
    for name in names:
        assert np.allclose(run[name], c_loop[name], rtol=1e-12, atol=1e-12), name


@pytest.mark.parametrize("grip", example.GRIPS)
def test_a_nose_over_where_the_grip_exceeds_the_tip_over_limit(results, models, grip):
    equilibrium = models[grip].static_equilibrium()
    tips = GRIPS[grip].mu_adhesion > equilibrium.com_to_front_contact / equilibrium.com_height
    for mode in ("controlled", "uncontrolled"):
        assert results[grip][mode]["end"] == ("nose-over" if tips else "stopped"), mode
    assert tips == (grip != "worst")  # c/h = 0.67: between worst's 0.38 and bad's 0.80


def test_on_the_worst_grip_the_controller_keeps_the_wheel_turning_and_stops_shorter(results,
                                                                                   models):
    runs = {mode: example.summary(results["worst"][mode]) for mode in results["worst"]}
    locked = results["worst"]["uncontrolled"]
    assert np.any((locked["front_wheel_speed"] < 0.01) & (locked["vehicle_speed"] > 2.0))
    slip_release = controller.settings(models["worst"], example.DT).slip_release
    assert runs["controlled"]["peak slip"] < slip_release < 1.0 == pytest.approx(
        runs["uncontrolled"]["peak slip"], abs=1e-3)
    assert runs["controlled"]["distance"] < 0.8 * runs["uncontrolled"]["distance"]
    assert runs["controlled"]["time"] < runs["uncontrolled"]["time"]
    # no pitching to speak of on a road that cannot lift the rear
    assert max(abs(r["pitch_rate"]).max() for r in results["worst"].values()) < 0.2


def test_it_runs_as_a_script(subprocess_env):
    # run from anywhere, it finds abs_controller beside it (its --help: no runs)
    proc = subprocess.run([sys.executable, str(EXAMPLES / "fmu_abs_controller.py"), "--help"],
                          cwd=ROOT / "docs", env=subprocess_env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "--output" in proc.stdout


def test_a_figure_path_that_cannot_be_written_is_refused_before_the_runs(subprocess_env,
                                                                         tmp_path):
    target = tmp_path / "no_such_folder" / "stops.png"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "fmu_abs_controller.py"),
                           "-o", str(target)], env=subprocess_env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.splitlines()[-1].endswith(f"no such directory {str(target.parent)!r}")
    assert proc.stdout == "" and not target.parent.exists()


def test_the_table(results):
    lines = example.table(results).splitlines()
    assert len(lines) == 2 + 2 * len(example.GRIPS)
    assert all(line.count("|") == 8 for line in lines)


@pytest.mark.slow  # matplotlib: seconds for the twelve panels
def test_the_figure(results, tmp_path):
    example.figure(results, tmp_path / "stops.png")
    assert (tmp_path / "stops.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
