"""Gosman–Ioannides eddy-interaction model of turbulent dispersion, as pure formulas (DESIGN §4).

A parcel meets one eddy at a time. At the eddy's birth (Gosman & Ioannides 1983, AIAA J. 21;
Shuen, Chen & Faeth 1983, AIChE J. 29, eqs. 9–11):

* eddy velocity, each Cartesian component ``u'_i ~ N(0, sigma^2)``, ``sigma^2 = 2k/3`` (isotropic);
* eddy length ``l_e = C_mu^{3/4} k^{3/2} / epsilon``, with C_mu = 0.09 (Launder & Spalding 1974,
  the k-epsilon constant; scene key ``dispersion.C_mu``);
* eddy lifetime ``t_e = l_e / sigma``;
* crossing time ``t_r = -tau_p ln(1 - l_e / (tau_p |u_g + u' - v|))``, only when
  ``l_e < tau_p |u_g + u' - v|`` (otherwise the parcel does not cross the eddy: ``t_r = inf``);
  the slip is taken relative to the instantaneous gas velocity u_g + u' just drawn;
* interaction time ``t_int = min(t_lifetime, t_r)``.

Lifetime rule (scene key ``dispersion.lifetime``):

* ``fixed``: ``t_lifetime = t_e`` (Gosman & Ioannides' rule);
* ``exponential``: ``t_lifetime ~ Exp(mean t_e)`` (a Markov chain of eddies).

Predicted long-time tracer diffusivity (tau_p -> 0, uniform k and epsilon, zero mean flow) for a
velocity that is piecewise constant over independent intervals T with ``<x^2> = 2 D t``:
``D = sigma^2 <T^2> / (2 <T>)`` (renewal theory), so

* fixed:       ``D = sigma^2 t_e / 2 = (2k/3) t_e / 2``,
* exponential: ``D = sigma^2 t_e   = (2k/3) t_e``,

with ``t_e = C_mu^{3/4} k / (epsilon sqrt(2/3))``: D = 0.0673 k^2/epsilon (fixed) or 0.135 k^2/epsilon
(exponential), against nu_t/Sc_t = 0.1 k^2/epsilon for Sc_t = 0.9.
"""

from __future__ import annotations

import math

from foamcouple.errors import FoamcoupleError

C_MU = 0.09  # Launder & Spalding (1974)
LIFETIME_RULES = {"fixed": 1, "exponential": 2}
DISPERSION_MODELS = ("eddy", "off")


def dispersion_code(model: str, lifetime: str) -> int:
    """The integer the move kernel switches on: 0 off, 1 eddy with fixed, 2 with exponential lifetimes."""
    if model not in DISPERSION_MODELS:
        raise FoamcoupleError(f"unknown dispersion model '{model}': valid are {', '.join(DISPERSION_MODELS)}")
    if model == "off":
        return 0
    try:
        return LIFETIME_RULES[lifetime]
    except KeyError:
        raise FoamcoupleError(f"unknown eddy lifetime rule '{lifetime}': valid are {', '.join(LIFETIME_RULES)}") from None


def eddy_velocity_variance(k: float) -> float:
    """sigma^2 = 2k/3, the variance of each eddy velocity component [m^2/s^2]."""
    return 2.0 * k / 3.0


def eddy_length(k: float, epsilon: float, c_mu: float = C_MU) -> float:
    """l_e = C_mu^{3/4} k^{3/2} / epsilon [m]."""
    return c_mu**0.75 * k**1.5 / epsilon


def eddy_lifetime(k: float, epsilon: float, c_mu: float = C_MU) -> float:
    """t_e = l_e / sqrt(2k/3) [s]."""
    return eddy_length(k, epsilon, c_mu) / math.sqrt(eddy_velocity_variance(k))


def crossing_time(eddy_size: float, tau: float, slip: float) -> float:
    """t_r = -tau ln(1 - l_e/(tau |slip|)); inf when the parcel cannot cross the eddy."""
    reach = tau * abs(slip)
    if eddy_size >= reach:
        return math.inf
    return -tau * math.log1p(-eddy_size / reach)


def tracer_diffusivity(k: float, epsilon: float, lifetime: str = "fixed", c_mu: float = C_MU) -> float:
    """Predicted long-time diffusivity of tracers [m^2/s] per direction for the lifetime rule."""
    variance, t_e = eddy_velocity_variance(k), eddy_lifetime(k, epsilon, c_mu)
    if lifetime == "fixed":
        return 0.5 * variance * t_e
    if lifetime == "exponential":
        return variance * t_e
    raise FoamcoupleError(f"unknown eddy lifetime rule '{lifetime}': valid are {', '.join(LIFETIME_RULES)}")
