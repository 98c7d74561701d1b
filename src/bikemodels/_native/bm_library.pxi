# The Python face of a generated function library (no mechanics), shared by
# every library's extension. The generated shim (generated/<lib>_ext.pyx)
# declares its C functions, fills ``_TABLE`` and ``_FUNCTIONS`` and defines
# ``_call``, then includes this file. Loops over rows run without the GIL.

import json

import numpy as np

MANIFEST = json.loads(_MANIFEST_JSON)


def functions():
    """{name: (number of q slots, number of p slots, output size)}."""
    out = {}
    for name, (index, size) in _FUNCTIONS.items():
        spec = MANIFEST["functions"][name]
        out[name] = (spec["slots"]["q"], spec["slots"]["p"], size)
    return out


def evaluate_rows(str name, q, p):
    """One generated function at each row of q (N, n_q) with parameters p: (N, size)."""
    if name not in _FUNCTIONS:
        raise KeyError(f"no generated function {name!r}; have {sorted(_FUNCTIONS)}")
    index, size = _FUNCTIONS[name]
    n_q, n_p, _ = functions()[name]
    qa = np.ascontiguousarray(q, dtype=np.float64)
    if qa.ndim == 1:
        qa = qa.reshape(1, -1)
    if qa.ndim != 2 or qa.shape[1] != n_q:
        raise ValueError(f"q must have shape (N, {n_q}), got {np.shape(q)}")
    pa = np.ascontiguousarray(p, dtype=np.float64)
    if pa.shape != (n_p,):
        raise ValueError(f"p must have shape ({n_p},), got {np.shape(p)}")
    out = np.empty((qa.shape[0], size))
    cdef double[:, ::1] qv = qa, ov = out
    cdef double[::1] pv = pa
    cdef double unused = 0.0
    cdef Py_ssize_t i, rows = qa.shape[0]
    cdef int k = index
    if rows == 0:
        return out
    with nogil:
        for i in range(rows):
            _call(k, &qv[i, 0], &unused, &unused, &unused, &pv[0], &ov[i, 0])
    return out
