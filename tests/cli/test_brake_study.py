"""`bikemodels brake-study`: each row is `bikemodels brake` with the same inputs;
the formats; a failing run is its own row (exit 1); bad input is one line, exit 2, nothing written."""
import json

import pytest

RIDER_WITHOUT_REACH = """\
[rider]
name = "short_legs_high_inseam"
sex = "male"
stature = 1.0
mass = 40.0
inseam = 1.2
frame_size = 0.61
"""


@pytest.fixture(scope="module")
def eight_runs():
    """Two riders x two grips x two rise rates at 20 km/h, as JSON rows."""
    from bikemodels.cli import main
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["brake-study", "--riders", "female_p5,male_p95", "--grips", "worst,good",
                     "--speeds", "20", "--pressure", "trapezoid:300..1500/2,100,1.0",
                     "--format", "json", "--quiet"])
    assert code == 0
    return json.loads(out.getvalue())["rows"]


def test_each_row_equals_bikemodels_brake_with_the_same_inputs(eight_runs, run_bikemodels):
    assert len(eight_runs) == 8
    for row in eight_runs[::3]:  # a few rows, both riders, both grips
        done = run_bikemodels("brake", "--rider", row["rider"], "--grip", row["grip"],
                              "--speed", row["speed_kmh"], "--pressure", row["pressure"],
                              "--format", "json")
        assert done.returncode == 0, done.stderr
        ref = json.loads(done.stdout)
        for name, event in ref["events"].items():
            ours = row[f"{name}_time"]
            assert (ours is None) if event is None else ours == pytest.approx(event["time"],
                                                                              rel=1e-12)
        for key in ("stopping_distance", "final_speed", "peak_deceleration", "peak_pitch_rate",
                    "peak_rear_lift_height"):
            assert row[key] == pytest.approx(ref["summary"][key], rel=1e-12, abs=1e-15), key


def test_outcomes_follow_their_definitions(eight_runs):
    """Nose-over: the nose-over event, after the rear lifted; front lock-up:
    the wheel locked and the rear stayed within 1 mm of the road."""
    from bikemodels.braking.manoeuvre import LIFT_CLEARANCE

    seen = set()
    for row in eight_runs:
        seen.add(row["outcome"])
        if row["outcome"] == "nose-over":
            assert row["ended_by"] == "nose_over"
            assert row["rear_liftoff_time"] < row["nose_over_time"]
        if row["outcome"] == "front lock-up":
            assert row["front_lockup_time"] is not None and row["rear_liftoff_time"] is None
            assert row["peak_rear_lift_height"] < LIFT_CLEARANCE
    # the paper's two failures of the grips: lock-up on wet, lift-off on dry
    assert {"nose-over", "front lock-up"} <= seen


def test_a_run_that_fails_is_its_row_and_the_others_are_kept(tmp_path, run_bikemodels):
    rider = tmp_path / "odd.toml"
    rider.write_text(RIDER_WITHOUT_REACH)
    out = tmp_path / "study.csv"
    done = run_bikemodels("brake-study", "--riders", f"female_p50,{rider}", "--grips", "good",
                          "--speeds", "15", "--pressure", "trapezoid:300,60,0.5",
                          "--format", "csv", "-o", out, "--quiet")
    assert done.returncode == 1
    assert "1 of 2 runs failed" in done.stderr and "pedal unreachable" in done.stderr
    import pandas as pd
    table = pd.read_csv(out, keep_default_na=False)
    assert list(table["rider"]) == ["female_p50", "short_legs_high_inseam"]
    assert table["error"][0] == "" and "pedal unreachable" in table["error"][1]
    assert float(table["stopping_distance"][0]) > 0


