"""The scene kinds' interface and registry (issue 12 item 2; issue 31 item 4): the values ``scene.kind`` may take.

A scene kind is a :class:`SceneKind` (the built-in ones are the plug-ins of :mod:`foamcouple.scenes`: riser,
vertical_pipe, pipe, box; anyone may register another) that says, for the scenes of its kind,

- which stages the scene uses (:meth:`~SceneKind.has_gas`, :meth:`~SceneKind.has_particles`,
  :meth:`~SceneKind.has_particle_sources`: the ``Scene`` properties of the same names ask the kind);
- its keys' defaults (:attr:`~SceneKind.defaults`, under the scene file) and checks (:meth:`~SceneKind.cells`,
  :meth:`~SceneKind.check`, run by :func:`foamcouple.scene.scene_from_dict`);
- its OpenFOAM case, if it has one (:attr:`~SceneKind.foam_patches`, :attr:`~SceneKind.foam_axial_patches`,
  :meth:`~SceneKind.foam_templates`; the templates of ``data/templates/openfoam/<name>/``, read by
  :mod:`foamcouple.foam.case`) and the figures of its gas run (:meth:`~SceneKind.gas_figures`);
- the verbs: :meth:`~SceneKind.write_case` (``setup``), :meth:`~SceneKind.run` and :meth:`~SceneKind.post`.

The registry is :data:`SCENE_KINDS`, a :class:`foamcouple.registry.Registry` like the model families', its names in
the kinds' :attr:`~SceneKind.order`. This module sits low in the layers (``tests/unit/test_architecture.py``), below
the plug-ins: the typed scene and ``foam/`` pick a kind by name here and call what it registered without importing
it; the plug-ins (which call the coupled run, the box and the report) sit above, and ``foamcouple``'s ``__init__``
imports every one of them, so the built-in kinds are registered before any scene is read.
"""

from __future__ import annotations

from foamcouple.errors import FoamcoupleError
from foamcouple.registry import Registry

#: the package of the built-in kinds' plug-ins (the README's key table lists those)
BUILTIN_PACKAGE = "foamcouple.scenes"


class SceneKind:
    """One scene kind; a plug-in subclasses it, overriding what its kind does differently."""

    name: str = ""
    #: place in the list of valid kinds (the built-in ones: riser, vertical_pipe, pipe, box), then registration order
    order: int = 100
    #: ``{section: {key: value}}``: this kind's defaults, applied under the scene file and its overrides
    defaults: dict[str, dict] = {}
    #: the patches of its OpenFOAM wedge mesh and their types (None: the kind has no OpenFOAM case)
    foam_patches: dict[str, str] | None = None
    #: the blockMeshDict entries of the inlet and outlet patches
    foam_axial_patches: tuple[str, str] = ("type patch;", "type patch;")

    @property
    def foam_template_layers(self) -> tuple[str, ...]:
        """The directories of ``data/templates/openfoam/`` over ``common/`` that its case is written from, later
        ones overriding earlier ones (the kind's own name)."""
        return (self.name,)

    # --- the stages the scene uses -----------------------------------------------------------------
    def has_gas(self, scene) -> bool:
        return scene.gas.model != "off"

    def has_particles(self, scene) -> bool:
        return False

    def has_particle_sources(self, scene) -> bool:
        """Two-way coupling: particleForce/particleSp and system/fvOptions."""
        return False

    # --- checks (after each key's own bounds) --------------------------------------------------------
    def cells(self, scene) -> tuple[int, str]:
        """The scene's cell count and how to say it in the one-line error when it is too many."""
        g = scene.geometry
        cells = g.cells_radial * g.cells_axial
        return cells, (f"geometry.cells_radial x geometry.cells_axial = {g.cells_radial} x {g.cells_axial} = "
                       f"{cells} cells")

    def check(self, scene) -> None:
        """Cross-key checks of this kind (raise FoamcoupleError with one line)."""

    # --- the OpenFOAM case and its gas run -----------------------------------------------------------
    def foam_templates(self, scene, wanted: dict) -> dict:
        """The case-relative template files to write (``wanted``: the common and the kind's, as found)."""
        return wanted

    def gas_figures(self, scene, case_dir) -> dict:
        """The pressure figures of a finished gas run for its summary.json."""
        raise FoamcoupleError(f"scene.kind = {self.name!r} has no gas summary")

    # --- the verbs -----------------------------------------------------------------------------------
    def write_case(self, scene, case_dir) -> None:
        """``setup``: every file the scene needs in ``case_dir`` (scene.toml is written by the verb)."""

    def run(self, scene, case_dir, *, restart: bool = False) -> bool:
        """``run``: returns whether the run met its convergence tests."""
        raise FoamcoupleError(f"scene.kind = {self.name!r}: nothing to run")

    def post(self, scene, case_dir) -> dict:
        """``post``: summary.json and the plots; returns the summary."""
        raise FoamcoupleError(f"scene.kind = {self.name!r}: nothing to post-process")


#: the valid ``scene.kind`` values, in their :attr:`SceneKind.order`, then the order they were registered in
SCENE_KINDS = Registry("scene kind", "scene.kind", order=lambda kind: kind.order)


def register(kind: SceneKind) -> SceneKind:
    """Add ``kind`` to the valid ``scene.kind`` values (a name registered twice is an error)."""
    if not isinstance(kind, SceneKind) or not isinstance(kind.name, str) or not kind.name:
        raise TypeError("register a SceneKind with a name")
    return SCENE_KINDS.register(kind.name, kind)


def shipped_names() -> tuple[str, ...]:
    """The built-in kinds' names (those of :data:`BUILTIN_PACKAGE`'s modules), as the README lists them."""
    return tuple(kind.name for kind in SCENE_KINDS.entries() if type(kind).__module__.startswith(BUILTIN_PACKAGE + "."))
