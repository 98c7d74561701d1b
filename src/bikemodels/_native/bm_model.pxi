# The Python face of one generated model, shared by every model's extension.
#
# A generated shim (generated/<model>_ext.pyx) includes bm_decls.pxi, declares
# its C functions, fills the module-level ``_MODEL`` descriptor, ``_call`` and
# the ``_FUNCTIONS`` table, then includes this file. Loops over many states run in C without the GIL.

import ctypes
import json

import numpy as np

from bikemodels.errors import ConcurrentUseError, ParameterError

from libc.stdlib cimport free, malloc
from libc.string cimport memcpy, memset

_ERRORS = {
    -1: "the holonomic constraints are singular in the dependent coordinates here",
    -2: "projection onto the holonomic constraints did not converge",
    -3: "the constraints are singular in the dependent speeds here",
    -4: "the reduced mass matrix is singular here",
    -5: "NaN or infinity in the state or the result",
    -10: "the step size fell below the resolution of the time (stiff or singular motion)",
    -11: "the maximum number of steps was reached",
    -12: "out of memory",
    -13: "the stiff solver (CVODE) failed",
    -14: "an input is outside its bounds",
}


_MANIFEST = json.loads(_MANIFEST_JSON)


# The C prototype of a controller for Plant.run (bm_controller in bm_integrate.h):
# int controller(double t, const double *y, const double *q, const double *u,
#                double *r, void *user); 0 goes on, anything else stops.
CONTROLLER = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double, ctypes.POINTER(ctypes.c_double),
                              ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double),
                              ctypes.POINTER(ctypes.c_double), ctypes.c_void_p)
MAX_RUN_STEPS = 1_000_000  # per Plant.run call: its rows stay below ~0.2 GB


def _input_bounds(values, name, n_r, default):
    """n_r bounds of a plant run's inputs (``default`` where None is given)."""
    if values is None:
        return np.full(max(n_r, 1), default)
    bounds = np.array(_as_float(values, name))
    if bounds.shape != (n_r,) or np.any(np.isnan(bounds)):
        raise ParameterError(name, f"must be {n_r} numbers ({default} for none)")
    return bounds


def _controller_address(controller):
    """The C address of a ctypes controller of the CONTROLLER prototype."""
    if not isinstance(controller, ctypes._CFuncPtr):
        raise TypeError("controller must be a compiled C function as a ctypes function "
                        "(bikemodels CONTROLLER prototype, e.g. CONTROLLER(('name', "
                        "ctypes.CDLL(path)))), got " + type(controller).__name__
                        + "; a Python controller steps the plant with step() in a loop")
    if controller.restype is not ctypes.c_int or \
            tuple(controller.argtypes or ()) != tuple(CONTROLLER._argtypes_):
        raise TypeError("controller must have the CONTROLLER prototype: int (double t, "
                        "const double *y, const double *q, const double *u, double *r, "
                        "void *user)")
    return ctypes.cast(controller, ctypes.c_void_p).value


def _user_address(user):
    if user is None:
        return 0
    if isinstance(user, int) and not isinstance(user, bool):
        return user
    try:
        return ctypes.cast(user, ctypes.c_void_p).value or 0
    except (TypeError, ctypes.ArgumentError):
        pass
    try:
        return ctypes.addressof(user)
    except TypeError:
        raise TypeError("user must be None, an address or a ctypes object, got "
                        + type(user).__name__) from None


class NativeModelError(ValueError):
    """The native solver could not evaluate the model at this state."""


class OutputSlots(dict):
    """{slot name: index in the flat output} of one generated function (the
    manifest's slot names); a name it does not have is refused with a
    KeyError naming it, the function and the names it has."""

    def __init__(self, str function, slots):
        super().__init__(slots)
        self.function = function

    def __missing__(self, name):
        raise KeyError(f"generated function {self.function!r} has no output slot {name!r}; "
                       f"have {list(self)}")


cdef inline void _check(int status, str what) except *:
    if status < 0:
        raise NativeModelError(f"{what}: {_ERRORS.get(status, 'error %d' % status)}")


