"""``foamcouple.studies`` from Python (issue 31, item 2): a study runs from a :class:`StudyRequest` made in Python,
with no argparse anywhere in the package, and gives what the command line gives (the CLI's study of the same
arguments reuses every run); a bad request field is the very one-line error the command line prints for the
option, raised before any run.

Sizes: two box runs (no OpenFOAM, ~1 s each once the kernels are compiled)."""

from __future__ import annotations

import ast
import json
from pathlib import Path
from unittest import mock

import pytest

from foamcouple import studies
from foamcouple.case import Case
from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.studies import (Engine, SensitivityRequest, StudyRequest, ValidationRequest, plan_study,
                                run_sensitivity, run_study, run_validation)
from foamcouple.studies.study import study_grid

BOX = ("box.end_time=0.01", "box.cells=2", "particles.parcels=300")
VARY = ("collisions.restitution=0.8:0.99",)


def _no_run(*args, **kwargs):
    raise AssertionError("a run started")


def test_no_module_of_the_package_imports_argparse_or_the_cli():
    for path in sorted(Path(studies.__file__).parent.glob("*.py")):
        tree = ast.parse(path.read_text())
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
        imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module}
        assert not {"argparse", "foamcouple.cli"} & imported, path.name


def test_a_study_runs_from_python_and_the_cli_reuses_its_runs(tmp_path, capsys):
    # Arrange
    out = tmp_path / "study"
    request = StudyRequest("box", output=str(out), vary=("run.seed=1,2",), overrides=BOX)
    # Act
    rows = run_study(request)
    # Assert: one row per seed, each run set up, run and posted with the request's scene
    assert [(row["run"], row["run.seed"], row["parcels"]) for row in rows] == [
        ("run000_seed=1", 1, 300), ("run001_seed=2", 2, 300)]
    summaries = [Case(out / row["run"]).summary_file for row in rows]
    assert all(path.is_file() for path in summaries)
    rates = [json.loads(path.read_text())["collision_rate_measured"] for path in summaries]
    assert all(rate > 0 for rate in rates) and rates[0] != rates[1]  # two seeds, two real runs
    assert {p.name for p in out.iterdir()} >= {"study.csv", "report.html", "run000_seed=1", "run001_seed=2"}
    table = (out / "study.csv").read_text()
    capsys.readouterr()
    # Act: the command line's study of the same arguments
    assert main(["study", "box", "-o", str(out), "--vary", "run.seed=1,2", *BOX]) == 0
    # Assert: the same scenes (every run reused), the same table
    assert "study: 2 of 2 runs reused" in capsys.readouterr().out
    assert (out / "study.csv").read_text() == table


@pytest.mark.parametrize("call, argv", [
    (lambda: run_study(StudyRequest("box", parcels="", overrides=BOX)), ["study", "box", "--parcels", "", *BOX]),
    (lambda: run_study(StudyRequest("box", vary=("run.seed",), overrides=BOX)),
     ["study", "box", "--vary", "run.seed", *BOX]),
    (lambda: run_study(StudyRequest("box", overrides=BOX, engine=Engine(workers=100000))),
     ["study", "box", "--workers", "100000", *BOX]),
    (lambda: run_validation(ValidationRequest(loadings=())), ["validate", "--loadings", ""]),
    (lambda: run_validation(ValidationRequest(switches=("none", "one-way"))),
     ["validate", "--switches", "none,one-way"]),
    (lambda: run_validation(ValidationRequest(output="")), ["validate", "-o", ""]),
    (lambda: run_sensitivity(SensitivityRequest("box", vary=VARY, samples=12, overrides=BOX)),
     ["sensitivity", "box", "--vary", *VARY, "--samples", "12", *BOX]),
    (lambda: run_sensitivity(SensitivityRequest("box", vary=VARY, outputs=("typo",), overrides=BOX)),
     ["sensitivity", "box", "--vary", *VARY, "--outputs", "typo", *BOX]),
    (lambda: run_sensitivity(SensitivityRequest("box", overrides=BOX)), ["sensitivity", "box", *BOX]),
], ids=["parcels-empty", "vary-form", "workers", "loadings-empty", "switches-none-and", "validate-o-empty",
        "samples", "outputs-typo", "no-vary"])
def test_a_bad_request_field_is_the_cli_s_one_line_error(tmp_path, monkeypatch, capsys, call, argv):
    monkeypatch.chdir(tmp_path)  # the default output directories would land here
    with mock.patch("foamcouple.studies.study.execute", _no_run):
        with pytest.raises(FoamcoupleError) as refused:
            call()
        code = main(argv)
    assert code == 2 and capsys.readouterr().err == f"foamcouple: {one_line(str(refused.value))}\n"
    assert list(tmp_path.iterdir()) == []  # refused before any run: nothing written


def test_swept_values_as_numbers_plan_the_runs_the_option_text_plans(tmp_path):
    """``parcels=(100, 200)`` and ``dt=[...]`` from Python sweep what ``--parcels 100,200 --dt ...`` sweeps; an
    empty sequence is the option's empty-list error, a bad number the scene key's."""
    as_text = StudyRequest("box", output=str(tmp_path / "a"), parcels="100,200", dt="1e-4,5e-5")
    as_numbers = StudyRequest("box", output=str(tmp_path / "b"), parcels=(100, 200), dt=[1e-4, 5e-5])
    assert study_grid(as_numbers) == study_grid(as_text)
    assert len(study_grid(as_numbers)) == 4
    with pytest.raises(FoamcoupleError, match="--parcels: give at least one value of particles.parcels"):
        study_grid(StudyRequest("box", parcels=()))
    errors = []
    for parcels in ((-5,), "-5"):
        with pytest.raises(FoamcoupleError) as error:
            plan_study(StudyRequest("box", output=str(tmp_path / "c"), parcels=parcels))
        errors.append(str(error.value))
    assert errors[0] == errors[1] and "particles.parcels" in errors[0]


def test_a_lone_text_or_number_for_a_sequence_field_is_one_item(tmp_path):
    """``vary="k=1,2"``, ``overrides="k=v"``, ``loadings="tsuji-..."`` and ``parcels=100`` from Python mean what
    the one option would: a one-item tuple, never the text's characters one by one."""
    request = StudyRequest("box", output=str(tmp_path / "s"), parcels=100, vary="collisions.restitution=0.8,0.9",
                           overrides=["box.cells=2"])
    assert request.vary == ("collisions.restitution=0.8,0.9",) and request.overrides == ("box.cells=2",)
    assert [run["overrides"] for run in plan_study(request).runs] == [
        {"particles.parcels": 100, "collisions.restitution": 0.8}, {"particles.parcels": 100, "collisions.restitution": 0.9}]
    loading = ValidationRequest().loadings[0]
    assert ValidationRequest(loadings=loading).loadings == (loading,)
    assert SensitivityRequest("box", vary="collisions.restitution=0.8:0.99").vary == ("collisions.restitution=0.8:0.99",)
