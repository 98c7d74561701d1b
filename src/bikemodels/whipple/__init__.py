"""The Whipple bicycle with crowned (toroidal) tyres: parameters, the native
model, linear stability over speed, nonlinear recovery maps, plots and the
``stability`` and ``recovery`` commands.

    >>> from bikemodels.whipple import Whipple, WhippleParameters
    >>> Whipple().with_crowns(rear=0.3).stability().weave_speed
"""
from .._lazy import lazy_names

__all__ = ["Whipple", "WhippleParameters", "load_parameters", "recovery"]
# imported on first use: the command line reads its options from this package's
# cli modules without loading the compiled model (see bikemodels._lazy)
__getattr__, __dir__ = lazy_names(__name__, {
    ".model": ["Whipple"],
    ".parameters": ["WhippleParameters"],
    ".readers": ["load_parameters"],
    ".recovery_map": ["recovery"],
})
