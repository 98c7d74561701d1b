"""``bikemodels brake --tyre-front FILE.tir --tyre-rear FILE.tir``: any
MF-Tyre property file (MF 5.2 or 6.x), each wheel its own, and one clear
line with exit code 2 for a file that is no tyre (in process,
``run_bikemodels``)."""
import json

import pytest

from bikemodels.braking import assemble
from bikemodels.tyre import BICYCLE_TYRE_PATH
from tests.paths import TIR_DIR

RUN = ("--speed", "20", "--pressure", "trapezoid:700,100,0.3", "--grip", "worst",
       "--format", "json")


def _with(text, key, value):
    lines = [f"{key} = {value}" if line.split("=")[0].strip() == key else line
             for line in text.splitlines()]
    assert lines != text.splitlines(), key
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def tyre_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("brake_tyres")
    text = BICYCLE_TYRE_PATH.read_text()
    mf61 = (TIR_DIR / "briann92_mf61_example.tir").read_text()
    files = {"copy": text, "sticky": _with(text, "PDX1", "1.30"),  # shipped: 1.187216
             "garbage": "\x00\x01 not a tyre\n",
             "nopdx1": "\n".join(line for line in text.splitlines()
                                 if line.split("=")[0].strip() != "PDX1") + "\n",
             "pushing": _with(text, "PDX1", "-2"),
             "lmuv": mf61.replace("[SCALING_COEFFICIENTS]\n",  # line 43: LMUV on 44
                                  "[SCALING_COEFFICIENTS]\nLMUV = 0.3\n")}
    paths = {}
    for name, content in files.items():
        paths[name] = folder / f"{name}.tir"
        paths[name].write_text(content)
    return paths


@pytest.fixture
def brake(run_bikemodels):
    def run(*args):
        out = run_bikemodels("brake", *RUN, *args)
        return out, (json.loads(out.stdout) if out.returncode == 0 else None)
    return run


def test_a_copy_of_the_shipped_tyre_gives_the_same_run(brake, tyre_files):
    _, shipped = brake()
    _, copied = brake("--tyre-front", tyre_files["copy"], "--tyre-rear", tyre_files["copy"])
    assert copied["events"] == shipped["events"]
    assert copied["summary"] == shipped["summary"]


def test_a_stickier_tyre_brakes_harder_and_locks_later(brake, tyre_files):
    _, shipped = brake()
    sticky = tyre_files["sticky"]
    _, grippy = brake("--tyre-front", sticky, "--tyre-rear", sticky)
    # PDX1 + 9.5 %: the front wheel carries more brake torque before it locks
    assert grippy["events"]["front_lockup"]["time"] > shipped["events"]["front_lockup"]["time"]
    assert grippy["summary"]["peak_deceleration"] > 1.05 * shipped["summary"]["peak_deceleration"]


def test_the_api_takes_the_same_files(tyre_files):
    sticky = tyre_files["sticky"]
    values = assemble("test_rider", grip="worst", tyre_front=sticky, tyre_rear=sticky).values
    assert values["PDX1_F"] == values["PDX1_R"] == 1.30
    shipped = assemble("test_rider", grip="worst").values
    assert shipped["PDX1_F"] == shipped["PDX1_R"] == 1.187216


def test_each_wheel_takes_its_own_file(tyre_files):
    values = assemble("test_rider", grip="worst", tyre_front=tyre_files["sticky"]).values
    assert values["PDX1_F"] == 1.30 and values["PDX1_R"] == 1.187216


@pytest.mark.parametrize("name", ["chrono_mf_185_80R14.tir", "briann92_mf61_example.tir"])
def test_car_tyre_files_with_shifts_and_mf61_run(brake, name):
    # a car tyre with load-dependent curvature and relaxation (PEX3, PTX2,
    # ...) and an MF 6.1 file: the compiled tyre carries every term
    out, run = brake("--tyre-front", TIR_DIR / name)
    assert out.returncode == 0, out.stderr
    assert run["summary"]["peak_deceleration"] > 0


@pytest.mark.parametrize("front, rear, message", [
    ("garbage", "garbage", "garbage.tir:1: content before the first [SECTION] header"),
    ("nothere", "nothere", "nothere.tir: no such file"),
    ("garbage", None, "garbage.tir:1: content before the first [SECTION] header"),
    (None, "nopdx1", "parameter 'PDX1': missing from"),
    ("pushing", None, "peak friction PDX1 must be positive (in "),
    ("lmuv", None, "lmuv.tir:44 (key 'LMUV'): friction that falls with slip speed"),
])
def test_bad_tyre_files_exit_2_with_one_line(brake, tyre_files, tmp_path, front, rear, message):
    def path(name):
        return tyre_files.get(name, tmp_path / f"{name}.tir")

    args = ((["--tyre-front", path(front)] if front else [])
            + (["--tyre-rear", path(rear)] if rear else []))
    out, _ = brake(*args)
    assert out.returncode == 2 and out.stdout == ""
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
