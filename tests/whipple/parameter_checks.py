"""Shared by the tests of bikemodels.whipple.parameters and .readers:
Meijaard et al. (2007) Table 1, the parameter order, and a check of ParameterError."""
import pytest

from bikemodels.errors import ParameterError
from tests.oracles import published

# Meijaard et al. (2007) Table 1, read from the paper's transcription
# (tests/data/published/whipple.md) rather than taken from the module.
TABLE_1 = published.table1()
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
