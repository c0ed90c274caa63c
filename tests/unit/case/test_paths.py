"""The case as one object (:class:`foamcouple.case.Case`, issue 31): its paths, time directories as a sorted
sequence, logs, scene, lock, journal and what a run wrote."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from foamcouple.case import OUTPUT_DIR, Case
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import load_scene


def test_the_files_are_properties_of_the_case(tmp_path):
    case = Case(str(tmp_path / "riser"))
    assert str(case) == str(tmp_path / "riser") and case.name == "riser"
    assert case.output == tmp_path / "riser" / OUTPUT_DIR
    assert (case.summary_file.name, case.status_file.name, case.history_file.name, case.checkpoint_file.name,
            case.journal_file.name) == ("summary.json", "status.json", "history.csv", "checkpoint.npz",
                                        "iteration.json")
    assert {case.summary_file.parent, case.checkpoint_file.parent, case.result("particles").parent} == {case.output}
    assert case.scene_file == case.root / "scene.toml" and case.log_file == case.root / "log.foamcouple"
    assert case.log("simpleFoam.3") == case.root / "log.simpleFoam.3"
    assert case.path("system/controlDict") == case.root / "system" / "controlDict"


def test_the_time_directories_are_a_sequence_sorted_by_time(tmp_path):
    case = Case(tmp_path)
    for name in ("0", "1e-3", "10", "2", "constant", "3.5x"):
        (tmp_path / name).mkdir()
    (tmp_path / "7").write_text("a file, not a time directory")
    assert [path.name for path in case.times] == ["0", "1e-3", "2", "10"] and case.latest_time.name == "10"


def test_a_case_without_time_directories_says_so(tmp_path):
    with pytest.raises(FoamcoupleError, match=r"has no time directory \(is it an OpenFOAM case\?\)$"):
        Case(tmp_path).latest_time


def test_the_solver_logs_come_in_outer_iteration_order(tmp_path):
    case = Case(tmp_path)
    assert case.solver_logs("simpleFoam") == []
    case.log("simpleFoam").write_text("")
    assert case.solver_logs("simpleFoam") == [case.log("simpleFoam")]
    for index in (10, 2, 0):
        case.log(f"simpleFoam.{index}").write_text("")
    case.log("simpleFoam.fields").write_text("")
    assert case.solver_logs("simpleFoam") == [case.log(f"simpleFoam.{i}") for i in (0, 2, 10)]
    assert case.logs == sorted(tmp_path.glob("log.*"))


def test_the_scene_is_the_one_setup_wrote_and_a_missing_one_is_one_line(tmp_path):
    with pytest.raises(FoamcoupleError, match="does not exist: create a case with 'foamcouple setup SCENE -o "):
        Case(tmp_path / "nosuch").scene
    with pytest.raises(FoamcoupleError, match=r"is not a foamcouple case \(no scene.toml\)"):
        Case(tmp_path).scene
    scene = load_scene("box")
    (tmp_path / "scene.toml").write_text(scene.to_toml())
    assert Case(tmp_path).scene == scene
    assert Case(tmp_path).scene_with(["particles.parcels=300"]).particles.parcels == 300


def test_the_journal_says_where_its_iteration_started(tmp_path):
    case = Case(tmp_path)
    assert case.journal_start() is None
    case.begin_iteration(3, "286")
    assert case.journal_start() == "286"
    case.journal_file.write_text("[1]")
    assert case.journal_start() is None
    case.end_iteration()
    assert not case.journal_file.exists()


def test_a_run_holds_the_case_and_the_case_says_so(tmp_path):
    case = Case(tmp_path)
    assert case.holder is None and case.running_pid is None
    with case.lock("run"):
        assert case.running_pid is not None and case.holder.verb == "run"
    with case.lock("post"):
        assert case.running_pid is None and case.holder.verb == "post"


def test_the_setup_files_a_run_needs_are_named(tmp_path):
    case = Case(tmp_path)
    with pytest.raises(FoamcoupleError, match=r"the case has no 0/ \(the initial fields\): set it up again with "
                                              rf"'foamcouple setup {tmp_path}/scene.toml -o {tmp_path} --force'"):
        case.require_setup_files()


def test_a_case_is_path_like(tmp_path):
    """``os.fspath``, ``Path`` and ``Case`` take a case: the verbs accept one as they accept its directory."""
    case = Case(tmp_path / "c")
    assert os.fspath(case) == str(tmp_path / "c") and Path(case) == case.root and Case(case).root == case.root
