"""The thresholds and defaults of the recovery maps
(:mod:`bikemodels.whipple.recovery_map`), in a module of their own: the
``recovery`` command's help quotes them without importing the model."""

#: The kick kinds, each with the argument of ``Whipple.simulate`` it sets and
#: its unit.
KICKS = {"roll": ("roll", "rad"), "roll-rate": ("roll_rate", "rad/s"),
         "steer-rate": ("steer_rate", "rad/s")}
#: The largest kick scanned by default, per kind, above every basin met on
#: the benchmark (0.29 rad, 2.7 rad/s roll rate, 4.6 rad/s steer rate at 5 m/s)
#: and the child's roller bike (8.9 rad/s roll rate at 10 m/s), so the scan
#: finds the edge instead of stopping short of it.
DEFAULT_MAX_KICK = {"roll": 1.0, "roll-rate": 10.0, "steer-rate": 20.0}

#: A run has recovered when its roll and steer angles stay within ± this
#: [rad] over the last :data:`SETTLE_WINDOW` of the horizon (about half a
#: degree of upright): far below any fall and well above the integration error.
RECOVERED_BAND = 0.01
#: [s] The two windows compared at the end of the horizon, longer than a
#: weave period (1.8 s at the benchmark's weave speed, 1.6 s or less at the
#: roller bike's, shorter above), so a window's peak is the oscillation's
#: envelope.
SETTLE_WINDOW = 3.0
#: [rad] An amplitude this small counts as settled without the shrinking
#: test: there the integration error (rtol 1e-8 of an O(1) state) is a
#: noticeable part of the signal, and a decay cannot be told from noise.
SETTLED_FLOOR = 1e-6
#: A run has fallen when its roll angle [rad] reaches ± this (the model's own limit,
#: ``model.ROLL_LIMIT``: the wheel planes nearly flat, the toroidal contact
#: close to undefined); a wheel's normal force reaching zero also ends a run
#: as fallen.
FALL_ROLL = 1.4
#: [s] Default length of each simulation. Beyond it the map is unchanged
#: wherever the least-damped mode decays at 0.3 /s or faster (the
#: benchmark at 4.5-5 m/s: 40 s and 60 s give the same values, 20 s the same
#: at 4.5 m/s where falls bound the basin but less at 5 m/s, where the band
#: does); slower decays (near the weave and capsize speeds) need longer.
DEFAULT_HORIZON = 40.0
#: Coarse kicks per sign, evenly spaced up to the largest kick.
COARSE_STEPS = 20
#: Default bisection tolerance, as a fraction of the largest kick.
TOLERANCE_FRACTION = 1e-3
#: Integrator tolerances of the map's runs (Dormand-Prince 5(4)); halving
#: rtol moves no value by more than the bisection tolerance
#: (tests/whipple/test_recovery.py).
RTOL, ATOL = 1e-8, 1e-10
#: The most points (crown pairs times speeds) of one map, about 50
#: simulations of ~10 ms each per point, so 20 000 points are about three
#: hours on one core.
MAX_POINTS = 20_000
