"""The case lock (:mod:`foamcouple.run_lock`): one holder at a time, named in the refusal, released by the kernel
when its process dies, read by status without creating anything."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from foamcouple.errors import FoamcoupleError
from foamcouple.case import Case
from foamcouple.run_lock import LOCK_NAME, Holder, lock_holder


def test_a_second_holder_is_refused_with_the_first_ones_verb_and_pid(tmp_path):
    case = Case(tmp_path)
    with case.lock("run"):
        with pytest.raises(FoamcoupleError, match=r"being run by another 'foamcouple run' \(pid \d+\).*'foamcouple post'"):
            with case.lock("post"):
                pass
        assert case.running_pid == os.getpid()  # a lock belongs to the open file: this process's other one is refused
    with case.lock("clean"):  # released with the first
        with pytest.raises(FoamcoupleError, match="being written by another 'foamcouple clean'"):
            with case.lock("run"):
                pass


def test_status_sees_a_run_holder_and_not_a_post_one(tmp_path):
    case = Case(tmp_path / "case")
    out = case.output
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(case), "run"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert lock_holder(out) == Holder(holder.pid, "run") and case.running_pid == holder.pid
    finally:
        holder.kill()
        holder.wait()
    assert lock_holder(out) is None and case.running_pid is None  # the kernel released the dead process's lock
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(case), "post"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert lock_holder(out) == Holder(holder.pid, "post") and case.running_pid is None
    finally:
        holder.kill()
        holder.wait()


def test_a_lock_file_of_an_older_version_holds_a_run(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / LOCK_NAME).write_text("4242")
    holder = subprocess.Popen([sys.executable, "-c", "import fcntl, sys, time; f = open(sys.argv[1]); "
                               "fcntl.flock(f, fcntl.LOCK_EX); print('locked', flush=True); time.sleep(600)",
                               str(out / LOCK_NAME)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert lock_holder(out) == Holder(4242, "run")
    finally:
        holder.kill()
        holder.wait()


def test_without_create_nothing_is_written(tmp_path):
    case = Case(tmp_path)
    out = case.output
    with case.lock("post", create=False):
        pass
    assert list(tmp_path.iterdir()) == []
    assert lock_holder(out) is None and not out.exists()


#: Holds the lock of the case argv[1] for verb argv[2], says so, and waits to be killed.
HOLD = """
import sys, time
from foamcouple.case import Case
with Case(sys.argv[1]).lock(sys.argv[2]):
    print("locked", flush=True)
    time.sleep(600)
"""


def test_a_released_lock_names_nobody_and_a_holder_that_wrote_nothing_leaves_nothing(tmp_path):
    case = Case(tmp_path)
    out = case.output
    with case.lock("run"):
        assert (out / LOCK_NAME).read_text() == f"{os.getpid()} run"
    assert list(tmp_path.iterdir()) == []  # the lock made postProcessing/foamcouple, and nothing else came
    with case.lock("run"):
        (out / "history.csv").write_text("a run's output")
    assert (out / LOCK_NAME).read_text() == "" and (out / "history.csv").is_file()
    with case.lock("post"):  # the directory was there: its lock file stays, empty
        pass
    assert sorted(p.name for p in out.iterdir()) == ["history.csv", LOCK_NAME] and (out / LOCK_NAME).read_text() == ""
