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
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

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
#: Free roll before the braking starts [s] (rounded to whole samples).
FREE_ROLL = 0.2
#: Relative step of the finite-difference Jacobian, in the scaled parameters:
#: far above the integrator's noise at the calibration's tolerance.
DIFF_STEP = 1e-5
SPEED = "speed"  # the start speed's name among the estimates [m/s]


class CalibrationWarning(BikemodelsWarning):
    """A fitted parameter the measurement cannot identify."""


@dataclass
class Calibration:
    """The fit: estimates, standard errors and correlations (in the order of
    ``names``; ``speed`` [m/s] last when fitted), residual RMS and noise per
    signal (SI units), the parameters and run at the optimum."""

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

    def to_dict(self):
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
            "starts": self.starts,
        }


def calibrate(model_or_parameters, measurement, parameters, bounds=None, sigma=None,
              speed=None, starts=1, seed=0, rtol=1e-7, sensors=None) -> Calibration:
    """Fit the model's ``parameters`` (names of its parameter vector, e.g.
    ``["mu_pad", "c_fork"]``) to ``measurement`` (a Measurement or a CSV path).

    ``model_or_parameters``: a BrakingModel (its road is kept) or
    BrakingParameters; its values start the fit. ``bounds``: {name: (lo, hi)}
    (default braking.limits; required for a slot without limits);
    ``sigma``: {signal: noise} (default estimated from the data); ``speed``:
    the start speed [m/s] (default fitted, from the first speed sample);
    ``starts``: fits from that many starts (the given values, then points
    drawn with ``seed`` in the bounds, log-uniform over a wide range), the
    lowest cost kept; ``rtol``: the integrator's tolerance; ``sensors``: the
    test bike's instruments (a SensorSpec: pulse-wheel teeth, time-out, ...;
    default SensorSpec()), whose readings the measurement's imu and pulse
    columns are fitted against.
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
    noise = _sigma(measurement, sigma)
    problem = _Problem(base, road, measurement, names, speed, noise, rtol, sensors)
    scale = np.where(x0 != 0, np.abs(x0), hi - lo)
    best, tried = None, []
    for start in _starts(x0, lo, hi, starts, seed, keep_last=speed is None):
        entry = {"start": dict(zip(names, map(float, start)))}
        try:
            sol = least_squares(lambda z: problem.residuals(z * scale), start / scale,
                                bounds=(lo / scale, hi / scale), method="trf",
                                diff_step=DIFF_STEP, xtol=1e-10, ftol=1e-8, gtol=1e-8)
        except BikemodelsError as exc:  # the model failed at a start far off
            if starts == 1:
                raise
            tried.append(dict(entry, error=str(exc)))
            continue
        tried.append(dict(entry, estimates=dict(zip(names, map(float, sol.x * scale))),
                          cost=float(sol.cost)))
        if best is None or sol.cost < best.cost:
            best = sol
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
    over sqrt(6); floored at 1e-9 of the signal's size (a noise-free signal)."""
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
    """One simulation per parameter vector: the model's residuals."""

    def __init__(self, base, road, measurement, names, speed, sigma, rtol, sensors):
        self.base, self.road, self.m = base, road, measurement
        self.names, self.speed, self.sigma, self.rtol = names, speed, sigma, rtol
        self.sensors = sensors
        dt = float(np.median(np.diff(measurement.time)))
        self.sample_rate = 1.0 / dt
        # the run's samples fall on the measurement's (uniform) times
        self.free_roll = max(round(FREE_ROLL / dt), 1) * dt
        self.simulations = 0

    def simulate(self, x):
        values = dict(zip(self.names, map(float, x)))
        speed = values.pop(SPEED, self.speed)
        if POSTURE_KEYS.intersection(values):
            params = self.base.with_posture_values(**values)
        else:
            params = self.base.with_values(**values)
        model = BrakingModel(params, road=self.road)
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
        return np.concatenate([(fitted[n] - self.m.signals[n]) / self.sigma[n]
                               for n in self.m.signals])

    def residuals(self, x):
        return self.weighted(self.simulate(x)[2])

    def report(self, x, jac, cost, tried, lo, hi) -> Calibration:
        params, result, fitted = self.simulate(x)
        n, m = len(x), jac.shape[0]
        chi2 = 2 * cost / max(m - n, 1)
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
                           fitted, self.m)
