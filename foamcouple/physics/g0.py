"""Radial distribution at contact g0(alpha) (Enskog factor), picked by name, alpha capped below packing.

All closures share the dilute limit g0 = 1 + 2.5 alpha + O(alpha^2) (the Enskog value for hard
spheres: g0 = 1 + (5/8) b n + ..., b n = 4 alpha). DESIGN §5 notes a public code that uses
1 + 4 alpha g0 instead; ``tests/unit/physics/test_g0.py`` pins the limit.

- ``none``:              g0 = 1
- ``CarnahanStarling``:  g0 = (1 - alpha/2) / (1 - alpha)^3               (Carnahan & Starling 1969, J. Chem.
                         Phys. 51, 635, via the contact value of their equation of state)
- ``MaAhmadi``:          g0 = (1 + 2.5 a + 4.5904 a^2 + 4.515439 a^3) / [1 - (a/a_m)^3]^0.67802,
                         a_m = 0.64356                                      (Ma & Ahmadi 1986, J. Chem. Phys. 84, 3449)
- ``LunSavage``:         g0 = (1 - a/a_m)^(-2.5 a_m), a_m = 0.64356          (Lun & Savage 1986, Acta Mech. 63, 15)

The closure is evaluated at min(alpha, alpha_max); ``alpha_max`` must lie below the closure's packing.
"""

from __future__ import annotations

import numpy as np

from foamcouple.errors import FoamcoupleError

#: random close packing used by Ma-Ahmadi and Lun-Savage
RANDOM_CLOSE_PACKING = 0.64356

#: alpha where each closure is singular (g0 -> infinity)
PACKING = {"none": np.inf, "CarnahanStarling": 1.0, "MaAhmadi": RANDOM_CLOSE_PACKING, "LunSavage": RANDOM_CLOSE_PACKING}


def _none(alpha):
    return np.ones_like(alpha)


def _carnahan_starling(alpha):
    return (1.0 - 0.5 * alpha) / (1.0 - alpha) ** 3


def _ma_ahmadi(alpha):
    a = alpha
    numerator = 1.0 + 2.5 * a + 4.5904 * a**2 + 4.515439 * a**3
    return numerator / (1.0 - (a / RANDOM_CLOSE_PACKING) ** 3) ** 0.67802


def _lun_savage(alpha):
    return (1.0 - alpha / RANDOM_CLOSE_PACKING) ** (-2.5 * RANDOM_CLOSE_PACKING)


CLOSURES = {
    "none": _none,
    "CarnahanStarling": _carnahan_starling,
    "MaAhmadi": _ma_ahmadi,
    "LunSavage": _lun_savage,
}


def check_closure(name: str, alpha_max: float) -> None:
    """Raise FoamcoupleError for an unknown closure or a cap at or above its packing."""
    if name not in CLOSURES:
        raise FoamcoupleError(f"unknown g0 closure '{name}': valid are {', '.join(CLOSURES)}")
    if not 0.0 < alpha_max < PACKING[name]:
        raise FoamcoupleError(
            f"collisions.alpha_max = {alpha_max} must lie in (0, {PACKING[name]}) for g0 = {name} (its packing limit)"
        )


def radial_distribution(name: str, alpha, alpha_max: float = 0.6):
    """g0 of volume fraction ``alpha`` (scalar or array) by closure name, alpha capped at ``alpha_max``."""
    check_closure(name, alpha_max)
    a = np.minimum(np.maximum(np.asarray(alpha, dtype=float), 0.0), alpha_max)
    out = CLOSURES[name](a)
    return float(out) if np.ndim(out) == 0 else out
