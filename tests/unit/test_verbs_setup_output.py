"""``foamcouple setup -o DIR [--force]`` never deletes what the user owns.

``--force`` replaces only an empty directory or a foamcouple case (one with a ``scene.toml``) that holds nothing
but setup's files (its manifest), a run's outputs and what ``--discard`` names; never the current directory, an
ancestor of it, $HOME or /, and never while the case's lock is held. The new case is staged beside the old one
and swapped in (old aside, new in, old deleted), so a failure at any point leaves the old case as it was. Bad
``-o`` paths are one-line errors (exit 2) that write nothing.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from foamcouple import verbs
from foamcouple.cli import main
from foamcouple.verbs import ASIDE_PREFIX, STAGING_PREFIX
from foamcouple.errors import FoamcoupleError
from foamcouple.manifest import MANIFEST


def _tree(root: Path) -> dict[str, str]:
    out = {}
    for path in sorted(root.rglob("*")):
        rel = str(path.relative_to(root))
        if path.is_symlink():
            out[rel] = "-> " + os.readlink(path)
        elif path.is_file():
            out[rel] = path.read_text(errors="replace")
        else:
            out[rel] = "<dir>"
    return out


def _setup(capsys, out, *extra, scene="box"):
    code = main(["setup", scene, "-o", str(out), *extra])
    captured = capsys.readouterr()
    return code, captured.err


def _refused(capsys, out, *extra, words=()):
    code, err = _setup(capsys, out, *extra)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("foamcouple: "), err
    assert all(w in lines[0] for w in words), lines[0]
    return lines[0]


def _no_leftovers(root: Path):
    assert not [p for p in root.rglob("*") if p.name.startswith((STAGING_PREFIX, ASIDE_PREFIX))]


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    work = tmp_path / "work"
    work.mkdir()
    (work / "notes.txt").write_text("mine")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / ".profile").write_text("mine")
    return tmp_path


@pytest.mark.parametrize("target", [".", "..", "work", "home", "/"])
def test_force_never_replaces_cwd_its_ancestors_home_or_root(sandbox, capsys, target):
    before = _tree(sandbox)
    out = {"work": sandbox / "work", "home": sandbox / "home"}.get(target, target)
    _refused(capsys, out, "--force", words=("choose a new directory",))
    assert _tree(sandbox) == before


def test_force_refuses_a_directory_that_is_not_a_case(sandbox, capsys):
    mine = sandbox / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    before = _tree(sandbox)
    _refused(capsys, mine, "--force", words=("not a foamcouple case", "scene.toml"))
    assert _tree(sandbox) == before


def _old_result(case: Path) -> Path:
    """A run's output in ``case`` (what --force may delete)."""
    path = case / "postProcessing" / "foamcouple" / "box.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("old")
    return path


def test_force_replaces_a_case_by_swapping(sandbox, capsys):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    old = _old_result(case)
    _refused(capsys, case, words=("--force",))  # without --force: refused, untouched
    assert old.is_file()
    code, err = _setup(capsys, case, "--force", "box.cells=3")
    assert code == 0, err
    assert sorted(p.name for p in case.iterdir()) == [MANIFEST, "scene.toml"]
    assert "cells = 3" in (case / "scene.toml").read_text()
    _no_leftovers(sandbox)


def test_empty_directory_is_used_without_force(sandbox, capsys):
    empty = sandbox / "empty"
    empty.mkdir()
    assert _setup(capsys, empty)[0] == 0
    assert (empty / "scene.toml").is_file()
    _no_leftovers(sandbox)


def test_failure_while_writing_keeps_the_old_case(sandbox, capsys, monkeypatch):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    _old_result(case)
    before = _tree(sandbox)

    def broken(scene, case):
        case.path("half").write_text("half-written")
        raise FoamcoupleError("the fvOption library is not built")

    monkeypatch.setattr(verbs, "write_case", broken)
    _refused(capsys, case, "--force", words=("not built",))
    assert _tree(sandbox) == before


def test_failed_swap_puts_the_old_case_back(sandbox, capsys, monkeypatch):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    _old_result(case)
    before = _tree(sandbox)
    rename = os.rename

    def failing_rename(src, dst):
        if Path(src).name.startswith(STAGING_PREFIX):
            raise OSError(28, "No space left on device")
        rename(src, dst)

    monkeypatch.setattr(verbs.os, "rename", failing_rename)
    _refused(capsys, case, "--force", words=("No space left",))
    monkeypatch.undo()
    assert _tree(sandbox) == before


