"""bikemodels.whipple.readers on BicycleParameters' files: every benchmark file it ships loads and analyses.

The files are copies (tests/data/bicycleparameters/, with their licence and
SOURCES.md). The oracle for their numbers is Meijaard et al. (2007)'s
closed-form matrices (tests/oracles/meijaard_formulas.py) evaluated on the same
values, itself checked against the paper's printed benchmark matrices.
"""
import hashlib
import re
import warnings

import numpy as np
import pytest

from bikemodels.errors import InertiaWarning, ParameterError
from bikemodels.whipple import Whipple, load_parameters, stability

from tests.oracles import published
from tests.oracles.meijaard_formulas import meijaard_eigenvalues, meijaard_matrices
from tests.paths import BICYCLEPARAMETERS, PARAMS

DATA = BICYCLEPARAMETERS
FILES = sorted(DATA.glob("*Benchmark.txt"))
# Measured bicycles whose principal moments miss I1 + I2 >= I3 (issue 6):
# the body and the moments (kg m^2) printed in BicycleParameters' units.
MEASURED_FLAT = {
    "Browser": ("rear frame", (0.480625, 0.805775, 1.3164)),
    "Yellow": ("front frame", (0.0260415, 0.12, 0.148358)),
    "Yellowrev": ("front frame", (0.026946, 0.1195, 0.149954)),
}


def bike_name(path):
    return path.name[: -len("Benchmark.txt")]


def load_quietly(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InertiaWarning)
        return load_parameters(path, **kw)


def test_ten_files_with_licence_and_provenance():
    assert [bike_name(f) for f in FILES] == [
        "Benchmark", "Browser", "Browserins", "Crescendo", "Fisher", "Pista", "Rigid",
        "Silver", "Yellow", "Yellowrev"]
    assert "BSD" in (DATA / "SOURCES.md").read_text()
    assert "Redistribution and use" in (DATA / "LICENSE.BicycleParameters-BSD-2-Clause.txt").read_text()
    table = dict(re.findall(r"^\| `(\w+\.txt)` \| `[^`]+` \| ([0-9a-f]{64}) \|$",
                            (DATA / "SOURCES.md").read_text(), re.M))
    assert sorted(table) == [f.name for f in FILES]
    for f in FILES:  # the copies are unchanged
        assert hashlib.sha256(f.read_bytes()).hexdigest() == table[f.name], f.name


def raw_values(path):
    """The file's nominal values, read with a regex (not our loader)."""
    return {k: float(v) for k, v in
            re.findall(r"^(\w+) = (-?[0-9.]+(?:[eE][-+]?[0-9]+)?)", path.read_text(), re.M)}


def test_oracle_is_meijaard_2007():
    # The formulas reproduce the paper's printed benchmark matrices (section 5,
    # printed to 14-16 digits; measured 2e-16) from Table 1 (our own copy of it: the file
    # BicycleParameters ships rounds IHxx, IHzz, IHxz to 3 digits).
    values = raw_values(PARAMS / "BenchmarkBenchmark.txt")
    for name, ours in zip(("M", "C1", "K0", "K2"), meijaard_matrices(values)):
        np.testing.assert_allclose(ours, published.matrix(name), rtol=1e-13, atol=1e-15,
                                   err_msg=name)


@pytest.mark.parametrize("path", FILES, ids=bike_name)
def test_loads_with_a_warning_only_for_the_measured_flat_frames(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        params = load_parameters(path)
    ours = [w for w in caught if issubclass(w.category, InertiaWarning)]
    assert len(caught) == len(ours)  # no other warning
    expected = MEASURED_FLAT.get(bike_name(path))
    if expected is None:
        assert ours == []
        return
    assert len(ours) == 1
    body, moments = expected
    message = str(ours[0].message)
    assert body in message and "I1 + I2 >= I3" in message, message
    for m in moments:
        assert f"{m:.6g}" in message, (m, message)
    margin = moments[0] + moments[1] - moments[2]
    assert f"({-100 * margin / moments[2]:.3g} % of the largest)" in message, message
    assert params.rcR == params.rcF == 0.0


@pytest.mark.parametrize("name", sorted(MEASURED_FLAT))
def test_strict_inertia_refuses_them(name):
    path = DATA / f"{name}Benchmark.txt"
    with pytest.raises(ParameterError, match="I1 \\+ I2 >= I3") as info:
        load_parameters(path, strict_inertia=True)
    assert str(path) in str(info.value)


def test_not_positive_definite_stays_an_error():
    params = load_quietly(DATA / "BrowserBenchmark.txt")
    with pytest.raises(ParameterError, match="positive definite") as info:
        params.replace(IBxz=1.0)  # IBxx IBzz = 0.40 < IBxz^2
    assert info.value.parameter == "IBxz"


@pytest.mark.parametrize("path", FILES, ids=bike_name)
def test_matrices_and_eigenvalues_agree_with_meijaard(path):
    params = load_quietly(path)
    values = params.to_dict()
    mats = Whipple(params).linear_matrices()
    for ours, theirs in zip((mats.M, mats.C1, mats.K0, mats.K2), meijaard_matrices(values)):
        # measured: at most 4e-16 relative to the largest entry
        scale = np.abs(theirs).max()
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-14 * scale)
    speeds = np.linspace(0.0, 10.0, 41)
    ev = stability.eigenvalues(mats.M, mats.C1, mats.K0, mats.K2, mats.g, speeds)
    for v, row in zip(speeds, ev):
        ref = meijaard_eigenvalues(values, v)
        # numpy's eig of the state matrix: measured agreement below 8e-15 of
        # the largest modulus (near a double root, should a grid speed fall
        # there, both solvers lose half the digits: 1e-6 allowed)
        scale = np.abs(ref).max()
        tol = 1e-12 * scale if np.min(np.abs(np.diff(ref))) > 1e-3 * scale else 1e-6 * scale
        np.testing.assert_allclose(row, ref, rtol=0, atol=tol, err_msg=f"{path.name} v={v}")


@pytest.mark.parametrize("path", FILES, ids=bike_name)
def test_stability_analyses(path):
    result = Whipple(load_quietly(path)).stability()
    assert np.isfinite(result.eigenvalues).all()
    assert result.modes.shape == result.eigenvalues.shape
