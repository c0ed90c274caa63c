"""``foamcouple clean`` and the case's ``Allclean`` never reach out of the case through a symbolic link: with
``constant/`` linked to a shared mesh (or ``system/`` to shared dictionaries) the target's ``polyMesh`` and
``controlDict`` stay as they are, the link is named, and the case's own outputs still go. No OpenFOAM needed:
the outputs are written as a run would leave them."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from foamcouple.cli import main
from foamcouple.foam.dictionary import set_entries


@pytest.fixture
def linked_case(tmp_path, capsys) -> tuple[Path, Path]:
    """(a riser case whose constant/ is a link to a shared folder holding a mesh, that shared folder)."""
    case, shared = tmp_path / "case", tmp_path / "shared-constant"
    assert main(["setup", "riser", "-o", str(case), "geometry.cells_radial=4", "geometry.cells_axial=8"]) == 0
    shutil.move(case / "constant", shared)
    (shared / "polyMesh").mkdir()
    (shared / "polyMesh" / "points").write_text("the shared mesh")
    (case / "constant").symlink_to(shared)
    for name in ("143/U", "log.simpleFoam", "postProcessing/foamcouple/history.csv"):
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text("run output")
    capsys.readouterr()
    return case, shared


def test_clean_leaves_a_linked_constant_alone_and_says_so(linked_case, capsys):
    case, shared = linked_case
    assert main(["clean", str(case)]) == 0
    line = capsys.readouterr().out.strip()
    assert "left alone constant" in line and "symbolic link" in line, line
    assert (shared / "polyMesh" / "points").read_text() == "the shared mesh"
    assert not (case / "143").exists() and not (case / "log.simpleFoam").exists()
    assert not (case / "postProcessing").exists()


def test_allclean_leaves_a_linked_constant_alone_and_says_so(linked_case):
    case, shared = linked_case
    proc = subprocess.run(["sh", str(case / "Allclean")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "constant/polyMesh left alone: constant is a symbolic link" in proc.stderr
    assert (shared / "polyMesh" / "points").read_text() == "the shared mesh"
    assert not (case / "143").exists() and not (case / "log.simpleFoam").exists()


def test_clean_does_not_restore_setup_files_through_a_link(tmp_path, capsys):
    case, shared = tmp_path / "case", tmp_path / "shared-system"
    assert main(["setup", "riser", "-o", str(case), "geometry.cells_radial=4", "geometry.cells_axial=8"]) == 0
    shutil.move(case / "system", shared)
    (case / "system").symlink_to(shared)
    set_entries(shared / "controlDict", {"endTime": 12345})  # as a run moves it on
    text = (shared / "controlDict").read_bytes()
    capsys.readouterr()
    assert main(["clean", str(case)]) == 0
    assert "left alone system" in capsys.readouterr().out
    assert (shared / "controlDict").read_bytes() == text


def test_every_output_pattern_is_at_most_one_folder_deep():
    # Allclean's link test looks at an output's parent only (foam/case.py: allclean_commands)
    from foamcouple.case import RUN_OUTPUT_GLOBS

    assert all(pattern.count("/") <= 1 for pattern in RUN_OUTPUT_GLOBS)
