"""Calibration of the braking model to a measured run: weighted least squares.

    >>> from bikemodels import braking
    >>> cal = braking.calibrate(braking.assemble("test_rider"), "run.csv",
    ...                         parameters=["mu_pad", "c_fork"])
    >>> cal.estimates, cal.standard_errors, cal.residual_rms

The model is driven by the measured pressure (time 0 = the measurement's
first row = the start of braking, after the manoeuvre's free roll) and
sampled at the measurement's times; each residual is (model - measured) /
sigma of its signal, sigma given or estimated from the data (the spread of
second differences: white noise of sigma gives 6 sigma^2, a smooth signal
sampled fast next to nothing). scipy's least_squares (trust region
reflective) fits the named slots of the model's parameter vector within
bounds (default braking.limits); unless ``speed`` is given, the speed at
the start of braking is fitted with them. Standard errors come from the
Jacobian at the optimum, scaled by the reduced chi-square.

The Jacobian is least_squares' own 2-point finite difference, its
columns' simulations on ``workers`` threads (the native integration runs
without the GIL; each thread has its own model, given each trial's
parameters in place: BrakingModel.set_parameters, which keeps the static
equilibrium when a trial's change leaves it as it was, e.g. a damper or
the pad friction). ``filter_cutoff`` passes measured and simulated signals
alike through a zero-phase Butterworth low-pass before the residual; the
noise sigma stays that of the raw data, and the reduced chi-square counts
the filtered noise's variance (noise_gain), so standard errors hold for
parameters whose effect lies in the pass band.

What can be fitted: any slot of the parameter vector (BrakingParameters.values:
brake hardware mu_pad, A_piston, ...; the fork, tyre springs and masses; the
passive rider's spring-dampers k_arm, c_arm, k_leg, ..., k_seat, c_seat);
a tyre key without its wheel's suffix (LMUX) for both wheels; and the
geometry that sets the rider's posture (POSTURE_KEYS: saddle G_x, G_z, grip
H_x, H_z, segment lengths, fixed angles psi_*), the posture solved again at
each trial. The springs' rest (rest_*, L0_arm, L0_leg) follows the posture.

Calibration is what a user does with their own data; it is no validation
of the model (tests/data/published/braking.md).
"""
from __future__ import annotations

import math
import os
import threading
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import butter, sosfiltfilt

from ..errors import BikemodelsError, BikemodelsWarning, ParameterError
from . import limits
from .manoeuvre import BrakingResult, Manoeuvre, run
from .measurement import Measurement, read_measurement_csv
from .model import BrakingModel
from .parameters import TYRE_KEYS, BrakingParameters
from .sensors import SensorSpec

#: The slots that set the rider's posture (solve_posture reads them): a fit
#: of any of them solves the posture again at every trial and relaxes the
#: springs in it (BrakingParameters.with_posture_values); the rest angles
#: and lengths (rest_*, L0_arm, L0_leg) follow and are not fitted.
POSTURE_KEYS = frozenset({
    "B_x", "B_z", "G_x", "G_z", "H_x", "H_z", "pedal_dx", "pedal_dz", "hip_dx", "hip_dz",
    "psi_foot", "psi_pelvis", "psi_hand", "ball_a", "ball_n", "L_thigh", "L_shank", "L_pelvis",
    "L_grip", "L_upper_arm", "L_lower_arm", "L_torso",
})
_RELAXED = ("L0_arm", "L0_leg")  # and rest_*: the springs' rest, from the posture
#: A parameter is unidentifiable when this relative change of it changes the
#: weighted sum of squares by less than one (less than the noise) ...
EFFECT_STEP = 0.1
#: ... or when its estimate correlates above this with another's.
MAX_CORRELATION = 0.95
#: Relative step of the finite-difference Jacobian, in the scaled parameters:
#: far above the integrator's noise at the calibration's tolerance.
DIFF_STEP = 1e-5
#: Order of the Butterworth low-pass of ``filter_cutoff`` (run forwards and
#: backwards by sosfiltfilt: zero phase, twice the order in attenuation).
FILTER_ORDER = 4
SPEED = "speed"  # the start speed's name among the estimates [m/s]


class CalibrationWarning(BikemodelsWarning):
    """A fitted parameter the measurement cannot identify: its effect below
    the noise, or its estimate correlated above MAX_CORRELATION with another's."""


