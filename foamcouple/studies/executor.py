"""Where the runs of a study or a sensitivity analysis execute (issue 14): in this process, one after
another (the default, as before); on a Dask ``LocalCluster`` of N worker processes (``--workers N``); or on
an existing Dask scheduler (``--scheduler ADDRESS``: a cluster whose workers have foamcouple and OpenFOAM
and see the study directory on a shared filesystem). Dask comes with the ``[studies]`` extra
(:mod:`foamcouple.extras`): in-process needs none of it.

:func:`execute` maps one picklable function over a list of picklable arguments (a study's run, or the
parameter dict of an analytic test function) and returns one :class:`Outcome` per argument, in their order.
A call that fails is an outcome with its one-line error and does not stop the others; progress lines say
how many calls are done, running and failed, and the Dask dashboard's address is printed.

Every worker is single-threaded: one Dask thread per worker process (a run owns its process: Numba's
``run.threads`` and the OpenFOAM ranks of ``run.np`` are the run's own), and OMP / MKL / OpenBLAS / Numba
threads = 1 in the environment the nanny starts a LocalCluster's workers with (``pre-spawn-environ``;
``dask worker`` gives OMP, MKL and OpenBLAS the same by default). Dask reschedules the call of a worker that
dies on another worker; what the call then does with the dead one's leftovers is the function's business (a
foamcouple run resumes from its checkpoint, :func:`foamcouple.studies.study.run_case`).
"""

from __future__ import annotations

import logging
import os
import re
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.extras import require
from foamcouple.scene import MAX_THREADS

#: the environment of a LocalCluster's worker processes: one thread for every numerical library
WORKER_ENVIRONMENT = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1, "NUMBA_NUM_THREADS": 1}
#: seconds to wait for a scheduler given by --scheduler to answer
CONNECT_TIMEOUT = 20
#: at most one progress line per this many seconds (a failure and the last call are always said)
PROGRESS_INTERVAL = 1.0
#: at most this many local worker processes (--workers; the scene's bound on threads and ranks)
MAX_WORKERS = MAX_THREADS
#: a scheduler address as ``dask scheduler`` prints it: [tcp:// or ws://]HOST:PORT, HOST a name, IPv4 or [IPv6]
_ADDRESS = re.compile(r"(?:(?P<protocol>[a-z]+)://)?"
                      r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9._-]*[A-Za-z0-9])?)"
                      r":(?P<port>[0-9]{1,5})")
#: the protocols Dask knows that --scheduler refuses, and why
_REFUSED_PROTOCOLS = {
    "tls": "needs a dask Security object with certificates, which foamcouple does not take",
    "wss": "needs a dask Security object with certificates, which foamcouple does not take",
    "ucx": "needs the UCX communication package (distributed-ucxx), which foamcouple does not use",
    "inproc": "reaches only a scheduler inside this process; use --workers N for a local cluster",
}
_ACCEPTED_PROTOCOLS = ("tcp", "ws")


def check_scheduler(address: str) -> None:
    """One line unless ``address`` is a Dask scheduler address foamcouple can connect to without more
    configuration: ``tcp://HOST:PORT``, ``ws://HOST:PORT`` or ``HOST:PORT`` (tcp), port 1-65535. tls and wss
    need certificates (a Security object the command line does not take), ucx a package foamcouple does not
    use, inproc a scheduler in this very process; the empty address used to run in this process silently."""
    shown = repr(address[:80]) + ("…" if len(address) > 80 else "")
    fix = "give tcp://HOST:PORT or HOST:PORT, the address 'dask scheduler' prints (e.g. tcp://127.0.0.1:8786)"
    found = _ADDRESS.fullmatch(address)
    protocol = found["protocol"] if found else (address.split("://", 1)[0] if "://" in address else None)
    if protocol in _REFUSED_PROTOCOLS:
        raise FoamcoupleError(f"--scheduler {shown}: {protocol}:// {_REFUSED_PROTOCOLS[protocol]}: {fix}")
    if found is None or (protocol is not None and protocol not in _ACCEPTED_PROTOCOLS):
        raise FoamcoupleError(f"--scheduler {shown} is not a Dask scheduler address: {fix}")
    if len(found["host"]) > 253:  # a DNS name's limit
        raise FoamcoupleError(f"--scheduler {shown}: the host name is longer than 253 characters: {fix}")
    if not 1 <= int(found["port"]) <= 65535:
        raise FoamcoupleError(f"--scheduler {shown}: port {int(found['port'])} is not in 1-65535: {fix}")


