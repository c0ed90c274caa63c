"""The architecture contract (issue 12, item 5): foamcouple's import graph has no cycle, and every import
points down these layers, top to bottom (``foo.*`` is a package with everything in it, a plain name one
module; a module belongs to its most specific entry, a plain name before a ``.*`` of the same package:
``scenes`` is the package's ``__init__``, ``scenes.*`` its other modules)::

    0  foamcouple                    the package's __init__ (re-exports Scene, load_scene, ... for users)
    1  cli                           argument parsing, printing, exit codes
       monitor | studies             the live convergence view (it draws what status reads); the studies
                                     package's __init__ (its entry points and request types, for the CLI)
       studies.validate | studies.sensitivity
                                     the Tsuji validation; Sobol' indices (issue 14): both run their cases
                                     through the study's run loop (its own layer between cli and studies.study)
    2  studies.study                 a study drives the verbs per run (on studies.executor, layer 5: in-process
                                     or Dask)
    3  verbs | doctor | status | clean
                                     setup / run / post as plain functions; the environment check; where a
                                     run stands; removing a run's outputs
       case_change                   run CASE key=value: a set-up case's scene changed in place
    4  scenes.*                      the scene kinds' plug-ins (riser, pipe, box, the wedge scenes' common
                                     part): their write_case / run / post call the layers below; the verbs
                                     reach them through the registry (scenes, layer 10), not by import
    5  coupling.* | box | momentum_box | post.* | studies.executor
                                     the coupled riser loop (run, window, checkpoint, files, console,
                                     guards), the DSMC box, the coupled momentum box;
                                     post: report, inputs, profiles, the pressure budget (post.budget,
                                     handed to the coupled run by the riser's plug-in: coupling does not
                                     import post); where the studies' runs execute (it knows no verb)
    6  tracker | collider | resume | uniform_gas
                                     one particle step; the DSMC stage; checkpoint and resume; the
                                     analytic gas of the coupled loop's tests and the momentum box
    7  cloud                         parcel state
    8  backends.* | foam.*           the Numba kernels; OpenFOAM cases, fields, runs (layered inside, below)
    9  scene | gas_field | gas_step | psic | convergence | batch_means | snapshots | progress | timers |
       provenance | run_lock | manifest
                                     the typed scene, the gas on the mesh, the coupled loop's gas seam
                                     (protocol), PSIC sources, convergence tests,
                                     batch-means errors, the particle VTK series writer, progress bar, timers,
                                     the provenance block of summary.json (below foam, so foam.gas may use it),
                                     the case lock, setup's manifest
    10 physics.* | mesh | data | scenes
                                     pure formulas; the (r, z) index; package data; the registry of scene
                                     kinds (foamcouple/scenes/__init__.py: the scene and foam/ pick a kind by
                                     name from it and call what the plug-in registered)
    11 registry | extras             the model registries' machinery (pick by name; arch-registries branch);
                                     the [studies] extra's packages, imported or a one-line error
    12 errors | atomic | user_cache  the error and warning types; atomic file writes; the user's cache directory

Inside ``foam`` (a layer of its own above):
``foam.gas | foam.coupled_gas → foam.case | foam.summary → foam.fields → foam.runner → foam.scan →
foam.casedir | foam.library | foam.solver_log | foam.quoting → foam.dictionary``.

An import may go to a lower layer, or stay inside its own entry (``post.report → post.inputs``); entries of
one layer are independent of each other (``coupling`` must not import ``post``, ``box`` not ``coupling``).
The graph is grimp's, function-level ("lazy") imports included, so an import hidden in a function is held
to the same rules; a new module must be placed in a layer here before the test passes. The last tests
prove the check bites: an upward edge, a sibling edge, a cycle and an unplaced module injected into the
graph are each reported.
"""

from __future__ import annotations

import grimp
import pytest

PACKAGE = "foamcouple"

