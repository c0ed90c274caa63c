"""``foamcouple study`` on Dask (issue 14): the same runs in-process, on a LocalCluster (``--workers 2``) and
on a scheduler and a worker started as separate processes (``--scheduler``, as on a cluster) give the same
results; a run killed with its worker in its second outer iteration resumes from its checkpoint when the
study is rerun, and the runs that had finished are not computed again.

Sizes: four box runs (no OpenFOAM, ~1 s each) for the comparison; three tiny coupled risers (real OpenFOAM,
6 × 40 cells, 300 parcels, 3 outer iterations, ~10 s each) for the kill.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from foamcouple.cli import main
from tests.conftest import foamcouple_cli, hang_guard

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from dask_processes import dask_processes  # noqa: E402  (bench/: the scheduler and workers as separate processes)

BOX = ["--vary", "run.seed=1,2,3,4", "box.end_time=0.01", "box.cells=2", "particles.parcels=300"]
RISER = ["--vary", "run.seed=1,2,3", "particles.parcels=300", "coupling.max_iterations=3", "gas.max_iterations=60",
         "geometry.cells_axial=40", "geometry.cells_radial=6", "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1",
         "coupling.averaging_time=0.2"]
#: summary.json keys that time the run or say where and when it ran (they differ between any two runs)
TIMING = ("wall_time", "wall_time_s", "wall_time_phases", "cpu_time_phases", "parcel_steps_per_second_collide",
          "provenance")


def _summaries(out: Path) -> dict[str, dict]:
    return {path.parts[-4]: {k: v for k, v in json.loads(path.read_text()).items() if k not in TIMING}
            for path in sorted(out.glob("run*/postProcessing/foamcouple/summary.json"))}


def _files(out: Path) -> dict[str, tuple[int, str]]:
    return {p.parts[-4]: (p.stat().st_mtime_ns, p.read_text())
            for p in sorted(out.glob("run*/postProcessing/foamcouple/summary.json"))}


def test_workers_and_scheduler_give_the_in_process_results(tmp_path, capsys):
    # Arrange: the in-process study is the reference
    assert main(["study", "box", "-o", str(tmp_path / "here"), *BOX]) == 0
    reference = _summaries(tmp_path / "here")
    assert len(reference) == 4
    # Act
    assert main(["study", "box", "-o", str(tmp_path / "local"), "--workers", "2", *BOX]) == 0
    local_out = capsys.readouterr().out
    with dask_processes(tmp_path / "dask") as cluster:
        assert main(["study", "box", "-o", str(tmp_path / "remote"), "--scheduler", cluster.address, *BOX]) == 0
    remote_out = capsys.readouterr().out
    # Assert: the same figures (the same seeds and kernels in another process: the same numbers, bit for bit),
    # each run logged
    for out in ("local", "remote"):
        assert _summaries(tmp_path / out) == reference, out
        assert sorted(p.stem for p in (tmp_path / out / "logs").glob("*.log")) == sorted(reference)
    assert "local Dask cluster of 2 worker processes; Dask dashboard http" in local_out
    assert f"on the Dask scheduler at {cluster.address}" in remote_out
    assert "foamcouple: study: 4 done, 0 running, 0 failed of 4" in local_out + remote_out


def test_a_failed_run_is_reported_with_its_log_and_the_others_finish(tmp_path, capsys):
    """A box at Txx = 1e10 m²/s² passes the scene's checks (nu0 dt / max_probability = 3.9e4 sub-cycles at the
    scene's temperature, within 1e5) but fails its run on the worker (the drawn cells' acceptance bounds need up
    to 2.2e5: the kernel's refusal, which needs the cloud); the other run finishes and the study names the
    failed one. (Txx = 1e11 failed the run's nu0 dt check here; since issue 32 setup refuses it.)"""
    code = main(["study", "box", "-o", str(tmp_path / "s"), "--workers", "2", "--vary", "box.Txx=0.01,1e10",
                 "box.end_time=0.01", "box.cells=2", "particles.parcels=300"])
    err = capsys.readouterr().err
    assert code == 2
    failed = "run001_Txx=10000000000.0"
    assert sorted(_summaries(tmp_path / "s")) == ["run000_Txx=0.01"]
    assert f"study run {failed} failed: at 'run' of" in err and "sub-cycles (limit 100000)" in err
    assert f"the end of its log {tmp_path / 's' / 'logs' / failed}.log" in err
    assert f"1 of 2 study runs failed ({failed}; see above)" in err


def _iteration(case: Path) -> int:
    journal = case / "postProcessing" / "foamcouple" / "iteration.json"
    try:
        return json.loads(journal.read_text())["iteration"]
    except (OSError, ValueError, KeyError):
        return -1


def test_a_run_killed_with_its_worker_resumes_and_finished_runs_are_kept(tmp_path):
    out = tmp_path / "study"
    with dask_processes(tmp_path / "dask") as cluster:
        # Arrange: the study on one separately started worker, in its own process group
        study = subprocess.Popen([sys.executable, "-m", "foamcouple.cli", "study", "riser", "-o", str(out),
                                  "--scheduler", cluster.address, *RISER],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            # Act: kill the worker once a run has finished and another is in its second outer iteration
            deadline = time.monotonic() + hang_guard(25)  # hang guard: quiet ~25 s (one run done, one in iteration 1; estimated)
            killed = None
            while killed is None and time.monotonic() < deadline and study.poll() is None:
                finished = set(_files(out))
                running = [c for c in sorted(out.glob("run*")) if c.name not in finished and _iteration(c) >= 1]
                if finished and running:
                    cluster.kill_workers()
                    killed = running[0]
                time.sleep(0.05)
            assert killed is not None, "no run reached its second outer iteration with another finished"
        finally:
            os.killpg(study.pid, signal.SIGKILL)
            study.wait(timeout=hang_guard(1))  # hang guard: SIGKILLed, reaped at once (quiet: 0 s)
    before = _files(out)
    history = (killed / "postProcessing" / "foamcouple" / "history.csv").read_text().splitlines()
    assert killed.name not in before and len(history) == 2  # header and outer iteration 0

    # the study rerun in-process
    proc = foamcouple_cli("study", "riser", "-o", str(out), *RISER)

    # Assert: finished runs untouched, the killed one resumed from its checkpoint, the third run done
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    after = _files(out)
    assert {name: after[name] for name in before} == before
    assert sorted(after) == ["run000_seed=1", "run001_seed=2", "run002_seed=3"]
    assert "resuming" in proc.stdout and "after outer iteration 0" in proc.stdout
    resumed = (killed / "postProcessing" / "foamcouple" / "history.csv").read_text().splitlines()
    assert resumed[:2] == history and len(resumed) == 4  # iteration 0 as the killed worker wrote it, then 1 and 2
