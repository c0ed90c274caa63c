"""Enskog factor closures: dilute limit 1 + 2.5 alpha + O(alpha^2), names, cap below packing (DESIGN §5)."""

import numpy as np
import pytest

from foamcouple.errors import FoamcoupleError
from foamcouple.physics.g0 import CLOSURES, PACKING, radial_distribution

DENSE = ("CarnahanStarling", "MaAhmadi", "LunSavage")


@pytest.mark.parametrize("name", DENSE)
def test_dilute_limit_is_one_plus_five_halves_alpha(name):
    # (g0 - 1)/alpha -> 2.5 with an O(alpha) remainder: at alpha = 1e-4 it is within 1e-3 of 2.5,
    # far from the 4 a wrong "1 + 4 alpha g0" would give.
    for alpha in (1e-4, 1e-5):
        slope = (radial_distribution(name, alpha) - 1.0) / alpha
        assert abs(slope - 2.5) < 10 * alpha
    # the second-order remainder shrinks like alpha^2
    r1 = radial_distribution(name, 1e-3) - 1 - 2.5e-3
    r2 = radial_distribution(name, 1e-4) - 1 - 2.5e-4
    assert abs(r2) < 0.02 * abs(r1) + 1e-15


def test_none_is_one():
    assert np.all(radial_distribution("none", np.linspace(0, 0.5, 6)) == 1.0)


def test_carnahan_starling_value():
    # (1 - 0.05) / 0.9^3 = 1.30315...
    assert radial_distribution("CarnahanStarling", 0.1) == pytest.approx(0.95 / 0.729, rel=1e-15)


@pytest.mark.parametrize("name", DENSE)
def test_cap_and_monotone(name):
    alpha = np.linspace(0.0, 0.7, 141)
    g = radial_distribution(name, alpha, alpha_max=0.55)
    assert np.all(np.isfinite(g)) and np.all(np.diff(g) >= 0)
    assert g[-1] == pytest.approx(radial_distribution(name, 0.55, alpha_max=0.55))


def test_alpha_at_or_above_packing_is_an_error():
    with pytest.raises(FoamcoupleError, match="packing"):
        radial_distribution("MaAhmadi", 0.1, alpha_max=PACKING["MaAhmadi"])
    with pytest.raises(FoamcoupleError, match="valid are"):
        radial_distribution("Enskog", 0.1)
    assert set(CLOSURES) == {"none", *DENSE}