def _as_float(x, str name):
    """float64 array of x; complex or non-numeric input is refused, never cut."""
    arr = np.asarray(x)
    if np.iscomplexobj(arr):
        raise ParameterError(name, "complex values are not accepted; pass real numbers")
    if arr.dtype.kind not in "biuf":
        raise ParameterError(name, f"must be real numbers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _vector(x, int size, str name):
    arr = _as_float(x, name)
    if arr.ndim != 1 or arr.shape[0] != size:
        raise ValueError(f"{name} must have shape ({size},), got {np.shape(x)}")
    return arr


def _rows(x, int size, str name):
    """(N, size) contiguous array from (size,) or (N, size); returns (arr, was_1d)."""
    arr = _as_float(x, name)
    if arr.ndim == 1 and arr.shape[0] == size:
        return arr.reshape(1, size), True
    if arr.ndim == 2 and arr.shape[1] == size:
        return arr, False
    raise ValueError(f"{name} must have shape ({size},) or (N, {size}), got {np.shape(x)}")


def _matching_rows(x, int size, Py_ssize_t rows, str name):
    """(rows, size) from None (zeros), one row (repeated) or rows rows."""
    if x is None:
        return np.zeros((rows, size))
    arr, _ = _rows(x, size, name)
    if arr.shape[0] == 1 and rows != 1:
        return np.ascontiguousarray(np.broadcast_to(arr, (rows, size)))
    if arr.shape[0] != rows:
        raise ValueError(f"{name} has {arr.shape[0]} rows, expected 1 or {rows}")
    return arr


cdef inline const double *_ptr(const double[::1] v) noexcept nogil:
    """First element, or NULL for an empty array (n_x = 0, n_r = 0)."""
    return NULL if v.shape[0] == 0 else &v[0]


cdef inline const double *_row(const double[:, ::1] v, Py_ssize_t i) noexcept nogil:
    return NULL if v.shape[1] == 0 else &v[i, 0]


cdef inline double *_wrow(double[:, ::1] v, Py_ssize_t i) noexcept nogil:
    return NULL if v.shape[1] == 0 else &v[i, 0]


cdef class _Tables:
    """The user tables of a model's lookups (a road profile), fixed when made:
    read only, shared by every workspace of the model (and its threads)."""

    cdef bm_table *c
    cdef object arrays  # keeps the knots, values and slopes alive
    cdef public object names

    def __cinit__(self):
        self.c = NULL

    def __init__(self, tables):
        self.names = list(_MANIFEST.get("tables", []))
        tables = dict(tables)
        unknown = sorted(set(tables) - set(self.names))
        if unknown:
            raise ValueError(f"no lookup table {unknown[0]!r} in this model; have {self.names}")
        self.c = <bm_table *> malloc(sizeof(bm_table) * max(len(self.names), 1))
        if self.c == NULL:
            raise MemoryError("bikemodels: cannot allocate the lookup tables")
        memset(self.c, 0, sizeof(bm_table) * max(len(self.names), 1))
        self.arrays = []
        cdef const double[::1] sv, fv, dv
        for k, name in enumerate(self.names):
            if name not in tables:
                continue  # n = 0: the lookups of this table read 0
            try:
                s, f, df = tables[name]
            except (TypeError, ValueError):
                raise ValueError(f"table {name!r} must be (knots, values, slopes)") from None
            s, f, df = (np.array(_as_float(a, f"table {name}"), copy=True) for a in (s, f, df))
            if s.ndim != 1 or s.shape[0] < 1 or f.shape != s.shape or df.shape != s.shape:
                raise ValueError(f"table {name!r}: knots, values and slopes must be 1-D "
                                 f"arrays of one length (at least 1)")
            if not (np.all(np.isfinite(s)) and np.all(np.isfinite(f))
                    and np.all(np.isfinite(df))):
                raise ValueError(f"table {name!r} must be finite")
            if np.any(np.diff(s) <= 0):
                raise ValueError(f"table {name!r}: knots must be strictly increasing")
            for a in (s, f, df):
                a.flags.writeable = False
            self.arrays.append((s, f, df))
            sv, fv, dv = s, f, df
            self.c[k].n = s.shape[0]
            self.c[k].s, self.c[k].f, self.c[k].df = &sv[0], &fv[0], &dv[0]

    def __dealloc__(self):
        free(self.c)


cdef class _Work:
    """One native workspace, owned by one call (or one OdeFunction): the
    solver's scratch memory is never shared between threads. The lookup
    tables it reads are the model's (read only)."""

    cdef bm_work *w
    cdef _Tables tables

    def __cinit__(self, _Tables tables=None):
        self.w = bm_work_new(&_MODEL)
        if self.w == NULL:
            raise MemoryError("bikemodels: cannot allocate the native workspace")
        self.tables = tables
        self.w.tables = tables.c if tables is not None else NULL

    def __dealloc__(self):
        bm_work_free(self.w)


cdef class NativeModel:
    """Generated model functions plus the generic constrained-dynamics solver.

    Arrays follow the manifest's orders: ``q`` coordinates, ``u`` speeds
    (u = q'), ``x`` first-order states (none for most models), ``r`` inputs,
    ``p`` parameters. ``y`` is the reduced state [independent coordinates,
    independent speeds, x].

    One NativeModel may be shared by threads: every call that releases the
    GIL works in a workspace of its own.

    ``tables``: {name: (knots, values, slopes)} for the model's table lookups
    (``table_names``; e.g. a road height profile), copied and fixed here;
    a table not given reads 0 everywhere.
    """

    cdef _Work layout  # index lists only; never used for solving
    cdef _Tables _tables
    cdef public object manifest

    def __cinit__(self, *args, **kwargs):
        self.layout = _Work()

    def __init__(self, tables=None):
        self.manifest = _MANIFEST  # parsed once per process; treat as read-only
        self._tables = _Tables(tables) if tables else None

    cdef _Work _work(self):
        return _Work(self._tables)

    @property
    def table_names(self):
        return list(_MANIFEST.get("tables", []))

    def table_values(self, str name, s):
        """The table ``name`` as the native layer interpolates it: (f(s), f'(s))."""
        if name not in self.table_names:
            raise KeyError(f"no lookup table {name!r}; have {self.table_names}")
        sa = np.array(_as_float(s, "s"), ndmin=1).reshape(-1)
        f, df = np.zeros(sa.shape[0]), np.zeros(sa.shape[0])
        if self._tables is None:
            return f, df
        cdef const bm_table *t = &self._tables.c[self.table_names.index(name)]
        cdef Py_ssize_t i
        cdef double[::1] fv = f, dv = df
        cdef const double[::1] sv = sa
        for i in range(sa.shape[0]):
            fv[i] = bm_table_eval(t, sv[i], &dv[i])
        return f, df

    @property
    def n(self):
        return _MODEL.n

    @property
    def n_x(self):
        return _MODEL.n_x

    @property
    def n_y(self):
        return self.layout.w.ny

    @property
    def n_constraints(self):
        return _MODEL.m

    @property
    def independent_coordinates(self):
        return [self.layout.w.ind_q[i] for i in range(self.layout.w.n_iq)]

    @property
    def independent_speeds(self):
        return [self.layout.w.ind_u[i] for i in range(self.layout.w.n_iu)]

    @property
    def state_names(self):
        """Names of the reduced state y: independent q, independent u, x."""
        q = [self.manifest["coordinates"][i]["name"] for i in self.independent_coordinates]
        u = [self.manifest["speeds"][i]["name"] for i in self.independent_speeds]
        return q + u + [item["name"] for item in self.manifest.get("states", [])]

    @property
    def event_names(self):
        return [item["name"] for item in self.manifest.get("events", [])]

    def output_slots(self, str name):
        """Where each named slot of the generated function ``name`` sits in its
        flat output (``evaluate``; columns of ``evaluate_rows``): an
        ``OutputSlots`` {slot name: index}, from the manifest's blocks that
        name their slots (matrix blocks such as the mass matrix do not)."""
        if name not in _FUNCTIONS:
            raise KeyError(f"no generated function {name!r}; have {sorted(_FUNCTIONS)}")
        return OutputSlots(name, {slot: block["offset"] + k
                                  for block in _MANIFEST["functions"][name]["blocks"]
                                  for k, slot in enumerate(block.get("slot_names", ()))})

    def evaluate(self, str name, q=None, u=None, r=None, p=None, x=None):
        """Raw output of one generated function (flat array, see the header;
        ``output_slots`` names its entries)."""
        if name not in _FUNCTIONS:
            raise KeyError(f"no generated function {name!r}; have {sorted(_FUNCTIONS)}")
        index, size = _FUNCTIONS[name]
        # The linearisation's "u" is the single reference speed.
        n_u = 1 if name == "linear" else _MODEL.n
        if p is None:
            raise ValueError("p (the parameters) is required")
        cdef const double[::1] qv = _vector(np.zeros(_MODEL.n) if q is None else q, _MODEL.n, "q")
        cdef const double[::1] uv = _vector(np.zeros(n_u) if u is None else u, n_u, "u")
        cdef const double[::1] xv = _vector(np.zeros(_MODEL.n_x) if x is None else x,
                                            _MODEL.n_x, "x")
        cdef const double[::1] rv = _vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r")
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        out = np.empty(size)
        cdef double[::1] ov = out
        cdef _Work work
        cdef const double *rr = _ptr(rv)
        if _MODEL.n_lookups and name != "linear":  # lookups' values and slopes after r
            work = self._work()
            rr = bm_full_inputs(work.w, &qv[0], &uv[0], _ptr(xv), rr, _ptr(pv))
        _call(index, &qv[0], &uv[0], _ptr(xv), rr, _ptr(pv), &ov[0])
        return out

    def evaluate_rows(self, str name, q, u, p, x=None, r=None):
        """One generated function at each row of q, u (and x, r): (N, size).

        x and r may be omitted (zeros), one row (shared) or one row per state.
        """
        if name not in _FUNCTIONS or name == "linear":
            raise KeyError(f"no generated state function {name!r}")
        index, size = _FUNCTIONS[name]
        qa, _ = _rows(q, _MODEL.n, "q")
        ua, _ = _rows(u, _MODEL.n, "u")
        if ua.shape[0] != qa.shape[0]:
            raise ValueError(f"q has {qa.shape[0]} rows but u has {ua.shape[0]}")
        cdef Py_ssize_t i, rows = qa.shape[0]
        xa = _matching_rows(x, _MODEL.n_x, rows, "x")
        ra = _matching_rows(r, _MODEL.n_r, rows, "r")
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        out = np.empty((rows, size))
        cdef const double[:, ::1] qv = qa, uv = ua, xv = xa, rv = ra
        cdef double[:, ::1] ov = out
        cdef int k = index
        cdef _Work work = self._work()
        cdef const double *rr
        with nogil:
            for i in range(rows):
                rr = bm_full_inputs(work.w, &qv[i, 0], &uv[i, 0], _row(xv, i), _row(rv, i),
                                    _ptr(pv))
                _call(k, &qv[i, 0], &uv[i, 0], _row(xv, i), rr, _ptr(pv), &ov[i, 0])
        return out

    def project(self, q, p, double tol=1e-13, int maxit=50):
        """Coordinates with the dependent entries solved from h(q) = 0."""
        qa = np.array(_vector(q, _MODEL.n, "q"))
        cdef double[::1] qv = qa
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef _Work work = self._work()
        cdef int status
        with nogil:
            status = bm_project(work.w, &qv[0], _ptr(pv), tol, maxit)
        _check(status, "project")
        return qa

    def dependent_speeds(self, q, u, p):
        """Speeds with the dependent entries solved from A(q) u = 0."""
        ua = np.array(_vector(u, _MODEL.n, "u"))
        cdef const double[::1] qv = _vector(q, _MODEL.n, "q")
        cdef double[::1] uv = ua
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef _Work work = self._work()
        cdef int status
        with nogil:
            status = bm_dependent_speeds(work.w, &qv[0], &uv[0], _ptr(pv))
        _check(status, "dependent_speeds")
        return ua

    def accelerations(self, q, u, p, r=None, x=None, bint rates=False):
        """u' and the constraint forces lam at consistent states; (N, n) rows allowed.

        With ``rates=True`` also the first-order state rates x': (udot, lam, xdot).
        """
        qa, single = _rows(q, _MODEL.n, "q")
        ua, _ = _rows(u, _MODEL.n, "u")
        if ua.shape[0] != qa.shape[0]:
            raise ValueError(f"q has {qa.shape[0]} rows but u has {ua.shape[0]}")
        cdef Py_ssize_t rows = qa.shape[0], i
        ra = _matching_rows(r, _MODEL.n_r, rows, "r")
        xa = _matching_rows(x, _MODEL.n_x, rows, "x")
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        udot = np.empty((rows, _MODEL.n))
        lam = np.empty((rows, _MODEL.m))
        xdot = np.empty((rows, _MODEL.n_x))
        cdef const double[:, ::1] qv = qa, uv = ua, rv = ra, xv = xa
        cdef double[:, ::1] dv = udot, lv = lam, gv = xdot
        cdef int status = 0
        cdef Py_ssize_t bad = -1
        cdef _Work work = self._work()
        with nogil:
            for i in range(rows):
                status = bm_accelerations(work.w, &qv[i, 0], &uv[i, 0], _row(xv, i),
                                          _row(rv, i), _ptr(pv), &dv[i, 0], _wrow(lv, i),
                                          _wrow(gv, i))
                if status < 0:
                    bad = i
                    break
        if bad >= 0:
            _check(status, f"accelerations at row {bad}")
        if rates:
            return (udot[0], lam[0], xdot[0]) if single else (udot, lam, xdot)
        return (udot[0], lam[0]) if single else (udot, lam)

    def state_derivative(self, y, p, r=None, q_guess=None, double tol=1e-13, int maxit=50,
                         int threads=1, bint chain=False):
        """Reduced ODE right-hand side y' for rows of y; returns (ydot, q, u, lam).

        ``r`` is one input vector for all rows or one row per state.
        ``q_guess``: one warm start for all rows, or one row per state (as
        ``integrate`` returns in info["q_rows"]).
        ``chain``: rows are a trajectory; each row's projection starts from
        the previous row's coordinates (q_guess for the first), one C loop.
        ``threads`` > 1 splits the rows over that many threads, each with its
        own workspace; the C loops release the GIL, so they run in parallel.
        """
        cdef int ny = self.layout.w.ny
        ya, single = _rows(y, ny, "y")
        cdef Py_ssize_t rows = ya.shape[0], i
        ra = _matching_rows(r, _MODEL.n_r, rows, "r")
        per_row = q_guess is not None and np.ndim(q_guess) == 2
        if per_row:
            if chain:
                raise ValueError("chain takes one q_guess (the first row's), not one per row")
            q_guess = _matching_rows(q_guess, _MODEL.n, rows, "q_guess")
        if threads > 1 and rows >= 2 * threads:
            from concurrent.futures import ThreadPoolExecutor

            bounds = np.linspace(0, rows, threads + 1).astype(int)

            def chunk(k):
                a, b = bounds[k], bounds[k + 1]
                guess = q_guess[a:b] if per_row else q_guess
                return self.state_derivative(ya[a:b], p, ra[a:b], guess, tol, maxit,
                                             chain=chain)

            with ThreadPoolExecutor(threads) as pool:
                parts = list(pool.map(chunk, range(threads)))
            return tuple(np.concatenate(arrays) for arrays in zip(*parts))
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        if per_row:
            qa = np.array(q_guess, dtype=np.float64, order="C")  # a copy: rows come back projected
        else:
            guess = (np.zeros(_MODEL.n) if q_guess is None
                     else _vector(q_guess, _MODEL.n, "q_guess"))
            qa = np.repeat(np.asarray(guess, dtype=np.float64)[None, :], rows, axis=0)
        ua = np.zeros((rows, _MODEL.n))
        ydot = np.empty((rows, ny))
        lam = np.empty((rows, _MODEL.m))
        cdef const double[:, ::1] yv = ya, rv = ra
        cdef double[:, ::1] qv = qa, uv = ua, dv = ydot, lv = lam
        cdef int status = 0
        cdef Py_ssize_t bad = -1
        cdef _Work work = self._work()
        cdef bint warm = chain
        with nogil:
            for i in range(rows):
                if warm and i > 0:
                    memcpy(&qv[i, 0], &qv[i - 1, 0], sizeof(double) * _MODEL.n)
                status = bm_state_derivative(work.w, &yv[i, 0], _row(rv, i), _ptr(pv),
                                             &qv[i, 0], &uv[i, 0], &dv[i, 0], _wrow(lv, i),
                                             tol, maxit)
                if status < 0:
                    bad = i
                    break
        if bad >= 0:
            _check(status, f"state derivative at row {bad}")
        if single:
            return ydot[0], qa[0], ua[0], lam[0]
        return ydot, qa, ua, lam

    def event(self, str kind, which, double level=0.0, int direction=0, bint terminal=False,
              name=None):
        """One event for ``integrate``: the zero crossing of value - level.

        kind "function": a generated event function (``event_names``);
        "multiplier": a constraint multiplier lam_i (constraint name or index);
        "state": an entry of the reduced state y (``state_names`` or index).
        direction +1 counts rising crossings only, -1 falling only, 0 both;
        a terminal event ends the run there.
        """
        names = {"function": self.event_names,
                 "multiplier": (self.manifest["constraints"]["holonomic"]
                                + self.manifest["constraints"]["nonholonomic"]),
                 "state": self.state_names}
        if kind not in names:
            raise ValueError(f"event kind must be one of {sorted(names)}, got {kind!r}")
        options = names[kind]
        if isinstance(which, str):
            if which not in options:
                raise ValueError(f"no {kind} named {which!r}; have {options}")
            index = options.index(which)
        else:
            index = int(which)
            if not 0 <= index < len(options):
                raise ValueError(f"{kind} index must be in 0..{len(options) - 1}, got {which}")
        if direction not in (-1, 0, 1):
            raise ValueError(f"event direction must be -1, 0 or +1, got {direction}")
        if not np.isfinite(level):
            raise ValueError(f"event level must be finite, got {level}")
        label = name if name is not None else (
            f"{options[index]}" + (f" = {level:g}" if level != 0.0 else ""))
        return {"kind": kind, "index": index, "level": float(level), "direction": direction,
                "terminal": bool(terminal), "name": str(label)}

    def _events(self, events):
        codes = {"function": 0, "multiplier": 1, "state": 2}
        specs = []
        for e in events:
            if isinstance(e, dict):  # as event() returns it, or with "which"
                e = dict(e)
                if "index" in e:
                    e["which"] = e.pop("index")
                specs.append(self.event(**e))
            else:
                specs.append(self.event(*e))
        table = np.zeros(len(specs), dtype=np.dtype(
            [("kind", np.intc), ("index", np.intc), ("direction", np.intc),
             ("terminal", np.intc), ("level", np.float64)], align=True))  # = bm_event
        for k, e in enumerate(specs):
            table[k] = (codes[e["kind"]], e["index"], e["direction"], e["terminal"], e["level"])
        return specs, table

    def _inputs(self, inputs, r):
        """(times, values) float64 arrays of the input table, or of constant r."""
        if inputs is None:
            return None, np.ascontiguousarray(
                _vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r"))
        try:
            times, table = inputs
        except (TypeError, ValueError):
            raise ValueError("inputs must be a pair (times, table)") from None
        times = _as_float(times, "inputs times")
        table = _as_float(table, "inputs table")
        if table.ndim == 1 and _MODEL.n_r == 1:
            table = table.reshape(-1, 1)
        if times.ndim != 1 or times.shape[0] < 1:
            raise ValueError("inputs times must be a 1-D array of at least one time")
        if table.shape != (times.shape[0], _MODEL.n_r):
            raise ValueError(f"inputs table must have shape ({times.shape[0]}, {_MODEL.n_r}) "
                             f"(one row per time, one column per input), got {table.shape}")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(table))):
            raise ValueError("inputs times and table must be finite")
        if np.any(np.diff(times) <= 0):
            raise ValueError("inputs times must be strictly increasing")
        return np.ascontiguousarray(times), np.ascontiguousarray(table)

    def integrate(self, y0, t_eval, p, r=None, q_guess=None, double rtol=1e-10,
                  atol=1e-12, long max_steps=10_000_000, double tol=1e-13, *,
                  str method="dp5", inputs=None, events=None, int max_events=10_000,
                  bint partial=False, bint profile=False, str linear_solver="ours",
                  double max_step=0.0):
        """Integrate the reduced ODE natively, no Python per step.

        ``method="dp5"``: Dormand-Prince 5(4) with dense output (non-stiff);
        ``method="stiff"``: SUNDIALS CVODE (BDF, difference-quotient Jacobian).
        ``inputs=(times, table)``: r(t) piecewise linear in the table's rows
        (held at the end rows outside), instead of the constant ``r``; no
        step straddles a breakpoint. ``events``: list of ``event(...)``
        dicts (or their argument tuples), located by the integrator.

        Returns (Y, info): Y at each t_eval (fewer rows when a terminal event
        ended the run first); info has steps, rejected, evaluations,
        jacobians, "t" (the times of Y), "q_rows" (per row of Y, the full
        coordinates of the last right-hand side before it: a close warm start
        for ``state_derivative``), "t_stop", "y_stop" (the final state),
        "q_stop" (full coordinates there), "events" (list of {name, index,
        time, y} in time order) and "termination" ({name, time} or None).
        A failure raises NativeModelError, unless ``partial``: then the rows
        up to the failure return, with info["failure"] = {message, time}.

        ``atol``: one absolute tolerance, or (``method="stiff"``) one per
        entry of y (states of different scale: angles, wheel angles, slips).
        ``profile`` (stiff): info["limiting"], how often each entry of y had
        the largest weighted local error estimate at an output time (the
        entries that limit the step size), and info["cvode"], CVODE's
        counters (error-test and Newton failures, Newton iterations,
        right-hand sides of the difference Jacobians, event evaluations).
        ``linear_solver`` (stiff): "ours" (bm_cvode_dense.h, row-major LU) or
        "sundials" (SUNLinSol_Dense), the baseline of bench/bench_braking.py.
        ``max_step`` > 0: no step longer (0: none), so that a feature of a
        lookup table (a road profile's piece) is not stepped over.
        """
        cdef int ny = self.layout.w.ny
        if method not in ("dp5", "stiff"):
            raise ValueError(f"method must be 'dp5' or 'stiff', got {method!r}")
        if linear_solver not in ("ours", "sundials"):
            raise ValueError(f"linear_solver must be 'ours' or 'sundials', got {linear_solver!r}")
        cdef const double[::1] yv = _vector(y0, ny, "y0")
        times = _as_float(t_eval, "t_eval")
        if times.ndim != 1 or times.shape[0] < 2:
            raise ValueError("t_eval must be a 1-D array of at least two times")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError("t_eval must be finite and strictly increasing")
        atol_arr = _as_float(atol, "atol")
        if np.ndim(atol) == 0:
            atol_vec = None
            atol_arr = atol_arr.reshape(1)
        elif atol_arr.shape == (ny,):
            if method != "stiff":
                raise ValueError("a vector atol needs method='stiff'")
            atol_vec = atol_arr
        else:
            raise ValueError(f"atol must be a number or have shape ({ny},), got "
                             f"{np.shape(atol)}")
        if not (rtol > 0 and np.all(atol_arr > 0) and np.all(np.isfinite(atol_arr))):
            raise ValueError(f"rtol and atol must be positive, got {rtol}, {atol}")
        if not (max_step >= 0 and np.isfinite(max_step)):
            raise ValueError(f"max_step must be a non-negative number of seconds (0: none), "
                             f"got {max_step}")
        cdef double atol_s = float(atol_arr[0])
        cdef const double[::1] atol_v = atol_arr
        limiting = np.zeros(ny, dtype=np.int_)
        cdef long[::1] limv = limiting
        if max_steps < 1 or max_events < 0:
            raise ValueError("max_steps must be positive and max_events not negative")
        specs, table = self._events(events or [])
        in_times, in_values = self._inputs(inputs, r)
        cdef const double[::1] tv = times
        cdef const double[::1] pv = _vector(p, _MODEL.n_p, "p")
        cdef const double[::1] itv = in_times if in_times is not None else np.zeros(0)
        cdef const double[::1] cv = in_values.reshape(-1)
        qa = np.array(_vector(np.zeros(_MODEL.n) if q_guess is None else q_guess,
                              _MODEL.n, "q_guess"))
        cdef double[::1] qv = qa
        cdef int count = times.shape[0], cap = max_events
        out = np.empty((count, ny))
        q_rows = np.empty((count, _MODEL.n))
        cdef double[:, ::1] qrv = q_rows
        y_stop = np.empty(ny)
        log_t = np.empty(max(cap, 1))
        log_which = np.zeros(max(cap, 1), dtype=np.intc)
        log_y = np.empty((max(cap, 1), ny))
        cdef double[:, ::1] ov = out, lyv = log_y
        cdef double[::1] ysv = y_stop, ltv = log_t
        cdef int[::1] lwv = log_which
        cdef bm_event[::1] ev = table  # Cython checks the layout against bm_event
        cdef bm_inputs spec
        spec.n_times = itv.shape[0]
        spec.times = _ptr(itv)
        spec.values = _ptr(cv)
        cdef bm_event_log log
        log.capacity = cap
        log.t, log.which, log.y = &ltv[0], &lwv[0], &lyv[0, 0]
        cdef _Work work = self._work()
        cdef bm_problem P
        cdef bm_integration_stats stats
        cdef int status, stiff = method == "stiff", n_ev = len(specs)
        if bm_problem_init(&P, work.w, _ptr(pv), spec, &ev[0] if n_ev else NULL, n_ev,
                           &qv[0], tol) < 0:
            raise MemoryError("bikemodels: cannot allocate the integration workspace")
        if atol_vec is not None:
            P.atol_vector = &atol_v[0]
        if profile and stiff:
            P.limiting = &limv[0]
        P.sundials_dense = linear_solver == "sundials"
        P.max_step = max_step
        P.q_rows = &qrv[0, 0]
        try:
            with nogil:
                if stiff:
                    status = bm_integrate_cvode(&P, &yv[0], &tv[0], count, rtol, atol_s,
                                                max_steps, &ov[0, 0], &ysv[0], &log, &stats)
                else:
                    status = bm_integrate_dp5(&P, &yv[0], &tv[0], count, rtol, atol_s,
                                              max_steps, &ov[0, 0], &ysv[0], &log, &stats)
        finally:
            bm_problem_free(&P)
        failure = None
        if status < 0:
            detail = stats.message.decode("utf-8", "replace") if status == -13 else ""
            reason = _ERRORS.get(status, 'error %d' % status) + (f" ({detail})" if detail else "")
            if not partial:
                raise NativeModelError(f"integration ({method}) at t = {stats.t_failed}: {reason}")
            failure = {"message": reason, "time": float(stats.t_failed)}
        found = [{"name": specs[log_which[k]]["name"], "index": int(log_which[k]),
                  "time": float(log_t[k]), "y": log_y[k].copy()}
                 for k in range(stats.n_found)]
        termination = None
        if stats.terminal >= 0:
            termination = {"name": specs[stats.terminal]["name"], "index": stats.terminal,
                           "time": float(stats.t_stop)}
        info = {"steps": stats.steps, "rejected": stats.rejected,
                "evaluations": stats.evaluations, "jacobians": stats.jacobians,
                "t": times[:stats.n_out].copy(), "q_rows": q_rows[:stats.n_out],
                "t_stop": float(stats.t_stop),
                "y_stop": y_stop, "q_stop": qa, "events": found, "termination": termination,
                "failure": failure}
        if stiff:  # CVODE's counters, for profiling
            info["cvode"] = {"err_fails": stats.err_fails, "conv_fails": stats.conv_fails,
                             "newton_iters": stats.newton_iters,
                             "jac_evaluations": stats.jac_evaluations,
                             "event_evaluations": stats.event_evaluations,
                             "last_order": stats.last_order}
            if profile:
                info["limiting"] = limiting
        return out[:stats.n_out], info

    def plant(self, y0, p, q_guess=None, r=None, int substeps=1, double rtol=1e-3,
              atol=1e-6, max_substeps=None, double tol=1e-13, jacobian_reuse=1):
        """A fixed-step plant (see ``Plant``) starting at reduced state y0."""
        return Plant(self, y0, p, q_guess, r, substeps, rtol, atol, max_substeps, tol,
                     jacobian_reuse)

    def ode_function(self, p, r=None, q_guess=None, double tol=1e-13, int maxit=50, *,
                     inputs=None):
        """A fast ``f(t, y)`` for scipy.integrate, parameters bound.

        ``inputs=(times, table)`` makes r(t) the table interpolated in C, as
        ``integrate`` does (else r is constant).
        """
        return OdeFunction(self, p, r, q_guess, tol, maxit, inputs)


