"""Eddy-interaction formulas (Gosman & Ioannides 1983) and the predicted tracer diffusivity."""

import math

import pytest

from foamcouple.errors import FoamcoupleError
from foamcouple.physics import dispersion


def test_eddy_scales():
    k, eps = 1.5, 3.0
    assert dispersion.eddy_length(k, eps) == pytest.approx(0.09**0.75 * k**1.5 / eps)
    assert dispersion.eddy_lifetime(k, eps) == pytest.approx(dispersion.eddy_length(k, eps) / math.sqrt(1.0))


def test_crossing_time_only_when_the_parcel_can_cross():
    assert dispersion.crossing_time(1.0, 0.1, 5.0) == math.inf  # tau |slip| = 0.5 < l_e
    assert dispersion.crossing_time(0.1, 0.1, 5.0) == pytest.approx(-0.1 * math.log(1 - 0.2))


def test_diffusivity_coefficients_quoted_in_design():
    # DESIGN §4: Gosman–Ioannides constants give D ~ 0.067 k^2/eps for the fixed lifetime
    assert dispersion.tracer_diffusivity(1.0, 1.0, "fixed") == pytest.approx(0.0673, abs=5e-4)
    assert dispersion.tracer_diffusivity(1.0, 1.0, "exponential") == pytest.approx(0.1345, abs=5e-4)


def test_codes_and_errors():
    assert dispersion.dispersion_code("off", "fixed") == 0
    assert dispersion.dispersion_code("eddy", "fixed") == 1
    assert dispersion.dispersion_code("eddy", "exponential") == 2
    assert dispersion.dispersion_code("langevin", "fixed") == 3
    with pytest.raises(FoamcoupleError, match="eddy"):
        dispersion.dispersion_code("brownian", "fixed")
    with pytest.raises(FoamcoupleError, match="exponential"):
        dispersion.dispersion_code("eddy", "gamma")
