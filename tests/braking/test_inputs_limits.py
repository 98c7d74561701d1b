"""Pressure inputs are bounded: each limit named in the error, refused before any run."""
import subprocess
import sys

import pytest

from bikemodels.braking import inputs, trapezoid
from bikemodels.errors import FileFormatError, ParameterError

BAR = 1e5


@pytest.mark.parametrize("args, name, message", [
    ((700 * BAR, 1e9 * BAR, 1.0), "level", "MAX_PRESSURE"),
    ((700 * BAR, 100 * BAR, 1e9), "pressure", "MAX_DURATION"),
    ((1e12 * BAR, 100 * BAR, 1.0), "rate", "MAX_RATE"),
    ((700 * BAR, 100 * BAR, 1.0, 1e12 * BAR), "release", "MAX_RATE"),
])
def test_trapezoid_limits(args, name, message):
    with pytest.raises(ParameterError, match=message) as err:
        trapezoid(*args)
    assert err.value.parameter == name


def test_the_limits_themselves_are_accepted():
    series = trapezoid(inputs.MAX_RATE, inputs.MAX_PRESSURE, 1.0)
    assert series.front.max() == inputs.MAX_PRESSURE


def test_csv_pressure_above_the_limit(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("time [s],pressure [bar]\n0,0\n0.1,501\n")
    with pytest.raises(ParameterError, match="501 bar is above 500 bar"):
        inputs.pressure_input(str(path))


def test_special_files_are_not_regular_files():
    with pytest.raises(FileFormatError, match="not a regular file"):
        inputs.read_pressure_csv("/dev/zero")


@pytest.mark.parametrize("pressure", ["trapezoid:700,1e9,1", "trapezoid:700,100,1e9",
                                      "/dev/zero"])
def test_cli_refuses_quickly(tmp_path, subprocess_env, pressure):
    proc = subprocess.run([sys.executable, "-m", "bikemodels", "brake", "--speed", "20",
                           "--pressure", pressure, "--grip", "good"], cwd=tmp_path,
                          capture_output=True, text=True, env=subprocess_env, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


@pytest.mark.parametrize("option", ["--rider", "--frame"])
def test_rider_and_frame_files_must_be_regular(tmp_path, subprocess_env, option):
    # reading /dev/zero as a TOML file never ended before files.read_toml
    proc = subprocess.run([sys.executable, "-m", "bikemodels", "brake", "--speed", "20",
                           "--pressure", "trapezoid:700,100,1", "--grip", "good",
                           option, "/dev/zero"], cwd=tmp_path, capture_output=True,
                          text=True, env=subprocess_env, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert "not a regular file" in proc.stderr and len(proc.stderr.splitlines()) == 1
