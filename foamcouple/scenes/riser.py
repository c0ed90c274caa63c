"""``scene.kind = "riser"``: a vertical riser (inlet at the bottom, outlet at the top), the gas coupled one- or
two-way to the particles, or the gas alone (``coupling.mode = off``)."""

from __future__ import annotations

from foamcouple.errors import FoamcoupleError
from foamcouple.scenes import register
from foamcouple.scenes.wedge import WedgeKind


class Riser(WedgeKind):
    name = "riser"
    order = 10

    def has_particles(self, scene) -> bool:
        return scene.coupling.mode != "off"

    def has_particle_sources(self, scene) -> bool:
        return scene.coupling.mode == "two-way"

    def check(self, scene) -> None:
        super().check(scene)
        if scene.has_particles:
            from foamcouple.scene import _smallest_radial_cell

            dr_min = _smallest_radial_cell(scene.geometry)
            if scene.particles.diameter >= dr_min:
                raise FoamcoupleError(
                    f"particles.diameter = {scene.particles.diameter} m is not smaller than the smallest cell "
                    f"({dr_min:.3g} m): lower it or coarsen geometry.cells_radial"
                )

    def foam_templates(self, scene, wanted: dict) -> dict:
        if not scene.has_particle_sources:  # the fvOption only where the particles feed the gas back
            wanted.pop("system/fvOptions", None)
        return wanted


KIND = register(Riser())
