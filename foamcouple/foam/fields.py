"""Per-cell OpenFOAM fields in and out of Python.

Reading goes through ``foamToVTK -no-point-data -with-ids`` and meshio (DESIGN §2): all values come back
as float32, in blocks of hexahedra and wedges whose concatenation is OpenFOAM's cell order, which the
``cellID`` array confirms. Writing is the other way round: full precision (``%.17g``) ASCII volFields with
an atomic rename, so a solver never reads a half-written source field.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import meshio
import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.casedir import OUTPUT_DIR
from foamcouple.foam.runner import run_app
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh

#: Patch types that are geometric constraints: a field on them takes the same type and no value.
CONSTRAINT_TYPES = ("wedge", "empty", "cyclic", "symmetry", "symmetryPlane", "processor")

#: OpenFOAM dimension sets of the fields foamcouple writes (kinematic sources, DESIGN §2, §6).
DIMENSIONS = {
    "particleForce": "[0 1 -2 0 0 0 0]",
    "particleSp": "[0 0 -1 0 0 0 0]",
    "particleSk": "[0 2 -3 0 0 0 0]",
    "particleSeps": "[0 2 -4 0 0 0 0]",
    "particleSkSp": "[0 0 -1 0 0 0 0]",
    "particleSepsSp": "[0 0 -1 0 0 0 0]",
    "alpha.particles": "[0 0 0 0 0 0 0]",
    "U.particles": "[0 1 -1 0 0 0 0]",
    "n.particles": "[0 -3 0 0 0 0 0]",
    "Theta.particles": "[0 2 -2 0 0 0 0]",
    "collisionRate": "[0 -3 -1 0 0 0 0]",
}

_HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  Written by foamcouple (foamcouple.foam.fields.write_cell_field).
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{location}";
    object      {name};
}}

dimensions      {dimensions};

"""


def _format_values(values: np.ndarray) -> str:
    if values.ndim == 1:
        rows = "\n".join(f"{v:.17g}" for v in values)
    else:
        rows = "\n".join(f"({v[0]:.17g} {v[1]:.17g} {v[2]:.17g})" for v in values)
    return f"{len(values)}\n(\n{rows}\n)"


def _boundary_entries(patches: dict[str, str]) -> str:
    lines = []
    for name, kind in patches.items():
        kind = kind if kind in CONSTRAINT_TYPES else "zeroGradient"
        lines.append(f"    {name}\n    {{\n        type            {kind};\n    }}")
    return "\n".join(lines)


def write_cell_field(
    time_dir: str | Path,
    name: str,
    values: np.ndarray,
    patches: dict[str, str],
    dimensions: str | None = None,
) -> Path:
    """Write a per-cell volScalarField (shape (n,)) or volVectorField (shape (n, 3)) atomically.

    Non-constraint patches get ``zeroGradient``; ``dimensions`` defaults to :data:`DIMENSIONS`.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim not in (1, 2) or (values.ndim == 2 and values.shape[1] != 3):
        raise ValueError(f"{name}: values must have shape (n,) or (n, 3), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise FoamcoupleError(f"{name}: refusing to write non-finite values into {time_dir}")
    if dimensions is None:
        if name not in DIMENSIONS:
            raise ValueError(f"{name}: no default dimensions, pass dimensions='[...]'")
        dimensions = DIMENSIONS[name]
    time_dir = Path(time_dir)
    cls = "volScalarField" if values.ndim == 1 else "volVectorField"
    kind = "scalar" if values.ndim == 1 else "vector"
    text = (
        _HEADER.format(cls=cls, location=time_dir.name, name=name, dimensions=dimensions)
        + f"internalField   nonuniform List<{kind}>\n{_format_values(values)}\n;\n\n"
        + f"boundaryField\n{{\n{_boundary_entries(patches)}\n}}\n"
    )
    path = time_dir / name
    atomic.write_text(path, text)
    return path


READ_VTK_DIR = f"{OUTPUT_DIR}/vtk-read"  # foamToVTK's output for reading (the user's VTK/ is theirs)


def _run_foam_to_vtk(case_dir: Path, fields: list[str]) -> Path:
    out = case_dir / READ_VTK_DIR
    shutil.rmtree(out, ignore_errors=True)
    run_app(case_dir, "foamToVTK",
            ["-latestTime", "-no-point-data", "-no-boundary", "-no-lagrangian", "-with-ids",
             "-fields", f"({' '.join(fields)})", "-name", READ_VTK_DIR], log_name="log.foamToVTK")
    files = sorted(out.glob("*/internal.vtu"))
    if len(files) != 1:
        raise FoamcoupleError(f"foamToVTK wrote {len(files)} internal-mesh files under {out}, expected one")
    return files[0]


def read_cell_fields(case_dir: str | Path, fields: list[str]) -> dict[str, np.ndarray]:
    """Cell values (float32, OpenFOAM cell order) of the latest time's named fields."""
    case_dir = Path(case_dir)
    mesh = meshio.read(_run_foam_to_vtk(case_dir, fields))
    data = {name: np.concatenate([np.asarray(block) for block in blocks]) for name, blocks in mesh.cell_data.items()}
    ids = data.get("cellID")
    if ids is None or not np.array_equal(ids.astype(np.int64), np.arange(len(ids))):
        raise FoamcoupleError(f"{case_dir}: foamToVTK cells are not in OpenFOAM order (cellID check failed)")
    missing = [name for name in fields if name not in data]
    if missing:
        raise FoamcoupleError(f"{case_dir}: fields {', '.join(missing)} not found in the latest time directory")
    return {name: data[name] for name in fields}


def read_gas_field(case_dir: str | Path, scene) -> GasField:
    """U, k, epsilon, nut and the kinematic p of the latest time as a :class:`GasField` on the structured (r, z)
    index.

    The wedge is symmetric about the x–z plane, so at a cell centre (x, ~0, z) U_x is radial and U_z
    axial; the circumferential U_y is dropped (no swirl).
    """
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    values = read_cell_fields(case_dir, ["U", "k", "epsilon", "nut", "p"])
    if len(values["k"]) != mesh.n_cells:
        raise FoamcoupleError(f"{case_dir}: {len(values['k'])} cells, the scene's mesh has {mesh.n_cells}")
    velocity = values["U"].astype(float)
    return GasField(
        mesh=mesh,
        u_r=velocity[:, 0],
        u_z=velocity[:, 2],
        k=values["k"].astype(float),
        epsilon=values["epsilon"].astype(float),
        nut=values["nut"].astype(float),
        density=scene.gas.density,
        viscosity=scene.gas.viscosity,
        p=values["p"].astype(float),
    )
