"""The common part of the OpenFOAM wedge scenes (:mod:`.riser`, :mod:`.pipe`): an axisymmetric wedge mesh,
simpleFoam's case written from ``data/templates/openfoam/{common,<kind>}/``, a gas-only run or a coupled one.
Registers no kind itself."""

from __future__ import annotations

from pathlib import Path

from foamcouple.errors import FoamcoupleError
from foamcouple.scene import MAX_STEPS
from foamcouple.scene_kinds import SceneKind


class WedgeKind(SceneKind):
    """An OpenFOAM wedge scene: the gas (unless ``gas.model = off``), with particles where the kind says so."""

    foam_patches = {"inlet": "patch", "outlet": "patch", "walls": "wall", "back": "wedge", "front": "wedge",
                    "axis": "empty"}

    def check(self, scene) -> None:
        """A coupled run's outer iteration in at most MAX_STEPS particle steps (particles.dt = 1e-300 would never
        end; the float step count may even be inf). particleSimpleFoam where particles are tracked only with
        two-way coupling (one-way: the gas must not see them); without particles it solves with the
        alpha.particles written in 0/ (zero unless edited: a fixed bed)."""
        if scene.gas.solver == "particleSimpleFoam" and scene.has_particles and not scene.has_particle_sources:
            raise FoamcoupleError(f"gas.solver = 'particleSimpleFoam' needs coupling.mode = 'two-way' (got "
                                  f"{scene.coupling.mode!r}: one-way coupling keeps the particles out of the gas)")
        if not scene.has_particles:
            return
        c, dt = scene.coupling, scene.particles.dt
        steps = (max(c.warmup_time, c.rewarm_time) + c.averaging_time) / dt
        if not steps <= MAX_STEPS:
            raise FoamcoupleError(f"particles.dt = {dt:g} s gives {steps:.3g} particle steps per outer iteration "
                                  f"(coupling.warmup_time + coupling.averaging_time): at most {MAX_STEPS:g}; "
                                  "raise particles.dt or shorten the coupling times")

    def gas_figures(self, scene, case_dir) -> dict:
        """``dp_total_Pa``: ρ (area-averaged p on the inlet − on the outlet)."""
        from foamcouple.foam.summary import kinematic_pressure_drop

        return {"dp_total_Pa": scene.gas.density * kinematic_pressure_drop(case_dir)}

    def write_case(self, scene, case_dir) -> None:
        if scene.has_gas:
            from foamcouple.foam.case import write_foam_case

            write_foam_case(scene, case_dir)

    def run(self, scene, case_dir, *, restart: bool = False) -> bool:
        if scene.has_particles:
            from foamcouple.coupling import run_coupled
            from foamcouple.post.budget import pressure_budget

            return bool(run_coupled(scene, case_dir, budget=pressure_budget, restart=restart)["converged"])
        from foamcouple.foam.gas import run_gas_case

        run_gas_case(scene, case_dir)
        return True

    def post(self, scene, case_dir) -> dict:
        from foamcouple.post import report

        if not scene.has_particles:
            return report.post_gas(scene, Path(case_dir))
        return report.post_riser(scene, Path(case_dir))
