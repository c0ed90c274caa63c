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

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from foamcouple.errors import FoamcoupleError
from foamcouple.registry import Registry

#: random close packing used by Ma-Ahmadi and Lun-Savage
RANDOM_CLOSE_PACKING = 0.64356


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


@dataclass(frozen=True)
class Closure:
    """A g0 closure: its formula of alpha and the alpha where it is singular (g0 -> infinity)."""

    name: str
    function: Callable
    packing: float


#: the closures by name (the valid ``collisions.g0``, in the README's order)
CLOSURES = Registry("g0 closure", "collisions.g0")
CLOSURES.register("none", Closure("none", _none, np.inf))
CLOSURES.register("CarnahanStarling", Closure("CarnahanStarling", _carnahan_starling, 1.0))
CLOSURES.register("MaAhmadi", Closure("MaAhmadi", _ma_ahmadi, RANDOM_CLOSE_PACKING))
CLOSURES.register("LunSavage", Closure("LunSavage", _lun_savage, RANDOM_CLOSE_PACKING))
#: alpha where each closure is singular (g0 -> infinity), by name
PACKING = CLOSURES.column("packing")


def check_closure(name: str, alpha_max: float) -> None:
    """Raise FoamcoupleError for an unknown closure or a cap at or above its packing."""
    packing = CLOSURES.pick(name).packing
    if not 0.0 < alpha_max < packing:
        raise FoamcoupleError(
            f"collisions.alpha_max = {alpha_max} must lie in (0, {packing}) for g0 = {name} (its packing limit)"
        )


def radial_distribution(name: str, alpha, alpha_max: float = 0.6):
    """g0 of volume fraction ``alpha`` (scalar or array) by closure name, alpha capped at ``alpha_max``."""
    check_closure(name, alpha_max)
    a = np.minimum(np.maximum(np.asarray(alpha, dtype=float), 0.0), alpha_max)
    out = CLOSURES.pick(name).function(a)
    return float(out) if np.ndim(out) == 0 else out
