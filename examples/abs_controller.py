"""The Python side of abs_controller.c: its state as a ctypes structure, the
settings the tests and the bench use, the build, and the same controller
written in Python (to step the plant with ``step`` and compare, or around
the braking FMU: fmu_settings, fmu_speeds).

Used by tests/braking/test_plant_controller.py and bench/bench_braking.py, which load
it by path (the checkout is not on sys.path).
"""
import ctypes
import shutil
import subprocess
from pathlib import Path

SOURCE = Path(__file__).with_name("abs_controller.c")
BAR = 1e5


class AbsState(ctypes.Structure):
    """abs_state in abs_controller.c, field by field."""

    _fields_ = [("i_x", ctypes.c_int), ("i_pitch", ctypes.c_int), ("i_theta_F", ctypes.c_int),
                ("R0", ctypes.c_double), ("dt", ctypes.c_double), ("rise", ctypes.c_double),
                ("fall", ctypes.c_double), ("p_max", ctypes.c_double),
                ("slip_apply", ctypes.c_double), ("slip_release", ctypes.c_double),
                ("v_stop", ctypes.c_double), ("p", ctypes.c_double),
                ("releasing", ctypes.c_int)]


def settings(model, dt):
    """700 bar/s up below 6 % front slip, down above 12 %, at most 100 bar;
    stop below 0.5 m/s; the pressure starts at 0."""
    return AbsState(model.index("x"), model.index("pitch"), model.index("theta_F"),
                    model.parameters.values["R0"], dt, 700 * BAR, 700 * BAR, 100 * BAR,
                    0.06, 0.12, 0.5, 0.0, 0)


def build(directory, prototype):
    """Compile abs_controller.c into ``directory``: abs_control as a ctypes
    function of ``prototype`` (the model's CONTROLLER)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise RuntimeError("no C compiler (cc or gcc) on PATH; the build needs one")
    library = Path(directory) / "abs_controller.so"
    subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(library), str(SOURCE)], check=True)
    return prototype(("abs_control", ctypes.CDLL(str(library))))


def python_control(s, u):
    """abs_control, line by line: the front pressure for the next step, or
    None to stop (s: an AbsState, updated; u: the full speeds)."""
    v = u[s.i_x]
    if v < s.v_stop:
        return None
    slip = (v - (u[s.i_pitch] + u[s.i_theta_F]) * s.R0) / v
    if slip > s.slip_release:
        s.releasing = 1
    elif slip < s.slip_apply:
        s.releasing = 0
    if s.releasing:
        s.p -= s.fall * s.dt
    elif slip < s.slip_apply:
        s.p += s.rise * s.dt
    s.p = min(max(s.p, 0.0), s.p_max)
    return s.p


def fmu_settings(model, dt):
    """settings for python_control around the braking FMU. The FMU gives the
    front wheel's circumferential speed omega_F R0 (front_wheel_speed), not
    its angular speeds: with R0 = 1 here and that speed where fmu_speeds puts
    it, the controller's wheel speed (u[pitch] + u[theta_F]) R0 is the FMU's
    front_wheel_speed unchanged, the slip the C loop's bit for bit."""
    s = settings(model, dt)
    s.R0 = 1.0
    return s


def fmu_speeds(model, vehicle_speed, front_wheel_speed):
    """The speeds python_control reads (with fmu_settings), from the FMU's
    outputs: the speed along the road at x, the wheel's at pitch."""
    u = [0.0] * model.n
    u[model.index("x")] = vehicle_speed
    u[model.index("pitch")] = front_wheel_speed
    return u
