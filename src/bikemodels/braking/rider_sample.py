"""Riders drawn at random from the ANSUR II body sizes: ``--riders sample:N[:SEED]``.

    >>> riders = sample_riders(1000, seed=7)   # the same 1000 riders for seed 7, every time

Each rider is a man or a woman with probability 1/2, and then stature,
mass and inseam (standing crotch height) are drawn from a trivariate
normal distribution in (stature, ln mass, inseam) of that sex:

- means and spreads from the percentiles the project ships
  (data/riders.toml, ANSUR II, Gordon et al. 2014, NATICK/TR-15/007):
  mean = P50, standard deviation = (P95 - P5) / (2 x 1.645); the mass is
  log-normal (its P5 and P95 lie symmetrically about P50 in ln mass:
  men ln(P50/P5) = 0.273, ln(P95/P50) = 0.269);
- correlations: ASSUMED equal to the unweighted Pearson correlations of
  the ANSUR II public data files (4,082 men, 1,986 women; the files
  reference/braking.md section 6.1 names), computed once for this module:

  ========  ====================  ==================  ===================
  sex       stature, ln mass      stature, inseam     ln mass, inseam
  ========  ====================  ==================  ===================
  men       0.47                  0.86                0.31
  women     0.54                  0.85                0.40
  ========  ====================  ==================  ===================

Draws outside the rider limits (limits.py: stature 1.0-2.3 m, mass
30-200 kg, inseam 0.5-1.2 m; beyond 4 standard deviations) are drawn again.
So is a rider who cannot sit on the bike (rejection sampling): one whose
relaxed posture on the test bike at the rider's frame size cannot be solved
(parameters.seated_posture), 1 draw in 300-400, nearly always a long
inseam on short de Leva legs, so that the saddle at 0.9 x inseam puts the
pedal out of reach. All draws come from one generator seeded by SEED: the
first draw of each sex as one batch, then the redraws in rounds, so the
same seed gives the same riders, and a rider that sits at the first draw
is the same whether or not others were drawn again. The number of redraws
is :attr:`RiderSample.redraws` (and the study's, the command's stderr).
The check is on the test bike: on frames of a study's own (--frames) a
drawn rider may still not fit, and that run is a row with its error.
The frame size follows the sizing rule of the shipped riders (Maier et al.
2017 section 2.4.1 and Table 1): 0.66 x inseam, then the nearest size of
Table 1 (:data:`MARKET_FRAME_SIZES`; the paper picked 50 cm for the 5th
percentile man, whose 0.66 x inseam, 50.9 cm, is nearer 51). The segments
follow from stature, mass and sex by de Leva (1996) and the saddle height
is 0.9 x inseam, as for the named riders (riders.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from . import limits
from .parameters import load_frame, seated_posture
from .riders import Rider, rider

#: Frame sizes [m] on the paper's market (Table 1 of Maier et al. 2017).
MARKET_FRAME_SIZES = (0.46, 0.50, 0.51, 0.56, 0.61)
FRAME_SIZE_PER_INSEAM = 0.66  # Maier et al. 2017, section 2.4.1
Z95 = 1.6448536269514722  # the standard normal's 95th percentile
#: Correlations of (stature, ln mass, inseam), see the module docstring.
CORRELATIONS = {
    "male": {("stature", "log_mass"): 0.47, ("stature", "inseam"): 0.86,
             ("log_mass", "inseam"): 0.31},
    "female": {("stature", "log_mass"): 0.54, ("stature", "inseam"): 0.85,
               ("log_mass", "inseam"): 0.40},
}
VARIABLES = ("stature", "log_mass", "inseam")
MAX_SAMPLE = 1_000_000
#: Rounds of redraws before giving up: one in 300-400 draws cannot sit, so a
#: second round nearly always ends it; 100 only if the bike fits no one.
MAX_REDRAW_ROUNDS = 100


@dataclass(frozen=True)
class RiderSample:
    """``riders``: the N riders drawn; ``redraws``: how many draws were
    rejected because the rider could not sit on the bike (each drawn again)."""

    riders: list
    redraws: int


def frame_size_for(inseam: float) -> float:
    """The frame size of a rider: the size of Maier et al. 2017 Table 1
    (MARKET_FRAME_SIZES) nearest 0.66 x inseam.

    Parameters
    ----------
    inseam : float
        Standing crotch height [m].

    Returns
    -------
    float
        The frame size [m].
    """
    target = FRAME_SIZE_PER_INSEAM * inseam
    return min(MARKET_FRAME_SIZES, key=lambda size: abs(size - target))


def distribution(sex: str):
    """The trivariate normal distribution the riders of one sex are drawn from
    (see the module: means and spreads from the shipped percentile riders,
    the ANSUR II correlations).

    Parameters
    ----------
    sex : {"male", "female"}

    Returns
    -------
    mean : numpy.ndarray
        Means of (stature [m], ln mass [ln kg], inseam [m]), shape (3,).
    covariance : numpy.ndarray
        Their covariance, shape (3, 3).
    """
    p5, p50, p95 = (rider(f"{sex}_p{p}") for p in (5, 50, 95))
    values = {"stature": lambda r: r.stature, "log_mass": lambda r: math.log(r.mass),
              "inseam": lambda r: r.inseam}
    mean = np.array([values[v](p50) for v in VARIABLES])
    sd = np.array([(values[v](p95) - values[v](p5)) / (2 * Z95) for v in VARIABLES])
    corr = np.eye(3)
    for (a, b), r in CORRELATIONS[sex].items():
        i, j = VARIABLES.index(a), VARIABLES.index(b)
        corr[i, j] = corr[j, i] = r
    return mean, corr * np.outer(sd, sd)


def sample_riders(n: int, seed: int = 0) -> list[Rider]:
    """Riders drawn as the module says; the same riders for the same seed.

    Parameters
    ----------
    n : int
        How many, 1 to MAX_SAMPLE.
    seed : int, optional
        Seed of numpy's default generator, not negative.

    Returns
    -------
    list of Rider
        Named ``sample{seed}_{k}``; stature and inseam [m], mass [kg], the
        frame size of :func:`frame_size_for`.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``riders``: ``n`` or ``seed`` not an integer or out of range.
    """
    return draw_riders(n, seed).riders


def draw_riders(n: int, seed: int = 0) -> RiderSample:
    """:func:`sample_riders` with the count of the riders drawn again.

    Parameters
    ----------
    n, seed : int
        As for :func:`sample_riders`.

    Returns
    -------
    RiderSample
        The riders and ``redraws``, how many draws could not sit on the test
        bike at their frame size and were drawn again.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        As for :func:`sample_riders`.
    """
    _check_sample(n, seed)
    rng = np.random.default_rng(seed)
    sexes = np.where(rng.random(n) < 0.5, "male", "female")
    todo = {sex: np.nonzero(sexes == sex)[0] for sex in ("male", "female")}
    shapes = {sex: distribution(sex) for sex in todo}
    bike = load_frame()  # read once: each rider is seated on it scaled to their size
    out = [None] * n
    redraws = 0
    for _ in range(MAX_REDRAW_ROUNDS):
        for sex, index in todo.items():
            draws = _draw_within_limits(rng, *shapes[sex], len(index))
            for k, (stature, log_mass, inseam) in zip(index, draws):
                out[k] = Rider(name=f"sample{seed}_{k}", sex=sex, stature=float(stature),
                               mass=float(math.exp(log_mass)), inseam=float(inseam),
                               frame_size=frame_size_for(inseam),
                               source=f"drawn from ANSUR II {sex} sizes (rider_sample.py), "
                                      f"seed {seed}, number {k}")
            todo[sex] = np.array([k for k in index if not _can_sit(out[k], bike)], dtype=int)
        rejected = sum(len(index) for index in todo.values())
        if not rejected:
            return RiderSample(out, redraws)
        redraws += rejected  # each drawn again in the next round
    raise ParameterError("riders", f"{rejected} drawn riders still cannot sit on the bike "
                                   f"after {MAX_REDRAW_ROUNDS} rounds of redraws "
                                   f"(parameters.seated_posture)")


def _can_sit(r: Rider, bike) -> bool:
    try:
        seated_posture(r, bike)
    except ParameterError:  # the pedals or the grips out of reach
        return False
    return True


def _check_sample(n, seed):
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_SAMPLE:
        raise ParameterError("riders", f"sample size must be an integer from 1 to "
                                       f"{MAX_SAMPLE:,}, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError("riders", f"sample seed must be a non-negative integer, got {seed!r}")


def _draw_within_limits(rng, mean, cov, n):
    bounds = np.array([limits.limits_of("rider", "stature"),
                       [math.log(x) for x in limits.limits_of("rider", "mass")],
                       limits.limits_of("rider", "inseam")])
    kept = np.empty((0, 3))
    while len(kept) < n:
        draws = rng.multivariate_normal(mean, cov, size=n - len(kept), method="cholesky")
        inside = np.all((draws > bounds[:, 0]) & (draws < bounds[:, 1]), axis=1)
        kept = np.vstack([kept, draws[inside]])
    return kept


def parse_sample(spec: str) -> tuple[int, int]:
    """The size and seed of a ``sample:N[:SEED]`` spec (the CLI's --riders),
    checked as :func:`sample_riders` checks them.

    Parameters
    ----------
    spec : str
        ``sample:N`` or ``sample:N:SEED`` (SEED default 0).

    Returns
    -------
    (int, int)
        (N, SEED).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``riders``: not of that form, or N or SEED out of range.
    """
    parts = spec.split(":")
    if len(parts) not in (2, 3) or parts[0] != "sample":
        raise ParameterError("riders", f"expected sample:N[:SEED], got {spec!r}")
    try:
        n = int(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else 0
    except ValueError:
        raise ParameterError("riders", f"sample:N[:SEED] takes whole numbers, got {spec!r}") \
            from None
    _check_sample(n, seed)
    return n, seed
