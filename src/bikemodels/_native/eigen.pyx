"""Eigenvalues of the linearised bicycle at many speeds, natively.

The model is ``M q'' + v C1 q' + (g K0 + v^2 K2) q = 0`` with
``q = [phi, delta]`` (roll, steer; Meijaard et al. 2007). Its eigenvalues are
the roots of the quartic ``det(M s^2 + v C1 s + g K0 + v^2 K2)``, solved in
closed form and polished in C (``bm_eigen.c``); the loop over speeds runs
without the GIL.

Conventions (the same as BicycleParameters' ``Bicycle.eig``):

* ``eigenvalues`` has shape ``(n_speeds, 4)``, complex.
* ``eigenvectors`` has shape ``(n_speeds, 4, 4)``, complex; column ``j`` of
  ``eigenvectors[i]`` belongs to ``eigenvalues[i, j]``; the state order is
  ``[phi, delta, phidot, deltadot]``.
* Within a speed, roots are sorted by real part descending, then imaginary
  part descending (a conjugate pair: positive imaginary part first). Real
  roots have an imaginary part of exactly 0 and pairs are exactly conjugate.
* Eigenvectors have unit Euclidean norm, as ``numpy.linalg.eig`` returns
  them, and their largest-modulus component is real and positive (numpy
  leaves that component real with an arbitrary sign; we fix the sign so the
  output is deterministic).

A scalar ``speeds`` gives shapes ``(4,)`` and ``(4, 4)``.
"""
import numpy as np

from libc.stddef cimport ptrdiff_t

from bikemodels.errors import ParameterError


cdef extern from "bm_eigen.h" nogil:
    int BM_EIGEN_OK
    void bm_charpoly(const double *M, const double *C1, const double *K0,
                     const double *K2, double g, double v, double *coeffs)
    int bm_quartic_roots(const double *coeffs, double *roots)
    int bm_eigen_speeds(const double *M, const double *C1, const double *K0,
                        const double *K2, double g, const double *speeds,
                        ptrdiff_t n, double *evals, double *evecs)


# M must be positive definite; below this ratio of its eigenvalues it is
# treated as singular (a root would run off to infinity).
MASS_CONDITION_LIMIT = 1e12
# Mass matrices are symmetric; allow the asymmetry a numerical
# linearisation leaves behind, relative to the largest entry.
MASS_SYMMETRY_TOL = 1e-8


def _real_array(name, value):
    try:
        raw = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise ParameterError(name, f"not a numeric array ({exc})") from None
    if raw.dtype.kind not in "iuf":  # complex is refused, never cut to its real part
        raise ParameterError(name, f"must be real numbers, got dtype {raw.dtype}")
    # asarray, not ascontiguousarray: that one turns 0-d into 1-d
    return np.asarray(raw, dtype=np.float64, order="C")


def check_matrix(name, value):
    """``value`` as a C-contiguous float64 2x2 array, or ParameterError."""
    a = _real_array(name, value)
    if a.shape != (2, 2):
        raise ParameterError(name, f"must have shape (2, 2), got {a.shape}")
    if not np.isfinite(a).all():
        raise ParameterError(name, "contains NaN or inf")
    return a


def check_mass(value, name="M"):
    """A symmetric positive definite, not nearly singular, 2x2 mass matrix."""
    M = check_matrix(name, value)
    scale = float(np.abs(M).max())
    if scale == 0.0:
        raise ParameterError(name, "is zero; the mass matrix must be positive definite")
    if abs(M[0, 1] - M[1, 0]) > MASS_SYMMETRY_TOL * scale:
        raise ParameterError(name, f"is not symmetric (M12 = {M[0, 1]!r}, M21 = {M[1, 0]!r})")
    w = np.linalg.eigvalsh(0.5 * (M + M.T))
    if w[0] <= 0.0:
        raise ParameterError(name, f"is not positive definite (eigenvalues {w[0]:.6g}, {w[1]:.6g})")
    if w[0] * MASS_CONDITION_LIMIT < w[1]:
        raise ParameterError(
            name, f"is nearly singular (condition number {w[1] / w[0]:.3g} > {MASS_CONDITION_LIMIT:.0e})")
    return M


