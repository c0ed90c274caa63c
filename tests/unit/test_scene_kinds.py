"""Scene kinds are plug-ins (issue 12, item 2; their registry ``foamcouple/scene_kinds.py``): a kind registered
here, by this module alone (its one ``scene_kinds.register`` below, no edit anywhere else), is a valid
``scene.kind`` that ``foamcouple setup``, ``run`` and ``post`` dispatch to; an unknown kind is one line listing the
valid ones."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from foamcouple import scene_kinds
from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.manifest import MANIFEST
from foamcouple.scene import load_scene, read_case_scene, reference_markdown


class Toy(scene_kinds.SceneKind):
    """A kind without gas or OpenFOAM: its case is one text file, its run and post one JSON file each."""

    name = "toy"
    defaults = {"box": {"cells": 3}, "particles": {"parcels": 10}}

    def has_gas(self, scene) -> bool:
        return False

    def check(self, scene) -> None:
        if scene.particles.parcels > 50:
            raise FoamcoupleError(f"particles.parcels = {scene.particles.parcels}: a toy holds at most 50")

    def write_case(self, scene, case_dir) -> None:
        (Path(case_dir) / "toy.txt").write_text(f"{scene.particles.parcels} parcels in {scene.box.cells} cells\n")

    def run(self, scene, case_dir, *, restart: bool = False) -> bool:
        (Path(case_dir) / "ran.json").write_text(json.dumps({"parcels": scene.particles.parcels}))
        return True

    def post(self, scene, case_dir) -> dict:
        summary = {"ran": json.loads((Path(case_dir) / "ran.json").read_text())}
        (Path(case_dir) / "summary.json").write_text(json.dumps(summary))
        return summary


TOY = scene_kinds.register(Toy())


def _toml(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.in.toml"
    path.write_text(text)
    return path


def test_a_registered_kind_is_set_up_run_and_posted_through_its_plug_in(tmp_path, capsys):
    scene_file = _toml(tmp_path, '[scene]\nname = "toy one"\nkind = "toy"\n[particles]\nparcels = 7\n')
    case = tmp_path / "case"
    assert main(["setup", str(scene_file), "-o", str(case)]) == 0
    assert f"foamcouple: wrote toy case 'toy one' to {case}" in capsys.readouterr().out
    assert sorted(p.name for p in case.iterdir()) == [MANIFEST, "scene.toml", "toy.txt"]  # its files, no OpenFOAM case
    scene = read_case_scene(case)
    assert scene.scene.kind == "toy" and scene.scene_kind is TOY and not scene.has_gas and not scene.has_particles
    assert scene.box.cells == 3  # the kind's default, under the scene file
    assert (case / "toy.txt").read_text() == "7 parcels in 3 cells\n"
    assert main(["run", str(case)]) == 0 and json.loads((case / "ran.json").read_text()) == {"parcels": 7}
    assert main(["post", str(case)]) == 0 and json.loads((case / "summary.json").read_text())["ran"]["parcels"] == 7


def test_a_kinds_defaults_yield_to_the_scene_and_its_checks_apply(tmp_path):
    toy = load_scene(_toml(tmp_path, '[scene]\nkind = "toy"\n[box]\ncells = 5\n'))
    assert (toy.box.cells, toy.particles.parcels) == (5, 10)
    box = load_scene(_toml(tmp_path, '[scene]\nkind = "box"\n'))
    assert (box.box.cells, box.particles.parcels) == (4, 20000)  # other kinds keep the schema's defaults
    with pytest.raises(FoamcoupleError, match=r"^particles.parcels = 51: a toy holds at most 50$"):
        load_scene(_toml(tmp_path, '[scene]\nkind = "toy"\n'), ["particles.parcels=51"])


def test_an_unknown_kind_is_one_line_listing_the_valid_kinds(tmp_path, capsys):
    scene_file = _toml(tmp_path, '[scene]\nkind = "nosuch"\n')
    case = tmp_path / "case"
    assert main(["setup", str(scene_file), "-o", str(case)]) == 2
    err = capsys.readouterr().err
    assert err == "foamcouple: scene.kind = 'nosuch': valid choices are riser, vertical_pipe, pipe, box, toy\n"
    assert not case.exists()
    with pytest.raises(FoamcoupleError,
                       match=r"^unknown scene kind 'nosuch' \(scene.kind\): valid are riser, vertical_pipe, pipe, box, toy$"):
        scene_kinds.SCENE_KINDS.pick("nosuch")


def test_the_built_in_kinds_come_first_and_the_readme_lists_only_them():
    assert scene_kinds.SCENE_KINDS.names() == ("riser", "vertical_pipe", "pipe", "box", "toy")
    assert scene_kinds.shipped_names() == ("riser", "vertical_pipe", "pipe", "box")
    assert "| riser / vertical_pipe / pipe / box |" in reference_markdown()


def test_a_kind_is_registered_once_and_only_as_a_scene_kind():
    with pytest.raises(FoamcoupleError, match=r"^scene kind 'toy' \(scene.kind\) is already registered$"):
        scene_kinds.register(Toy())
    with pytest.raises(TypeError, match="register a SceneKind with a name"):
        scene_kinds.register(object())
    assert scene_kinds.SCENE_KINDS.pick("toy") is TOY


def test_a_kind_without_an_openfoam_case_is_refused_by_the_case_writer(tmp_path):
    from foamcouple.foam.case import PATCHES, write_foam_case

    assert list(PATCHES) == ["riser", "vertical_pipe", "pipe"] and "toy" not in PATCHES
    with pytest.raises(FoamcoupleError, match=r"scene.kind = 'toy' has no OpenFOAM case \(valid: riser, vertical_pipe, pipe\)"):
        write_foam_case(load_scene(_toml(tmp_path, '[scene]\nkind = "toy"\n')), tmp_path / "case")