@dataclass
class Calibration:
    """The result of :func:`calibrate`.

    Attributes
    ----------
    names : list of str
        The fitted parameters, in the order of the estimates and of the
        correlation matrix; ``speed`` last when the start speed was fitted.
    estimates : dict
        Name -> value at the optimum (SI units; ``speed`` in m/s).
    standard_errors : dict
        Name -> standard error (SI units; from the Jacobian at the optimum,
        scaled by the reduced chi-square; inf for a parameter without effect).
    correlation : numpy.ndarray
        The estimates' correlation matrix (NaN for a parameter without effect).
    residual_rms : dict
        Signal -> RMS of measured minus fitted (SI units, unfiltered).
    sigma : dict
        Signal -> the noise the residuals were weighted by (SI units).
    unidentifiable : dict
        Name -> why the measurement cannot identify it (also warned,
        :class:`CalibrationWarning`).
    cost : float
        Half the weighted sum of squares at the optimum.
    reduced_chi_square : float
        The weighted sum of squares over the residuals' degrees of freedom
        (about 1 when the model fits to the noise).
    simulations : int
        Runs of the model the fit took (every start).
    starts : list of dict
        Per start: ``{"start", "estimates", "cost"}``, or ``{"start",
        "error"}`` where the model failed.
    parameters : ~bikemodels.braking.parameters.BrakingParameters
        The parameters at the optimum.
    result : ~bikemodels.braking.manoeuvre.BrakingResult
        The run at the optimum.
    fitted : dict
        Signal -> the model's values at the measurement's times (SI units,
        unfiltered).
    measurement : ~bikemodels.braking.measurement.Measurement
        What was fitted.
    filter_cutoff : float or None
        The low-pass cutoff [Hz] the residuals were taken through, or None.
    """

    names: list
    estimates: dict
    standard_errors: dict
    correlation: np.ndarray
    residual_rms: dict
    sigma: dict
    unidentifiable: dict  # name -> why
    cost: float  # half the weighted sum of squares
    reduced_chi_square: float
    simulations: int
    starts: list  # per start: {"start", "estimates", "cost"} or {"start", "error"}
    parameters: BrakingParameters
    result: BrakingResult
    fitted: dict  # signal -> model values at the measurement's times
    measurement: Measurement = field(repr=False)
    filter_cutoff: float | None = None  # Hz

    def to_dict(self):
        """The fit as plain data (JSON-ready; a non-finite number as None).

        Returns
        -------
        dict
            ``estimates``, ``standard_errors``, ``correlation`` (``names``
            and ``matrix``), ``residual_rms``, ``sigma``, ``unidentifiable``,
            ``cost``, ``reduced_chi_square``, ``simulations``, ``starts``,
            ``filter_cutoff`` (SI units, as the attributes).
        """
        def number(x):
            return float(x) if math.isfinite(x) else None

        return {
            "estimates": {k: float(v) for k, v in self.estimates.items()},
            "standard_errors": {k: number(v) for k, v in self.standard_errors.items()},
            "correlation": {"names": list(self.names),
                            "matrix": [[number(x) for x in row] for row in self.correlation]},
            "residual_rms": dict(self.residual_rms), "sigma": dict(self.sigma),
            "unidentifiable": dict(self.unidentifiable), "cost": self.cost,
            "reduced_chi_square": self.reduced_chi_square, "simulations": self.simulations,
            "starts": self.starts, "filter_cutoff": self.filter_cutoff,
        }


