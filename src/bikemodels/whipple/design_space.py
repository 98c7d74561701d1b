"""The box of varied parameters, shared by the sweep and the optimiser.

    >>> from bikemodels.whipple.design_space import grid_points, linear_matrices_batch, parse_axes
    >>> base = WhippleParameters.benchmark()
    >>> axes = parse_axes(["rcR=0:0.3:31", "rcF=0:0.2:21"], base)   # checked on the whole box
    >>> M, C1, K0, K2 = linear_matrices_batch(base, list(axes), grid_points(axes))

A box is parsed from the command line's ``--vary`` (``NAME=LO:HI`` bounds for
``optimize``, ``NAME=LO:HI:N`` grid axes for ``sweep``) or from a mapping,
and checked once (:func:`check_box`: the model is well defined on the whole
box) before any work starts. :func:`linear_matrices_batch` then gives
M, C1, K0, K2 at many points of it in one call.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from ..casadi_functions import linear_matrices_function
from ..errors import BikemodelsError, ParameterError
from .model import Whipple
from .parameters import PARAMETER_NAMES, WhippleParameters

MAX_VARIED = 14  # parameters varied at once: check_box visits all 2**n corners
MAX_GRID_POINTS = 5_000_000


# -- optimize: NAME=LO:HI bounds -------------------------------------------
def parse_bounds(vary) -> dict:
    """The optimiser's box from a mapping or ``NAME=LO:HI`` strings.

    Parameters
    ----------
    vary : dict or str or iterable of str
        ``{'rcR': (lo, hi)}`` or strings such as ``'rcR=0:0.3'`` (the command
        line's ``--vary``); bounds in the parameter's SI unit.

    Returns
    -------
    dict
        ``{name: (lo, hi)}`` with finite lo < hi.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming an unknown or twice-varied parameter, or bounds that are not two
        finite numbers with lo < hi.
    ~bikemodels.errors.BikemodelsError
        If nothing is varied or a string is not ``NAME=LO:HI``.
    """
    out = {}
    items = vary.items() if isinstance(vary, dict) else (_split_bounds(v) for v in _specs(vary))
    for name, bounds in items:
        if not isinstance(name, str) or name not in PARAMETER_NAMES:
            raise ParameterError(str(name), f"unknown; the parameters are "
                                            f"{', '.join(PARAMETER_NAMES)}")
        if name in out:
            raise ParameterError(name, "varied twice")
        try:
            lo, hi = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ParameterError(name, f"bounds must be two numbers (lo, hi), got "
                                       f"{bounds!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError(name, f"bounds must be finite with lower < upper, got {lo}:{hi}")
        out[name] = (lo, hi)
    if not out:
        raise BikemodelsError("nothing to vary: give at least one NAME=LO:HI")
    return out


def _specs(vary):
    """The 'NAME=...' strings of a --vary list (a lone string is one of them)."""
    specs = [vary] if isinstance(vary, str) else vary
    try:
        specs = list(specs)
    except TypeError:
        raise BikemodelsError(f"vary must be a mapping or 'NAME=...' strings, got "
                              f"{vary!r}") from None
    if not all(isinstance(s, str) for s in specs):
        raise BikemodelsError(f"vary must be a mapping or 'NAME=...' strings, got {vary!r}")
    return specs


def _split_bounds(text):
    name, sep, rng = text.partition("=")
    parts = rng.split(":")
    if not sep or len(parts) != 2:
        raise BikemodelsError(f"--vary {text!r}: use NAME=LO:HI")
    try:
        return name.strip(), (float(parts[0]), float(parts[1]))
    except ValueError:
        raise BikemodelsError(f"--vary {text!r}: bounds must be numbers") from None


# -- sweep: NAME=LO:HI:N grid axes -----------------------------------------
def parse_axes(specs, base: WhippleParameters) -> dict:
    """The sweep's grid axes from ``NAME=LO:HI:N`` strings or a mapping of arrays,
    checked on the whole box (:func:`check_box`).

    Parameters
    ----------
    specs : dict or str or iterable of str
        ``{'rcR': values}`` or strings such as ``'rcR=0:0.3:31'`` (N evenly
        spaced values from LO to HI, in the parameter's SI unit).
    base : ~bikemodels.whipple.parameters.WhippleParameters
        The bicycle the varied parameters replace values of.

    Returns
    -------
    dict
        ``{name: numpy.ndarray of values}``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming the ``--vary`` entry: an unknown or twice-varied parameter, a
        malformed string, values that are not finite numbers, or a grid of more
        than :data:`MAX_GRID_POINTS` points.
    ~bikemodels.errors.ParameterError
        If the box reaches an ill-defined model (see :func:`check_box`).
    """
    axes = {}
    if not isinstance(base, WhippleParameters):
        raise BikemodelsError(f"parameters must be WhippleParameters, got "
                              f"{type(base).__name__}")
    items = specs.items() if isinstance(specs, dict) else (_split_axis(s) for s in _specs(specs))
    for name, values in items:
        if not isinstance(name, str) or name not in PARAMETER_NAMES:
            raise BikemodelsError(f"--vary {name}: unknown parameter; the parameters are "
                                  f"{', '.join(PARAMETER_NAMES)}")
        if name in axes:
            raise BikemodelsError(f"--vary {name}: varied twice")
        try:
            values = np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise BikemodelsError(f"--vary {name}: values must be numbers") from None
        if values.size > MAX_GRID_POINTS:
            raise BikemodelsError(f"--vary {name}: {values.size} values; the grid has at most "
                                  f"{MAX_GRID_POINTS:,} points")
        if values.size < 1 or not np.isfinite(values).all():
            raise BikemodelsError(f"--vary {name}: needs finite values")
        axes[name] = values
    if not axes:
        raise BikemodelsError("nothing to vary: give at least one --vary NAME=LO:HI:N")
    total = math.prod(len(v) for v in axes.values())
    if total > MAX_GRID_POINTS:
        raise BikemodelsError(f"the grid has {total} points; at most {MAX_GRID_POINTS:,}")
    check_box(base, {n: (float(v.min()), float(v.max()))
                     for n, v in axes.items()})
    return axes


def _split_axis(text):
    name, sep, rng = text.partition("=")
    parts = rng.split(":")
    if not sep or len(parts) != 3:
        raise BikemodelsError(f"--vary {text!r}: use NAME=LO:HI:N")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise BikemodelsError(f"--vary {text!r}: LO, HI must be numbers and N an integer") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi and n >= 1) or (n > 1 and lo == hi):
        raise BikemodelsError(f"--vary {text!r}: needs finite LO < HI and N >= 1")
    if n == 1 and lo != hi:  # one value: LO alone, HI would be dropped without a word
        raise BikemodelsError(f"--vary {text!r}: N = 1 gives LO only; give N >= 2, or "
                              f"LO = HI for one value")
    if n > MAX_GRID_POINTS:  # before the values are made
        raise BikemodelsError(f"--vary {text!r}: {n} values; the grid has at most "
                              f"{MAX_GRID_POINTS:,} points")
    return name.strip(), np.linspace(lo, hi, n)


def grid_points(axes: dict) -> np.ndarray:
    """Every combination of the axes' values.

    Parameters
    ----------
    axes : dict
        ``{name: values}`` as from :func:`parse_axes`.

    Returns
    -------
    numpy.ndarray
        Shape (n, len(axes)), one point per row, the last axis varying fastest.
    """
    return np.array(list(itertools.product(*axes.values())), dtype=float).reshape(-1, len(axes))


# -- the box -----------------------------------------------------------------
def check_box(base: WhippleParameters, bounds: dict):
    """Refuse bounds under which the model is ill-defined, before any solve.

    Every validity rule of a parameter set (positive masses and radii,
    physical inertia, crown radius <= 100 x wheel radius, |lam| < pi/2) is a
    convex condition in the parameters, so it holds on the whole box iff it
    holds at every corner; all 2^n corners are checked. A base set whose
    inertias are rigid-body ones keeps the strict triangle inequality on the
    whole box.

    Parameters
    ----------
    base : ~bikemodels.whipple.parameters.WhippleParameters
        The bicycle.
    bounds : dict
        ``{name: (lo, hi)}`` (SI units).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If more than :data:`MAX_VARIED` parameters are varied.
    ~bikemodels.errors.ParameterError
        Naming the parameter and the corner where the model is ill-defined.
    """
    names = list(bounds)
    if len(names) > MAX_VARIED:
        raise BikemodelsError(f"at most {MAX_VARIED} parameters can be varied at once")
    # A designed body must be rigid (I1 + I2 >= I3); only a base set that is
    # already measured-imperfect keeps the lenient rule of measured bicycles.
    try:
        base.replace(strict_inertia=True)
        strict = True
    except ParameterError:
        strict = False
    for corner in itertools.product(*(bounds[n] for n in names)):
        try:
            base.replace(strict_inertia=strict, **dict(zip(names, corner)))
        except ParameterError as exc:
            where = ", ".join(f"{n}={v:g}" for n, v in zip(names, corner))
            raise ParameterError(exc.parameter, f"the bounds reach an ill-defined model "
                                 f"(at {where}): {str(exc).split(': ', 1)[1]}") from None


# -- M, C1, K0, K2 over many points -------------------------------------------
_BATCH = {}  # the casadi Function, built once per process


def linear_matrices_batch(base: WhippleParameters, names, points):
    """M, C1, K0, K2 of Meijaard et al. (2007) at many points of a validated box.

    With casadi: the generated ``linear`` program and its reduction as one
    casadi Function, evaluated over all points in one ``map`` call (~20 us a
    point); without: ``Whipple.linear_matrices`` point by point (~0.5 ms).

    Parameters
    ----------
    base : ~bikemodels.whipple.parameters.WhippleParameters
        The bicycle the varied parameters replace values of.
    names : sequence of str
        The varied parameters, in the columns' order.
    points : numpy.ndarray
        Shape (n, len(names)), values in SI units (e.g. from
        :func:`grid_points`); the box must have passed :func:`check_box`.

    Returns
    -------
    M, C1, K0, K2 : numpy.ndarray
        Each of shape (n, 2, 2) (kg m^2, kg m, kg m, kg).
    """
    try:
        import casadi  # noqa: F401
    except ImportError:
        mats = [Whipple(base.replace(**dict(zip(names, map(float, pt))))).linear_matrices()
                for pt in points]
        return tuple(np.array([getattr(m, k) for m in mats]) for k in ("M", "C1", "K0", "K2"))
    P = np.repeat(base.to_array()[:, None], len(points), axis=1)
    for k, name in enumerate(names):
        P[PARAMETER_NAMES.index(name)] = points[:, k]
    if "f" not in _BATCH:
        _BATCH["f"] = linear_matrices_function()
    out = _BATCH["f"].map(len(points))(P)
    # each output is 2 x 2n (column blocks per point, column-major inside)
    return tuple(np.array(o).reshape(2, len(points), 2).transpose(1, 0, 2) for o in out)
