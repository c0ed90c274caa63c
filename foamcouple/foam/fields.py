"""Per-cell OpenFOAM fields in and out of Python.

Reading parses the latest time directory's volField files with foamlib (issue 33, item 9): float64 values
in OpenFOAM's cell order, to the digits the case wrote (``writePrecision`` 12), a uniform field as one value
per cell. The former route, foamToVTK and meshio, gave float32: OpenFOAM 1912's foamToVTK writes Float32 in
every format (binary, ``-ascii`` with 6 digits, ``-legacy``) and has no precision option. Writing is the
other way round: full precision (``%.17g``) ASCII volFields with an atomic rename, so a solver never reads a
half-written source field.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from foamlib import FoamFieldFile

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.foam.dictionary import boundary_patches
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


#: the header note of constant/polyMesh/owner that OpenFOAM writes with every mesh (nCells:N)
_CELL_COUNT = re.compile(rb"nCells:\s*(\d+)")


def patch_types(case: Case) -> dict[str, str]:
    """Patch name -> type from ``constant/polyMesh/boundary`` (written by blockMesh; read by PyFoam)."""
    path = case.path("constant/polyMesh/boundary")
    if not path.is_file():
        raise FoamcoupleError(f"{path} is missing: run blockMesh first")
    return boundary_patches(path)


def _cell_count(case: Case) -> int:
    """The mesh's number of cells, from the note in the header of ``constant/polyMesh/owner``."""
    owner = case.path("constant/polyMesh/owner")
    try:
        with owner.open("rb") as file:
            found = _CELL_COUNT.search(file.read(4096))
    except OSError as exc:
        raise FoamcoupleError(f"{owner}: cannot read it ({exc.strerror}): run blockMesh first") from None
    if found is None:
        raise FoamcoupleError(f"{owner}: its header has no 'nCells:' note (not written by OpenFOAM?)")
    return int(found.group(1))


def _internal_field(path: Path, n_cells: int) -> np.ndarray:
    """The internal field of one volField file, (n_cells,) or (n_cells, 3) float64 (a uniform value repeated)."""
    field = FoamFieldFile(path)
    try:
        values = np.asarray(field.internal_field, dtype=float)
        uniform_ndim = 1 if str(field.class_).endswith("VectorField") else 0  # one value for every cell
    except (ValueError, KeyError, TypeError) as exc:  # foamlib's decode errors are ValueErrors
        raise FoamcoupleError(f"{path}: not a readable OpenFOAM field ({one_line(str(exc))[:200]})") from None
    if values.ndim == uniform_ndim:
        values = np.broadcast_to(values, (n_cells, *values.shape)).copy()
    if values.ndim != uniform_ndim + 1 or values.shape[0] != n_cells:
        raise FoamcoupleError(f"{path}: internal field of shape {values.shape}, the mesh has {n_cells} cells")
    return values


def read_cell_fields(case: Case, fields: list[str]) -> dict[str, np.ndarray]:
    """Cell values (float64, OpenFOAM cell order) of the latest time's named fields, to the digits written."""
    time_dir = case.latest_time
    missing = [name for name in fields if not (time_dir / name).is_file()]
    if missing:
        raise FoamcoupleError(f"{case}: fields {', '.join(missing)} not found in the latest time directory "
                              f"{time_dir.name}")
    n_cells = _cell_count(case)
    return {name: _internal_field(time_dir / name, n_cells) for name in fields}


def read_gas_field(case: Case, scene) -> GasField:
    """U, k, epsilon, nut and the kinematic p of the latest time as a :class:`GasField` on the structured (r, z)
    index.

    The wedge is symmetric about the x–z plane, so at a cell centre (x, ~0, z) U_x is radial and U_z
    axial; the circumferential U_y is dropped (no swirl).
    """
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    values = read_cell_fields(case, ["U", "k", "epsilon", "nut", "p"])
    if len(values["k"]) != mesh.n_cells:
        raise FoamcoupleError(f"{case}: {len(values['k'])} cells, the scene's mesh has {mesh.n_cells}")
    velocity = values["U"]
    return GasField(
        mesh=mesh,
        u_r=velocity[:, 0],
        u_z=velocity[:, 2],
        k=values["k"],
        epsilon=values["epsilon"],
        nut=values["nut"],
        density=scene.gas.density,
        viscosity=scene.gas.viscosity,
        p=values["p"],
    )
