"""Any valid pressure CSV runs: times that are not exact decimals near a
breakpoint, or that do not start at 0, give the run of the exact series.

The times are shifted by t - t[0] and land a few units of roundoff off the
sample grid; CVODE restarts at each breakpoint and could not step to a
sample 1e-16 s past it ("the step size fell below the resolution of the
time") until the plan moved such samples onto the breakpoint."""
import numpy as np
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, read_pressure_csv, run
from bikemodels.braking.inputs import PressureSeries

KMH = 1 / 3.6
CLEAN = "time [s],pressure [bar]\n0,0\n0.1,40\n0.4,40\n0.5,0\n"


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="good")


@pytest.fixture(scope="module")
def reference(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("clean") / "clean.csv"
    path.write_text(CLEAN)
    return run(model, Manoeuvre(20 * KMH, read_pressure_csv(path), free_roll=0.1))


@pytest.mark.parametrize("text", [
    # non-decimal times, as a logger writes them
    "time [s],pressure [bar]\n0,0\n0.1,40\n0.4000000000000004,40\n0.5,0\n",
    "time [s],pressure [bar]\n0,0\n0.10000000000000003,40\n0.39999999999999997,40\n0.5,0\n",
    # offset times: the first row is the start of braking
    "time [s],pressure [bar]\n0.3,0\n0.4,40\n0.7,40\n0.8,0\n",
    "time [s],pressure [bar]\n1.1,0\n1.2000000000000002,40\n1.5000000000000004,40\n1.6,0\n",
    "time [ms],pressure [bar]\n12345.6,0\n12445.6,40\n12745.6,40\n12845.6,0\n",
])
def test_roundoff_in_the_times_gives_the_exact_series_run(model, reference, tmp_path, text):
    path = tmp_path / "p.csv"
    path.write_text(text)
    res = run(model, Manoeuvre(20 * KMH, read_pressure_csv(path), free_roll=0.1))
    assert res.stats["ended_by"] == reference.stats["ended_by"]
    assert len(res.signals) == len(reference.signals)
    for key in ("stopping_distance", "final_speed", "peak_deceleration"):
        assert res.summary[key] == pytest.approx(reference.summary[key], rel=1e-6, abs=1e-9), key


def test_a_sample_on_a_breakpoint_is_not_moved():
    """Only samples within manoeuvre.TIME_SNAP of a breakpoint move."""
    from bikemodels.braking.manoeuvre import TIME_SNAP, _snap_to_breakpoints
    breaks = np.array([-0.1, 0.0, 0.4000000000000004, 0.5])
    samples = np.array([-0.1, 0.3999, 0.4000000000000005, 0.4 + 10 * TIME_SNAP, 0.5])
    snapped = _snap_to_breakpoints(samples, breaks)
    assert snapped.tolist() == [-0.1, 0.3999, 0.4000000000000004, 0.4 + 10 * TIME_SNAP, 0.5]


@pytest.mark.parametrize("times, message", [
    ([0.0, 1e-300, 0.1], "apart; at least"),
    ([-0.1, 0.0, 0.1], "starts at -0.1 s"),
])
def test_series_times_that_cannot_be_integrated_are_refused(times, message):
    with pytest.raises(ValueError, match=message):
        PressureSeries(np.array(times), np.zeros(3))


def test_csv_ramp_faster_than_the_trapezoid_limit_names_the_line(tmp_path):
    from bikemodels.errors import FileFormatError
    path = tmp_path / "p.csv"
    path.write_text("time [s],pressure [bar]\n0,0\n0.1,0\n0.1000001,80\n0.5,80\n")
    with pytest.raises(FileFormatError, match=r"p.csv:4: .*MAX_RATE"):
        read_pressure_csv(path)