def calibrate(model_or_parameters, measurement, parameters, bounds=None, sigma=None,
              speed=None, starts=1, seed=0, rtol=1e-7, sensors=None, workers=None,
              filter_cutoff=None) -> Calibration:
    """Fit model parameters to a measured braking run (weighted least squares).

    Parameters
    ----------
    model_or_parameters : BrakingModel or BrakingParameters
        The model (its road is kept) or its parameters
        (:class:`~bikemodels.braking.model.BrakingModel`,
        :class:`~bikemodels.braking.parameters.BrakingParameters`); their
        values start the fit.
    measurement : ~bikemodels.braking.measurement.Measurement or path
        The measured run, or its CSV file (:func:`read_measurement_csv`).
    parameters : str or list of str
        The parameters to fit: slots of ``BrakingParameters.values``
        (``mu_pad``, ``c_fork``, ``k_arm`` ...), a tyre key without its
        wheel's suffix (``LMUX``: both wheels) or a posture key
        (:data:`POSTURE_KEYS`).
    bounds : dict, optional
        Name -> (lo, hi) in SI units; default the braking limits (required
        for a slot without limits), never wider than them.
    sigma : dict, optional
        Signal -> its noise (SI units); default estimated from the data
        (:func:`noise_estimate`).
    speed : float, optional
        The speed at the start of braking [m/s]; default fitted, from the
        first speed sample.
    starts : int, optional
        Fits from that many starts (the given values, then points drawn
        with ``seed`` in the bounds, log-uniform over a wide range); the
        lowest cost is kept.
    seed : int, optional
        Seed of the drawn starts.
    rtol : float, optional
        The integrator's relative tolerance (absolute: ``rtol`` / 100).
    sensors : ~bikemodels.braking.sensors.SensorSpec, optional
        The test bike's instruments (pulse-wheel teeth, time-out ...),
        whose readings the measurement's imu and pulse columns are fitted
        against; default ``SensorSpec()``.
    workers : int, optional
        Threads for the finite-difference Jacobian's simulations (one per
        fitted parameter and iteration, run concurrently: the integration
        releases the GIL); default every available core, at most one per
        fitted parameter; 1: serial. The estimates do not depend on it.
    filter_cutoff : float, optional
        Cutoff [Hz] of a zero-phase low-pass (Butterworth of order
        :data:`FILTER_ORDER`, scipy.signal.sosfiltfilt) that measured and
        simulated signals pass alike before the residual, below half the
        sample rate; default none. For signals that ring above what the
        fit should follow (an IMU's specific force near lock-up).

    Returns
    -------
    Calibration

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the parameter, bound, signal or option that is unknown or out
        of range (before any simulation).
    ~bikemodels.errors.FileFormatError
        For a measurement CSV that cannot be read.
    ~bikemodels.errors.BikemodelsError
        If the model fails (from every start, with ``starts`` > 1).

    Warns
    -----
    CalibrationWarning
        Naming each parameter the measurement cannot identify.
    """
    base, road = _base(model_or_parameters)
    if not isinstance(measurement, Measurement):
        measurement = read_measurement_csv(measurement)
    names = _names(parameters, base)
    lo, hi = _bounds(names, bounds, base)
    x0 = np.clip([base.value(n) for n in names], lo, hi)
    if speed is None:
        lo, hi = np.append(lo, 0.01), np.append(hi, limits.MAX_SPEED)
        x0 = np.append(x0, np.clip(_first_speed(measurement), lo[-1], hi[-1]))
        names = names + [SPEED]
    else:
        limits.check_input("speed", speed, 0.0, limits.MAX_SPEED, "m/s")
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise ParameterError("starts", f"must be a whole number >= 1, got {starts!r}")
    if sensors is None:
        sensors = SensorSpec()
    if not isinstance(sensors, SensorSpec):
        raise ParameterError("sensors", f"must be a SensorSpec, got {type(sensors).__name__}")
    workers = _workers(workers, len(names))
    noise = _sigma(measurement, sigma)
    lowpass = _lowpass(filter_cutoff, measurement)
    problem = _Problem(base, road, measurement, names, speed, noise, rtol, sensors,
                       filter_cutoff, lowpass)
    scale = np.where(x0 != 0, np.abs(x0), hi - lo)
    best, tried = None, []
    # The Jacobian's columns (one simulation each, the integration without
    # the GIL) run on a pool of threads through least_squares' own finite
    # differences (workers=): the same steps and arithmetic as serially.
    pool = ThreadPoolExecutor(workers) if workers > 1 else None
    try:
        for start in _starts(x0, lo, hi, starts, seed, keep_last=speed is None):
            entry = {"start": dict(zip(names, map(float, start)))}
            try:
                sol = least_squares(lambda z: problem.residuals(z * scale), start / scale,
                                    bounds=(lo / scale, hi / scale), method="trf",
                                    diff_step=DIFF_STEP, xtol=1e-10, ftol=1e-8, gtol=1e-8,
                                    workers=None if pool is None else pool.map)
            except BikemodelsError as exc:  # the model failed at a start far off
                if starts == 1:
                    raise
                tried.append(dict(entry, error=str(exc)))
                continue
            tried.append(dict(entry, estimates=dict(zip(names, map(float, sol.x * scale))),
                              cost=float(sol.cost)))
            if best is None or sol.cost < best.cost:
                best = sol
    finally:
        if pool is not None:
            pool.shutdown()
    if best is None:
        raise BikemodelsError("calibration: the model failed from every start")
    x = best.x * scale
    jac = best.jac / scale  # d(weighted residual)/d(parameter)
    return problem.report(x, jac, float(best.cost), tried, lo, hi)


