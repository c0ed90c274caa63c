"""``foamcouple run CASE key=value`` (:mod:`foamcouple.case_change`) and ``foamcouple keys CASE``: a set-up
case's scene changed in place as setup would have written it — validated like setup's overrides, recorded in
scene.toml and the manifest, the changed dictionaries rewritten only where they are still setup's, the mesh
never — and whether the run resumes or starts over. No OpenFOAM needed: nothing here runs a solver."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from foamcouple.case import Case
from foamcouple.case_change import change_case
from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.manifest import MANIFEST

SMALL = ("geometry.cells_radial=4", "geometry.cells_axial=8")


def _files(case: Path) -> dict[str, str]:
    return {str(p.relative_to(case)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(case.rglob("*")) if p.is_file()}


@pytest.fixture
def case(tmp_path, capsys) -> Path:
    case = tmp_path / "case"
    assert main(["setup", "riser", "-o", str(case), *SMALL, "coupling.mode=off"]) == 0
    capsys.readouterr()
    return case


def test_a_tracker_key_is_recorded_and_nothing_else_changes(case):
    before = _files(case)
    scene, restart = change_case(Case(case), ("coupling.max_iterations=7",), say=lambda line: None)
    assert scene.coupling.max_iterations == 7 and Case(case).scene.coupling.max_iterations == 7 and not restart
    after = _files(case)
    assert {name for name in after if after[name] != before.get(name)} == {"scene.toml"}


def test_a_dictionary_key_rewrites_the_files_setup_would_have_written(case, tmp_path, capsys):
    said = []
    change_case(Case(case), ("gas.velocity=5",), say=said.append)
    fresh = tmp_path / "fresh"
    assert main(["setup", "riser", "-o", str(fresh), *SMALL, "coupling.mode=off", "gas.velocity=5"]) == 0
    assert _files(case) == _files(fresh)  # byte for byte the case setup writes for the new scene
    assert "0/U" in said[0] and "gas.velocity=5" in said[0]


def test_a_key_that_adds_files_adds_them_to_the_manifest(case, tmp_path, capsys):
    change_case(Case(case), ("coupling.mode=two-way",), say=lambda line: None)
    fresh = tmp_path / "fresh"
    assert main(["setup", "riser", "-o", str(fresh), *SMALL]) == 0
    assert _files(case) == _files(fresh) and "system/fvOptions" in json.loads((case / MANIFEST).read_text())["files"]


def test_a_dictionary_edited_since_setup_is_not_overwritten(case):
    (case / "0" / "U").write_text((case / "0" / "U").read_text() + "// my note\n")
    before = _files(case)
    with pytest.raises(FoamcoupleError, match=r"gas.velocity=5: changes 0/U, which differ from what setup wrote.*"
                                              r"foamcouple setup .*/scene.toml -o .* --force gas.velocity=5"):
        change_case(Case(case), ("gas.velocity=5",), say=print)
    assert _files(case) == before


def test_a_mesh_key_needs_a_new_setup(case):
    before = _files(case)
    with pytest.raises(FoamcoupleError, match=r"changes the mesh \(system/blockMeshDict\)"):
        change_case(Case(case), ("geometry.cells_axial=10",), say=print)
    assert _files(case) == before


def test_the_checkpoint_decides_between_resume_and_start_over(case):
    checkpoint = case / "postProcessing" / "foamcouple" / "checkpoint.npz"
    checkpoint.parent.mkdir(parents=True)
    checkpoint.write_bytes(b"a checkpoint")
    said = []
    assert change_case(Case(case), ("coupling.max_iterations=9",), say=said.append)[1] is False  # resume-free key
    assert "starts over" not in said[-1]
    assert change_case(Case(case), ("particles.parcels=300",), say=said.append)[1] is True
    assert "the run starts over" in said[-1]


def test_bad_overrides_are_one_line_and_change_nothing(case, capsys):
    before = _files(case)
    for bad in ("particles.parcels=-1", "particles.parcles=3", "particles.parcels"):
        assert main(["run", str(case), bad]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("foamcouple: "), lines
    assert _files(case) == before


def test_dry_run_shows_the_change_and_writes_nothing(case, capsys):
    before = _files(case)
    assert main(["run", str(case), "--dry-run", "particles.parcels=300"]) == 0
    assert "parcels = 300" in capsys.readouterr().out and _files(case) == before


def test_keys_of_a_case_shows_its_values(case, capsys):
    assert main(["keys", str(case), "particles.parcels=300"]) == 0
    out = capsys.readouterr().out
    assert "(value: case " in out
    row = next(line for line in out.splitlines() if line.startswith("particles.parcels "))
    assert "300 *" in row
    row = next(line for line in out.splitlines() if line.startswith("coupling.mode "))
    assert "'off' *" in row


def test_run_of_a_missing_directory_says_it_does_not_exist(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nosuch")]) == 2
    assert "does not exist" in capsys.readouterr().err
