"""``scene.kind = "pipe"``: fully developed pipe flow, the gas alone, periodic (cyclic) inlet and outlet
driven by meanVelocityForce (``system/fvOptions`` of its templates)."""

from __future__ import annotations

from foamcouple.scene_kinds import register
from foamcouple.scenes.wedge import WedgeKind


class Pipe(WedgeKind):
    name = "pipe"
    order = 20
    foam_patches = {**WedgeKind.foam_patches, "inlet": "cyclic", "outlet": "cyclic"}
    foam_axial_patches = ("type cyclic; neighbourPatch outlet;", "type cyclic; neighbourPatch inlet;")

    def gas_figures(self, scene, case_dir) -> dict:
        """``dp_dz`` = ρ × meanVelocityForce's pressure gradient, ``dp_total_Pa`` = dp_dz × length."""
        from foamcouple.foam.summary import pipe_pressure_gradient

        dp_dz = scene.gas.density * pipe_pressure_gradient(case_dir, scene.gas.solver)
        return {"dp_dz": dp_dz, "dp_total_Pa": dp_dz * scene.geometry.length}


KIND = register(Pipe())