def _base(model_or_parameters):
    if isinstance(model_or_parameters, BrakingModel):
        return model_or_parameters.parameters, model_or_parameters.road
    if isinstance(model_or_parameters, BrakingParameters):
        return model_or_parameters, None
    raise ParameterError("model", f"must be a BrakingModel or BrakingParameters, got "
                                  f"{type(model_or_parameters).__name__}")


def _names(parameters, base):
    if isinstance(parameters, str):
        parameters = [parameters]
    names = list(parameters) if parameters is not None else []
    if not names:
        raise ParameterError("parameters", "name one or more parameters to fit")
    for name in names:
        if not isinstance(name, str) or (name not in base.values and name not in TYRE_KEYS):
            raise ParameterError(name if isinstance(name, str) else "parameters",
                                 "no such model parameter (the names of "
                                 "BrakingParameters.values, e.g. mu_pad, c_fork, k_fork; a "
                                 "tyre key without _F or _R, e.g. LMUX, fits both wheels')")
        if name in _RELAXED or name.startswith("rest_"):
            raise ParameterError(name, "follows from the rider's posture (the springs' rest); "
                                       "fit the geometry that sets the posture instead (e.g. "
                                       "G_x, H_z, psi_pelvis)")
    if len(set(names)) != len(names):
        raise ParameterError("parameters", "a parameter is named twice")
    return names


def _table_limits(name):
    for table in ("frame", "passive_rider", "model", "contact"):
        found = limits.limits_of(table, name)
        if found:
            return found
    return None


def _bounds(names, bounds, base):
    bounds = {} if bounds is None else dict(bounds)
    unknown = sorted(set(bounds) - set(names))
    if unknown:
        raise ParameterError(unknown[0], "bounds given for a parameter that is not fitted")
    lo, hi = [], []
    for name in names:
        allowed = _table_limits(name)
        pair = bounds.get(name, allowed)
        if pair is None:
            raise ParameterError(name, "has no default bounds (braking.limits); give them, "
                                       "bounds={name: (lo, hi)}")
        try:
            a, b = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ParameterError(name, f"bounds must be (lo, hi), got {pair!r}") from None
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise ParameterError(name, f"bounds must be finite with lo < hi, got {pair!r}")
        if allowed and (a < allowed[0] or b > allowed[1]):
            raise ParameterError(name, f"bounds ({a:g}, {b:g}) reach outside its limits "
                                       f"[{allowed[0]:g}, {allowed[1]:g}] (braking.limits)")
        lo.append(a)
        hi.append(b)
    return np.array(lo), np.array(hi)


def available_cores() -> int:
    """The cores this process may run on: ``calibrate``'s default workers.

    Returns
    -------
    int
        The CPU affinity's count where the system tells it, else the
        machine's.
    """
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _workers(workers, count):
    """Threads for the Jacobian's columns: default every core, at most one
    per fitted parameter (a column each)."""
    if workers is None:
        return max(1, min(available_cores(), count))
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("workers", f"must be a whole number >= 1 (1: serial), "
                                        f"got {workers!r}")
    return workers


def _lowpass(cutoff, measurement):
    """The zero-phase low-pass of ``filter_cutoff`` [Hz] as second-order
    sections at the measurement's sample rate, or None (no filter)."""
    if cutoff is None:
        return None
    rate = 1.0 / float(np.median(np.diff(measurement.time)))
    if isinstance(cutoff, bool) or not isinstance(cutoff, (int, float)) \
            or not (math.isfinite(cutoff) and 0 < cutoff < rate / 2):
        raise ParameterError("filter_cutoff", f"must lie in (0, {rate / 2:g}) Hz (below half "
                                              f"the measurement's {rate:g} Hz sample rate), "
                                              f"got {cutoff!r}")
    sos = butter(FILTER_ORDER, cutoff, fs=rate, output="sos")
    if measurement.time.size <= 3 * (2 * len(sos) + 1):  # sosfiltfilt's edge padding
        raise ParameterError("filter_cutoff", f"the measurement's {measurement.time.size} "
                                              "samples are too few to filter")
    return sos


