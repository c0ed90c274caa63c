"""``scene.kind = "riser"``: a vertical riser (inlet at the bottom, outlet at the top), the gas coupled one- or
two-way to the particles, or the gas alone (``coupling.mode = off``)."""

from __future__ import annotations

import math

import numpy as np

from foamcouple.errors import FoamcoupleError
from foamcouple.physics.g0 import check_closure
from foamcouple.scene_kinds import register
from foamcouple.scenes.wedge import WedgeKind


class Riser(WedgeKind):
    name = "riser"
    order = 10

    def has_particles(self, scene) -> bool:
        return scene.coupling.mode != "off"

    def has_particle_sources(self, scene) -> bool:
        return scene.coupling.mode == "two-way"

    def check(self, scene) -> None:
        """The wedge's checks; with particles, what the coupled run needs from the scene alone, so that
        ``setup`` refuses it, not the run after its first gas solve: particles smaller than the smallest cell,
        an inflow that sets the parcel weight (:func:`_check_inflow`) and, with collisions, g0's cap below its
        closure's packing."""
        super().check(scene)
        if not scene.has_particles:
            return
        from foamcouple.scene import _smallest_radial_cell

        dr_min = _smallest_radial_cell(scene.geometry)
        if not math.isfinite(dr_min):
            raise FoamcoupleError(f"geometry.diameter = {scene.geometry.diameter:g} m with geometry.cells_radial = "
                                  f"{scene.geometry.cells_radial}: the cell sizes are beyond floating point: use "
                                  "physical values")
        if scene.particles.diameter >= dr_min:
            raise FoamcoupleError(
                f"particles.diameter = {scene.particles.diameter} m is not smaller than the smallest cell "
                f"({dr_min:.3g} m): lower it or coarsen geometry.cells_radial"
            )
        _check_inflow(scene)
        if scene.has_collisions:
            check_closure(scene.collisions.g0, scene.collisions.alpha_max)

    def foam_templates(self, scene, wanted: dict) -> dict:
        if not scene.has_particle_sources:  # the fvOption only where the particles feed the gas back
            wanted.pop("system/fvOptions", None)
        return wanted


def _check_inflow(scene) -> None:
    """The parcel weight (:func:`foamcouple.tracker.default_parcel_weight`: resident mass / (parcels x particle
    mass)) needs particles.velocity and particles.mass_flux > 0 and a particle mass and resident mass in
    floating point (particles.diameter = 1e-300: d^3 = 0). The resident mass is bounded with the slowest
    residence velocity it may use, particles.velocity."""
    p, g = scene.particles, scene.geometry
    if p.velocity <= 0.0 or p.mass_flux <= 0.0:
        raise FoamcoupleError(f"particles.velocity = {p.velocity:g} and particles.mass_flux = {p.mass_flux:g}: "
                              "both must be > 0 for a riser with particles (they set the parcel weight)")
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        mass = np.float64(p.density) * np.pi * np.float64(p.diameter) ** 3 / 6.0
        resident = np.float64(p.mass_flux) * np.pi * (0.5 * np.float64(g.diameter)) ** 2 * g.length / p.velocity
        weight = resident / (p.parcels * mass)
    if not (0.0 < mass < np.inf and 0.0 < weight < np.inf):
        raise FoamcoupleError(f"particles.diameter = {p.diameter:g} m, particles.density = {p.density:g} and "
                              f"particles.mass_flux = {p.mass_flux:g} in a riser of geometry.diameter = "
                              f"{g.diameter:g} m and geometry.length = {g.length:g} m give a particle mass {float(mass):.3g} kg and a "
                              f"parcel weight up to {float(weight):.3g} beyond floating point: use physical values")


KIND = register(Riser())
