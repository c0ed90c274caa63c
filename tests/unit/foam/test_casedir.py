"""``foamcouple run`` of a case whose ``0/`` was removed (issue 32): the coupled riser was an ``IndexError`` at
``foamcouple/coupling/checkpoint.py`` (the first time directory of none). Every wedge run (coupled riser, gas-only
riser, periodic pipe, vertical pipe) now refuses it in one line naming the case, ``0/`` and the way back
(``foamcouple setup CASE/scene.toml -o CASE --force``), before the run writes anything; and that way back works.
``foamcouple.foam.casedir.require_setup_files``."""

from __future__ import annotations

import shutil

import pytest

from foamcouple.cli import main


@pytest.mark.parametrize("scene, overrides", [("riser", ["particles.parcels=200"]), ("riser", ["coupling.mode=off"]),
                                              ("pipe", []), ("tsuji-eta1", ["particles.parcels=200"])],
                         ids=["coupled-riser", "gas-only-riser", "pipe", "vertical-pipe"])
@pytest.mark.parametrize("removed", ["0", "system/controlDict"])
def test_run_without_what_setup_wrote_is_one_line(tmp_path, capsys, scene, overrides, removed):
    case = tmp_path / "case"
    assert main(["setup", scene, "-o", str(case), *overrides]) == 0
    (shutil.rmtree if removed == "0" else lambda p: p.unlink())(case / removed)
    before = sorted(p.relative_to(case) for p in case.rglob("*"))
    capsys.readouterr()
    assert main(["run", str(case)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    what = "0/ (the initial fields)" if removed == "0" else removed
    assert lines[0] == (f"foamcouple: {case}: the case has no {what}: set it up again with 'foamcouple setup "
                        f"{case}/scene.toml -o {case} --force' (its results are replaced)"), lines[0]
    assert sorted(p.relative_to(case) for p in case.rglob("*")) == before  # nothing written
    assert main(["setup", str(case / "scene.toml"), "-o", str(case), "--force"]) == 0  # the way back
    assert (case / "0").is_dir() and (case / "system" / "controlDict").is_file()
