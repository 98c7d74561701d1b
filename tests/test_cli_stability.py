"""`bikemodels stability`: outputs users script against, and errors that help."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bikemodels.cli import main

import published


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_benchmark_has_the_published_speeds(capsys):
    code, out, _ = run(capsys, "stability", "--format", "json", "--speeds", "0:10:1")
    assert code == 0
    data = json.loads(out)
    for key in ("weave_speed", "capsize_speed", "speeds", "eigenvalues", "matrices"):
        assert key in data
    assert data["weave_speed"] == pytest.approx(published.characteristic("weave_speed"), abs=1e-9)
    assert data["capsize_speed"] == pytest.approx(published.characteristic("capsize_speed"), abs=1e-9)
    assert data["speeds"] == [float(v) for v in range(11)]
    table2 = published.table2_eigenvalues()
    for v, row in zip(data["speeds"], data["eigenvalues"]):
        key = lambda z: (z.real, z.imag)  # noqa: E731
        got = sorted((complex(a, b) for a, b in row), key=key)
        want = sorted(table2[v], key=key)
        assert max(abs(a - b) for a, b in zip(got, want)) < 1e-10
    assert np.allclose(data["matrices"]["M"], published.matrix("M"), rtol=1e-12, atol=0)


def test_rear_crown_table_and_plot(capsys, tmp_path):
    plot = tmp_path / "eig.png"
    code, out, err = run(capsys, "stability", "--rear-crown", "0.3", "--plot", str(plot))
    assert code == 0
    assert "weave speed:" in out and "capsize speed:     none in range" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_csv_has_a_row_per_speed(capsys):
    code, out, _ = run(capsys, "stability", "--format", "csv", "--speeds", "1:3:0.5")
    lines = out.strip().splitlines()
    assert code == 0 and lines[0].startswith("speed,") and len(lines) == 1 + 5


@pytest.mark.parametrize("argv, needle", [
    (["stability", "--speeds", "10:0:1"], "--speeds"),
    (["stability", "--speeds", "a:b:c"], "--speeds"),
    (["stability", "--rear-crown", "-0.1"], "rcR"),
    (["stability", "--front-crown", "nan"], "rcF"),
    (["stability", "--params", "/nonexistent/bike.toml"], "bike.toml"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_unknown_option_exits_2_without_traceback(tmp_path, subprocess_env):
    proc = subprocess.run([sys.executable, "-m", "bikemodels.cli", "stability", "--bogus"],
                          capture_output=True, text=True, cwd=tmp_path, env=subprocess_env)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "--bogus" in proc.stderr


def test_parameter_file_is_used(capsys, tmp_path):
    """A file with a longer trail moves the weave speed: the file is really read."""
    source = Path(__file__).parent / "data" / "params" / "benchmark.toml"
    text = source.read_text().replace("c = 0.08", "c = 0.1")
    assert text != source.read_text()
    bike = tmp_path / "trail.toml"
    bike.write_text(text)
    _, out, _ = run(capsys, "stability", "--params", str(bike), "--format", "json")
    assert json.loads(out)["weave_speed"] != pytest.approx(published.characteristic("weave_speed"), abs=1e-3)
