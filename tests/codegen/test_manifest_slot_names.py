"""The manifest names the slots of each generated output where the model names them."""
import pytest
import sympy as sm

from codegen import generate, stiff_test
from codegen.program import Block


@pytest.fixture(scope="module")
def manifest():
    spec = stiff_test.build()
    programs, n, m = generate.build_programs(spec)
    return spec, generate._manifest(spec, programs, "hash", n, m)


def _blocks(manifest, function):
    return {b["name"]: b for b in manifest["functions"][function]["blocks"]}


def test_outputs_events_and_energy_carry_their_slot_names(manifest):
    spec, man = manifest
    for output in spec.extra_outputs:
        assert _blocks(man, output.name)[output.name]["slot_names"] == output.slot_names
    assert _blocks(man, "events")["events"]["slot_names"] == [ev.name for ev in spec.events]
    assert _blocks(man, "energy")["energy"]["slot_names"] == ["energy"]


def test_matrix_blocks_name_no_slots(manifest):
    _, man = manifest
    for block in _blocks(man, "eom").values():
        assert "slot_names" not in block


def test_a_block_refuses_a_wrong_number_of_slot_names():
    a, b = sm.symbols("a b")
    with pytest.raises(ValueError, match="block pair: 1 slot names for 2 expressions"):
        Block("pair", (2,), [a, b], "two values", slot_names=["first"])
