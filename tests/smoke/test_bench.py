"""The benchmark harness runs end to end and writes the keys scripts read (no assertion on speed: STYLE 10)."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
REQUIRED_KEYS = ("full_step_1thread", "full_step_2threads", "ratio_vs_dpmfoam", "ratio_vs_dpmfoam_collisions",
                 "move_bandwidth_fraction", "cost_ratio_1e7_vs_1e5", "bytes_per_parcel", "nproc", "cpu_model", "date")


def test_quick_bench_writes_every_key_finite_or_explained(tmp_path):
    # Arrange
    output = tmp_path / "results.json"
    # Act
    proc = subprocess.run([sys.executable, str(BENCH / "run.py"), "--quick", "--no-peer", "--output", str(output)],
                          capture_output=True, text=True, timeout=120, check=False)
    # Assert
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = json.loads(output.read_text())
    for key in REQUIRED_KEYS:
        assert key in results, key
        value = results[key]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            assert math.isfinite(value) and value > 0, (key, value)
        elif key in ("cpu_model", "date"):
            assert isinstance(value, str) and value, key
        else:
            assert value is None and key in results["skipped"], (key, value)
    assert results["skipped"]["ratio_vs_dpmfoam"]  # --no-peer says so
    assert results["bytes_per_parcel"] == 148
    assert results["full_step_1thread"] is not None, results["skipped"].get("full_step_1thread")
    assert all(v > 0 for v in results["bandwidth_GBps"].values())
    assert "full step" in proc.stdout


@pytest.mark.parametrize("script, arguments", [
    ("bench_step.py", ["--parcels", "4000", "--threads", "1", "--steps", "2", "--repeats", "1"]),
    ("bench_move.py", ["--parcels", "4000", "--steps", "2"]),
    ("bench_collide.py", ["4000", "2"]),
])
def test_entry_point_prints_its_figures_from_the_shared_problem(script, arguments):
    # Act
    proc = subprocess.run([sys.executable, str(BENCH / script), *arguments], capture_output=True, text=True,
                          timeout=120, check=False)
    # Assert
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "parcel-steps/s" in proc.stdout


def _require_dpmfoam() -> None:
    if shutil.which("DPMFoam") is None:
        pytest.skip("DPMFoam not installed (make system)")


@pytest.mark.openfoam
def test_dpmfoam_peer_gives_a_positive_particle_throughput(tmp_path):
    # Arrange
    _require_dpmfoam()
    sys.path.insert(0, str(BENCH))
    try:
        from peer_dpmfoam import PeerProblem, particle_throughput
    finally:
        sys.path.remove(str(BENCH))
    # Act
    drag = particle_throughput(PeerProblem(parcels=4000, steps=12), tmp_path)
    dem = particle_throughput(PeerProblem(parcels=400, steps=4, dt=2e-5, collisions=True), tmp_path)
    # Assert
    assert abs(drag["cells"] - 200) <= 20 and drag["step_s_with_parcels"] > drag["step_s_empty"]
    assert math.isfinite(drag["parcel_steps_per_s"]) and drag["parcel_steps_per_s"] > 0
    assert math.isfinite(dem["parcel_steps_per_s"]) and dem["parcel_steps_per_s"] > 0
    assert dem["dem_subcycles_per_step"] >= 1
