"""What the box physics tests share: the seed particle, a reference temperature, the built-in box scene
with overrides, the kinetic-theory collision frequency, and the FOAMCOUPLE_FULL switch (full sizes)."""

import os

from foamcouple.physics import kinetic
from foamcouple.scene import load_scene

FULL = os.environ.get("FOAMCOUPLE_FULL") == "1"
DIAMETER = 0.406e-3
TEMPERATURE = 0.01


def nu0(volume_fraction: float, g0: float = 1.0) -> float:
    """Collision frequency per particle at TEMPERATURE for the seed diameter."""
    return kinetic.collision_frequency(kinetic.number_density(volume_fraction, DIAMETER), DIAMETER, TEMPERATURE, g0)


def box_scene(**overrides):
    """The built-in box scene at TEMPERATURE with the seed diameter and ``section.key`` overrides."""
    base = {"box.Txx": TEMPERATURE, "box.Tyy": TEMPERATURE, "box.Tzz": TEMPERATURE, "particles.diameter": DIAMETER}
    base.update(overrides)
    return load_scene("box").replace(**base)
