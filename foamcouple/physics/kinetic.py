"""Kinetic theory of a homogeneous gas of hard spheres: collision rates and Haff's cooling law.

Conventions (DESIGN §5): T = <c^2>/3 per unit mass, sigma = pi d^2, <g> = 4 sqrt(T/pi) (mean relative
speed of two Maxwellian spheres, Chapman & Cowling 1970, §5.21), alpha = n pi d^3/6.

Haff's law (Haff 1983, J. Fluid Mech. 134, 401; Brilliantov & Poeschel 2004, *Kinetic Theory of
Granular Gases*, eq. 6.11), derived here for the DSMC normalisation: a smooth collision loses
(1/2)(1 - e^2) m_eff g_n^2 with m_eff = m/2. Over collisions g_n = g cos(theta) with
<cos^2 theta> = 1/2 (the normal density ~ cos theta) and the collision-weighted <g^3>/<g> = 8 T, so
the mean loss per collision is (1 - e^2) m T. With E/V = (3/2) n m T and Z = (1/2) n^2 sigma <g> g0:

    dT/dt = -(2/3)(1 - e^2) Z T / n = -(4/3)(1 - e^2) n d^2 g0 sqrt(pi) T^(3/2)
    =>  T(t) = T0 / (1 + t/tau)^2,   1/tau = (2/3)(1 - e^2) n d^2 g0 sqrt(pi T0) = (1 - e^2) nu0 / 6

which is the DESIGN §8 formula (nu0 = n sigma <g> g0 at T0).
"""

from __future__ import annotations

import math


def number_density(volume_fraction: float, diameter: float) -> float:
    """n = 6 alpha / (pi d^3)."""
    return 6.0 * volume_fraction / (math.pi * diameter**3)


def volume_fraction(number_density: float, diameter: float) -> float:
    """alpha = n pi d^3 / 6."""
    return number_density * math.pi * diameter**3 / 6.0


def mean_relative_speed(temperature: float) -> float:
    """<g> = 4 sqrt(T/pi) for a Maxwellian of granular temperature T (per unit mass)."""
    return 4.0 * math.sqrt(temperature / math.pi)


def collision_frequency(number_density: float, diameter: float, temperature: float, g0: float = 1.0) -> float:
    """Collisions per particle per unit time, nu = n sigma <g> g0."""
    return number_density * math.pi * diameter**2 * mean_relative_speed(temperature) * g0


def collision_rate(number_density: float, diameter: float, temperature: float, g0: float = 1.0) -> float:
    """Binary collisions per unit volume and time, Z = (1/2) n nu = (1/2) n^2 sigma <g> g0."""
    return 0.5 * number_density * collision_frequency(number_density, diameter, temperature, g0)


def haff_time(number_density: float, diameter: float, temperature: float, restitution: float, g0: float = 1.0) -> float:
    """tau of Haff's law T = T0/(1 + t/tau)^2 for smooth spheres:
    1/tau = (2/3)(1 - e^2) n d^2 g0 sqrt(pi T0). Infinite for e = 1."""
    rate = (2.0 / 3.0) * (1.0 - restitution**2) * number_density * diameter**2 * g0 * math.sqrt(math.pi * temperature)
    return math.inf if rate == 0.0 else 1.0 / rate


def haff_temperature(t: float, temperature0: float, tau: float) -> float:
    """T(t) = T0 / (1 + t/tau)^2."""
    return temperature0 / (1.0 + t / tau) ** 2