@dataclass(frozen=True)
class Engine:
    """How to execute: in-process (neither set), ``workers`` local Dask worker processes, or the Dask
    scheduler at ``scheduler`` (``tcp://host:8786``); both checked when made (:func:`check_scheduler`), so a
    verb that makes its engine before its first run refuses a bad one before any run."""

    workers: int = 0
    scheduler: str | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.workers <= MAX_WORKERS:
            raise FoamcoupleError(f"--workers {self.workers}: give a number of worker processes from 1 to "
                                  f"{MAX_WORKERS} (0 or none: in this process)")
        if self.scheduler is not None:
            check_scheduler(self.scheduler)
        if self.workers and self.scheduler:
            raise FoamcoupleError("--workers and --scheduler: give one (--workers starts a local cluster, "
                                  "--scheduler uses a running one)")
        for module in ("dask", "distributed") if self.distributed else ():  # the [studies] extra, before any run
            require(module, "--workers" if self.workers else "--scheduler")

    @property
    def distributed(self) -> bool:
        """Whether the calls go to Dask worker processes (not this process)."""
        return bool(self.workers or self.scheduler)

    def describe(self) -> str:
        if self.workers:
            return f"a local Dask cluster of {self.workers} worker process{'es' if self.workers > 1 else ''}"
        return f"the Dask scheduler at {self.scheduler}" if self.scheduler else "this process"


@dataclass(frozen=True)
class Outcome:
    """One call: its name, its result (None when it failed) and its one-line error (None when it did not)."""

    name: str
    result: Any = None
    error: str | None = None

    @property
    def failed(self) -> bool:
        return self.error is not None


class Progress:
    """The progress lines ``foamcouple: <what>: D done, R running, F failed of N`` (thread-safe: the Dask
    client reports started calls from its own thread)."""

    def __init__(self, what: str, total: int, interval: float = PROGRESS_INTERVAL) -> None:
        self.what, self.total, self.interval = what, total, interval
        self.running: set[str] = set()
        self.ended: set[str] = set()
        self.done = self.failed = 0
        self._lock = threading.Lock()
        self._last = -float("inf")

    def started(self, name: str) -> None:
        with self._lock:
            if name in self.ended:  # a start event that came after the result
                return
            self.running.add(name)
            self._say(f"{name} started", force=False)

    def stopped(self, name: str) -> None:
        """The call of ``name`` returned or raised on its worker (its result may still be on the way)."""
        with self._lock:
            self.running.discard(name)
            self.ended.add(name)

    def finished(self, name: str, error: str | None) -> None:
        with self._lock:
            self.running.discard(name)
            self.ended.add(name)
            if error is None:
                self.done += 1
            else:
                self.failed += 1
            finished = self.done + self.failed == self.total
            self._say(f"{name} {'failed' if error else 'done'}", force=error is not None or finished)

    def _say(self, event: str, force: bool) -> None:
        now = time.monotonic()
        if force or now - self._last >= self.interval:
            self._last = now
            print(f"foamcouple: {self.what}: {self.done} done, {len(self.running)} running, {self.failed} failed "
                  f"of {self.total} ({event})", flush=True)


def execute(function: Callable[[Any], Any], arguments: Sequence[Any], names: Sequence[str], engine: Engine, *,
            what: str = "study") -> list[Outcome]:
    """``function(argument)`` for every argument on ``engine``, one :class:`Outcome` per argument in order.
    In-process a :class:`FoamcoupleError` (a user's error) is an outcome and anything else propagates as
    before; on Dask every exception of a call is its outcome (its traceback is the worker's)."""
    if len(set(names)) != len(names):
        raise ValueError("execute: the names must be unique")
    progress = Progress(what, len(arguments))
    if not engine.distributed:
        return [_call_here(function, argument, name, progress) for argument, name in zip(arguments, names)]
    return _execute_on_dask(function, arguments, names, engine, progress)


