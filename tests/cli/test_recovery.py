"""`bikemodels recovery`: the map on stdout in three formats, the figure, and
bad input as one line with exit 2 and nothing left behind.

Kept cheap: one or two speeds, 10 s horizons; speeds where the bicycle
falls soon, or (4.5 m/s) a roll kick whose basin falls bound."""
import json

import pytest

from tests.oracles import published


def test_csv_has_a_row_per_crown_and_speed(run_bikemodels):
    # 3 m/s: below the weave speed of both (4.29 m/s knife edges, Meijaard
    # 2007; 5.05 m/s with a 0.3 m rear crown): nothing recovers
    code, out, err = run_bikemodels("recovery", "--kick", "steer-rate", "--speeds", "3:3:1",
                                    "--rear-crown", "0,0.3", "--front-crown", "0.05",
                                    "--format", "csv", "--max-kick", "6", "--horizon", "10")
    assert code == 0, err
    lines = out.strip().splitlines()
    header = lines[0].split(",")
    assert header[:3] == ["rear_crown", "front_crown", "speed"] and len(lines) == 1 + 2
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    assert [(r["rear_crown"], r["front_crown"], r["linear_stable"]) for r in rows] == [
        ("0.0", "0.05", "False"), ("0.3", "0.05", "False")]
    assert all(float(r["recovered"]) <= 6e-3 for r in rows)  # the tolerance, 1/1000 of 6


def test_json_states_the_thresholds_and_the_table_names_them(run_bikemodels):
    code, out, err = run_bikemodels("recovery", "--kick", "roll", "--speeds", "4:4.5:0.5",
                                    "--format", "json", "--max-kick", "0.5", "--horizon", "10")
    assert code == 0, err
    data = json.loads(out)
    assert data["kick"] == "roll" and data["unit"] == "rad"
    assert set(data["thresholds"]) >= {"recovered_band_rad", "fall_roll_rad", "settle_window_s"}
    (low, high), = data["stable_ranges"][0]["ranges"]
    assert low == pytest.approx(published.characteristic("weave_speed"), abs=1e-6)
    assert high == 4.5  # the map's last speed
    assert data["rows"][0]["recovered"] == 0 and 0 < data["rows"][1]["recovered"] < 0.5
    code, out, _ = run_bikemodels("recovery", "--kick", "roll", "--speeds", "4.5:4.5:1",
                                  "--max-kick", "0.5", "--horizon", "10")
    assert code == 0 and "0.01 rad" in out and "1.4 rad" in out and "bisection" in out


def test_plot_is_written(run_bikemodels, tmp_path):
    plot = tmp_path / "map.png"
    code, _, err = run_bikemodels("recovery", "--kick", "roll", "--speeds", "3:3:1",
                                  "--rear-crown", "0,0.1", "--horizon", "10", "--plot", plot)
    assert code == 0, err
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "plot written" in err


BAD = [
    ("empty-speeds", ["--kick", "roll", "--speeds", "5:4:1"], "--speeds"),
    ("negative-speeds", ["--kick", "roll", "--speeds", "-1:1:1"], "--speeds"),
    ("negative-kick", ["--kick", "roll-rate", "--max-kick", "-1"], "--max-kick"),
    ("zero-kick", ["--kick", "roll-rate", "--max-kick", "0"], "--max-kick"),
    ("roll-past-fall", ["--kick", "roll", "--max-kick", "2"], "--max-kick"),
    ("unknown-kick", ["--kick", "yaw"], "--kick"),
    ("no-kick", [], "--kick"),
    ("rear-crown-negative", ["--kick", "roll", "--rear-crown", "0,-0.1"], "--rear-crown"),
    ("front-crown-huge", ["--kick", "roll", "--front-crown", "1e308"], "rcF"),
    ("crown-text", ["--kick", "roll", "--rear-crown", "0,wide"], "--rear-crown"),
    ("horizon-short", ["--kick", "roll", "--horizon", "1"], "--horizon"),
    ("workers-zero", ["--kick", "roll", "--workers", "0"], "--workers"),
    ("plot-format", ["--kick", "roll", "--plot", "map.xyz"], "unsupported figure format"),
    ("params-missing", ["--kick", "roll", "--params", "/nonexistent/bike.toml"], "bike.toml"),
]


@pytest.mark.parametrize("argv, needle", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_input_is_one_line_and_exit_2(run_bikemodels, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_bikemodels("recovery", "--speeds", "5:5:1", *argv) \
        if "--speeds" not in argv else run_bikemodels("recovery", *argv)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err, err
    assert lines[0].startswith("bikemodels recovery: error:") or "usage" not in lines[0]
    assert list(tmp_path.iterdir()) == []  # nothing left behind
