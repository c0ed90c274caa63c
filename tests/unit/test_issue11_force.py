"""``foamcouple setup -o DIR [--force]`` never deletes what the user owns (issue 11, data loss).

``--force`` replaces only an empty directory or a foamcouple case (one with a ``scene.toml``), never the
current directory, an ancestor of it, $HOME or /. The new case is staged beside the old one and swapped in
(old aside, new in, old deleted), so a failure at any point leaves the old case as it was. Bad ``-o``
paths are one-line errors (exit 2) that write nothing.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from foamcouple import verbs
from foamcouple.cli import ASIDE_PREFIX, STAGING_PREFIX, main
from foamcouple.errors import FoamcoupleError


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


def test_force_replaces_a_case_by_swapping(sandbox, capsys):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    (case / "old-result.txt").write_text("old")
    _refused(capsys, case, words=("--force",))  # without --force: refused, untouched
    assert (case / "old-result.txt").is_file()
    code, err = _setup(capsys, case, "--force", "box.cells=3")
    assert code == 0, err
    assert sorted(p.name for p in case.iterdir()) == ["scene.toml"]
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
    (case / "old-result.txt").write_text("old")
    before = _tree(sandbox)

    def broken(scene, case_dir):
        (Path(case_dir) / "half").write_text("half-written")
        raise FoamcoupleError("the fvOption library is not built")

    monkeypatch.setattr(verbs, "write_case", broken)
    _refused(capsys, case, "--force", words=("not built",))
    assert _tree(sandbox) == before


def test_failed_swap_puts_the_old_case_back(sandbox, capsys, monkeypatch):
    case = sandbox / "case"
    assert _setup(capsys, case)[0] == 0
    (case / "old-result.txt").write_text("old")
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
