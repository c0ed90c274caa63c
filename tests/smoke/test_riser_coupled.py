"""The coupled riser end to end through the CLI with real OpenFOAM (issue 5), at a tiny size.

One two-way and one one-way run per session (2000 parcels, 0.5 s warm-up and window, ≤ 4 outer
iterations); the full-size seed riser is `make demo` and the README study.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import foamcouple_cli, hang_guard, read_summary
from tests.physics.box_common import FULL

pytestmark = pytest.mark.openfoam

TINY = ("particles.parcels=2000", "coupling.warmup_time=0.5", "coupling.rewarm_time=0.2",
        "coupling.averaging_time=0.5", "coupling.max_iterations=4")
PARTICLE_FIELDS = ("alpha.particles", "U.particles", "n.particles", "Theta.particles", "collisionRate")


def _run(case: Path, *overrides: str) -> Path:
    """setup, run, post; at this size the run may end NOT converged (exit code 3, said in its summary)."""
    for args in (("setup", "riser", "-o", str(case), *TINY, *overrides), ("run", str(case)), ("post", str(case))):
        proc = foamcouple_cli(*args)
        assert proc.returncode in ((0, 3) if args[0] == "run" else (0,)), proc.stdout + proc.stderr
        if args[0] == "run":
            converged = json.loads((case / "postProcessing" / "foamcouple" / "coupling.json").read_text())["converged"]
            assert converged == (proc.returncode == 0)
    return case


@pytest.fixture(scope="module")
def two_way(tmp_path_factory) -> Path:
    return _run(tmp_path_factory.mktemp("coupled") / "two-way")


@pytest.fixture(scope="module")
def one_way(tmp_path_factory) -> Path:
    return _run(tmp_path_factory.mktemp("coupled") / "one-way", "coupling.mode=\"one-way\"")


def _latest(case: Path) -> Path:
    return max((p for p in case.iterdir() if p.name.replace(".", "").isdigit()), key=lambda p: float(p.name))


def test_two_way_summary(two_way):
    summary = read_summary(two_way)
    for key in ("converged", "outer_iterations", "alpha_mean_axial", "alpha_bottom_over_top", "alpha_wall_over_core",
                "dp_total_Pa", "solids_holdup_kg", "mass_balance_error", "parcels_lost", "wall_time_s",
                "standard_errors"):
        assert key in summary, key
    assert summary["mass_balance_error"] < 1e-9
    assert summary["parcels_lost"] == 0
    assert set(summary["alpha_wall_over_core"]) == {"2.5", "4"}
    assert len(summary["alpha_mean_axial"]) == 200
    assert summary["dp_total_Pa"] > summary["dp_gas_only_Pa"]  # the solids load the gas


def test_two_way_writes_fields_history_and_plots(two_way):
    latest = _latest(two_way)
    for name in (*PARTICLE_FIELDS, "particleForce", "particleSp"):
        assert (latest / name).is_file(), name
    out = two_way / "postProcessing" / "foamcouple"
    rows = list(csv.DictReader(open(out / "history.csv")))
    assert [int(r["iteration"]) for r in rows] == list(range(len(rows)))
    for png in ("alpha_axial.png", "alpha_radial.png", "convergence.png", "particles_snapshot.png"):
        assert (out / png).stat().st_size > 1000, png


def test_one_way_writes_no_sources(one_way):
    assert not (one_way / "system" / "fvOptions").exists()
    assert not list(one_way.glob("*/particleForce")) and not list(one_way.glob("*/particleSp"))
    rows = list(csv.DictReader(open(one_way / "postProcessing" / "foamcouple" / "history.csv")))
    assert int(rows[0]["gas_iterations"]) > 0
    assert all(int(r["gas_iterations"]) == 0 for r in rows[1:])  # the gas is solved once
    for name in PARTICLE_FIELDS:
        assert (_latest(one_way) / name).is_file()
    summary = read_summary(one_way)
    assert summary["mass_balance_error"] < 1e-9 and summary["parcels_lost"] == 0


@pytest.mark.skipif(shutil.which("pvbatch") is None, reason="ParaView's pvbatch is installed by 'make system'")
def test_paraview_opens_case_and_particle_series(two_way):
    series = two_way / "postProcessing" / "foamcouple" / "particles" / "particles.vtp.series"
    proc = subprocess.run(["pvbatch", str(Path(__file__).with_name("paraview_check.py")), str(two_way / "case.foam"),
                           str(series)], capture_output=True, text=True,
                          timeout=hang_guard(10))  # hang guard: quiet ~3-7 s (pvbatch reading the case; estimated)
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout.strip().splitlines()[-1])
    for name in (*PARTICLE_FIELDS, "U", "p", "particleForce"):
        assert name in found["cell_arrays"], name
    assert found["n_cells"] == 4000
    assert found["points"] > 0 and "speed" in found["point_arrays"]
    assert len(found["series_times"]) == read_summary(two_way)["outer_iterations"]


SUMMARY_FIGURES = ("outer_iterations", "converged", "dp_total_Pa", "dp_gas_only_Pa", "dp_budget_residual_Pa",
                   "solids_holdup_kg", "alpha_bottom_over_top", "alpha_wall_over_core", "alpha_mean_axial")


# every moment once and both filesystems in CI; FOAMCOUPLE_FULL=1 adds the tracking moment on the disk too
KILL_MOMENTS = [("disk", 0.2), ("disk", 4.0), ("tmpfs", 1.0)] + ([("disk", 1.0)] if FULL else [])


@pytest.mark.parametrize("where, delay", KILL_MOMENTS)
def test_kill_and_resume_reproduces_the_uninterrupted_run(two_way, tmp_path, where, delay):
    # killed (SIGKILL) inside outer iteration 1 at several moments (gas solve, tracking, writing), on the disk
    # and on tmpfs: the resumed run's whole summary equals the uninterrupted one's
    if where == "tmpfs" and not Path("/dev/shm").is_dir():
        pytest.skip("no /dev/shm")
    root = Path(tempfile.mkdtemp(dir="/dev/shm")) if where == "tmpfs" else tmp_path
    case = root / "resumed"
    try:
        assert foamcouple_cli("setup", "riser", "-o", str(case), *TINY).returncode == 0
        checkpoint = case / "postProcessing" / "foamcouple" / "checkpoint.npz"
        proc = subprocess.Popen([sys.executable, "-m", "foamcouple.cli", "run", str(case)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.time() + hang_guard(20)  # hang guard: quiet ~20 s (the tiny riser's first iteration; estimated)
        while not checkpoint.exists() and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        time.sleep(delay)  # now inside outer iteration 1 (gas solve, tracking or writing)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        assert checkpoint.exists()
        reference = read_summary(two_way)
        for args in (("run", str(case)), ("post", str(case))):
            done = foamcouple_cli(*args)
            expected = 0 if args[0] == "post" or reference["converged"] else 3  # as the uninterrupted run ended
            assert done.returncode == expected, done.stderr
        resumed = read_summary(case)
        for key in SUMMARY_FIGURES:
            np.testing.assert_allclose(np.array(resumed[key] if not isinstance(resumed[key], dict)
                                                else list(resumed[key].values()), dtype=float),
                                       np.array(reference[key] if not isinstance(reference[key], dict)
                                                else list(reference[key].values()), dtype=float),
                                       rtol=1e-9, atol=0, err_msg=key)
        assert resumed["mass_balance_error"] < 1e-9 and resumed["parcels_lost"] == 0
    finally:
        if where == "tmpfs":
            shutil.rmtree(root, ignore_errors=True)


def test_a_second_run_and_an_edited_mesh_are_refused(two_way, tmp_path):
    case = tmp_path / "copy"
    shutil.copytree(two_way, case)
    scene = (case / "scene.toml").read_text()
    (case / "scene.toml").write_text(scene.replace("radial_grading = 0.5", "radial_grading = 0.6"))
    done = foamcouple_cli("run", str(case))
    assert done.returncode == 2 and "not the one scene.toml describes" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_restart_moves_the_results_aside(two_way, tmp_path):
    case = tmp_path / "again"
    shutil.copytree(two_way, case)
    (case / "postProcessing" / "foamcouple" / "checkpoint.npz").unlink()
    refused = foamcouple_cli("run", str(case))
    assert refused.returncode == 2 and "no checkpoint" in refused.stderr and "--restart" in refused.stderr
    (case / "VTK").mkdir(exist_ok=True)
    (case / "VTK" / "mine.vtk").write_text("the user's own export")
    again = foamcouple_cli("run", str(case), "--restart")
    assert (case / "VTK" / "mine.vtk").read_text() == "the user's own export"  # foamcouple reads via its own dir
    assert again.returncode in (0, 3), again.stderr
    aside = list(case.glob("foamcouple-aside-*"))
    assert len(aside) == 1 and any(p.name != "0" and p.name.replace(".", "").isdigit() for p in aside[0].iterdir())
    restarted = json.loads((case / "postProcessing" / "foamcouple" / "coupling.json").read_text())
    assert restarted["dp_gas_only_Pa"] == pytest.approx(read_summary(two_way)["dp_gas_only_Pa"], rel=1e-6)  # not 334
