"""The Whipple bicycle with crowned (toroidal) tyres: parameters, the native
model, linear stability over speed, plots and the ``stability`` command.

    >>> from bikemodels.whipple import Whipple, WhippleParameters
    >>> Whipple().with_crowns(rear=0.3).stability().weave_speed
"""
from .model import Whipple
from .parameters import WhippleParameters
from .readers import load_parameters

__all__ = ["Whipple", "WhippleParameters", "load_parameters"]
