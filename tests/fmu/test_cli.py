"""``bikemodels export-fmu``: the FMU written from the command line, and bad input
as one line on stderr, exit code 2 and no file left (run away from the checkout)."""
import os
import subprocess
import sys
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from bikemodels.fmu import export
from bikemodels.whipple import Whipple
from tests.fmu.slaves import Slave


def _export(tmp_path, env, *args):
    return subprocess.run([sys.executable, "-m", "bikemodels", "export-fmu", *args],
                          cwd=tmp_path, capture_output=True, text=True, env=env)


def test_braking_fmu_from_the_command_line(tmp_path, subprocess_env):
    out = _export(tmp_path, subprocess_env, "braking", "--grip", "worst", "--speed", "15",
                  "--fmi", "2", "-o", "plant.fmu")
    assert out.returncode == 0, out.stderr
    assert out.stdout == "plant.fmu: FMI 2.0 co-simulation FMU (braking)\n" and not out.stderr
    path = tmp_path / "plant.fmu"
    assert validate_fmu(str(path)) == []
    fmu = Slave(fmpy.extract(str(path), str(tmp_path / "unzipped")))
    assert fmu.version == 2
    assert fmu.get("vehicle_speed")["vehicle_speed"] == pytest.approx(15 / 3.6, rel=1e-9)
    fmu.fmu.freeInstance()
    assert sorted(os.listdir(tmp_path)) == ["plant.fmu", "unzipped"]


def test_the_sensor_settings_from_a_file_are_the_fmus_start_values(tmp_path, subprocess_env):
    (tmp_path / "sensors.toml").write_text("[sensors]\nteeth = 24\nsample_rate = 100\n"
                                           "accel_noise = 0.3\nseed = 5\n")
    out = _export(tmp_path, subprocess_env, "braking", "--sensors", "sensors.toml", "-o",
                  "plant.fmu")
    assert out.returncode == 0, out.stderr
    fmu = Slave(fmpy.extract(str(tmp_path / "plant.fmu"), str(tmp_path / "unzipped")))
    got = fmu.get("teeth", "sample_rate", "accel_noise", "seed", "gyro_noise")
    assert got == {"teeth": 24, "sample_rate": 100.0, "accel_noise": 0.3, "seed": 5,
                   "gyro_noise": 0.0}
    fmu.fmu.freeInstance()


def test_whipple_fmu_from_the_command_line(tmp_path, subprocess_env):
    out = _export(tmp_path, subprocess_env, "whipple", "--rear-crown", "0.3", "--speed", "4",
                  "-o", "bike.fmu")
    assert out.returncode == 0, out.stderr
    fmu = Slave(fmpy.extract(str(tmp_path / "bike.fmu"), str(tmp_path / "unzipped")))
    assert fmu.version == 3
    rR = Whipple().parameters.rR
    got = fmu.get("rcR", "rcF", "u_theta_R")
    assert got == {"rcR": 0.3, "rcF": 0.0, "u_theta_R": -4 / rR}
    fmu.fmu.freeInstance()


@pytest.mark.parametrize("args, message", [
    (["bogus", "-o", "x.fmu"], "invalid choice: 'bogus'"),
    (["whipple", "--grip", "good", "-o", "x.fmu"], "--grip does not apply to the whipple"),
    (["whipple", "--rider", "male_p5", "-o", "x.fmu"], "--rider does not apply"),
    (["braking", "--rear-crown", "0.3", "-o", "x.fmu"], "--rear-crown does not apply to the "
                                                        "braking model (whipple only)"),
    (["braking", "--params", "bike.toml", "-o", "x.fmu"], "--params does not apply"),
    (["braking", "-o", "missing/x.fmu"], "no directory missing"),
    (["whipple", "-o", "."], "is a directory"),
    (["braking"], "required: -o"),
    (["braking", "--speed", "0", "-o", "x.fmu"], "(0, 72] km/h"),
    (["whipple", "--speed", "nan", "-o", "x.fmu"], "--speed"),
    (["whipple", "--fmi", "4", "-o", "x.fmu"], "invalid choice: 4"),
    (["braking", "--grip", "icy", "-o", "x.fmu"], "unknown grip 'icy'"),
    (["braking", "--rider", "nobody", "-o", "x.fmu"], "unknown rider"),
    (["whipple", "--params", "nofile.toml", "-o", "x.fmu"], "nofile.toml"),
    (["whipple", "--sensors", "s.toml", "-o", "x.fmu"], "--sensors does not apply"),
    (["braking", "--sensors", "nosensors.toml", "-o", "x.fmu"], "nosensors.toml"),
])
def test_bad_input_is_one_line_exit_2_and_no_file(tmp_path, subprocess_env, args, message):
    out = _export(tmp_path, subprocess_env, *args)
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("bikemodels export-fmu: error: "), out.stderr
    assert message in lines[0]
    assert os.listdir(tmp_path) == []


def test_a_failed_write_leaves_no_file_and_keeps_an_older_one(tmp_path, monkeypatch):
    bike = Whipple()
    target = bike.export_fmu(tmp_path / "bike.fmu", fmi_version=2)
    older = target.read_bytes()
    calls = []

    def failing(self, info, data, *args, **kwargs):
        calls.append(info)
        if len(calls) == 3:
            raise OSError("disk full")
        return original(self, info, data, *args, **kwargs)

    original = zipfile.ZipFile.writestr
    monkeypatch.setattr(zipfile.ZipFile, "writestr", failing)
    with pytest.raises(OSError, match="disk full"):
        bike.export_fmu(target, fmi_version=3)
    assert os.listdir(tmp_path) == ["bike.fmu"] and target.read_bytes() == older


def test_the_same_export_gives_the_same_file(tmp_path):
    bike = Whipple().with_crowns(front=0.1)
    a = bike.export_fmu(tmp_path / "a.fmu").read_bytes()
    b = bike.export_fmu(tmp_path / "b.fmu").read_bytes()
    c = bike.export_fmu(tmp_path / "c.fmu", speed=4.0).read_bytes()
    assert a == b != c


def test_the_python_api_refuses_a_bad_version_or_path_before_computing(tmp_path):
    bike = Whipple()
    with pytest.raises(ValueError, match="fmi_version.*must be 3 or 2"):
        bike.export_fmu(tmp_path / "x.fmu", fmi_version=1)
    with pytest.raises(ValueError, match="no directory"):
        bike.export_fmu(tmp_path / "no" / "x.fmu")
    with pytest.raises(ValueError, match="is a directory"):
        export.check_target(tmp_path)
    assert os.listdir(tmp_path) == []
