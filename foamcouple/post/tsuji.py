"""The measurements of Tsuji, Morikawa & Shiomi (1984), LDV measurements of an air-solid two-phase flow in a
vertical pipe (J. Fluid Mech. 139, 417–434): what ``foamcouple validate`` compares its runs with and what
``post`` draws on a tsuji scene's section_profiles.png (:func:`reference_of`).

The figures are digitised from the paper's Figs. 7 and 9 (gas and particle axial velocity at the centre and
near the wall; U_c/U_b); the published k-ε + stochastic-collision Euler–Lagrange code's U_c/U_b are given
beside them.
"""

from __future__ import annotations

#: scene -> η, U_b [m/s] and the paper's figures: gas centre velocity, U_c/U_b, gas at r/R = 0.95, particle
#: centre velocity, particle at r/R = 0.93 [m/s]; ``el``: U_c/U_b of the published Euler–Lagrange code.
REFERENCE = {
    "tsuji-eta1": {"eta": 1.0, "U_b": 15.6, "gas_centre_velocity": 18.84, "gas_centre_over_bulk": 1.21,
                   "gas_velocity_0.95R": 13.45, "particle_centre_velocity": 17.48, "particle_velocity_0.93R": 14.04,
                   "el": 1.17},
    "tsuji-eta2": {"eta": 2.1, "U_b": 15.3, "gas_centre_velocity": 17.36, "gas_centre_over_bulk": 1.14,
                   "gas_velocity_0.95R": 12.24, "particle_centre_velocity": 16.06, "particle_velocity_0.93R": 12.93,
                   "el": 1.14},
    "tsuji-eta4": {"eta": 4.2, "U_b": 14.0, "gas_centre_velocity": 14.58, "gas_centre_over_bulk": 1.04,
                   "gas_velocity_0.95R": 11.55, "particle_centre_velocity": 13.95, "particle_velocity_0.93R": 11.55,
                   "el": 1.10},
}


def reference_of(scene) -> dict | None:
    """The measurements of ``scene``'s flow: its scene name's loading at the bulk velocity measured (a tsuji
    scene whose ``gas.velocity`` was changed is another flow); None for any other scene."""
    reference = REFERENCE.get(scene.scene.name)
    if reference is None or abs(scene.gas.velocity - reference["U_b"]) > 1e-9 * reference["U_b"]:
        return None
    return reference
