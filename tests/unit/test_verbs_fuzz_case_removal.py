"""Property-based fuzz of what deletes inside a case — ``setup --force`` (with ``--discard``) and ``clean`` —
through ``foamcouple.cli.main`` in-process, on cases holding a run's outputs, files the user added at any depth,
empty folders, and symbolic links to folders and files outside the case (a shared ``constant/``, a linked time
directory, a linked ``postProcessing/``).

Whatever the layout, ``main`` must return 0 or 2 and never raise; on 2 print one line and change nothing;
never change anything outside the case; ``setup --force`` succeeds only when every entry foamcouple did not
write was named with ``--discard``, and ``clean`` leaves every such entry in place.

Derandomized (tests/conftest.py). FOAMCOUPLE_FUZZ_EXAMPLES sets the count (default 500, shared by the two
tests: 250 each).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foamcouple.cli import main
from foamcouple.manifest import MANIFEST
from tests.conftest import tree_state

EXAMPLES = int(os.environ.get("FOAMCOUPLE_FUZZ_EXAMPLES", "500")) // 2
OUTCOMES: dict[str, set[int]] = {"setup": set(), "clean": set()}
SMALL = ("geometry.cells_radial=4", "geometry.cells_axial=8")
#: what a run writes (clean's list), case-relative
RUN_OUTPUTS = ["143/U", "286/p", "log.simpleFoam", "log.simpleFoam.2", "postProcessing/foamcouple/history.csv",
               "constant/polyMesh/points", "processor0/0/U", "dynamicCode/x", "VTK/a.vtk", "foamcouple-aside-1/x"]
#: where a user's entry may go: the case's own folders and new ones
PLACES = ["", "system/", "constant/", "0/", "postProcessing/", "data/", "data/deep/er/", "143/"]
NAMES = ["thesis.tex", "notes.md", "myDict", "U.orig", ".hidden", "a b", "log.keep", "scene.toml.bak", "café"]
#: links: (case-relative name, what it points to outside the case)
LINKS = [("constant", "shared/constant"), ("system", "shared/system"), ("200", "shared/time"),
         ("postProcessing", "shared/post"), ("mesh", "shared/constant"), ("0/link", "shared/file.txt"),
         ("dangling", "shared/nowhere")]


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> Path:
    """A riser case as setup writes it (copied per example)."""
    case = tmp_path_factory.mktemp("template") / "case"
    assert main(["setup", "riser", "-o", str(case), *SMALL]) == 0
    return case


@st.composite
def layouts(draw) -> dict:
    """A case's extra entries: run outputs, the user's files and empty folders, links out of the case."""
    return {
        "outputs": draw(st.lists(st.sampled_from(RUN_OUTPUTS), max_size=5, unique=True)),
        "files": draw(st.lists(st.tuples(st.sampled_from(PLACES), st.sampled_from(NAMES)), max_size=3, unique=True)),
        "empty": draw(st.lists(st.sampled_from(["empty", "system/empty", "data"]), max_size=2, unique=True)),
        "links": draw(st.lists(st.sampled_from(LINKS), max_size=2, unique_by=lambda link: link[0])),
        "drop_manifest": draw(st.booleans()),
    }


def _build(root: Path, template: Path, layout: dict) -> tuple[Path, Path]:
    """(the case, the folder outside it that links point into), with ``layout`` written into the case."""
    case, shared = root / "case", root / "shared"
    shutil.copytree(template, case, symlinks=True)
    for name in ("constant/transportProperties", "system/controlDict", "time/U", "post/x.csv", "file.txt"):
        (shared / name).parent.mkdir(parents=True, exist_ok=True)
        (shared / name).write_text(f"shared {name}")
    (shared / "constant" / "polyMesh").mkdir()
    (shared / "constant" / "polyMesh" / "points").write_text("the shared mesh")
    for name, target in layout["links"]:
        path = case / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.symlink_to(root / target)
    for name in layout["outputs"]:
        path = case / name
        if not any(p.is_symlink() for p in [path, *path.parents]):
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("run output")
    for place, name in layout["files"]:
        path = case / place / name
        if not any(p.is_symlink() for p in [path, *path.parents]):
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("the user's")
    for name in layout["empty"]:
        if not (case / name).exists() and not any(p.is_symlink() for p in (case / name).parents):
            (case / name).mkdir(parents=True)
    if layout["drop_manifest"]:
        (case / MANIFEST).unlink()
    return case, shared


def _one_line(capsys) -> None:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foamcouple: "), lines


def _foreign(case: Path, template: Path) -> set[str]:
    """The case's entries (top-level names of each chain) that neither setup nor a run wrote."""
    from foamcouple.foam.casedir import run_outputs
    from foamcouple.manifest import foreign_entries, read_manifest

    return set(foreign_entries(case, read_manifest(template), run_outputs(case)))


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(layout=layouts(), discard_all=st.booleans(), extra=st.sampled_from([(), ("../shared",), ("nosuch",)]))
def test_force_deletes_nothing_but_what_foamcouple_wrote_or_the_user_named(template, capsys, layout, discard_all,
                                                                           extra):
    with tempfile.TemporaryDirectory(prefix="fc-fuzz-force-") as scratch:
        case, shared = _build(Path(scratch), template, layout)
        foreign = _foreign(case, template)
        named = sorted({name.rstrip("/").split("/")[0] if discard_all else name.rstrip("/") for name in foreign})
        discard = [arg for name in (named if discard_all else named[:1]) for arg in ("--discard", name)]
        discard += [arg for name in extra for arg in ("--discard", name)]
        outside, before = tree_state(shared), tree_state(case)
        code = main(["setup", "riser", "-o", str(case), "--force", *discard, *SMALL])
        assert code in (0, 2)
        OUTCOMES["setup"].add(code)
        assert tree_state(shared) == outside  # nothing outside the case, ever
        if code == 2:
            _one_line(capsys)
            assert tree_state(case) == before
        else:
            capsys.readouterr()
            assert not extra and (discard_all or len(foreign) <= 1)  # every foreign entry was named
            assert (case / MANIFEST).is_file()
        if not foreign and not extra:
            assert code == 0  # a case of foamcouple's files and outputs alone is replaced


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(layout=layouts())
def test_clean_never_reaches_out_of_the_case_and_keeps_the_users_files(template, capsys, layout):
    with tempfile.TemporaryDirectory(prefix="fc-fuzz-clean-") as scratch:
        case, shared = _build(Path(scratch), template, layout)
        outside = tree_state(shared)
        users = [case / place / name for place, name in layout["files"]
                 if (case / place / name).is_file() and not (case / place / name).is_symlink()
                 and not any(p.is_symlink() for p in (case / place / name).parents)]
        users = [path for path in users if not _is_output(case, path)]
        code = main(["clean", str(case)])
        assert code in (0, 2)
        OUTCOMES["clean"].add(code)
        if code == 2:
            _one_line(capsys)
        else:
            capsys.readouterr()
        assert tree_state(shared) == outside
        assert all(path.read_text() == "the user's" for path in users)


def _is_output(case: Path, path: Path) -> bool:
    """Inside one of clean's outputs (postProcessing/, a time directory, log.*): clean removes it with them."""
    first = path.relative_to(case).parts[0]
    try:
        float(first)
        return first not in ("0",)
    except ValueError:
        return first in ("postProcessing", "processor0", "dynamicCode", "VTK") or first.startswith("log.")


def test_the_fuzz_reached_both_outcomes_of_force():
    # runs after the two above in the same file (pytest keeps the order; xdist keeps a file on one worker)
    assert OUTCOMES["setup"] == {0, 2}
    assert 0 in OUTCOMES["clean"]
