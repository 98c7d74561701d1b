"""The four road grips of the BikeSafe paper, each by the Burckhardt surface
that stands for it: on their own (no numpy) so that the command line lists
the ``--grip`` choices without importing the tyre models.
:data:`bikemodels.tyre.burckhardt.GRIPS` is made of them."""

# The paper (Maier et al. 2017, Fig. 6) draws its four grips but does not
# tabulate them. Its text names three of the surfaces: strong braking "in a
# car park on a plain, dry concrete road surface (normal grip)" (3.1), rear
# lift-off "on a plain, dry, and asphalted road surface (good grip)" (3.2),
# lock-up "on a plain, wet, and polished concrete road surface (worst grip)"
# (3.3). Burckhardt's table has no polished concrete; his slipperiest wet
# paving, wet cobblestone (peak 0.38, sliding 0.28; snow and ice are not
# paving), stands for it. The fourth, "bad", is not named: wet asphalt (peak
# 0.80) sits between normal and worst.
# ASSUMPTION in two places (worst, bad); change it here.
GRIP_SURFACES = {
    "good": "asphalt_dry",
    "normal": "concrete_dry",
    "bad": "asphalt_wet",
    "worst": "cobblestone_wet",
}
