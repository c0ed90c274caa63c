"""PSIC sources (Crowe, Sharma & Stock 1977) in the semi-implicit form the gas solver takes (DESIGN §6).

From the per-cell drag sums β = Σ W m_p/τ_p h / (T V) [kg/m³s] and β v̄_p, the force of the particles on
the gas per unit volume is β (v̄_p − u_g). For the kinematic solver it is split into an explicit and an
implicit part, S = particleForce − particleSp · U, with

    particleForce = β v̄_p / ρ_g   [m/s²],     particleSp = β / ρ_g   [1/s],

so that the implicit part (``fvm::Sp``) raises the diagonal and keeps the gas stable for any mass loading.
Velocities are (radial, axial) pairs; on the wedge's centre plane radial is x.
"""

from __future__ import annotations

import numpy as np


def semi_implicit_sources(beta: np.ndarray, beta_velocity: np.ndarray, gas_density: float
                          ) -> tuple[np.ndarray, np.ndarray]:
    """(particleForce (n, 3) [m/s²], particleSp (n,) [1/s]) from β and β v̄_p (n, 2 radial/axial)."""
    force = np.zeros((len(beta), 3))
    force[:, 0] = beta_velocity[:, 0] / gas_density
    force[:, 2] = beta_velocity[:, 1] / gas_density
    return force, beta / gas_density


def relax(old: np.ndarray, new: np.ndarray, relaxation: float) -> np.ndarray:
    """Under-relaxation S ← (1 − ω) S_old + ω S_new."""
    return (1.0 - relaxation) * old + relaxation * new
