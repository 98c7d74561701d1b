"""Shared by the tests of bikemodels.whipple.parameters and .readers:
Meijaard et al. (2007) Table 1, the parameter order, and a check of ParameterError."""
import math

import pytest

from bikemodels.errors import ParameterError

# Meijaard et al. (2007) Table 1, typed in again from the paper's table
# (tests/data/published/whipple.md) rather than taken from the module.
TABLE_1 = {
    "w": 1.02, "c": 0.08, "lam": math.pi / 10, "g": 9.81,
    "rR": 0.3, "mR": 2.0, "IRxx": 0.0603, "IRyy": 0.12,
    "xB": 0.3, "zB": -0.9, "mB": 85.0,
    "IBxx": 9.2, "IByy": 11.0, "IBzz": 2.8, "IBxz": 2.4,
    "xH": 0.9, "zH": -0.7, "mH": 4.0,
    "IHxx": 0.05892, "IHyy": 0.06, "IHzz": 0.00708, "IHxz": -0.00756,
    "rF": 0.35, "mF": 3.0, "IFxx": 0.1405, "IFyy": 0.28,
}
ORDER = ("w c lam g rR mR IRxx IRyy xB zB mB IBxx IByy IBzz IBxz "
         "xH zH mH IHxx IHyy IHzz IHxz rF mF IFxx IFyy rcR rcF").split()


def raises_parameter(name, *fragments):
    """Context manager: ParameterError naming ``name`` (and the fragments)."""
    class _Check:
        def __enter__(self):
            self._ctx = pytest.raises(ParameterError)
            self.info = self._ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self._ctx.__exit__(*exc)
            err = self.info.value
            assert err.parameter == name, str(err)
            assert repr(name) in str(err), str(err)
            for fragment in fragments:
                assert fragment in str(err), (fragment, str(err))
            return handled
    return _Check()
