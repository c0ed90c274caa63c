"""``scene.kind = "vertical_pipe"``: a riser of pipe-flow proportions (upward gas–particle flow in a long pipe,
Tsuji, Morikawa & Shiomi 1984) whose ``post`` also reports the developed measuring section: the gas and
particle axial-velocity profiles, U_c/U_b, the turbulence intensity and how much the profiles still change
over the last 20 diameters (:mod:`foamcouple.post.section`). Its OpenFOAM case is the riser's."""

from __future__ import annotations

from pathlib import Path

from foamcouple.scene_kinds import register
from foamcouple.scenes.riser import Riser


class VerticalPipe(Riser):
    name = "vertical_pipe"
    order = 15
    foam_template_layers = ("riser",)

    def post(self, scene, case_dir) -> dict:
        from foamcouple.post import report

        if not scene.has_particles:
            return report.post_gas_section(scene, Path(case_dir))
        return report.post_riser(scene, Path(case_dir), with_section=True)


KIND = register(VerticalPipe())
