"""``scene.kind = "box"``: the periodic DSMC box (:mod:`foamcouple.box`), particles without gas and without an
OpenFOAM case."""

from __future__ import annotations

import math
from pathlib import Path

from foamcouple.errors import FoamcoupleError
from foamcouple.scene import MAX_BOX_ROWS, MAX_STEPS
from foamcouple.scenes import SceneKind, register


class Box(SceneKind):
    name = "box"
    order = 30

    def has_gas(self, scene) -> bool:
        return False

    def has_particles(self, scene) -> bool:
        return True

    def cells(self, scene) -> tuple[int, str]:
        return scene.box.cells**3, f"box.cells = {scene.box.cells} gives {scene.box.cells**3} cells"

    def check(self, scene) -> None:
        """At least one step of at most box.end_time (it would otherwise run one step of particles.dt, e.g.
        1e300 s, instead of box.end_time), at most MAX_STEPS steps and MAX_BOX_ROWS rows of box.csv."""
        dt, end = scene.particles.dt, scene.box.end_time
        if dt > end:
            raise FoamcoupleError(f"particles.dt = {dt:g} s is longer than box.end_time = {end:g} s (the box runs "
                                  f"whole steps): set particles.dt <= {end:g} or raise box.end_time")
        steps = end / dt  # float: inf or beyond int64 for tiny dt, compared before any int()
        if not steps <= MAX_STEPS:
            raise FoamcoupleError(f"particles.dt = {dt:g} s gives {steps:.3g} steps over box.end_time = {end:g} s: "
                                  f"at most {MAX_STEPS:g}; raise particles.dt to >= {end / MAX_STEPS:.3g} "
                                  "or lower box.end_time")
        rows = round(steps) / scene.box.output_interval
        if rows > MAX_BOX_ROWS:
            raise FoamcoupleError(f"box.output_interval = {scene.box.output_interval} writes {rows:.3g} rows of "
                                  f"box.csv: at most {MAX_BOX_ROWS:g}; raise box.output_interval to "
                                  f">= {math.ceil(round(steps) / MAX_BOX_ROWS)}")

    def run(self, scene, case_dir, *, restart: bool = False) -> bool:
        from foamcouple.box import run_box

        run_box(scene, Path(case_dir))
        return True

    def post(self, scene, case_dir) -> dict:
        from foamcouple.post import report

        return report.post_box(scene, Path(case_dir))


KIND = register(Box())
