"""Running an OpenFOAM application in a case (:func:`foamcouple.foam.runner.run_app`) named by a relative
directory, as ``make demo`` names ``demo/riser``: the log and its alias (``log.blockMesh.0`` and
``log.blockMesh``) are the case's files, not paths taken twice relative to it (the demo broke on that once)."""

from __future__ import annotations

from foamcouple.case import Case
from foamcouple.foam.case import write_foam_case
from foamcouple.foam.runner import run_app
from foamcouple.scene import load_scene


def test_a_relative_case_gets_its_log_and_alias(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case = Case("runs/riser")
    write_foam_case(load_scene("riser", ["geometry.cells_radial=4", "geometry.cells_axial=8"]), case)
    lines = run_app(case, "blockMesh", log=case.solver_log("blockMesh", 0), alias=case.solver_log("blockMesh"))
    numbered, alias = tmp_path / "runs/riser/log.blockMesh.0", tmp_path / "runs/riser/log.blockMesh"
    assert numbered.is_file() and alias.is_file() and not alias.is_symlink()
    assert numbered.read_text() == alias.read_text() == "".join(lines) and "End" in lines[-1] + lines[-2]
    assert (tmp_path / "runs/riser/constant/polyMesh/owner").is_file()
    assert sorted(p.name for p in (tmp_path / "runs/riser").glob(".log*")) == []  # no temporary left behind
