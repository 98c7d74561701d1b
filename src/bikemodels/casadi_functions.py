"""The generated CasADi functions of a model (needs the optional casadi package).

They are the same straight-line programs as the generated C, as casadi
SX graphs: use them for exact derivatives and optimisation, e.g.

    >>> f = casadi_functions("whipple_toroidal")["eom"]
    >>> f(q, u, r, p)          # same flat output as the C function
"""
from __future__ import annotations

import importlib

from .errors import BikemodelsError


def _module(model: str):
    try:
        return importlib.import_module(f"bikemodels._generated.{model}_casadi")
    except ModuleNotFoundError as exc:
        if exc.name != f"bikemodels._generated.{model}_casadi":
            raise
        raise BikemodelsError(f"no generated CasADi functions for model {model!r}") from None


def casadi_functions(model: str = "whipple_toroidal", names=None) -> dict:
    """The model's generated programs as casadi Functions.

    Parameters
    ----------
    model : str, optional
        The generated model (e.g. ``whipple_toroidal``).
    names : iterable of str, optional
        The programs wanted (e.g. ``["eom", "linear"]``); default all.

    Returns
    -------
    dict
        ``{name: casadi.Function}``; inputs and outputs as the C functions'
        (SI units).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If casadi is not installed or the model has no generated CasADi
        functions.
    """
    try:
        import casadi  # noqa: F401
    except ImportError as exc:
        raise BikemodelsError("the CasADi functions need casadi: pip install 'bikemodels[casadi]'") from exc
    return _module(model).functions(names)


def _call(f, **inputs):
    """Call a generated function by input name. Inputs it has but we do not
    pass (an empty state, say) take their default, zeros."""
    return f.call({name: inputs[name] for name in f.name_in() if name in inputs})[f.name_out(0)]


def _block(lay, raw, name):
    """A block of the flat (row-major) output as a casadi matrix."""
    import casadi as ca

    where, shape = lay.slices[name]
    rows, cols = (shape[0], 1) if len(shape) == 1 else shape
    return ca.reshape(raw[where.start:where.stop], cols, rows).T  # casadi is column-major


def _selection(n, index):
    """n x len(index) matrix with a one per column at the given rows."""
    import numpy as np

    S = np.zeros((n, len(index)))
    S[index, np.arange(len(index))] = 1.0
    return S


def reduce_linear_casadi(manifest, raw):
    """:func:`bikemodels.linearize.reduce_linear` transcribed for casadi SX/MX.

    The same elimination, with selection matrices in place of fancy indexing,
    so the result stays a symbolic expression of the parameters.

    Parameters
    ----------
    manifest : dict
        The model's generated manifest.
    raw : casadi.SX or casadi.MX
        The flat output of the generated ``linear`` program.

    Returns
    -------
    mass, damping, stiffness : casadi.SX or casadi.MX
        The reduced matrices of the independent speeds and coordinates.
    """
    import casadi as ca

    from .linearize import layout

    lay = layout(manifest)
    n, m, n_hol = lay.n, lay.m, lay.n_hol
    Sq_i, Sq_d = _selection(n, lay.ind_q), _selection(n, lay.dep_q)
    Su_i, Su_d = _selection(n, lay.ind_u), _selection(n, lay.dep_u)
    M0, A0 = _block(lay, raw, "mass_matrix"), _block(lay, raw, "constraint_matrix")
    F0, u0 = _block(lay, raw, "forcing"), _block(lay, raw, "u0")
    F_q, F_u = _block(lay, raw, "forcing_dq"), _block(lay, raw, "forcing_du")
    first = lay.slices["constraint_dq0"][0].start
    dA = [ca.reshape(raw[first + j * m * n:first + (j + 1) * m * n], n, m).T for j in range(n)]

    A_dep = A0 @ Su_d
    lam0 = ca.solve(A_dep.T, -(Su_d.T @ F0))
    G = ca.horzcat(*[dA[j].T @ lam0 for j in range(n)])
    B = ca.horzcat(*[dA[j] @ u0 for j in range(n)])
    T = Sq_i
    if n_hol:
        H0 = A0[:n_hol, :]
        T = Sq_i - Sq_d @ ca.solve(H0 @ Sq_d, H0 @ Sq_i)
    C = Su_i - Su_d @ ca.solve(A_dep, A0 @ Su_i)
    E = -Su_d @ ca.solve(A_dep, B)
    D = E @ T
    inertial = M0 @ E - F_u
    return C.T @ M0 @ C, C.T @ inertial @ C, C.T @ (inertial @ D - (F_q + G) @ T)


def linear_matrices_function(model: str = "whipple_toroidal", manifest=None):
    """A casadi Function p -> (M, C1, K0, K2) of the lateral coordinates (roll, steer).

    Built from the generated ``linear`` program exactly as
    ``Whipple.linear_matrices`` does in numpy (exact linearisations at v = 0
    and v = 1 separate the terms), so every parameter, crown radii included,
    is an input with exact derivatives.

    Parameters
    ----------
    model : str, optional
        The generated model.
    manifest : dict, optional
        Its manifest; default :func:`load_manifest` of ``model``.

    Returns
    -------
    casadi.Function
        Input ``p`` (all parameters in the manifest's order, SI units), outputs
        ``M``, ``C1``, ``K0``, ``K2`` (2 x 2; Meijaard et al. 2007).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If casadi or the model's generated functions are missing.
    """
    import casadi as ca

    if manifest is None:
        manifest = load_manifest(model)
    lin = casadi_functions(model, ["linear"])["linear"]
    n_p = manifest["sizes"]["n_p"]
    p = ca.SX.sym("p", n_p)
    names = [c["name"] for c in manifest["coordinates"]]
    roll, steer = names.index("roll"), names.index("steer")
    ind_q, ind_u = [i for i in range(len(names)) if i not in manifest["dependent_coordinates"]], \
        [i for i in range(len(names)) if i not in manifest["dependent_speeds"]]
    lat_u = _selection(len(ind_u), [ind_u.index(roll), ind_u.index(steer)])
    lat_q = _selection(len(ind_q), [ind_q.index(roll), ind_q.index(steer)])

    def lateral(v):
        mass, damping, stiffness = reduce_linear_casadi(manifest, _call(lin, u=v, p=p))
        return lat_u.T @ mass @ lat_u, lat_u.T @ damping @ lat_u, lat_u.T @ stiffness @ lat_q

    M, _, K_at_0 = lateral(0.0)
    _, C1, K_at_1 = lateral(1.0)
    g = p[[c["name"] for c in manifest["parameters"]].index("g")]
    return ca.Function("linear_matrices", [p], [M, C1, K_at_0 / g, K_at_1 - K_at_0],
                       ["p"], ["M", "C1", "K0", "K2"])


def load_manifest(model: str = "whipple_toroidal") -> dict:
    """The model's generated manifest (package data of ``bikemodels._generated``).

    Parameters
    ----------
    model : str, optional
        The generated model.

    Returns
    -------
    dict
        Names, sizes and order of the coordinates, speeds, parameters,
        constraints and generated functions.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If there is no manifest for ``model``.
    """
    import json
    from importlib import resources

    try:
        text = resources.files("bikemodels._generated").joinpath(f"{model}_manifest.json").read_text()
    except FileNotFoundError:
        raise BikemodelsError(f"no manifest for model {model!r}") from None
    return json.loads(text)