def test_missing_parents_are_created_and_removed_again_on_failure(sandbox, capsys, monkeypatch):
    monkeypatch.setattr(verbs, "write_case", lambda scene, d: (_ for _ in ()).throw(FoamcoupleError("boom")))
    before = _tree(sandbox)
    _refused(capsys, sandbox / "new" / "nested" / "case", words=("boom",))
    assert _tree(sandbox) == before
    monkeypatch.undo()
    assert _setup(capsys, sandbox / "new" / "nested" / "case")[0] == 0


@pytest.mark.parametrize("kind", ["file", "devnull", "symlink", "dangling", "proc", "long", "under_a_file",
                                  "path_too_long"])
def test_bad_output_paths_are_one_line_and_write_nothing(sandbox, capsys, kind):
    (sandbox / "a_file").write_text("a file")
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    (sandbox / "link").symlink_to(case)
    (sandbox / "dangling").symlink_to(sandbox / "nowhere")
    out = {
        "file": sandbox / "a_file",
        "devnull": "/dev/null",
        "symlink": sandbox / "link",
        "dangling": sandbox / "dangling",
        "proc": "/proc/foamcouple-x",
        "long": sandbox / ("c" * 300),
        "under_a_file": sandbox / "a_file" / "sub",
        "path_too_long": sandbox / "/".join(["d" * 250] * 20) / "case",
    }[kind]
    before = _tree(sandbox)
    _refused(capsys, out, "--force")
    assert _tree(sandbox) == before
    assert not Path("/proc/foamcouple-x").exists()


@pytest.fixture
def readonly_dir(tmp_path):
    path = tmp_path / "ro"
    path.mkdir()
    if os.geteuid() != 0:
        path.chmod(0o555)
        yield path
        path.chmod(0o755)
        return
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(path)], capture_output=True)
    if proc.returncode != 0:
        pytest.skip("root without a read-only mount: a read-only directory cannot be made")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], capture_output=True)


def test_read_only_parent_is_one_line(sandbox, capsys, readonly_dir):
    _refused(capsys, readonly_dir / "case", words=("cannot",))
    assert list(readonly_dir.iterdir()) == []
    _no_leftovers(readonly_dir.parent)


# --- --force deletes only what foamcouple wrote --------------------------------------------------------------


def _riser(capsys, out, *extra):
    """A small riser case (OpenFOAM dictionaries, fvOptions): setup writes many files in several folders."""
    code, err = _setup(capsys, out, "geometry.cells_radial=4", "geometry.cells_axial=8", *extra, scene="riser")
    assert code == 0, err


def _run_outputs(case: Path) -> None:
    """What a run of ``case`` writes (time directories, logs, postProcessing, the mesh), without running it."""
    for name in ("143/U", "log.simpleFoam", "log.simpleFoam.1", "postProcessing/foamcouple/history.csv",
                 "constant/polyMesh/points", "processor0/0/U"):
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text("run output")


def test_a_file_named_scene_toml_does_not_make_a_case_to_delete(sandbox, capsys):
    # the reproduction: mkdir p; echo x > p/scene.toml; echo keep > p/thesis.tex; setup riser -o p --force
    mine = sandbox / "p"
    mine.mkdir()
    (mine / "scene.toml").write_text("x\n")
    (mine / "thesis.tex").write_text("keep")
    before = _tree(sandbox)
    _refused(capsys, mine, "--force", words=(MANIFEST, "scene.toml cannot be read"))
    assert _tree(sandbox) == before


def test_force_refuses_a_case_holding_files_foamcouple_did_not_write(sandbox, capsys):
    case = sandbox / "case"
    _riser(capsys, case)
    _run_outputs(case)
    (case / "thesis.tex").write_text("years of work")
    (case / "system" / "myFunctions").write_text("mine")
    (case / "data").mkdir()
    (case / "data" / "a.csv").write_text("1,2")
    (case / "empty").mkdir()
    before = _tree(sandbox)
    line = _refused(capsys, case, "--force", words=("did not write", "--discard"))
    assert "data/, empty/, system/myFunctions, thesis.tex" in line  # a foreign folder is named once
    assert _tree(sandbox) == before


