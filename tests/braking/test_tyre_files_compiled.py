"""Each wheel's compiled Magic Formula against the tyre library's, for any
MF-Tyre file: the braking model's generated C (codegen/braking_ebike.py)
and bikemodels.tyre.MagicFormula (Pacejka 2012 eqs. 4.E1-4.E18, checked
there against MFeval) are two codes of the same equations.

Front and rear get different files (a car tyre with every shift and load
term, an MF 6.1 file at a pressure off its nominal one, a truck tyre, the
shipped 47-622), so a mixed-up wheel or a dropped term shows: Fx at the
tyre's own load over slip, and the transient slip's rate, which carries
the relaxation length (PTX1..3 in MF 5.2, Kxk / Cx in MF 6.x).
"""
import math
import warnings

import numpy as np
import pytest

from bikemodels.braking import BrakingModel, assemble
from bikemodels.tyre import BICYCLE_TYRE_PATH, MagicFormula, TyreFileWarning, read_tir
from tests.paths import TIR_DIR

CAR = TIR_DIR / "chrono_mf_185_80R14.tir"  # MF 5.2, PEX3, PEX4, PHX, PVX, PTX2, PTX3 set
MF61 = TIR_DIR / "briann92_mf61_example.tir"  # no pressure terms, no carcass stiffness
TRUCK = TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"  # no FITTYP, no relaxation data
SLIPS = np.linspace(-1.0, 0.25, 11)
SINK = (0.004, 0.012, 0.025)  # the bike pressed down [m]: loads of ~0.3 to 3 kN per tyre


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The test files by name; "mf61p": the MF 6.1 file at 1.3 x its nominal
    pressure with pressure terms and a longitudinal carcass stiffness."""
    text = MF61.read_text()
    for key, value in (("PPX1", -0.3), ("PPX2", 0.1), ("PPX3", -0.15), ("PPX4", 0.2)):
        text = "\n".join(f"{key} = {value}" if line.split("=")[0].strip() == key else line
                         for line in text.splitlines())
    text = text.replace("[OPERATING_CONDITIONS]\n", "[OPERATING_CONDITIONS]\nINFLPRES = 130000\n")
    text = text.replace("[STRUCTURAL]\n", "[STRUCTURAL]\nLONGITUDINAL_STIFFNESS = 3.5e5\n"
                        "PCFX1 = 0.2\nPCFX2 = 0.05\nPCFX3 = 0.1\n")
    pressured = tmp_path_factory.mktemp("tir") / "mf61_pressured.tir"
    pressured.write_text(text + "\n")
    return {"car": CAR, "mf61": MF61, "truck": TRUCK, "bicycle": BICYCLE_TYRE_PATH,
            "mf61p": pressured}


def _library_tyre(path, params, wheel):
    """The file's MagicFormula with the model's grip scaling and radius."""
    v = params.tyre(wheel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TyreFileWarning)  # a file lacking keys: defaults
        mf = MagicFormula(read_tir(path))
    return mf.with_coefficients(LMUX=v["LMUX"], LKX=v["LKX"], LEX=v["LEX"], LCX=v["LCX"],
                                UNLOADED_RADIUS=params.values["R0"])


def _model(front, rear):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TyreFileWarning)
        params = assemble("test_rider", grip="good", tyre_front=front, tyre_rear=rear)
    return BrakingModel(params)


def _tyre_states(model):
    """(q, u, tyres rows, slip states) over loads and slips, rolling at 5 m/s."""
    eq = model.static_equilibrium()
    i = model.index
    for sink in SINK:
        q = eq.q.copy()
        q[i("z")] -= sink
        u = np.zeros(model.n)
        u[i("x")] = 5.0
        u[i("theta_R")] = u[i("theta_F")] = 5.0 / model.parameters.values["R0"]
        for k_rear, k_front in zip(SLIPS, SLIPS[::-1]):
            x = np.array([k_rear, k_front])
            tyres = model.native.evaluate("tyres", q=q, u=u, x=x, p=model.p).reshape(2, 7)
            yield q, u, x, tyres


@pytest.mark.parametrize("front, rear", [("car", "mf61"), ("mf61p", "truck"), ("bicycle", "car")])
def test_each_wheels_compiled_fx_is_its_files_magic_formula(files, front, rear):
    front, rear = files[front], files[rear]
    model = _model(front, rear)
    tyres = {"front": (_library_tyre(front, model.parameters, "front"), 1),
             "rear": (_library_tyre(rear, model.parameters, "rear"), 0)}
    checked = 0
    for _, _, x, rows in _tyre_states(model):
        for wheel, (mf, row) in tyres.items():
            fz, fx = rows[row, 0], rows[row, 1]
            assert fz > 100.0  # in contact, loaded
            expected = float(mf.fx0(x[row], fz))
            assert fx == pytest.approx(expected, rel=1e-12, abs=1e-9), (wheel, x[row], fz)
            checked += 1
    assert checked == 2 * len(SINK) * len(SLIPS)


@pytest.mark.parametrize("front, rear", [("car", "mf61p"), ("mf61p", "car")])
def test_each_wheels_relaxation_is_its_files(files, front, rear):
    # d kappa'/dt = (-Vsx - V kappa') / hypot(sigma(Fz) r, sigma_min), the
    # secant ratio r = ((Fx0 - SVx)(k + SHx) + Kxk eps^2) / (Kxk ((k + SHx)^2 + eps^2))
    # (codegen/braking_ebike.py), sigma(Fz) the library's relaxation length
    front, rear = files[front], files[rear]
    model = _model(front, rear)
    v = model.parameters.values
    tyres = {"front": (_library_tyre(front, model.parameters, "front"), 1),
             "rear": (_library_tyre(rear, model.parameters, "rear"), 0)}
    for q, u, x, rows in _tyre_states(model):
        rates = model.native.evaluate("eom", q=q, u=u, x=x, p=model.p)[-2:]  # no brake
        for wheel, (mf, row) in tyres.items():
            fz, vx, vsx, k = rows[row, 0], rows[row, 4], rows[row, 5], x[row]
            t = mf.terms(k, fz)
            s = k + float(t.shx)
            eps = 1e-4
            secant = (((float(t.fx0) - float(t.svx)) * s + float(t.kxk) * eps ** 2)
                      / (float(t.kxk) * (s ** 2 + eps ** 2) + 1e-9))
            sigma = math.hypot(float(mf.relaxation_length(fz)) * secant, v["sigma_min"])
            expected = (-vsx - math.hypot(vx, v["v_low"]) * k) / sigma
            assert rates[row] == pytest.approx(expected, rel=1e-10), (wheel, k, fz)
