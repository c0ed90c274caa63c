"""``foamcouple setup box`` + ``run`` end to end: box.csv columns, summary.json keys, no OpenFOAM files."""

import csv
import json
import subprocess
import sys

from foamcouple.manifest import MANIFEST


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "foamcouple.cli", *args], capture_output=True, text=True)


def test_box_setup_and_run(tmp_path):
    case = tmp_path / "box"
    setup = _cli("setup", "box", "-o", str(case), "particles.parcels=4000", "box.cells=6",
                 "collisions.restitution=0.9", "box.end_time=0.05", "box.output_interval=5")  # fmt: skip
    assert setup.returncode == 0, setup.stderr
    assert sorted(p.name for p in case.iterdir()) == [MANIFEST, "scene.toml"]  # no OpenFOAM files
    run = _cli("run", str(case))
    assert run.returncode == 0, run.stderr
    out = case / "postProcessing" / "foamcouple"
    with open(out / "box.csv") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["t", "T", "Txx", "Tyy", "Tzz", "Trot", "collisions", "a2"]
    assert len(rows) == 1 + 1 + 10  # t = 0 and every 5 of 50 steps
    summary = json.loads((out / "summary.json").read_text())
    for key in ("collision_rate_measured", "collision_rate_theory", "haff_tau_fit", "haff_tau_theory", "counters"):
        assert key in summary
    for name in ("system", "constant", "0", "Allrun", "case.foam"):
        assert not (case / name).exists()


def test_box_bad_scheme_is_one_line_error(tmp_path):
    proc = _cli("setup", "box", "-o", str(tmp_path / "b"), 'collisions.scheme="nanbu"')
    assert proc.returncode == 2 and "valid choices" in proc.stderr
