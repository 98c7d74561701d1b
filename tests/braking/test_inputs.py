"""Bad input to the braking model: one clear error naming what was wrong."""
import math

import numpy as np
import pytest

from bikemodels.braking import (Manoeuvre, assemble, load_frame, parse_trapezoid, read_pressure_csv,
                                rider, trapezoid)
from bikemodels.braking.parameters import DATA
from bikemodels.errors import BikemodelsError, FileFormatError, ParameterError


def test_unknown_rider():
    with pytest.raises(ParameterError, match="unknown rider 'nobody'"):
        rider("nobody")


def test_negative_pressure():
    with pytest.raises(ParameterError, match="must not be negative"):
        trapezoid(100e5, -10e5, 0.5)
    with pytest.raises(ParameterError, match="rate"):
        parse_trapezoid("-100,80,0.5")
    with pytest.raises(ParameterError, match="RATE,LEVEL,HOLD"):
        parse_trapezoid("100,80")


def _csv(tmp_path, text):
    path = tmp_path / "p.csv"
    path.write_text(text)
    return path


def test_csv_reads_bar_and_pascal(tmp_path):
    a = read_pressure_csv(_csv(tmp_path, "time [s],pressure [bar]\n0,0\n0.1,50\n0.5,50\n"))
    b = read_pressure_csv(_csv(tmp_path, "time [ms],pressure [Pa]\n0,0\n100,5e6\n500,5e6\n"))
    assert np.allclose(a.time, b.time) and np.allclose(a.front, b.front)
    assert a.at(0.05) == (2.5e6, 0.0)


def test_csv_missing_column(tmp_path):
    with pytest.raises(FileFormatError, match=r"p.csv:1: missing column pressure \[bar\]"):
        read_pressure_csv(_csv(tmp_path, "time [s]\n0\n1\n"))


def test_csv_unknown_unit(tmp_path):
    with pytest.raises(FileFormatError, match=r"p.csv:1: unknown pressure unit \[atm\]"):
        read_pressure_csv(_csv(tmp_path, "time [s],pressure [atm]\n0,0\n1,1\n"))


def test_csv_header_without_unit(tmp_path):
    with pytest.raises(FileFormatError, match="must read 'name \\[unit\\]'"):
        read_pressure_csv(_csv(tmp_path, "time,pressure\n0,0\n1,1\n"))


def test_csv_non_monotonic_time(tmp_path):
    with pytest.raises(FileFormatError, match="p.csv:4: time is not strictly increasing"):
        read_pressure_csv(_csv(tmp_path, "time [s],pressure [bar]\n0,0\n0.2,10\n0.1,20\n"))


def test_csv_negative_pressure_and_bad_number(tmp_path):
    with pytest.raises(FileFormatError, match="p.csv:3: negative pressure"):
        read_pressure_csv(_csv(tmp_path, "time [s],pressure [bar]\n0,0\n0.2,-1\n"))
    with pytest.raises(FileFormatError, match="p.csv:3: not a number"):
        read_pressure_csv(_csv(tmp_path, "time [s],pressure [bar]\n0,0\n0.2,abc\n"))


def test_unreachable_pedal():
    tall_saddle = rider("female_p5").with_(saddle_height=0.95)
    with pytest.raises(ParameterError, match="pedal unreachable for female_p5"):
        assemble(tall_saddle)


def test_unreachable_handlebar(tmp_path):
    text = (DATA / "frame_61.toml").read_text().replace("H_x = 0.82 ", "H_x = 1.60 ")
    path = tmp_path / "long.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match="handlebar.*unreachable for test_rider"):
        assemble("test_rider", frame=load_frame(path), fit_frame_size=False)


def test_frame_file_errors_name_file_line_and_key(tmp_path):
    text = (DATA / "frame_61.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(text.replace("k_fork = 25000.0", "k_fork = -25000.0"))
    with pytest.raises(FileFormatError, match=r"bad.toml:\d+ \(key 'k_fork'\): must be positive"):
        load_frame(path)
    path.write_text(text.replace("k_fork = 25000.0", "k_forks = 25000.0"))
    with pytest.raises(FileFormatError, match="unknown key"):
        load_frame(path)


def test_manoeuvre_checks_speed():
    with pytest.raises(ParameterError, match="speed"):
        Manoeuvre(-1.0, trapezoid(1e7, 1e6, 0.1))
    with pytest.raises(ParameterError, match="speed"):
        Manoeuvre(math.nan, trapezoid(1e7, 1e6, 0.1))


def test_unknown_grip():
    with pytest.raises(ParameterError, match="unknown grip 'ice'"):
        assemble("test_rider", grip="ice")


def test_errors_are_bikemodels_errors():
    assert issubclass(FileFormatError, BikemodelsError)


def test_rider_file(tmp_path):
    from bikemodels.braking import load_rider
    path = tmp_path / "me.toml"
    path.write_text('[rider]\nname = "me"\nsex = "female"\nstature = 1.70\nmass = 60.0\n'
                    'inseam = 0.80\nframe_size = 0.53\nelbow_flexion_deg = 30\n')
    me = load_rider(path)
    assert me.name == "me" and me.elbow_flexion == pytest.approx(math.radians(30))
    params = assemble(me)
    assert params.frame.frame_size == 0.53
    path.write_text('[rider]\nsex = "female"\nstature = 1.70\nmass = 60.0\ninseam = 0.80\n'
                    'frame_size = 0.53\nweight = 3\n')
    with pytest.raises(FileFormatError, match="unknown rider keys \\['weight'\\]"):
        load_rider(path)
