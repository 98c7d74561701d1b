"""The speeds the stability analysis takes, in a module of their own: the
``stability`` command's help quotes them without importing the analysis
(scipy, the compiled eigenvalue solver)."""

#: Largest |speed| analysed [m/s]: faster than any bicycle has gone (the
#: motor-paced record is 82 m/s), and it bounds the internal scan.
MAX_SPEED = 100.0
#: Most speeds a caller may ask for in one analysis.
MAX_SPEEDS = 100_000
#: Step of the internal scan that labels modes and brackets critical speeds [m/s].
SCAN_STEP = 0.01
