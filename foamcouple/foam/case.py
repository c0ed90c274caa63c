"""Write an ordinary OpenFOAM case (simpleFoam or particleSimpleFoam, k-epsilon) for a riser or pipe scene.

Every dictionary comes from a readable template under ``foamcouple/data/templates/openfoam/`` (package
data) — ``common/`` for all kinds, then the kind's own (``riser/``, ``pipe/``; the patches and the files a
scene leaves out come from its plug-in, :mod:`foamcouple.scenes`) — with ``$name`` placeholders
(:class:`string.Template`) filled from the scene. Inlet turbulence from an intensity I and a mixing length L
(Versteeg & Malalasekera 2007, eq. 9.3–9.4): ``k = 1.5 (I U)^2``, ``epsilon = C_mu^0.75 k^1.5 / L``.

With ``gas.solver = "particleSimpleFoam"`` (foamcouple's compiled solver, :mod:`foamcouple.foam.library`) the case
also gets its entries — ``particlePhase`` in transportProperties, the schemes of the α-weighted fluxes, the
smoothing solver — and ``0/alpha.particles`` (zeros); a simpleFoam case is written as before.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from collections.abc import Iterator, Mapping
from string import Template

import numpy as np

from foamcouple import atomic, data
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.casedir import allclean_commands
from foamcouple.foam.fields import write_cell_field
from foamcouple.foam.library import library_path, solver_dir
from foamcouple.foam.quoting import foam_comment, foam_number, foam_string, foam_word, shell_comment, shell_quote
from foamcouple.foam.solver_log import controlled_fields
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.scene_kinds import SCENE_KINDS

TEMPLATES = data.TEMPLATES_DIR / "openfoam"
C_MU = 0.09

class _KindPatches(Mapping):
    """scene kind -> the patches of its wedge mesh and their types, for the kinds with an OpenFOAM case (each
    kind's ``foam_patches``, :mod:`foamcouple.scene_kinds`)."""

    def __getitem__(self, kind: str) -> dict[str, str]:
        try:
            patches = SCENE_KINDS.pick(kind).foam_patches
        except FoamcoupleError:
            patches = None
        if patches is None:
            raise KeyError(kind)
        return patches

    def __iter__(self) -> Iterator[str]:
        return (name for name, kind in zip(SCENE_KINDS.names(), SCENE_KINDS.entries()) if kind.foam_patches is not None)

    def __len__(self) -> int:
        return sum(1 for _ in self)


#: Patches of the generated wedge mesh and their types, per scene kind (blockMeshDict template).
PATCHES: Mapping[str, dict[str, str]] = _KindPatches()


def inlet_turbulence(scene: Scene) -> tuple[float, float]:
    """(k, epsilon) at the inlet from the turbulence intensity and mixing length."""
    k = 1.5 * (scene.gas.turbulence_intensity * scene.gas.velocity) ** 2
    epsilon = C_MU**0.75 * k**1.5 / scene.gas.turbulence_length_scale
    return k, epsilon


def _residual_control(scene: Scene) -> str:
    return "\n".join(f"        {foam_word(name):<15} {foam_number(scene.gas.tolerance, 'g')};"
                     for name in controlled_fields(scene.gas.model))


def solve_commands(np_ranks: int, solver: str = "simpleFoam") -> str:
    """The gas solve of Allrun: serial, or decomposePar + mpirun + reconstructPar."""
    if np_ranks == 1:
        return f"{solver} > log.{solver} 2>&1"
    return (
        "decomposePar -force > log.decomposePar 2>&1\n"
        f"mpirun -np {shell_quote(str(int(np_ranks)))} {solver} -parallel > log.{solver} 2>&1\n"
        "reconstructPar -latestTime > log.reconstructPar 2>&1"
    )


#: Allrun's lines that find foamcouple for a run of a case with particles: ``$FOAMCOUPLE`` (a command), else
#: ``foamcouple`` on PATH, else ``python3 -m foamcouple.cli`` (the case holds no path into a checkout).
FIND_FOAMCOUPLE = """\
# 'foamcouple run' runs the coupled loop: find foamcouple at run time.
if [ "$step" = run ] && [ -z "${FOAMCOUPLE:-}" ]; then
    if command -v foamcouple > /dev/null 2>&1; then
        FOAMCOUPLE=foamcouple
    elif python3 -c "import foamcouple.cli" > /dev/null 2>&1; then
        FOAMCOUPLE="python3 -m foamcouple.cli"
    else
        echo "Allrun: cannot find foamcouple: put foamcouple on PATH or set FOAMCOUPLE (or run './Allrun gas')" >&2
        exit 1
    fi
fi
"""
#: Allrun's lines that run the case as ``foamcouple run`` does, then ``foamcouple post``; the exit code is the
#: run's (3: it ended without meeting its convergence tests; post runs then too).
COUPLED_RUN = """\
status=0
$FOAMCOUPLE run . || status=$?
if [ "$status" -eq 0 ] || [ "$status" -eq 3 ]; then
    $FOAMCOUPLE post .
fi
exit "$status"
"""


def allrun_commands(scene: Scene) -> dict[str, str]:
    """Allrun's placeholders: ``purpose`` (the line that says what it runs), ``find_foamcouple`` and ``solve``
    (what runs after the mesh): a gas-only case its gas solve; a case with particles ``foamcouple run .`` and
    ``foamcouple post .``, and with ``./Allrun gas`` the gas solve alone (the zero sources setup wrote: outer
    iteration 0 of the run)."""
    gas = solve_commands(scene.run.np, scene.gas.solver)
    if not scene.has_particles:
        return {"purpose": "Reproduces 'foamcouple run' with plain OpenFOAM commands ('./Allrun gas' is the same).",
                "find_foamcouple": "", "solve": gas}
    indented = "\n".join("    " + line for line in gas.splitlines())
    return {"purpose": "Reproduces 'foamcouple run' and 'foamcouple post': the mesh, then 'foamcouple run .'; "
                       "'./Allrun gas': the gas alone.",
            "find_foamcouple": FIND_FOAMCOUPLE,
            "solve": f'if [ "$step" = gas ]; then\n{indented}\n    exit 0\nfi\n{COUPLED_RUN.rstrip()}'}


def _find_at_run_time(comment: str, name: str, variable: str, verb: str, path_variable: str) -> str:
    """Allrun's lines that put the directory of a foamcouple build (``name``) on ``path_variable``, found at run
    time (the case holds no path into a checkout, so a copied case or a moved checkout still runs):
    ``$variable``, else ``foamcouple <verb>``, else ``python3 -m foamcouple.foam.library`` (``path`` for libdir)."""
    library_verb = "path" if verb == "libdir" else verb
    return f"""\
# {comment}; find its directory at run time.
if [ -z "${{{variable}:-}}" ]; then
    {variable}="$(foamcouple {verb} 2>/dev/null || python3 -m foamcouple.foam.library {library_verb} 2>/dev/null)" || true
fi
if [ -z "${variable}" ]; then
    echo "Allrun: cannot find {name}: put foamcouple on PATH or set {variable}" >&2
    exit 1
fi
export {path_variable}="${variable}${{{path_variable}:+:${path_variable}}}"
"""


def restore_commands(end_time: str) -> str:
    """Allclean's lines that put back setup's ``endTime`` and ``writeInterval`` (``end_time``, a number) in
    system/controlDict, where a run moved them on, changing only their value as the run did
    (:func:`foamcouple.foam.dictionary.set_entries`); a controlDict reached through a symbolic link is left
    alone and named, as ``foamcouple clean`` does."""
    value = shell_quote(foam_number(int(end_time)))
    edits = " ".join(f"-e 's/^\\({key}[[:space:]]\\{{1,\\}}\\)[^[:space:];]\\{{1,\\}};/\\1'{value}';/'"
                     for key in ("endTime", "writeInterval"))
    return f"""\
# 'foamcouple run' moves endTime and writeInterval on in system/controlDict: put back setup's values.
for link in system system/controlDict; do
    if [ -L "$link" ]; then
        echo "Allclean: system/controlDict left alone: $link is a symbolic link (its target is not this case's)" >&2
        exit 0
    fi
done
if [ -f system/controlDict ]; then
    sed -i {edits} system/controlDict
fi"""


#: the fvOption library's directory on LD_LIBRARY_PATH
LIBRARY_ENV = _find_at_run_time("The particleSources fvOption is loaded by name (controlDict: libs)",
                                "the particleSources library", "FOAMCOUPLE_LIBDIR", "libdir", "LD_LIBRARY_PATH")
#: particleSimpleFoam's directory on PATH
SOLVER_ENV = _find_at_run_time("particleSimpleFoam is foamcouple's compiled solver (make library)",
                               "particleSimpleFoam", "FOAMCOUPLE_BINDIR", "bindir", "PATH")

#: particleSimpleFoam's settings (transportProperties), the schemes of its alpha-weighted fluxes (fvSchemes:
#: the momentum equation subtracts Sp(div(alphaPhic)) itself, the turbulence equations use bounded schemes) and
#: the solver of the optional alpha smoothing (fvSolution).
PARTICLE_PHASE = """\

// particleSimpleFoam: alpha_c = max(1 - alpha_p, 1 - alphaMax), alpha_p from alpha.particles, smoothed by
// (1 - L^2 laplacian) when smoothingLength L > 0 [m]
particlePhase
{{
    alphaMax        {alpha_max};
    smoothingLength {smoothing};
}}

"""
PARTICLE_SCHEMES = """\
    div(alphaPhic,U) Gauss linearUpwind grad(U);
    div(alphaPhic,k) bounded Gauss upwind;
    div(alphaPhic,epsilon) bounded Gauss upwind;
    div(((alphac*nuEff)*dev2(T(grad(U))))) Gauss linear;
"""
PARTICLE_SOLVERS = """\
    alphaSmooth
    {
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-10;
        relTol          0;
    }
"""


def uses_particle_solver(scene: Scene) -> bool:
    return scene.gas.solver == "particleSimpleFoam"


def _values(scene: Scene) -> dict[str, str]:
    g, gas = scene.geometry, scene.gas
    try:
        k, epsilon = inlet_turbulence(scene)
    except OverflowError:
        k = epsilon = math.inf
    if not (math.isfinite(k) and math.isfinite(epsilon) and math.isfinite(gas.kinematic_viscosity)):
        raise FoamcoupleError(
            "gas.velocity, gas.turbulence_intensity, gas.turbulence_length_scale, gas.viscosity and gas.density "
            f"give a non-finite inlet k, epsilon or nu (k = {k:g}, epsilon = {epsilon:g}): use physical values"
        )
    half = math.radians(g.wedge_angle) / 2
    radius = g.diameter / 2
    libs = ""
    if scene.has_particle_sources:
        # by file name only: the runner and Allrun put its directory on LD_LIBRARY_PATH
        libs = f"libs ({foam_string(library_path().name)});"
    inlet_patch, outlet_patch = scene.scene_kind.foam_axial_patches
    particle = uses_particle_solver(scene)
    if particle:
        solver_dir()  # built and current, or the error with its fix now rather than at run time
    return {
        "application": foam_word(gas.solver),
        "particle_phase": PARTICLE_PHASE.format(alpha_max=foam_number(gas.alpha_max, ".12g"),
                                                smoothing=foam_number(gas.alpha_smoothing, ".12g"))
        if particle else "",
        "particle_schemes": PARTICLE_SCHEMES if particle else "",
        "particle_solvers": PARTICLE_SOLVERS if particle else "",
        "scene_name": foam_comment(scene.scene.name),
        "end_time": foam_number(gas.max_iterations),
        "libs": libs,
        "residual_control": _residual_control(scene),
        "np": foam_number(scene.run.np),
        "nu": foam_number(gas.kinematic_viscosity, ".12g"),
        "viscosity": foam_number(gas.viscosity, "g"),
        "density": foam_number(gas.density, "g"),
        "simulation_type": foam_word("RAS" if gas.model == "kEpsilon" else "laminar"),
        "velocity": foam_number(gas.velocity, ".12g"),
        "k": foam_number(k, ".12g"),
        "epsilon": foam_number(epsilon, ".12g"),
        "turbulence_intensity": foam_number(gas.turbulence_intensity, "g"),
        "turbulence_length_scale": foam_number(gas.turbulence_length_scale, "g"),
        "wedge_angle": foam_number(g.wedge_angle, "g"),
        "x_wall": foam_number(radius * math.cos(half)),
        "y_wall": foam_number(radius * math.sin(half)),
        "length": foam_number(g.length),
        "cells_radial": foam_number(g.cells_radial),
        "cells_axial": foam_number(g.cells_axial),
        "radial_grading": foam_number(g.radial_grading),
        "inlet_patch": inlet_patch,
        "outlet_patch": outlet_patch,
    }


#: the case's shell scripts (shell-quoted values, executable)
SCRIPTS = ("Allrun", "Allclean")


def _template_files(scene: Scene) -> dict[str, Path]:
    """Case-relative path -> template, the kind's own files overriding the common ones."""
    wanted: dict[str, Path] = {}
    for layer in ("common", *scene.scene_kind.foam_template_layers):
        root = TEMPLATES / layer
        for path in sorted(root.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:  # an installed package byte-compiles its .py
                wanted[str(path.relative_to(root))] = path
    if scene.gas.model != "kEpsilon":
        for name in ("0/k", "0/epsilon", "0/nut"):
            wanted.pop(name, None)
    return scene.scene_kind.foam_templates(scene, wanted)


def write_zero_sources(scene: Scene, time_dir: str | Path) -> None:
    """Zero particleForce and particleSp (the fvOption's inputs) for every cell of the scene's mesh."""
    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    patches = PATCHES[scene.scene.kind]
    write_cell_field(time_dir, "particleForce", np.zeros((n, 3)), patches)
    write_cell_field(time_dir, "particleSp", np.zeros(n), patches)


def write_zero_alpha(scene: Scene, time_dir: str | Path) -> None:
    """Zero alpha.particles (particleSimpleFoam's particle volume fraction) for every cell of the scene's mesh."""
    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    write_cell_field(time_dir, "alpha.particles", np.zeros(n), PATCHES[scene.scene.kind])


def write_foam_case(scene: Scene, case_dir: str | Path) -> None:
    """Write the OpenFOAM files of ``scene`` into ``case_dir`` (and nothing the scene does not use)."""
    if scene.scene.kind not in PATCHES:
        raise FoamcoupleError(f"scene.kind = {scene.scene.kind!r} has no OpenFOAM case (valid: {', '.join(PATCHES)})")
    case_dir = Path(case_dir)
    values = _values(scene)
    # Allrun and Allclean are shell scripts: their values go through the shell quoting functions, not the OpenFOAM ones
    library_env = (LIBRARY_ENV if scene.has_particle_sources else "") + (
        SOLVER_ENV if uses_particle_solver(scene) else "")
    shell_values = {**values, **allrun_commands(scene), "scene_name": shell_comment(scene.scene.name),
                    "library_env": library_env, "clean_commands": allclean_commands(),
                    "restore_commands": restore_commands(values["end_time"])}
    for relative, template in _template_files(scene).items():
        try:
            text = Template(template.read_text()).substitute(shell_values if relative in SCRIPTS else values)
        except (KeyError, ValueError) as exc:
            raise FoamcoupleError(f"template {template}: bad placeholder {exc}") from None
        atomic.write_text(case_dir / relative, text)
    for script in SCRIPTS:
        os.chmod(case_dir / script, 0o777 & ~atomic.current_umask())
    if scene.has_particle_sources:
        write_zero_sources(scene, case_dir / "0")
    if uses_particle_solver(scene):
        write_zero_alpha(scene, case_dir / "0")
    atomic.write_text(case_dir / "case.foam", "")