def _first_speed(measurement):
    for name in ("vehicle_speed", "rear_wheel_speed", "front_wheel_speed", "rear_pulse_speed",
                 "front_pulse_speed"):
        if name in measurement.signals:
            return float(measurement.signals[name][0])
    raise ParameterError("speed", "the measurement has no speed signal: give the speed at "
                                  "the start of braking")


def noise_estimate(values) -> float:
    """The noise of a signal sampled fast: the spread (median absolute
    deviation, robust against a lock-up's kink) of its second differences
    over sqrt(6); floored at 1e-9 of the signal's size (a noise-free signal).

    Parameters
    ----------
    values : array_like
        The samples (any unit), at a uniform rate.

    Returns
    -------
    float
        The noise's standard deviation (the samples' unit).
    """
    d2 = np.diff(np.asarray(values, dtype=float), 2)
    spread = 1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6) if d2.size else 0.0
    return float(max(spread, 1e-9 * max(np.max(np.abs(values)), 1e-3)))


def _sigma(measurement, sigma):
    sigma = {} if sigma is None else dict(sigma)
    unknown = sorted(set(sigma) - set(measurement.signals))
    if unknown:
        raise ParameterError("sigma", f"{unknown[0]!r} is not a measured signal; measured: "
                                      f"{', '.join(measurement.signals)}")
    out = {}
    for name, values in measurement.signals.items():
        if name in sigma:
            value = sigma[name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not (math.isfinite(value) and value > 0):
                raise ParameterError("sigma", f"{name}: must be a positive number, "
                                              f"got {value!r}")
            out[name] = float(value)
        else:
            out[name] = noise_estimate(values)
    return out


def _starts(x0, lo, hi, count, seed, keep_last):
    """The given start, then ``count - 1`` drawn in the bounds; ``keep_last``:
    the last entry (the fitted start speed) stays the measured one."""
    yield x0
    rng = np.random.default_rng(seed)
    wide = (lo > 0) & (hi / np.where(lo > 0, lo, 1.0) >= 100)
    for _ in range(count - 1):
        u = rng.uniform(size=x0.size)
        x = np.where(wide, lo * (hi / np.where(lo > 0, lo, 1.0)) ** u, lo + (hi - lo) * u)
        if keep_last:
            x[-1] = x0[-1]
        yield x


class _Problem:
    """One simulation per parameter vector: the model's residuals. Safe to
    call from several threads: each thread has a model of its own (a model's
    parameter vector and equilibrium are one trial's state), given each
    trial's parameters in place (BrakingModel.set_parameters: the static
    equilibrium solved again only when the trial's change moves it)."""

    def __init__(self, base, road, measurement, names, speed, sigma, rtol, sensors,
                 filter_cutoff, lowpass):
        self.base, self.road, self.m = base, road, measurement
        self.names, self.speed, self.sigma, self.rtol = names, speed, sigma, rtol
        self.sensors, self.filter_cutoff, self.lowpass = sensors, filter_cutoff, lowpass
        dt = float(np.median(np.diff(measurement.time)))
        self.sample_rate = 1.0 / dt
        # the run's samples fall on the measurement's (uniform) times
        # one sample of steady rolling before the braking: ``speed`` is then
        # the speed at the start of braking, as measured (a longer free roll
        # loses to rolling resistance, ~0.17 % in 0.2 s, which biased mu_pad
        # by ~0.4 % in a fit with the speed given)
        self.free_roll = dt
        self.measured = {n: self.filtered(v) for n, v in measurement.signals.items()}
        self.noise_gain = self._noise_gain()
        self.simulations = 0
        self._count = threading.Lock()
        self._local = threading.local()  # .model: this thread's
        self._caller = threading.get_ident()  # the thread that runs least_squares
        self._caller_model = None

    def filtered(self, values):
        """A signal through the low-pass (as it is without one)."""
        return values if self.lowpass is None else sosfiltfilt(self.lowpass, values)

    def _noise_gain(self):
        """The variance of white noise of variance 1 after the low-pass: the
        sum of squares of its impulse response, mid-measurement (1: none)."""
        if self.lowpass is None:
            return 1.0
        impulse = np.zeros(self.m.time.size)
        impulse[impulse.size // 2] = 1.0
        return float(np.sum(self.filtered(impulse) ** 2))

    def _model(self, params):
        """This thread's model with ``params``; a worker thread's takes the
        equilibrium of the trial point (the calling thread's model) where
        its column's change leaves it as it was."""
        model = getattr(self._local, "model", None)
        if model is None:
            model = self._local.model = BrakingModel(params, road=self.road)
            if threading.get_ident() == self._caller:
                self._caller_model = model
        trial_point = () if self._caller_model in (None, model) else (self._caller_model,)
        model.set_parameters(params, equilibria_from=trial_point)
        return model

    def simulate(self, x):
        values = dict(zip(self.names, map(float, x)))
        speed = values.pop(SPEED, self.speed)
        if POSTURE_KEYS.intersection(values):
            params = self.base.with_posture_values(**values)
        else:
            params = self.base.with_values(**values)
        model = self._model(params)
        with self._count:
            self.simulations += 1
        result = run(model, Manoeuvre(speed, self.m.pressure, free_roll=self.free_roll,
                                      sample_rate=self.sample_rate, rtol=self.rtol,
                                      atol=self.rtol * 1e-2, stop_at_nose_over=False,
                                      sensors=self.sensors))
        t = result.signals["time"].to_numpy()
        # after a standstill (the run's end) the model holds its last state
        fitted = {name: np.interp(self.m.time, t, result.signals[name].to_numpy())
                  for name in self.m.signals}
        return params, result, fitted

    def weighted(self, fitted):
        return np.concatenate([(self.filtered(fitted[n]) - self.measured[n]) / self.sigma[n]
                               for n in self.m.signals])

    def residuals(self, x):
        return self.weighted(self.simulate(x)[2])

    def report(self, x, jac, cost, tried, lo, hi) -> Calibration:
        params, result, fitted = self.simulate(x)
        n, m = len(x), jac.shape[0]
        # the low-pass keeps noise_gain of the noise's variance in each of
        # the m residuals (1 without one); the fit takes n degrees of freedom
        chi2 = 2 * cost / max(m * self.noise_gain - n, 1)
        norms = np.linalg.norm(jac, axis=0)
        live = norms > 0
        cov = np.full((n, n), np.nan)
        if live.any():
            sub = np.linalg.pinv(jac[:, live].T @ jac[:, live]) * chi2
            cov[np.ix_(live, live)] = sub
        se = np.sqrt(np.diag(cov))
        se = np.where(live, se, np.inf)
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(np.sqrt(np.diag(cov)), np.sqrt(np.diag(cov)))
        why = {}
        for k, name in enumerate(self.names):
            step = EFFECT_STEP * (abs(x[k]) if x[k] != 0 else hi[k] - lo[k])
            if norms[k] * step < 1.0:
                why[name] = (f"a {EFFECT_STEP:.0%} change of it moves the signals by less than "
                             f"their noise (weighted change {norms[k] * step:.3g} < 1)")
                continue
            partners = [self.names[j] for j in range(n)
                        if j != k and abs(corr[k, j]) > MAX_CORRELATION]
            if partners:
                why[name] = (f"correlated above {MAX_CORRELATION} with "
                             + ", ".join(f"{p} ({corr[k, self.names.index(p)]:+.3f})"
                                         for p in partners))
        for name, text in why.items():
            warnings.warn(CalibrationWarning(f"{name} cannot be identified from this "
                                             f"measurement: {text}"), stacklevel=3)
        rms = {s: float(np.sqrt(np.mean((fitted[s] - self.m.signals[s]) ** 2)))
               for s in self.m.signals}
        return Calibration(list(self.names), dict(zip(self.names, map(float, x))),
                           dict(zip(self.names, map(float, se))), corr, rms, dict(self.sigma),
                           why, cost, float(chi2), self.simulations, tried, params, result,
                           fitted, self.m, self.filter_cutoff)