def _call_here(function: Callable[[Any], Any], argument: Any, name: str, progress: Progress) -> Outcome:
    progress.started(name)
    try:
        result = function(argument)
    except FoamcoupleError as exc:
        outcome = Outcome(name, error=one_line(str(exc)))
    else:
        outcome = Outcome(name, result=result)
    progress.finished(name, outcome.error)
    return outcome


@dataclass(frozen=True)
class _Failure:
    """What a worker returns for a call that raised a FoamcoupleError: the user's one line, not a traceback
    in the worker's log."""

    error: str


def _announced(function: Callable[[Any], Any], argument: Any, name: str, topic: str) -> Any:
    """On a worker: call, telling the client when ``name`` starts and stops (Dask events on ``topic``, in
    order per worker, so a worker's next call never shows as running beside the one it just finished)."""
    from distributed import get_worker

    worker = get_worker()
    worker.log_event(topic, ("started", name))
    try:
        return function(argument)
    except FoamcoupleError as exc:
        return _Failure(one_line(str(exc)))
    finally:
        worker.log_event(topic, ("stopped", name))


def _connect(engine: Engine):
    """(client, cluster): a LocalCluster of single-threaded workers and its client, or a client of the
    scheduler at ``engine.scheduler`` (cluster None)."""
    import dask
    from distributed import Client, LocalCluster

    if engine.workers:
        environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_ENVIRONMENT}
        # worker-saturation 1.0: a worker holds only the call it runs, so a free worker takes the next one
        with dask.config.set({"distributed.nanny.pre-spawn-environ": environ,
                              "distributed.scheduler.worker-saturation": 1.0}):
            cluster = LocalCluster(n_workers=engine.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=logging.ERROR)
        return Client(cluster), cluster
    try:
        return Client(engine.scheduler, timeout=CONNECT_TIMEOUT), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise FoamcoupleError(f"--scheduler {engine.scheduler}: no Dask scheduler answers there "
                              f"({one_line(str(exc))}): start one with 'dask scheduler' or give its address "
                              "(tcp://HOST:8786)") from None


def _execute_on_dask(function: Callable[[Any], Any], arguments: Sequence[Any], names: Sequence[str],
                     engine: Engine, progress: Progress) -> list[Outcome]:
    from distributed import as_completed

    kept = {key: os.environ.get(key) for key in WORKER_ENVIRONMENT}
    client, cluster = _connect(engine)
    try:
        info = client.scheduler_info()
        dashboard = client.dashboard_link if "dashboard" in info.get("services", {}) else "none (not served)"
        print(f"foamcouple: {progress.what} of {len(arguments)} runs on {engine.describe()}; Dask dashboard "
              f"{dashboard}", flush=True)
        if engine.scheduler and not info.get("workers"):
            print(f"foamcouple: the scheduler has no workers yet: start them with 'dask worker {engine.scheduler} "
                  "--nthreads 1' (the runs wait for them)", flush=True)
        topic = f"foamcouple-started-{uuid.uuid4().hex}"
        said = {"started": progress.started, "stopped": progress.stopped}
        client.subscribe_topic(topic, lambda event: said[event[1][0]](event[1][1]))  # event: (time, message)
        token = uuid.uuid4().hex[:8]
        futures = {client.submit(_announced, function, argument, name, topic, key=f"{name}-{token}", pure=False): index
                   for index, (argument, name) in enumerate(zip(arguments, names))}
        outcomes: list[Outcome | None] = [None] * len(arguments)
        for future in as_completed(futures):
            index = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # a worker's exception (or a lost worker): this call's outcome, not the study's
                outcome = Outcome(names[index], error=one_line(f"{type(exc).__name__}: {exc}"))
            else:
                failed = isinstance(result, _Failure)
                outcome = (Outcome(names[index], error=result.error) if failed
                           else Outcome(names[index], result=result))
            progress.finished(names[index], outcome.error)
            outcomes[index] = outcome
        client.unsubscribe_topic(topic)
        return outcomes
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        # a LocalCluster's nannies live in this process and set pre-spawn-environ in its os.environ: put ours
        # back (Numba refuses a changed NUMBA_NUM_THREADS once its threads run)
        for key, value in kept.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