cdef class OdeFunction:
    """y' = f(t, y) of the reduced ODE with parameters and inputs bound.

    Keeps the last dependent coordinates as the next Newton start, so each
    call usually projects in one or two iterations. That warm start is one
    integration's state: a call while another thread's call runs is refused
    (ConcurrentUseError), as for a Plant.
    """

    cdef NativeModel model
    cdef _Work work  # its own: an OdeFunction is one integration's state
    cdef bint busy
    cdef double[::1] p, r, q, u, lam
    cdef const double[::1] in_times, in_values
    cdef bm_inputs table
    cdef double tol
    cdef int maxit, ny
    cdef public long calls

    def __init__(self, NativeModel model, p, r, q_guess, double tol, int maxit, inputs=None):
        self.model = model
        self.work = model._work()
        self.table.n_times, self.table.times, self.table.values = 0, NULL, NULL
        if inputs is not None:
            times, values = model._inputs(inputs, None)
            self.in_times, self.in_values = times, values.reshape(-1)
            self.table.n_times = times.shape[0]
            self.table.times, self.table.values = _ptr(self.in_times), _ptr(self.in_values)
        self.p = np.array(_vector(p, _MODEL.n_p, "p"))
        self.r = np.array(_vector(np.zeros(_MODEL.n_r) if r is None else r, _MODEL.n_r, "r"))
        self.q = np.array(_vector(np.zeros(_MODEL.n) if q_guess is None else q_guess,
                                  _MODEL.n, "q_guess"))
        self.u = np.zeros(_MODEL.n)
        self.lam = np.zeros(_MODEL.m)
        self.tol, self.maxit = tol, maxit
        self.ny = self.work.w.ny
        self.calls = 0

    def __call__(self, double t, y):
        cdef const double[::1] yv = y if (type(y) is np.ndarray and y.dtype == np.float64
                                          and y.ndim == 1 and y.flags.c_contiguous) \
            else _vector(y, self.ny, "y")
        if yv.shape[0] != self.ny:
            raise ValueError(f"y must have shape ({self.ny},), got {np.shape(y)}")
        out = np.empty(self.ny)
        cdef double[::1] ov = out
        cdef int status
        if self.busy:  # the GIL makes this test and the set below one step
            raise ConcurrentUseError("right-hand side: in use by another thread's call; "
                                     "one OdeFunction is one integration: give each thread "
                                     "its own (NativeModel.ode_function)")
        self.busy = True
        try:
            with nogil:
                if self.table.n_times > 0:
                    bm_inputs_at(&self.table, _MODEL.n_r, t, &self.r[0])
                status = bm_state_derivative(self.work.w, &yv[0], _ptr(self.r), _ptr(self.p),
                                             &self.q[0], &self.u[0], &ov[0],
                                             NULL if _MODEL.m == 0 else &self.lam[0],
                                             self.tol, self.maxit)
        finally:
            self.busy = False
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


