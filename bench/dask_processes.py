"""A Dask scheduler and workers started as separate processes, as on a cluster (``dask scheduler`` and
``dask worker ADDRESS --nthreads 1``), for ``bench/study_scaling.py`` and the test of ``foamcouple study
--scheduler`` (``tests/smoke/test_study_dask.py``). Each process leads its own process group, so killing a
worker kills what it started (OpenFOAM's solver included), as a node that dies would.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

#: the ``dask`` command of this interpreter's environment
DASK = str(Path(sys.executable).with_name("dask"))
#: a hang guard, not a time limit (tests/smoke/test_study_dask.py waits on it): the scheduler and a worker start in
#: ~5 s on an idle machine (measured: 4.9 s for both), a worker registers and a killed group is reaped in < 1 s
START_TIMEOUT = 600.0


@dataclass
class DaskProcesses:
    """The scheduler's address, its process and the worker processes (one Popen per ``dask worker``)."""

    directory: Path
    address: str = ""
    scheduler: subprocess.Popen | None = None
    workers: list[subprocess.Popen] = field(default_factory=list)

    def start_worker(self) -> subprocess.Popen:
        """One ``dask worker --nthreads 1`` (with its nanny) against the scheduler, once it has registered."""
        known = self._worker_count()
        log = open(self.directory / f"worker{len(self.workers)}.log", "w")
        worker = subprocess.Popen([DASK, "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                   "--local-directory", str(self.directory / "dask-worker-space")],
                                  stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.workers.append(worker)
        _wait(lambda: self._worker_count() > known, f"a dask worker to register (see {log.name})")
        return worker

    def kill_workers(self) -> None:
        """SIGKILL every worker's process group (nanny, worker and their children) and wait for them."""
        for worker in self.workers:
            _kill_group(worker)
        self.workers.clear()

    def _worker_count(self) -> int:
        from distributed import Client

        with Client(self.address, timeout=START_TIMEOUT) as client:
            return len(client.scheduler_info()["workers"])


def _wait(done, what: str) -> None:
    deadline = time.monotonic() + START_TIMEOUT
    while not done():
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out waiting for {what}")
        time.sleep(0.2)


def _address(scheduler_file: Path) -> str:
    """The scheduler's address from its file ("" while the file is missing or half written)."""
    try:
        return json.loads(scheduler_file.read_text()).get("address", "")
    except (OSError, ValueError):
        return ""


def _kill_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.wait(timeout=START_TIMEOUT)


@contextmanager
def dask_processes(directory: Path, workers: int = 1) -> Iterator[DaskProcesses]:
    """``dask scheduler`` (a free port, its address from the scheduler file) and ``workers`` single-threaded
    ``dask worker`` processes; all stopped on exit."""
    directory.mkdir(parents=True, exist_ok=True)
    scheduler_file = directory / "scheduler.json"
    scheduler_file.unlink(missing_ok=True)
    processes = DaskProcesses(directory)
    log = open(directory / "scheduler.log", "w")
    processes.scheduler = subprocess.Popen([DASK, "scheduler", "--port", "0", "--dashboard-address", ":0",
                                            "--scheduler-file", str(scheduler_file)],
                                           stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        _wait(lambda: bool(_address(scheduler_file)), f"the dask scheduler (see {log.name})")
        processes.address = _address(scheduler_file)
        for _ in range(workers):
            processes.start_worker()
        yield processes
    finally:
        processes.kill_workers()
        _kill_group(processes.scheduler)
