"""The measurements of Tsuji, Morikawa & Shiomi (1984), LDV measurements of an air-solid two-phase flow in a
vertical pipe (J. Fluid Mech. 139, 417–434): what ``foamcouple validate`` compares its runs with and what
``post`` draws on a tsuji scene's section_profiles.png (:func:`reference_of`).

The figures are digitised from the paper's Figs. 7 and 9 (gas and particle axial velocity at the centre and
near the wall; U_c/U_b); the published k-ε + stochastic-collision Euler–Lagrange code's U_c/U_b are given
beside them.
"""

from __future__ import annotations

import functools

from foamcouple.scene import load_scene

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


@functools.cache
def _scene_name(builtin: str) -> str:
    """``scene.name`` of a built-in tsuji scene (what a case set up from it keeps in its scene.toml)."""
    return load_scene(builtin, []).scene.name


def reference_of(scene) -> dict | None:
    """The measurements of ``scene``'s flow: the loading of the built-in tsuji scene it was set up from (its
    ``scene.name``) at the bulk velocity measured (one whose ``gas.velocity`` was changed is another flow);
    None for any other scene."""
    for builtin, reference in REFERENCE.items():
        same_flow = abs(scene.gas.velocity - reference["U_b"]) <= 1e-9 * reference["U_b"]
        if scene.scene.name == _scene_name(builtin) and same_flow:
            return reference
    return None