cdef class Plant:
    """A real-time plant: the model with its state, advanced by fixed steps.

    ``step(dt, r)`` holds the inputs r over the step and advances the state
    by ``substeps`` steps of ROS2 (an L-stable linearly implicit method of
    order 2, stable on stiff dynamics at any step size): one difference
    Jacobian (n_y + 1 right-hand sides) and one LU per call plus 2
    right-hand sides per substep, no iteration. With ``rtol`` > 0 each
    substep's embedded error estimate is checked against ``rtol`` and
    ``atol`` (a number or n_y numbers); a substep above them is redone at
    half the step with a new Jacobian, up to ``max_substeps`` substeps per
    call (default 16 x substeps), so the cost of a step stays bounded:
    at most 1 + log2(max_substeps / substeps) Jacobians (one more, and the
    call redone without control, should the model fail to evaluate a state
    there). ``rtol=0``: no error control, a fixed cost.
    ``jacobian_reuse`` (with rtol > 0): calls one Jacobian may serve. ROS2
    is a W-method, of order 2 with any matrix in W, so an older Jacobian
    keeps the order; a substep it fails is first redone at the same step
    with a new Jacobian (one substep more per call at most), then halved as
    above. 1: a new Jacobian every call. ``y``, ``q``, ``u``, ``lam``, ``x``
    are the state after the last step (q, u full; lam the constraint forces).

    One plant is one simulation: a call made while another thread's call
    runs (the step itself runs without the GIL) is refused with
    ConcurrentUseError, and the state and clock stay those of the running
    call. Refused rather than queued behind a lock: steps of one simulation
    from several threads would interleave in an arbitrary order, each with
    the inputs of whichever thread came last; give each thread its own
    plant, or serialise the calls in the caller.
    """

    cdef _Work work
    cdef bint busy
    cdef bm_problem P
    cdef bint ready
    cdef double[::1] pv, qv, yv, scratch, atolv
    cdef int[::1] piv
    cdef object q_arr, y_arr, p_arr
    # read-only: the clock counts the steps taken, and the step settings are
    # checked once, in __init__ (a NaN clock or zero substeps reached the C step)
    cdef readonly double t
    cdef readonly int substeps, max_substeps
    cdef readonly double rtol
    cdef bm_integration_stats counts
    cdef bm_jacobian_reuse reuse

    def __init__(self, NativeModel model, y0, p, q_guess=None, r=None, int substeps=1,
                 double rtol=1e-3, atol=1e-6, max_substeps=None, double tol=1e-13,
                 jacobian_reuse=1):
        cdef int ny = model.layout.w.ny
        if substeps < 1:
            raise ValueError(f"substeps must be at least 1, got {substeps}")
        if not (isinstance(jacobian_reuse, (int, np.integer))
                and not isinstance(jacobian_reuse, bool) and 1 <= jacobian_reuse <= 1_000_000):
            raise ValueError(f"jacobian_reuse must be an integer from 1 to 1000000 (calls "
                             f"per Jacobian), got {jacobian_reuse!r}")
        self.reuse.max_calls, self.reuse.calls, self.reuse.gamma_h = jacobian_reuse, 0, 0.0
        if not (rtol >= 0 and np.isfinite(rtol)):
            raise ValueError(f"rtol must be a non-negative number (0: no error control), "
                             f"got {rtol}")
        limit = 16 * substeps if max_substeps is None else max_substeps
        if not (isinstance(limit, (int, np.integer)) and substeps <= limit <= 1_000_000):
            raise ValueError(f"max_substeps must be an integer from substeps ({substeps}) "
                             f"to 1000000, got {max_substeps!r}")
        tols = np.broadcast_to(np.asarray(atol, dtype=np.float64), (ny,)) \
            if np.ndim(atol) == 0 else np.asarray(atol, dtype=np.float64)
        if tols.shape != (ny,) or not np.all(np.isfinite(tols) & (tols > 0)):
            raise ValueError(f"atol must be a positive number or {ny} positive numbers")
        self.atolv = np.array(tols)
        self.rtol, self.max_substeps = rtol, limit
        self.work = model._work()
        self.y_arr = np.array(_vector(y0, ny, "y0"))
        self.p_arr = np.array(_vector(p, _MODEL.n_p, "p"))
        self.q_arr = np.array(_vector(np.zeros(_MODEL.n) if q_guess is None else q_guess,
                                      _MODEL.n, "q_guess"))
        self.yv, self.pv, self.qv = self.y_arr, self.p_arr, self.q_arr
        self.scratch = np.empty(ny * (2 * ny + 7) + _MODEL.n)  # bm_fixed_step's work
        self.piv = np.empty(max(ny, 1), dtype=np.intc)
        self.t, self.substeps = 0.0, substeps
        memset(&self.counts, 0, sizeof(self.counts))
        cdef bm_inputs spec
        spec.n_times, spec.times, spec.values = 0, NULL, NULL
        if bm_problem_init(&self.P, self.work.w, _ptr(self.pv), spec, NULL, 0, &self.qv[0],
                           tol) < 0:
            raise MemoryError("bikemodels: cannot allocate the plant")
        self.ready = True
        self._set_inputs(r)
        cdef int status
        with nogil:  # q, u, lam consistent with y0
            status = bm_rhs(&self.P, 0.0, &self.yv[0], &self.scratch[0])
        _check(status, "plant initial state")

    def __dealloc__(self):
        if self.ready:
            bm_problem_free(&self.P)

    cdef _set_inputs(self, r):
        cdef const double[::1] rv = _vector(np.zeros(_MODEL.n_r) if r is None else r,
                                            _MODEL.n_r, "r")
        cdef int j
        for j in range(_MODEL.n_r):
            self.P.r[j] = rv[j]

    cdef _claim(self, what):
        """Mark the plant in use by this call (the GIL makes test and set one
        step); a second thread's call meanwhile is refused."""
        if self.busy:
            raise ConcurrentUseError(f"plant {what}: the plant is in use by another thread's "
                                     "call; one plant is one simulation: give each thread its "
                                     "own plant, or serialise the calls")
        self.busy = True

    def step(self, double dt, r=None):
        """Advance by dt [s] with inputs r held (None: keep the last); returns y."""
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"dt must be a positive number of seconds, got {dt}")
        self._claim("step")
        cdef int status
        try:
            if r is not None:
                self._set_inputs(r)
            with nogil:
                status = bm_fixed_step(&self.P, self.t, &self.yv[0], dt, self.substeps,
                                       self.max_substeps, self.rtol, _ptr(self.atolv),
                                       &self.scratch[0], &self.piv[0], &self.reuse,
                                       &self.counts)
            # (a failed step leaves y and q as they were before it)
            _check(status, f"plant step at t = {self.t}")
            self.t += dt
            return np.array(self.yv)
        finally:
            self.busy = False

    def run(self, double dt, long steps, controller, user=None, r_min=None, r_max=None):
        """Close the loop with a compiled controller, no Python per step.

        Before each of up to ``steps`` steps of ``dt`` the controller (a C
        function as a ctypes function of the ``CONTROLLER`` prototype) gets
        the time, the reduced state y, the full q and u and the inputs r
        (holding their last values) and ``user`` (None, an address or a
        ctypes object), writes r for the step and returns 0 to go on or
        anything else to stop. Each step is ``step(dt)``: same method,
        control and Jacobian reuse. ``r_min``, ``r_max``: lower and upper
        bounds of the inputs (n_r numbers each, -inf / inf for none); an
        input outside its bounds, or not finite, stops the run with
        ParameterError naming it. Returns
        (t, Y, R): the times of Y's rows (the first the state before the
        run), the states there, and the inputs held over each step (one row
        fewer). A failing step raises NativeModelError; the plant keeps the
        state before it."""
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"dt must be a positive number of seconds, got {dt}")
        if not 1 <= steps <= MAX_RUN_STEPS:
            raise ValueError(f"steps must be from 1 to {MAX_RUN_STEPS} per run, got {steps}")
        cdef size_t address = _controller_address(controller)
        cdef size_t user_address = _user_address(user)
        cdef int ny = self.work.w.ny, n_r = _MODEL.n_r, stopped = 0, status
        lower = _input_bounds(r_min, "r_min", n_r, -np.inf)
        upper = _input_bounds(r_max, "r_max", n_r, np.inf)
        if np.any(lower > upper):
            raise ParameterError("r_max", "must not be below r_min")
        cdef const double[::1] lv = lower, uv = upper
        Y = np.empty((steps + 1, ny))
        R = np.empty((steps, max(n_r, 1)))
        cdef double[:, ::1] yr = Y, rr = R
        cdef double t0 = self.t, t = self.t
        cdef long taken = 0
        self._claim("run")
        try:
            with nogil:
                status = bm_fixed_step_loop(&self.P, &t, &self.yv[0], dt, steps, self.substeps,
                                            self.max_substeps, self.rtol, _ptr(self.atolv),
                                            &self.scratch[0], &self.piv[0], &self.reuse,
                                            <bm_controller>address, <void *>user_address,
                                            &lv[0], &uv[0], &yr[0, 0], &rr[0, 0], &taken,
                                            &stopped, &self.counts)
            self.t = t
        finally:
            self.busy = False
        if status == -14 or (status == -5 and not np.all(np.isfinite(R[taken, :n_r]))):
            names = _MANIFEST["inputs"] if "inputs" in _MANIFEST else []
            row = R[taken, :n_r]
            j = next(k for k in range(n_r)
                     if not (lower[k] <= row[k] <= upper[k]) or not np.isfinite(row[k]))
            name = names[j]["name"] if j < len(names) and isinstance(names[j], dict) \
                else f"r[{j}]"
            what = "not finite" if not np.isfinite(row[j]) else \
                f"below its lower bound {lower[j]:g}" if row[j] < lower[j] else \
                f"above its upper bound {upper[j]:g}"
            raise ParameterError(name, f"the controller set {row[j]:g} at t = {t:g} s "
                                       f"(step {taken + 1}): {what}")
        if status < 0:
            _check(status, f"plant run, step {taken + 1} at t = {t}")
        times = t0 + dt * np.arange(taken + 1)
        return times, Y[:taken + 1], R[:taken, :n_r]

    # The state, read only between calls (a running step writes it).
    @property
    def y(self):
        self._idle("y")
        return np.array(self.yv)

    @property
    def q(self):
        self._idle("q")
        return np.array(self.qv)

    @property
    def u(self):
        self._idle("u")
        return np.array(<double[:_MODEL.n]> self.P.u)

    @property
    def lam(self):
        self._idle("lam")
        return np.array(<double[:_MODEL.m]> self.P.lam) if _MODEL.m else np.zeros(0)

    @property
    def x(self):
        return self.y[self.work.w.n_iq + self.work.w.n_iu:]

    @property
    def r(self):
        self._idle("r")
        return np.array(<double[:_MODEL.n_r]> self.P.r) if _MODEL.n_r else np.zeros(0)

    cdef _idle(self, what):
        if self.busy:
            raise ConcurrentUseError(f"plant {what}: read while another thread's call steps "
                                     "the plant; read it between calls")

    @property
    def stats(self):
        """Totals since the plant was made: substeps, right-hand sides, Jacobians,
        substeps redone at half the step (``rejected``) and substeps accepted
        above the tolerance at the max_substeps bound (``over_tolerance``)."""
        return {"steps": self.counts.steps, "evaluations": self.counts.evaluations,
                "jacobians": self.counts.jacobians, "rejected": self.counts.rejected,
                "over_tolerance": self.counts.err_fails}
