"""Hard-sphere binary collision: normal restitution, Coulomb friction with sticking/sliding, spin.

Pure-Python reference of the impulse the Numba kernels apply (``backends/numba/collide.py``), valid
for unequal diameters and masses of solid spheres (Walton 1993, "Numerical simulation of inelastic,
frictional particle-particle interactions", in *Particulate Two-Phase Flow*, ch. 25; Crowe,
Sommerfeld & Tsuji, *Multiphase Flows with Droplets and Particles*, 1998, §5.3 eqs. 5.49-5.56;
Lun 1991, J. Fluid Mech. 233, 539, eqs. 2.1-2.6).

Derivation (k the unit normal from the centre of i to the centre of j, a = d/2 the radii,
I = m d^2/10 = (2/5) m a^2 for a solid sphere; J the impulse on i, -J on j)::

    contact-point velocity of i:  v_i + omega_i x ( a_i k)
    contact-point velocity of j:  v_j + omega_j x (-a_j k)
    g_c = g + (a_i omega_i + a_j omega_j) x k,            g = v_i - v_j
    dv_i = J/m_i,  dv_j = -J/m_j
    domega_i = a_i (k x J)/I_i,  domega_j = a_j (k x J)/I_j       (same sign for both)
    dg_c = J (1/m_i + 1/m_j) + (a_i^2/I_i + a_j^2/I_j) (k x J) x k
         = J_n / m_eff + B J_t / m_eff,   B = 1 + m_eff (a_i^2/I_i + a_j^2/I_j)

For solid spheres a^2/I = 5/(2m) whatever the size, so B = 1 + (5/2) m_eff (1/m_i + 1/m_j) = 7/2
for *any* pair of diameters and masses (the factor 7/2 of the equal-sphere formulas carries over).

- normal:    g_n' = -e g_n        =>  J_n = -(1 + e) m_eff g_n k
- sticking:  g_t' = 0             =>  J_t = -(1/B) m_eff g_t = -(2/7) m_eff g_t,
             allowed while |J_t| <= mu |J_n|, i.e. |g_t| <= B mu (1 + e) g_n = (7/2) mu (1 + e) g_n
- sliding:   J_t = -mu (1 + e) m_eff g_n t,  t = g_t/|g_t|

Energy change: dE = J . (g_c + g_c')/2 = -(1/2)(1 - e^2) m_eff g_n^2 + J_t . (g_t + g_t')/2 <= 0.

Collision normal (hard spheres): the impact parameter is uniform over the disc pi (a_i + a_j)^2, so
k is distributed ~ (g_hat . k) on the hemisphere g_hat . k > 0: cos(theta) = sqrt(1 - U), azimuth
uniform (Bird 1994, *Molecular Gas Dynamics and the Direct Simulation of Gas Flows*, §2.5).

:data:`COLLISION_SCHEMES` names the DSMC schemes (the valid ``collisions.scheme``); each entry's ``code`` is the
one the collision kernel's per-cell loop switches on to call that scheme's selection function
(``backends/numba/collide.py``), None for ``off`` (no kernel runs). Adding a scheme: one ``register`` call here,
its ``_select_<scheme>`` kernel and branch in ``_collide_range``, its test (``babovsky_pairs`` alone runs its own
per-range loop, ``_pairs_range``, for speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foamcouple.registry import Registry

#: the DSMC collision schemes by name (the valid ``collisions.scheme``, in the README's order; DESIGN §5)
COLLISION_SCHEMES = Registry("collision scheme", "collisions.scheme")
COLLISION_SCHEMES.register("babovsky_pairs", code=1, doc="Babovsky 1989: disjoint random pairs, both updated")
COLLISION_SCHEMES.register("nanbu_babovsky", code=0, doc="Nanbu 1980 / Babovsky 1986: one-sided updates")
COLLISION_SCHEMES.register("ntc", code=2, doc="Bird 1994: no-time-counter candidate pairs")
COLLISION_SCHEMES.register("off", code=None, doc="no collisions (no kernel runs)")

#: moment of inertia of a solid sphere, I = INERTIA_FACTOR m a^2
INERTIA_FACTOR = 0.4
#: B = 1 + m_eff (a_i^2/I_i + a_j^2/I_j) = 1 + 1/INERTIA_FACTOR for any pair of solid spheres
TANGENTIAL_INERTIA = 1.0 + 1.0 / INERTIA_FACTOR  # 7/2


def sphere_mass(diameter, density):
    """m = rho pi d^3 / 6."""
    return density * math.pi * diameter**3 / 6.0


def moment_of_inertia(mass, diameter):
    """I = m d^2 / 10 (solid sphere)."""
    return INERTIA_FACTOR * mass * (0.5 * diameter) ** 2


def cross_section(d_i, d_j):
    """sigma = pi (d_i + d_j)^2 / 4 (= pi d^2 for equal spheres)."""
    return math.pi * (0.5 * (d_i + d_j)) ** 2


def perpendicular_basis(unit):
    """Two unit vectors completing ``unit`` to a right-handed orthonormal basis (robust near the axes)."""
    x, y, z = unit
    if abs(x) < 0.5:
        e1 = np.array([0.0, -z, y]) / math.sqrt(y * y + z * z)
    else:
        e1 = np.array([z, 0.0, -x]) / math.sqrt(x * x + z * z)
    e2 = np.cross(unit, e1)
    return e1, e2


def collision_normal(g, u_theta, u_phi):
    """Contact normal k (from i to j) for relative velocity ``g`` and two uniforms on [0, 1):
    cos(theta) = sqrt(1 - u_theta) with theta measured from g_hat, azimuth 2 pi u_phi."""
    g = np.asarray(g, dtype=float)
    g_hat = g / np.linalg.norm(g)
    cos_t = math.sqrt(1.0 - u_theta)
    sin_t = math.sqrt(u_theta)
    phi = 2.0 * math.pi * u_phi
    e1, e2 = perpendicular_basis(g_hat)
    return cos_t * g_hat + sin_t * (math.cos(phi) * e1 + math.sin(phi) * e2)


def contact_velocity(v_i, v_j, omega_i, omega_j, d_i, d_j, k):
    """g_c = v_i - v_j + (a_i omega_i + a_j omega_j) x k, the slip velocity of i on j at the contact."""
    return (
        np.asarray(v_i, float)
        - np.asarray(v_j, float)
        + np.cross(0.5 * d_i * np.asarray(omega_i, float) + 0.5 * d_j * np.asarray(omega_j, float), k)
    )


@dataclass(frozen=True)
class Impulse:
    """The impulse J on particle i (-J on j) and how it was decided."""

    J: np.ndarray
    normal: np.ndarray  # J_n
    tangential: np.ndarray  # J_t
    sticking: bool
    g_n: float
    g_t: np.ndarray  # tangential contact velocity before


def hard_sphere_impulse(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k, restitution, friction) -> Impulse:
    """Impulse on i of a collision with normal ``k`` (from i to j), Walton's model with B = 7/2.

    ``friction`` may be ``math.inf`` (always sticking). If g_n <= 0 (not approaching) J = 0."""
    k = np.asarray(k, dtype=float)
    m_eff = m_i * m_j / (m_i + m_j)
    g_c = contact_velocity(v_i, v_j, omega_i, omega_j, d_i, d_j, k)
    g_n = float(np.dot(np.asarray(v_i, float) - np.asarray(v_j, float), k))
    g_t = g_c - np.dot(g_c, k) * k
    if g_n <= 0.0:
        zero = np.zeros(3)
        return Impulse(zero, zero, zero, False, g_n, g_t)
    J_n = -(1.0 + restitution) * m_eff * g_n * k
    g_t_mag = float(np.linalg.norm(g_t))
    sticking = friction > 0.0 and g_t_mag <= TANGENTIAL_INERTIA * friction * (1.0 + restitution) * g_n
    if friction == 0.0:
        J_t = np.zeros(3)
    elif sticking:
        J_t = -(m_eff / TANGENTIAL_INERTIA) * g_t
    else:
        J_t = -friction * (1.0 + restitution) * m_eff * g_n * (g_t / g_t_mag)
    return Impulse(J_n + J_t, J_n, J_t, bool(sticking), g_n, g_t)


def apply_impulse(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k, J_n, J_t):
    """Post-collision (v_i, v_j, omega_i, omega_j) for impulse J = J_n + J_t on i and -J on j at the
    contact. The spins change by a (k x J)/I = a (k x J_t)/I (k x J_n = 0 exactly)."""
    k = np.asarray(k, dtype=float)
    J = J_n + J_t
    I_i = moment_of_inertia(m_i, d_i)
    I_j = moment_of_inertia(m_j, d_j)
    kxJ = np.cross(k, J_t)
    return (
        np.asarray(v_i, float) + J / m_i,
        np.asarray(v_j, float) - J / m_j,
        np.asarray(omega_i, float) + 0.5 * d_i * kxJ / I_i,
        np.asarray(omega_j, float) + 0.5 * d_j * kxJ / I_j,
    )


def collide_pair(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k, restitution, friction):
    """Post-collision states of a pair for a given normal ``k``: (v_i, v_j, omega_i, omega_j)."""
    imp = hard_sphere_impulse(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k, restitution, friction)
    return apply_impulse(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k, imp.normal, imp.tangential)


def kinetic_energy(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j) -> float:
    """Translational plus rotational kinetic energy of the pair."""
    I_i = moment_of_inertia(m_i, d_i)
    I_j = moment_of_inertia(m_j, d_j)
    return 0.5 * (
        m_i * np.dot(v_i, v_i) + m_j * np.dot(v_j, v_j) + I_i * np.dot(omega_i, omega_i) + I_j * np.dot(omega_j, omega_j)
    )


def contact_angular_momentum(v_i, v_j, omega_i, omega_j, d_i, d_j, m_i, m_j, k):
    """Angular momentum of the pair about the contact point: centres at -a_i k and +a_j k."""
    r_i = -0.5 * d_i * np.asarray(k, float)
    r_j = 0.5 * d_j * np.asarray(k, float)
    return (
        m_i * np.cross(r_i, v_i)
        + m_j * np.cross(r_j, v_j)
        + moment_of_inertia(m_i, d_i) * np.asarray(omega_i, float)
        + moment_of_inertia(m_j, d_j) * np.asarray(omega_j, float)
    )