LAYERS: tuple[tuple[str, ...], ...] = (
    ("foamcouple",),
    ("foamcouple.cli",),
    ("foamcouple.monitor", "foamcouple.studies"),
    ("foamcouple.studies.validate", "foamcouple.studies.sensitivity"),
    ("foamcouple.studies.study",),
    ("foamcouple.verbs", "foamcouple.doctor", "foamcouple.status", "foamcouple.clean"),
    ("foamcouple.case_change",),
    ("foamcouple.scenes.*",),
    ("foamcouple.coupling.*", "foamcouple.box", "foamcouple.momentum_box", "foamcouple.post.*",
     "foamcouple.studies.executor"),
    ("foamcouple.tracker", "foamcouple.collider", "foamcouple.resume", "foamcouple.uniform_gas"),
    ("foamcouple.cloud",),
    ("foamcouple.backends.*", "foamcouple.foam.*"),
    ("foamcouple.scene", "foamcouple.gas_field", "foamcouple.gas_step", "foamcouple.psic", "foamcouple.convergence",
     "foamcouple.batch_means", "foamcouple.snapshots", "foamcouple.progress", "foamcouple.timers",
     "foamcouple.provenance", "foamcouple.run_lock", "foamcouple.manifest"),
    ("foamcouple.physics.*", "foamcouple.mesh", "foamcouple.data", "foamcouple.scenes"),
    ("foamcouple.registry", "foamcouple.extras"),
    ("foamcouple.errors", "foamcouple.atomic", "foamcouple.user_cache"),
)

FOAM_LAYERS: tuple[tuple[str, ...], ...] = (
    ("foamcouple.foam", "foamcouple.foam.gas", "foamcouple.foam.coupled_gas"),
    ("foamcouple.foam.case", "foamcouple.foam.summary"),
    ("foamcouple.foam.fields",),
    ("foamcouple.foam.runner",),
    ("foamcouple.foam.scan",),
    ("foamcouple.foam.casedir", "foamcouple.foam.library", "foamcouple.foam.solver_log", "foamcouple.foam.quoting"),
    ("foamcouple.foam.dictionary",),
)


def _matches(entry: str, module: str) -> bool:
    if entry.endswith(".*"):
        base = entry[:-2]
        return module == base or module.startswith(base + ".")
    return module == entry


def _place(module: str, layers) -> tuple[int, str] | None:
    """(layer index, entry) of the most specific entry naming ``module`` (the longest; on a tie, a plain name
    before a ``.*`` of the same package); None when no entry does."""
    found = [(len(entry.removesuffix(".*")), not entry.endswith(".*"), index, entry)
             for index, layer in enumerate(layers) for entry in layer if _matches(entry, module)]
    if not found:
        return None
    _, _, index, entry = max(found)
    return index, entry


def edges(graph: grimp.ImportGraph) -> list[tuple[str, str]]:
    return sorted((importer, imported) for importer in graph.modules
                  for imported in graph.find_modules_directly_imported_by(importer))


def layer_violations(graph: grimp.ImportGraph, layers, modules=None) -> list[str]:
    """Unplaced modules, and imports up the layers or across entries of one layer, as readable lines.
    ``modules``: check only the modules (and edges among them) for which it is true."""
    keep = modules or (lambda m: True)
    problems = []
    for module in sorted(m for m in graph.modules if keep(m)):
        if _place(module, layers) is None:
            problems.append(f"{module} is in no layer: place it in tests/unit/test_architecture.py")
    for importer, imported in edges(graph):
        if not (keep(importer) and keep(imported)):
            continue
        source, target = _place(importer, layers), _place(imported, layers)
        if source is None or target is None:
            continue
        if target[0] < source[0]:
            problems.append(f"{importer} (layer {source[0]}) imports {imported} (layer {target[0]}, above it)")
        elif target[0] == source[0] and target[1] != source[1]:
            problems.append(f"{importer} imports {imported}: both in layer {source[0]}, which are independent")
    return problems


def cycles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The import cycles: strongly connected components of more than one module, or a module importing
    itself (Tarjan's algorithm, iterative)."""
    succ = {m: sorted(graph.find_modules_directly_imported_by(m)) for m in graph.modules}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    counter = 0
    for root in sorted(succ):
        if root in index:
            continue
        work = [(root, iter(succ[root]))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            advanced = False
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(succ[child])))
                    advanced = True
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in succ[node]:
                    found.append(sorted(component))
    return sorted(found)


