"""``foamcouple study`` keys each run by its full resolved scene, not by its label (issue 11): a study rerun
in the same directory with other base overrides reruns its runs (once it reused the old ones under the new
values); rerun unchanged, it reuses them. The box scene: no OpenFOAM, about a second per run.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from foamcouple.case import Case
from foamcouple.cli import main

BASE = ["box.end_time=0.01", "box.cells=2"]


def _study(out: Path, *overrides: str) -> None:
    assert main(["study", "box", "-o", str(out), "--parcels", "200,400", *BASE, *overrides]) == 0


def _summaries(out: Path) -> dict[str, tuple[int, str]]:
    found = {}
    for path in sorted(out.glob("run*/postProcessing/foamcouple/summary.json")):
        found[path.parts[-4]] = (path.stat().st_mtime_ns, path.read_text())
    return found


def test_changed_base_reruns_and_unchanged_base_reuses(tmp_path):
    out = tmp_path / "study"
    _study(out)
    first = _summaries(out)
    assert len(first) == 2

    _study(out)  # the same study: every run reused
    assert _summaries(out) == first

    _study(out, "collisions.restitution=0.5", "run.seed=7")  # same labels, other base: every run again
    second = _summaries(out)
    assert set(second) == set(first)
    for name in first:
        assert second[name][0] != first[name][0], name
        scene = Case(out / name).scene
        assert scene.collisions.restitution == 0.5 and scene.run.seed == 7
    with open(out / "study.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["run"] for r in rows] == sorted(first)
    for row in rows:
        summary = json.loads((out / row["run"] / "postProcessing" / "foamcouple" / "summary.json").read_text())
        assert float(row["parcels"]) == Case(out / row["run"]).scene.particles.parcels
        assert summary  # the table was built from the rerun's own summaries