def test_force_deletes_setup_files_run_outputs_and_what_discard_names(sandbox, capsys):
    case = sandbox / "case"
    _riser(capsys, case)
    _run_outputs(case)
    (case / "thesis.tex").write_text("years of work")
    (case / "data").mkdir()
    (case / "data" / "a.csv").write_text("1,2")
    (sandbox / "beside.txt").write_text("mine")
    _refused(capsys, case, "--force", "--discard", "thesis.tex", words=("data/",))  # one named, one not
    assert (case / "thesis.tex").is_file()
    code, err = _setup(capsys, case, "--force", "--discard", "thesis.tex", "--discard", "data", "geometry.cells_radial=4",
                       "geometry.cells_axial=8", scene="riser")
    assert code == 0, err
    assert not (case / "thesis.tex").exists() and not (case / "data").exists() and not (case / "143").exists()
    assert (sandbox / "beside.txt").read_text() == "mine"
    _no_leftovers(sandbox)


def test_the_manifest_lists_exactly_what_setup_wrote(sandbox, capsys):
    case = sandbox / "case"
    _riser(capsys, case, "coupling.mode=two-way")
    listed = json.loads((case / MANIFEST).read_text())["files"]
    written = sorted(str(p.relative_to(case)) for p in case.rglob("*") if not p.is_dir())
    assert listed == written and "system/fvOptions" in listed and MANIFEST in listed


def test_a_case_set_up_before_manifests_is_judged_by_its_scene(sandbox, capsys):
    case = sandbox / "case"
    _riser(capsys, case)
    (case / MANIFEST).unlink()
    _run_outputs(case)
    (case / "notes.md").write_text("mine")
    _refused(capsys, case, "--force", words=("notes.md",))
    (case / "notes.md").unlink()
    code, err = _setup(capsys, case, "--force", "geometry.cells_radial=4", "geometry.cells_axial=8", scene="riser")
    assert code == 0, err
    assert (case / MANIFEST).is_file() and not (case / "143").exists()


def test_a_linked_folder_is_foreign_and_its_target_is_never_touched(sandbox, capsys):
    case = sandbox / "case"
    _riser(capsys, case)
    shared = sandbox / "shared-mesh"
    shutil.move(case / "constant", shared)
    (shared / "polyMesh").mkdir()
    (shared / "polyMesh" / "points").write_text("the shared mesh")
    (case / "constant").symlink_to(shared)
    before = _tree(sandbox)
    _refused(capsys, case, "--force", words=("constant",))
    assert _tree(sandbox) == before
    code, err = _setup(capsys, case, "--force", "--discard", "constant", "geometry.cells_radial=4",
                       "geometry.cells_axial=8", scene="riser")
    assert code == 0, err
    assert (shared / "polyMesh" / "points").read_text() == "the shared mesh"  # the link went, not its target
    assert (case / "constant").is_dir() and not (case / "constant").is_symlink()


@pytest.mark.parametrize("name, words", [("../beside.txt", ("inside the case",)), ("/etc/passwd", ("inside the case",)),
                                         (".", ("inside the case",)), ("nosuch.txt", ("no such entry",))])
def test_discard_takes_only_entries_of_the_case(sandbox, capsys, name, words):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    (sandbox / "beside.txt").write_text("mine")
    before = _tree(sandbox)
    _refused(capsys, case, "--force", "--discard", name, words=("--discard", *words))
    assert _tree(sandbox) == before


def test_discard_without_a_case_to_replace_is_refused(sandbox, capsys):
    _refused(capsys, sandbox / "new", "--discard", "x", words=("--discard", "--force"))
    assert not (sandbox / "new").exists()


def test_force_is_refused_while_the_case_is_locked(sandbox, capsys):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    old = _old_result(case)
    before = _tree(sandbox)
    # a run in another process: flock locks belong to the open file, so this holder excludes the setup below
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(case)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        _refused(capsys, case, "--force", words=("being run by another 'foamcouple run'", "setup --force"))
    finally:
        holder.kill()
        holder.wait()
    assert old.is_file()
    after = _tree(sandbox)
    assert after.pop("case/postProcessing/foamcouple/run.lock").endswith(" run")  # the holder's, nothing else
    assert after == before
    assert _setup(capsys, case, "--force")[0] == 0  # the kernel released the dead holder's lock


#: Holds a case's lock as 'foamcouple run' does, says so, and waits to be killed.
HOLD_LOCK = """
import sys, time
from foamcouple.case import Case
with Case(sys.argv[1]).lock("run"):
    print("locked", flush=True)
    time.sleep(600)
"""