def check_scalar(name, value):
    a = _real_array(name, value)
    if a.ndim != 0:
        raise ParameterError(name, f"must be a scalar, got shape {a.shape}")
    x = float(a)
    if not np.isfinite(x):
        raise ParameterError(name, "is NaN or inf")
    return x


def check_speeds(value, name="speeds"):
    """(1-D float64 speeds, was_scalar)."""
    a = _real_array(name, value)
    if a.ndim > 1:
        raise ParameterError(name, f"must be a scalar or 1-D, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ParameterError(name, "contains NaN or inf")
    return np.ascontiguousarray(a.reshape(-1)), a.ndim == 0


def check_model(M, C1, K0, K2, g):
    """Validated (M, C1, K0, K2, g); errors name the argument."""
    return (check_mass(M), check_matrix("C1", C1), check_matrix("K0", K0),
            check_matrix("K2", K2), check_scalar("g", g))


cdef int _pack(str name, object value, double *out) except -1:
    """Copy a float64 (2, 2) array of any strides (read-only too) into out[4].

    Shape and dtype are checked before any element is read: an array of
    another shape never lets the C code read past its end.
    """
    cdef const double[:, :] a
    try:
        a = value
    except (ValueError, TypeError, BufferError):
        raise ParameterError(name, f"must be a float64 array of shape (2, 2), got "
                             f"{_describe(value)}") from None
    if a.shape[0] != 2 or a.shape[1] != 2:
        raise ParameterError(name, f"must have shape (2, 2), got ({a.shape[0]}, {a.shape[1]})")
    out[0] = a[0, 0]
    out[1] = a[0, 1]
    out[2] = a[1, 0]
    out[3] = a[1, 1]
    return 0


def _describe(value):
    try:
        a = np.asarray(value)
        return f"shape {a.shape}, dtype {a.dtype}"
    except Exception:
        return type(value).__name__


def eigen_checked(M, C1, K0, K2, g, speeds, bint vectors=False):
    """The native call on validated values (see ``check_model``).

    Returns ``(eigenvalues, eigenvectors or None)`` with shapes
    ``(n, 4)`` and ``(n, 4, 4)``. For callers that evaluate many times
    (root finding) and validated once: it still checks shapes and dtypes
    (float64 ``(2, 2)`` matrices, a real ``g``, 1-D float64 ``speeds``)
    before touching memory, but not finiteness or definiteness. Any
    strides are accepted, read-only arrays too.
    """
    cdef double m[4]
    cdef double c1[4]
    cdef double k0[4]
    cdef double k2[4]
    _pack("M", M, m)
    _pack("C1", C1, c1)
    _pack("K0", K0, k0)
    _pack("K2", K2, k2)
    if isinstance(g, (complex, np.complexfloating)) or not isinstance(g, (float, int, np.floating, np.integer)):
        raise ParameterError("g", f"must be a real number, got {type(g).__name__}")
    cdef double gg = g
    cdef const double[:] sv
    try:
        sv = speeds
    except (ValueError, TypeError, BufferError):
        raise ParameterError("speeds", f"must be a 1-D float64 array, got "
                             f"{_describe(speeds)}") from None
    cdef ptrdiff_t n = sv.shape[0]
    cdef const double[::1] sp
    if n > 0 and sv.strides[0] != sizeof(double):
        sp = np.ascontiguousarray(np.asarray(speeds))
    else:
        sp = sv if n > 0 else np.zeros(1)
    ev = np.empty((n, 4, 2), dtype=np.float64)
    cdef double[:, :, ::1] ev_view = ev
    cdef double *ev_ptr = &ev_view[0, 0, 0] if n > 0 else NULL
    cdef double *vec_ptr = NULL
    cdef double[:, :, :, ::1] vec_view
    vec = None
    if vectors:
        vec = np.empty((n, 4, 4, 2), dtype=np.float64)
        vec_view = vec
        if n > 0:
            vec_ptr = &vec_view[0, 0, 0, 0]
    cdef const double *spp = &sp[0] if n > 0 else NULL
    cdef int status
    with nogil:
        status = bm_eigen_speeds(m, c1, k0, k2, gg, spp, n, ev_ptr, vec_ptr)
    if status != BM_EIGEN_OK:
        raise ParameterError("M", "is singular (det(M) = 0)")
    values = ev.view(np.complex128).reshape(n, 4)
    if vectors:
        return values, vec.view(np.complex128).reshape(n, 4, 4)
    return values, None


def eigenvalues(M, C1, K0, K2, g, speeds, vectors=False):
    """Eigenvalues (and eigenvectors) of the bicycle at each speed.

    Parameters
    ----------
    M, C1, K0, K2 : array_like, shape (2, 2)
        Mass, velocity-damping, gravity-stiffness and speed-stiffness
        matrices for ``q = [phi, delta]``. ``M`` must be symmetric positive
        definite.
    g : float
        Gravitational acceleration [m/s^2].
    speeds : float or array_like, shape (n,)
        Forward speeds [m/s].
    vectors : bool
        Also return eigenvectors.

    Returns
    -------
    eigenvalues : ndarray, complex, shape (n, 4)
        Sorted per speed by real part descending, then imaginary part
        descending.
    eigenvectors : ndarray, complex, shape (n, 4, 4)
        Only if ``vectors``; columns are eigenvectors in the state order
        ``[phi, delta, phidot, deltadot]``, unit norm, largest-modulus
        component real and positive.

    Raises
    ------
    bikemodels.errors.ParameterError (a ValueError)
        Naming the argument: wrong shape, NaN/inf, or ``M`` not positive
        definite.
    """
    M, C1, K0, K2, g = check_model(M, C1, K0, K2, g)
    v, scalar = check_speeds(speeds)
    values, vecs = eigen_checked(M, C1, K0, K2, g, v, vectors)
    if scalar:
        values = values[0]
        vecs = None if vecs is None else vecs[0]
    return (values, vecs) if vectors else values


def charpoly(M, C1, K0, K2, g, speeds):
    """Coefficients of det(M s^2 + v C1 s + g K0 + v^2 K2), highest power
    first, shape ``(n, 5)``."""
    cdef const double[:, ::1] Mv, C1v, K0v, K2v
    Mv, C1v, K0v, K2v = (check_matrix("M", M), check_matrix("C1", C1),
                         check_matrix("K0", K0), check_matrix("K2", K2))
    cdef double gg = check_scalar("g", g)
    v, _ = check_speeds(speeds)
    cdef const double[::1] sp = v
    cdef ptrdiff_t i, n = sp.shape[0]
    out = np.empty((n, 5), dtype=np.float64)
    cdef double[:, ::1] ov = out
    with nogil:
        for i in range(n):
            bm_charpoly(&Mv[0, 0], &C1v[0, 0], &K0v[0, 0], &K2v[0, 0], gg, sp[i], &ov[i, 0])
    return out


def quartic_roots(coeffs):
    """Roots of quartics ``c0 s^4 + c1 s^3 + c2 s^2 + c3 s + c4``.

    ``coeffs`` has shape ``(5,)`` or ``(n, 5)``; ``c0`` must be non-zero.
    Returns complex roots, shape ``(4,)`` or ``(n, 4)``, sorted by real part
    descending, then imaginary part descending.
    """
    a = _real_array("coeffs", coeffs)
    single = a.ndim == 1
    if a.ndim not in (1, 2) or a.shape[a.ndim - 1] != 5:
        raise ParameterError("coeffs", f"must have shape (5,) or (n, 5), got {a.shape}")
    a = np.ascontiguousarray(a.reshape(-1, 5))
    if not np.isfinite(a).all():
        raise ParameterError("coeffs", "contains NaN or inf")
    if (a[:, 0] == 0.0).any():
        raise ParameterError("coeffs", "leading coefficient is zero (not a quartic)")
    cdef const double[:, ::1] cv = a
    cdef ptrdiff_t i, n = cv.shape[0]
    out = np.empty((n, 4, 2), dtype=np.float64)
    cdef double[:, :, ::1] ov = out
    with nogil:
        for i in range(n):
            bm_quartic_roots(&cv[i, 0], &ov[i, 0, 0])
    roots = out.view(np.complex128).reshape(n, 4)
    return roots[0] if single else roots
