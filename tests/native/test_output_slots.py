"""NativeModel.output_slots: the manifest's slot names of a generated output, by index.

Checked on the integrator test model (codegen/stiff_test.py), whose outputs
are simple enough to write out by hand.
"""
import numpy as np
import pytest

from bikemodels._native import braking_ebike, stiff_test, whipple_toroidal

P = np.array([0.5, 0.04, 3e7, 1e4])  # mu, k1, k2, k3


@pytest.fixture(scope="module")
def model():
    return stiff_test.NativeModel()


def test_named_slots_index_the_values_the_spec_says(model):
    q, u, x, r = np.array([0.3]), np.array([-2.0]), np.array([0.2, 0.5, 0.25]), np.array([1.5])
    total = model.evaluate("robertson_total", q=q, u=u, x=x, r=r, p=P)
    assert total[model.output_slots("robertson_total")["total"]] == pytest.approx(0.95, rel=1e-15)
    power = model.evaluate("power", q=q, u=u, x=x, r=r, p=P)
    assert power[model.output_slots("power")["power"]] == pytest.approx(-3.0, rel=1e-15)
    energy = model.evaluate("energy", q=q, u=u, x=x, p=P)  # (v^2 + s^2) / 2
    assert energy[model.output_slots("energy")["energy"]] == pytest.approx(2.045, rel=1e-15)
    assert model.output_slots("events") == {"position": 0}


def test_an_unknown_slot_is_refused_by_name(model):
    slots = model.output_slots("robertson_total")
    with pytest.raises(KeyError, match=r"'robertson_total' has no output slot 'totl'.*'total'"):
        slots["totl"]
    with pytest.raises(KeyError, match=r"no generated function 'robertson'"):
        model.output_slots("robertson")


def test_matrix_blocks_have_no_named_slots(model):
    assert model.output_slots("eom") == {}
    with pytest.raises(KeyError, match="'eom' has no output slot 'mass_matrix'"):
        model.output_slots("eom")["mass_matrix"]


@pytest.mark.parametrize("module", [stiff_test, whipple_toroidal, braking_ebike])
def test_named_slots_are_distinct_and_inside_each_output(module):
    native = module.NativeModel()
    for name, entry in native.manifest["functions"].items():
        slots = native.output_slots(name)
        named = sum(len(b.get("slot_names", ())) for b in entry["blocks"])
        assert len(slots) == named, name  # no name given twice
        assert all(0 <= k < entry["size"] for k in slots.values()), name
        assert len(set(slots.values())) == len(slots), name
