"""The case lock: one ``flock`` (``postProcessing/foamcouple/run.lock``, which the kernel releases when the
process dies) that every verb writing into a case holds while it writes — ``run`` of every scene kind
(coupled, gas-only, box), ``post``, ``clean`` and ``setup --force``. A second writer is a one-line error naming
the holder's verb and pid, so two runs never interleave their outputs and no case is replaced or cleaned
under a running solver.

The lock file holds ``<pid> <verb>`` of its holder while it is held and nothing after (so a verb that wrote no
other file leaves the case as it found it); :func:`lock_holder` reads it without creating anything, for
``status`` and ``monitor`` (:attr:`foamcouple.case.Case.running_pid`: a case is *running* only while a ``run``
holds it). A run that creates the output
directory for its lock and then fails before it writes anything else takes the lock and the directories it
created away again: a refused run writes nothing.
"""

from __future__ import annotations

import fcntl
import os
from dataclasses import dataclass
from pathlib import Path

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError, one_line

LOCK_NAME = "run.lock"


@dataclass(frozen=True)
class Holder:
    """Who holds a case's lock: the process id (0 when it wrote none yet) and its verb (``run``, ``post``, ...)."""

    pid: int
    verb: str


def _parse(text: str) -> Holder:
    pid, _, verb = text.strip().partition(" ")
    return Holder(int(pid) if pid.isdigit() else 0, verb.strip() or "run")


class CaseLock:
    """``with CaseLock(out_dir, case, "post"):`` — hold the lock in ``out_dir`` of the case named ``case`` while
    ``verb`` writes into it (module docstring; :meth:`foamcouple.case.Case.lock` builds it); raises
    :class:`FoamcoupleError` when another process holds it. ``create=False``: create
    nothing — take the lock file when it is there, and when it is not (a case never run; a run creates it before
    it locks it), no process holds the case."""

    def __init__(self, out_dir: Path, case: str, verb: str, *, create: bool = True) -> None:
        self.path, self.case, self.verb, self.create = Path(out_dir) / LOCK_NAME, case, verb, create
        self._file = None
        self._created: list[Path] = []  # the directories __enter__ made for the lock, innermost first

    def __enter__(self) -> "CaseLock":
        if self.create:
            self._created = atomic.make_dirs(self.path.parent)
        elif not self.path.is_file():
            return self
        handle = open(self.path, "a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = _parse(handle.read())
            handle.close()
            atomic.remove_empty_dirs(self._created)
            raise FoamcoupleError(busy_message(self.case, holder, self.verb)) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()} {self.verb}")
        handle.flush()
        self._file = handle
        return self

    def __exit__(self, *exc) -> None:
        if self._file is None:
            return
        if self._created and [p.name for p in self.path.parent.iterdir()] == [LOCK_NAME]:
            self.path.unlink()  # still held: a verb that tries now fails on the lock, not on the missing file
            self._file.close()
            atomic.remove_empty_dirs(self._created)
        else:
            self._file.truncate(0)
            self._file.close()
        self._file = None


def busy_message(case: str, holder: Holder, verb: str) -> str:
    """The one line a verb gets when ``holder`` has the case named ``case``."""
    case = one_line(case)
    doing = "is being run by" if holder.verb == "run" else "is being written by"
    return (f"{case} {doing} another 'foamcouple {holder.verb}' (pid {holder.pid or '?'}): wait for it or stop it "
            f"before 'foamcouple {verb}'")


def lock_holder(out_dir: Path) -> Holder | None:
    """Who holds ``out_dir``'s case lock now, None when nobody does. Only reads: takes the lock for a moment
    when it is free, creates nothing."""
    path = Path(out_dir) / LOCK_NAME
    try:
        handle = open(path)
    except OSError:
        return None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _parse(handle.read())
        fcntl.flock(handle, fcntl.LOCK_UN)
    return None

