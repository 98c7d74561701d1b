# The Python face of one generated model, shared by every model's extension.
#
# A generated shim (generated/<model>_ext.pyx) includes bm_decls.pxi, declares
# its C functions, fills the module-level ``_MODEL`` descriptor, ``_call`` and
# the ``_FUNCTIONS`` table, then includes this file. Loops over many states run in C without the GIL.

import json

import numpy as np


from libc.string cimport memcpy

_ERRORS = {
    -1: "the holonomic constraints are singular in the dependent coordinates here",
    -2: "projection onto the holonomic constraints did not converge",
    -3: "the constraints are singular in the dependent speeds here",
    -4: "the reduced mass matrix is singular here",
    -5: "NaN or infinity in the state or the result",
    -10: "the step size fell below the resolution of the time (stiff or singular motion)",
    -11: "the maximum number of steps was reached",
}


_MANIFEST = json.loads(_MANIFEST_JSON)


class NativeModelError(ValueError):
    """The native solver could not evaluate the model at this state."""


cdef inline void _check(int status, str what) except *:
    if status < 0:
        raise NativeModelError(f"{what}: {_ERRORS.get(status, 'error %d' % status)}")


def _vector(x, int size, str name):
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] != size:
        raise ValueError(f"{name} must have shape ({size},), got {np.shape(x)}")
    return arr


def _rows(x, int size, str name):
    """(N, size) contiguous array from (size,) or (N, size); returns (arr, was_1d)."""
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] == size:
        return arr.reshape(1, size), True
    if arr.ndim == 2 and arr.shape[1] == size:
        return arr, False
    raise ValueError(f"{name} must have shape ({size},) or (N, {size}), got {np.shape(x)}")