def _build() -> grimp.ImportGraph:
    return grimp.build_graph(PACKAGE, cache_dir=None)  # function-level imports are part of grimp's graph


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    return _build()


def _in_foam(module: str) -> bool:
    return module == "foamcouple.foam" or module.startswith("foamcouple.foam.")


def test_the_import_graph_has_no_cycle(graph):
    assert cycles(graph) == []


def test_every_import_points_down_the_layers(graph):
    assert layer_violations(graph, LAYERS) == []


def test_foam_is_layered_inside(graph):
    assert layer_violations(graph, FOAM_LAYERS, modules=_in_foam) == []


def test_the_graph_holds_function_level_imports(graph):
    """The scene kinds' plug-ins import the box and the coupled run (the verbs reach them through the scene
    kind registry), the CLI the study and doctor, inside their functions: the contract sees those imports."""
    assert graph.direct_import_exists(importer="foamcouple.scenes.box", imported="foamcouple.box")
    assert graph.direct_import_exists(importer="foamcouple.scenes.wedge", imported="foamcouple.coupling")
    assert graph.direct_import_exists(importer="foamcouple.cli", imported="foamcouple.studies")
    assert graph.direct_import_exists(importer="foamcouple.cli", imported="foamcouple.doctor")


def test_the_cli_and_the_study_drive_the_verbs_not_each_other(graph):
    assert not graph.direct_import_exists(importer="foamcouple.studies.study", imported="foamcouple.cli")
    assert graph.direct_import_exists(importer="foamcouple.studies.study", imported="foamcouple.verbs")
    assert graph.direct_import_exists(importer="foamcouple.cli", imported="foamcouple.verbs")
    assert not graph.find_shortest_chain(importer="foamcouple.coupling", imported="foamcouple.post.budget")


@pytest.mark.parametrize("importer, imported, says", [
    ("foamcouple.mesh", "foamcouple.tracker", "above it"),  # upward, and a cycle with tracker -> mesh
    ("foamcouple.foam.runner", "foamcouple.coupling", "above it"),
    ("foamcouple.errors", "foamcouple.cli", "above it"),
    ("foamcouple.coupling", "foamcouple.post.report", "independent"),  # siblings of one layer
    ("foamcouple.box", "foamcouple.coupling", "independent"),
])
def test_an_injected_bad_import_is_reported(importer, imported, says):
    bad = _build()
    bad.add_import(importer=importer, imported=imported)
    problems = layer_violations(bad, LAYERS)
    assert any(importer in line and imported in line and says in line for line in problems), problems


def test_an_injected_cycle_is_reported():
    bad = _build()
    bad.add_import(importer="foamcouple.foam.casedir", imported="foamcouple.foam.fields")  # fields -> casedir exists
    assert ["foamcouple.foam.casedir", "foamcouple.foam.fields"] in cycles(bad)
    assert any("foamcouple.foam.casedir" in line and "above it" in line
               for line in layer_violations(bad, FOAM_LAYERS, modules=_in_foam))


def test_a_deliberately_bad_graph_fails_every_check():
    bad = grimp.ImportGraph()
    for module in ("foamcouple", "foamcouple.cli", "foamcouple.verbs", "foamcouple.errors", "foamcouple.stray"):
        bad.add_module(module)
    bad.add_import(importer="foamcouple.cli", imported="foamcouple.verbs")
    bad.add_import(importer="foamcouple.verbs", imported="foamcouple.cli")
    bad.add_import(importer="foamcouple.errors", imported="foamcouple.errors")
    problems = layer_violations(bad, LAYERS)
    assert "foamcouple.stray is in no layer: place it in tests/unit/test_architecture.py" in problems
    assert any(line.startswith("foamcouple.verbs (layer 5) imports foamcouple.cli (layer 1") for line in problems)
    assert cycles(bad) == [["foamcouple.cli", "foamcouple.verbs"], ["foamcouple.errors"]]