def test_sampled_riders_who_cannot_sit_are_drawn_again_and_counted(capsys):
    """Seed 26 first draws a rider who cannot reach the pedals
    (tests/braking/test_study.py): no failed row, the redraw on stderr."""
    from bikemodels.cli import main

    code = main(["brake-study", "--riders", "sample:12:26", "--grips", "worst", "--speeds", "15",
                 "--pressure", "trapezoid:300,60,0.5", "--format", "csv", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0
    assert "sampled rider(s) could not sit on the bike" in captured.err
    assert "failed" not in captured.err and len(captured.out.splitlines()) == 13


def test_table_and_parquet(tmp_path, run_bikemodels):
    args = ["brake-study", "--riders", "female_p50", "--grips", "good", "--speeds", "15",
            "--pressure", "trapezoid:300,60,0.5", "--quiet"]
    done = run_bikemodels(*args)
    assert done.returncode == 0 and done.stdout.split()[:3] == ["rider", "frame_size", "grip"]
    target = tmp_path / "study.parquet"
    done = run_bikemodels(*args, "--format", "parquet", "-o", target)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        assert done.returncode == 2 and "pip install 'bikemodels[parquet]'" in done.stderr
        assert not target.exists()
        return
    import pandas as pd
    assert done.returncode == 0
    assert list(pd.read_parquet(target)["rider"]) == ["female_p50"]


def test_plots_the_envelope_of_named_riders_and_the_fraction_of_sampled_ones(tmp_path,
                                                                               run_bikemodels):
    for riders, n, name in (("female_p50", 1, "envelope.png"), ("sample:2:3", 2, "fraction.png")):
        target = tmp_path / name
        done = run_bikemodels("brake-study", "--riders", riders, "--grips", "good,worst",
                              "--speeds", "15", "--pressure", "trapezoid:300..900/2,60,0.5",
                              "--format", "csv", "--plot", target, "--quiet")
        assert done.returncode == 0, done.stderr
        assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(done.stdout.splitlines()) == 1 + 4 * n  # header, 2 grips x 2 rates each


GOOD = {"--riders": "female_p50", "--grips": "good", "--speeds": "15",
        "--pressure": "trapezoid:300,60,0.5"}


@pytest.mark.parametrize("change, message", [
    ({"--riders": "nobody"}, "unknown rider 'nobody'"),
    ({"--riders": "sample:-3"}, "sample size must be an integer"),
    ({"--riders": "sample:3:x"}, "whole numbers"),
    ({"--grips": "icy,good"}, "unknown grip 'icy'"),
    ({"--frames": "no_such_frame.toml"}, "no_such_frame.toml: no such file"),
    ({"--speeds": ""}, "empty entry"),
    ({"--speeds": "15,"}, "empty entry"),
    ({"--speeds": "0"}, "speeds"),
    ({"--pressure": ""}, "no pressure input"),
    ({"--pressure": "trapezoid:300..1500,100,1.0"}, "LO..HI/N"),
    ({"--pressure": "trapezoid:300..1500/x,100,1.0"}, "LO..HI/N"),
    ({"--pressure": "trapezoid:300..1500/13,100"}, "RATE,LEVEL,HOLD"),
    ({"--riders": "sample:300000", "--grips": "all"}, "1,200,000 runs"),
    ({"--scheduler": "127.0.0.1:abc"}, "cannot connect"),
    ({"--workers": "0"}, "--workers must be an integer from 1"),
    ({"--format": "parquet", "-o": None}, "-o FILE"),
    ({"-o": "no_such_dir/out.csv"}, "no_such_dir"),
    ({"--plot": "fig.png"}, "two rise rates"),
    ({"--plot": "fig.txt", "--pressure": "trapezoid:300..600/2,60,0.5"}, "figure format"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(change, message, tmp_path,
                                                          run_bikemodels, monkeypatch):
    monkeypatch.chdir(tmp_path)
    options = {**GOOD, "-o": "out.csv", **change}
    argv = [x for item in options.items() if item[1] is not None for x in item]
    done = run_bikemodels("brake-study", *argv, "--quiet")
    assert done.returncode == 2, done.stderr
    assert done.stdout == "" and done.stderr.count("\n") == 1
    assert message in done.stderr
    assert list(tmp_path.iterdir()) == []  # no output, no temporary file