cdef class NativeModel:
    """Generated model functions plus the generic constrained-dynamics solver.

    Arrays follow the manifest's orders: ``q`` coordinates, ``u`` speeds
    (u = q'), ``r`` inputs, ``p`` parameters. ``y`` is the reduced state
    [independent coordinates, independent speeds].
    """

    cdef bm_work *work
    cdef public object manifest

    def __cinit__(self):
        self.work = bm_work_new(&_MODEL)
        if self.work == NULL:
            raise MemoryError("bikemodels: cannot allocate the native workspace")

    def __dealloc__(self):
        bm_work_free(self.work)

    def __init__(self):
        self.manifest = _MANIFEST  # parsed once per process; treat as read-only

    @property
    def n(self):
        return _MODEL.n

    @property
    def n_constraints(self):
        return _MODEL.m

    @property
    def independent_coordinates(self):
        return [self.work.ind_q[i] for i in range(self.work.n_iq)]

    @property
    def independent_speeds(self):
        return [self.work.ind_u[i] for i in range(self.work.n_iu)]

    def evaluate(self, str name, q=None, u=None, r=None, p=None):
        """Raw output of one generated function (flat array, see the header)."""
        if name not in _FUNCTIONS:
            raise KeyError(f"no generated function {name!r}; have {sorted(_FUNCTIONS)}")
        index, size = _FUNCTIONS[name]
        # The linearisation's "u" is the single reference speed.
        n_u = 1 if name == "linear" else _MODEL.n
        cdef double[::1] qv = _vector(np.zeros(_MODEL.n) if q is None else q, _MODEL.n, "q")
        cdef double[::1] uv = _vector(np.zeros(n_u) if u is None else u, n_u, "u")
        cdef double[::1] rv = _vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r")
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        out = np.empty(size)
        cdef double[::1] ov = out
        _call(index, &qv[0], &uv[0], &rv[0], &pv[0], &ov[0])
        return out

    def evaluate_rows(self, str name, q, u, p):
        """One generated function of (q, u, p) at each row of q and u: (N, size)."""
        if name not in _FUNCTIONS or name == "linear":
            raise KeyError(f"no generated state function {name!r}")
        index, size = _FUNCTIONS[name]
        qa, _ = _rows(q, _MODEL.n, "q")
        ua, _ = _rows(u, _MODEL.n, "u")
        if ua.shape[0] != qa.shape[0]:
            raise ValueError(f"q has {qa.shape[0]} rows but u has {ua.shape[0]}")
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef double[::1] rv = np.zeros(max(_MODEL.n_r, 1))
        out = np.empty((qa.shape[0], size))
        cdef double[:, ::1] qv = qa, uv = ua, ov = out
        cdef Py_ssize_t i, rows = qa.shape[0]
        cdef int k = index
        with nogil:
            for i in range(rows):
                _call(k, &qv[i, 0], &uv[i, 0], &rv[0], &pv[0], &ov[i, 0])
        return out

    def project(self, q, p, double tol=1e-13, int maxit=50):
        """Coordinates with the dependent entries solved from h(q) = 0."""
        qa = np.array(_vector(q, _MODEL.n, "q"))
        cdef double[::1] qv = qa
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        _check(bm_project(self.work, &qv[0], &pv[0], tol, maxit), "project")
        return qa

    def dependent_speeds(self, q, u, p):
        """Speeds with the dependent entries solved from A(q) u = 0."""
        ua = np.array(_vector(u, _MODEL.n, "u"))
        cdef double[::1] qv = _vector(q, _MODEL.n, "q")
        cdef double[::1] uv = ua
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        _check(bm_dependent_speeds(self.work, &qv[0], &uv[0], &pv[0]), "dependent_speeds")
        return ua

    def accelerations(self, q, u, p, r=None):
        """u' and the constraint forces lam at consistent states; (N, n) rows allowed."""
        qa, single = _rows(q, _MODEL.n, "q")
        ua, _ = _rows(u, _MODEL.n, "u")
        if ua.shape[0] != qa.shape[0]:
            raise ValueError(f"q has {qa.shape[0]} rows but u has {ua.shape[0]}")
        ra, _ = _rows(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r")
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef Py_ssize_t rows = qa.shape[0], i
        cdef Py_ssize_t r_step = 0 if ra.shape[0] == 1 else _MODEL.n_r
        if ra.shape[0] not in (1, rows):
            raise ValueError(f"r must have 1 or {rows} rows, got {ra.shape[0]}")
        udot = np.empty((rows, _MODEL.n))
        lam = np.empty((rows, _MODEL.m))
        cdef double[:, ::1] qv = qa, uv = ua, dv = udot, lv = lam
        cdef double[:, ::1] rv = ra
        cdef int status = 0
        cdef Py_ssize_t bad = -1
        with nogil:
            for i in range(rows):
                status = bm_accelerations(self.work, &qv[i, 0], &uv[i, 0],
                                          &rv[0, 0] + i * r_step, &pv[0], &dv[i, 0], &lv[i, 0])
                if status < 0:
                    bad = i
                    break
        if bad >= 0:
            _check(status, f"accelerations at row {bad}")
        return (udot[0], lam[0]) if single else (udot, lam)

    def state_derivative(self, y, p, r=None, q_guess=None, double tol=1e-13, int maxit=50,
                         int threads=1):
        """Reduced ODE right-hand side y' for rows of y; returns (ydot, q, u, lam).

        ``threads`` > 1 splits the rows over that many threads, each with its
        own workspace; the C loops release the GIL, so they run in parallel.
        """
        cdef int ny = self.work.n_iq + self.work.n_iu
        ya, single = _rows(y, ny, "y")
        if threads > 1 and ya.shape[0] >= 2 * threads:
            from concurrent.futures import ThreadPoolExecutor

            def chunk(rows):
                return NativeModel().state_derivative(rows, p, r, q_guess, tol, maxit)

            with ThreadPoolExecutor(threads) as pool:
                parts = list(pool.map(chunk, np.array_split(ya, threads)))
            return tuple(np.concatenate(arrays) for arrays in zip(*parts))
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef double[::1] rv = _vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r")
        cdef Py_ssize_t rows = ya.shape[0], i
        guess = np.zeros(_MODEL.n) if q_guess is None else _vector(q_guess, _MODEL.n, "q_guess")
        qa = np.repeat(np.asarray(guess, dtype=np.float64)[None, :], rows, axis=0)
        ua = np.zeros((rows, _MODEL.n))
        ydot = np.empty((rows, ny))
        lam = np.empty((rows, _MODEL.m))
        cdef double[:, ::1] yv = ya, qv = qa, uv = ua, dv = ydot, lv = lam
        cdef int status = 0
        cdef Py_ssize_t bad = -1
        with nogil:
            for i in range(rows):
                status = bm_state_derivative(self.work, &yv[i, 0], &rv[0], &pv[0], &qv[i, 0],
                                             &uv[i, 0], &dv[i, 0], &lv[i, 0], tol, maxit)
                if status < 0:
                    bad = i
                    break
        if bad >= 0:
            _check(status, f"state derivative at row {bad}")
        if single:
            return ydot[0], qa[0], ua[0], lam[0]
        return ydot, qa, ua, lam

    def integrate(self, y0, t_eval, p, r=None, q_guess=None, double rtol=1e-10,
                  double atol=1e-12, long max_steps=10_000_000, double tol=1e-13):
        """Integrate the reduced ODE natively (Dormand-Prince 5(4), dense output).

        Returns (Y at each t_eval, stats dict). t_eval must increase; it
        starts at the initial time.
        """
        cdef int ny = self.work.n_iq + self.work.n_iu
        cdef double[::1] yv = _vector(y0, ny, "y0")
        times = np.ascontiguousarray(t_eval, dtype=np.float64)
        if times.ndim != 1 or times.shape[0] < 2:
            raise ValueError("t_eval must be a 1-D array of at least two times")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError("t_eval must be finite and strictly increasing")
        if not (rtol > 0 and atol > 0):
            raise ValueError(f"rtol and atol must be positive, got {rtol}, {atol}")
        cdef double[::1] tv = times
        cdef double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef double[::1] rv = _vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r")
        qa = np.array(_vector(np.zeros(_MODEL.n) if q_guess is None else q_guess,
                              _MODEL.n, "q_guess"))
        cdef double[::1] qv = qa
        out = np.empty((times.shape[0], ny))
        cdef double[:, ::1] ov = out
        cdef bm_integration_stats stats
        cdef int status, count = times.shape[0]
        with nogil:
            status = bm_integrate(self.work, &yv[0], &tv[0], count, &rv[0], &pv[0], &qv[0],
                                  rtol, atol, max_steps, tol, &ov[0, 0], &stats)
        info = {"steps": stats.steps, "rejected": stats.rejected,
                "evaluations": stats.evaluations}
        if status < 0:
            _check(status, f"integration at t = {stats.t_failed}")
        return out, info

    def ode_function(self, p, r=None, q_guess=None, double tol=1e-13, int maxit=50):
        """A fast ``f(t, y)`` for scipy.integrate, parameters bound."""
        return OdeFunction(self, p, r, q_guess, tol, maxit)


cdef class OdeFunction:
    """y' = f(t, y) of the reduced ODE with parameters and inputs bound.

    Keeps the last dependent coordinates as the next Newton start, so each
    call usually projects in one or two iterations.
    """

    cdef NativeModel model
    cdef double[::1] p, r, q, u, lam
    cdef double tol
    cdef int maxit, ny
    cdef public long calls

    def __init__(self, NativeModel model, p, r, q_guess, double tol, int maxit):
        self.model = model
        self.p = np.array(_vector(p, _MODEL.n_p, "p"))
        self.r = np.array(_vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r"))
        self.q = np.array(_vector(np.zeros(_MODEL.n) if q_guess is None else q_guess,
                                  _MODEL.n, "q_guess"))
        self.u = np.zeros(_MODEL.n)
        self.lam = np.zeros(_MODEL.m)
        self.tol, self.maxit = tol, maxit
        self.ny = model.work.n_iq + model.work.n_iu
        self.calls = 0

    def __call__(self, double t, y):
        cdef double[::1] yv = y if (type(y) is np.ndarray and y.dtype == np.float64
                                    and y.flags.c_contiguous) else _vector(y, self.ny, "y")
        if yv.shape[0] != self.ny:
            raise ValueError(f"y must have shape ({self.ny},), got {np.shape(y)}")
        out = np.empty(self.ny)
        cdef double[::1] ov = out
        cdef int status
        with nogil:
            status = bm_state_derivative(self.model.work, &yv[0], &self.r[0], &self.p[0],
                                         &self.q[0], &self.u[0], &ov[0], &self.lam[0],
                                         self.tol, self.maxit)
        self.calls += 1
        if status < 0:
            _check(status, f"right-hand side at t = {t}")
        return out

    @property
    def last_coordinates(self):
        return np.array(self.q)

    @property
    def last_speeds(self):
        return np.array(self.u)

    @property
    def last_multipliers(self):
        return np.array(self.lam)
