"""A parameter set without a static equilibrium in reach: the error names
the frame or passive-rider key whose spring cannot carry the load (a
ParameterError, a ValueError), and a key that does not cause it is not
blamed."""
import pytest

from bikemodels.braking import BrakingModel, assemble
from bikemodels.errors import ParameterError


@pytest.mark.parametrize("changes, key", [
    ({"k_tyre": 1e4}, "k_tyre"),  # 1e4 N/m: ~6 cm under the rear wheel's 600 N
    ({"k_fork": 1e3, "fork_travel": 0.3}, "k_fork"),  # the fork sags past 8 cm
])
def test_no_equilibrium_names_the_soft_spring(changes, key):
    model = BrakingModel(assemble("test_rider").with_values(**changes))
    with pytest.raises(ParameterError, match="no static equilibrium found") as err:
        model.static_equilibrium()
    assert err.value.parameter == key
    assert isinstance(err.value, ValueError)


def test_a_soft_fork_with_its_stop_in_reach_has_an_equilibrium():
    # the same soft spring on the shipped 63 mm travel: the fork sits on its
    # end stop, an equilibrium (so the key above is blamed for the search
    # bound, not for being soft)
    eq = BrakingModel(assemble("test_rider").with_values(k_fork=1e3)).static_equilibrium()
    assert 0.05 < eq.fork_sag < 0.07
