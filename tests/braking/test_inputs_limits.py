"""Pressure inputs are bounded: each limit named in the error, refused before any run."""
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
