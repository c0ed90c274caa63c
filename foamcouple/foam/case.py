"""Write an ordinary OpenFOAM case (simpleFoam, k-epsilon) for a riser or pipe scene.

Every dictionary comes from a readable template under ``templates/openfoam/`` — ``common/`` for all
kinds, then ``riser/`` or ``pipe/`` — with ``$name`` placeholders (:class:`string.Template`) filled from
the scene. Inlet turbulence from an intensity I and a mixing length L (Versteeg & Malalasekera 2007,
eq. 9.3–9.4): ``k = 1.5 (I U)^2``, ``epsilon = C_mu^0.75 k^1.5 / L``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from string import Template

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene

TEMPLATES = Path(__file__).resolve().parents[2] / "templates" / "openfoam"
C_MU = 0.09

#: Patches of the generated wedge mesh and their types, per scene kind (blockMeshDict template).
PATCHES = {
    "riser": {"inlet": "patch", "outlet": "patch", "walls": "wall", "back": "wedge", "front": "wedge",
              "axis": "empty"},
    "pipe": {"inlet": "cyclic", "outlet": "cyclic", "walls": "wall", "back": "wedge", "front": "wedge",
             "axis": "empty"},
}
_AXIAL_PATCH_ENTRIES = {
    "riser": ("type patch;", "type patch;"),
    "pipe": ("type cyclic; neighbourPatch outlet;", "type cyclic; neighbourPatch inlet;"),
}


def inlet_turbulence(scene: Scene) -> tuple[float, float]:
    """(k, epsilon) at the inlet from the turbulence intensity and mixing length."""
    k = 1.5 * (scene.gas.turbulence_intensity * scene.gas.velocity) ** 2
    epsilon = C_MU**0.75 * k**1.5 / scene.gas.turbulence_length_scale
    return k, epsilon


def _residual_control(scene: Scene) -> str:
    fields = ["p", "k", "epsilon"] if scene.gas.model == "kEpsilon" else ["p"]
    return "\n".join(f"        {name:<15} {scene.gas.tolerance:g};" for name in fields)


def solve_commands(np_ranks: int) -> str:
    """The solver part of Allrun: serial, or decomposePar + mpirun + reconstructPar."""
    if np_ranks == 1:
        return "simpleFoam > log.simpleFoam 2>&1"
    return (
        "decomposePar -force > log.decomposePar 2>&1\n"
        f"mpirun -np {np_ranks} simpleFoam -parallel > log.simpleFoam 2>&1\n"
        "reconstructPar -latestTime > log.reconstructPar 2>&1"
    )


def _values(scene: Scene) -> dict[str, str]:
    g, gas = scene.geometry, scene.gas
    k, epsilon = inlet_turbulence(scene)
    half = math.radians(g.wedge_angle) / 2
    radius = g.diameter / 2
    libs = ""
    if scene.has_particle_sources:
        from foamcouple.foam.library import library_path

        libs = f'libs ("{library_path()}");'
    inlet_patch, outlet_patch = _AXIAL_PATCH_ENTRIES[scene.scene.kind]
    return {
        "scene_name": scene.scene.name,
        "end_time": str(gas.max_iterations),
        "libs": libs,
        "residual_control": _residual_control(scene),
        "np": str(scene.run.np),
        "nu": f"{gas.kinematic_viscosity:.12g}",
        "viscosity": f"{gas.viscosity:g}",
        "density": f"{gas.density:g}",
        "simulation_type": "RAS" if gas.model == "kEpsilon" else "laminar",
        "velocity": f"{gas.velocity:.12g}",
        "k": f"{k:.12g}",
        "epsilon": f"{epsilon:.12g}",
        "turbulence_intensity": f"{gas.turbulence_intensity:g}",
        "turbulence_length_scale": f"{gas.turbulence_length_scale:g}",
        "wedge_angle": f"{g.wedge_angle:g}",
        "x_wall": f"{radius * math.cos(half):.17g}",
        "y_wall": f"{radius * math.sin(half):.17g}",
        "length": f"{g.length:.17g}",
        "cells_radial": str(g.cells_radial),
        "cells_axial": str(g.cells_axial),
        "radial_grading": f"{g.radial_grading:.17g}",
        "inlet_patch": inlet_patch,
        "outlet_patch": outlet_patch,
        "solve": solve_commands(scene.run.np),
    }


def _template_files(scene: Scene) -> dict[str, Path]:
    """Case-relative path -> template, the kind's own files overriding the common ones."""
    wanted: dict[str, Path] = {}
    for layer in ("common", scene.scene.kind):
        root = TEMPLATES / layer
        for path in sorted(root.rglob("*")):
            if path.is_file():
                wanted[str(path.relative_to(root))] = path
    if scene.gas.model != "kEpsilon":
        for name in ("0/k", "0/epsilon", "0/nut"):
            wanted.pop(name, None)
    if scene.scene.kind == "riser" and not scene.has_particle_sources:
        wanted.pop("system/fvOptions", None)
    return wanted


def write_decompose_par_dict(scene: Scene, case_dir: str | Path, np_ranks: int) -> None:
    """(Re)write system/decomposeParDict for ``np_ranks`` axial slices."""
    text = (TEMPLATES / "common" / "system" / "decomposeParDict").read_text()
    values = {"scene_name": scene.scene.name, "np": str(np_ranks)}
    atomic.write_text(Path(case_dir) / "system" / "decomposeParDict", Template(text).substitute(values))


def write_zero_sources(scene: Scene, time_dir: str | Path) -> None:
    """Zero particleForce and particleSp (the fvOption's inputs) for every cell of the scene's mesh."""
    from foamcouple.foam.fields import write_cell_field

    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    patches = PATCHES[scene.scene.kind]
    write_cell_field(time_dir, "particleForce", np.zeros((n, 3)), patches)
    write_cell_field(time_dir, "particleSp", np.zeros(n), patches)


def write_foam_case(scene: Scene, case_dir: str | Path) -> None:
    """Write the OpenFOAM files of ``scene`` into ``case_dir`` (and nothing the scene does not use)."""
    if scene.scene.kind not in PATCHES:
        raise FoamcoupleError(f"scene.kind = {scene.scene.kind!r} has no OpenFOAM case (valid: riser, pipe)")
    case_dir = Path(case_dir)
    values = _values(scene)
    for relative, template in _template_files(scene).items():
        try:
            text = Template(template.read_text()).substitute(values)
        except (KeyError, ValueError) as exc:
            raise FoamcoupleError(f"template {template}: bad placeholder {exc}") from None
        atomic.write_text(case_dir / relative, text)
    os.chmod(case_dir / "Allrun", 0o755)
    if scene.has_particle_sources:
        write_zero_sources(scene, case_dir / "0")
    atomic.write_text(case_dir / "case.foam", "")
