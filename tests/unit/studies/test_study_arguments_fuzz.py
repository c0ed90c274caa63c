"""Property-based fuzz of the arguments of ``study``, ``validate`` and ``sensitivity`` (issue 32: ``--scheduler
tls://…`` was a TypeError traceback, ``--scheduler ""`` ran in-process, ``validate --loadings ""`` a traceback,
``sensitivity --outputs typo`` was refused after all its runs).

Through ``foamcouple.cli.main`` in-process, with the executor replaced by one that stops at the first run
(:class:`Started`: no run, no Dask connection), every example must either be refused — exit code 2, exactly one
line ``foamcouple: ...`` on stderr — or reach the first run with every argument checked; and in both cases
nothing is written. Derandomized (tests/conftest.py); FOAMCOUPLE_FUZZ_EXAMPLES sets the count (default 500).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foamcouple.cli import main
from foamcouple.studies.validate import SWITCHES

EXAMPLES = int(os.environ.get("FOAMCOUPLE_FUZZ_EXAMPLES", "500"))
OUTCOMES: dict[str, int] = {}  # "refused" / "started" / verb -> examples


class Started(Exception):
    """The executor was called: every argument passed its checks (the fuzz stops there)."""


def _stop(*args, **kwargs):
    raise Started


SCHEDULERS = ["", " ", "\t", "\n", "tcp://127.0.0.1:8786", "127.0.0.1:8786", "localhost:8786", "tcp://[::1]:8786",
              "ws://h:8786", "tls://h:8786", "wss://h:1", "ucx://h:8786", "inproc://x", "h:0", "h:70000", "tcp://h",
              "http://h:1", "a b:1", "scheduler.json", "x" * 300 + ":1", "tcp://h:8786/path", "\udcff:1"]
WORKERS = ["0", "1", "2", "-1", "1024", "1025", "x", "1e3", ""]
OUTPUT = ["fresh", "nested/new", "existing_dir", "a_file", "", " ", "/proc/foamcouple-fuzz", "long", "file/sub"]
OVERRIDES = ["box.end_time=0.01", "particles.parcels=100", "particles.dt=1e300", "box.cells=2", "run.threads=2",
             "geometry.length=1" + "0" * 400, "gas.velocty=1", "coupling.max_iterations=3", "nosuch"]
free_text = st.text(max_size=12).filter(lambda t: not t.startswith("-"))


def _option(name: str, values) -> st.SearchStrategy:
    """[] or [name, value]."""
    return st.one_of(st.just([]), values.map(lambda v: [name, v]))


def _engine() -> st.SearchStrategy:
    return st.tuples(_option("--workers", st.sampled_from(WORKERS)),
                     _option("--scheduler", st.one_of(st.sampled_from(SCHEDULERS), free_text)),
                     ).map(lambda t: t[0] + t[1])


def _study() -> st.SearchStrategy:
    values = st.sampled_from(["", "100", "100,200", "1e3", "-1", ",", "100,,200", "x", "0.001,0.002", "1" * 400])
    vary = st.sampled_from(["run.seed=1,2", "box.Txx=0.01,1", "particles.parcels=100,200", "run.seed", "=1,2",
                            "nosuch.key=1", "run.seed=", "box.cells=1,2,3", "collisions.scheme=off,ntc",
                            "scene.name=a,b"])
    return st.tuples(st.sampled_from(["box", "riser", "nosuch"]), _option("--parcels", values), _option("--dt", values),
                     st.lists(vary, max_size=3).map(lambda items: [x for item in items for x in ("--vary", item)]),
                     ).map(lambda t: ["study", t[0], *t[1], *t[2], *t[3]])


def _validate() -> st.SearchStrategy:
    scenes = st.sampled_from(["", "tsuji-eta1", "tsuji-eta4", "tsuji-eta1,tsuji-eta4", "tsuji-eta1,tsuji-eta1", "x",
                              ",", "tsuji-eta2, tsuji-eta4", "riser"])
    switches = st.sampled_from(["", "none", "one-way", "bogus", "none,one-way", "one-way,one-way",
                                ",".join(SWITCHES), "wall-smooth, collisions-off"])
    return st.tuples(_option("--loadings", scenes), _option("--switch-loadings", scenes),
                     _option("--switches", switches)).map(lambda t: ["validate", *t[0], *t[1], *t[2]])


def _sensitivity() -> st.SearchStrategy:
    vary = st.sampled_from(["collisions.restitution=0.8:0.99", "box.volume_fraction=0.05:0.3",
                            "particles.parcels=100:200", "x", "a.b=1:0", "gas.model=0:1", "run.seed=1:1",
                            "collisions.restitution=nan:1", "box.Txx=1e400:1e401", "box.Txx=0:1:2", "=0:1"])
    outputs = st.sampled_from(["", "typo", "collision_rate_measured", "dp_total_Pa", "parcels,parcels", ",",
                               "parcels, steps", "alpha_wall_over_core_4"])
    numbers = st.sampled_from(["2", "4", "3", "0", "-4", str(2**40), "x", "1.5"])
    return st.tuples(st.sampled_from(["box", "riser"]),
                     st.lists(vary, max_size=3).map(lambda items: [x for item in items for x in ("--vary", item)]),
                     _option("--outputs", outputs), _option("--samples", numbers),
                     _option("--seed", st.sampled_from(["0", "1", "-1", str(2**64), "x"])),
                     _option("--resamples", st.sampled_from(["1", "0", "100", str(10**12), "-5"])),
                     _option("--confidence", st.sampled_from(["0.95", "0", "1", "nan", "inf", "-0.5", "x"])),
                     ).map(lambda t: ["sensitivity", t[0], *t[1], *t[2], *t[3], *t[4], *t[5], *t[6]])


def _files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _output(box: Path, choice: str) -> str:
    return {"fresh": str(box / "fresh"), "nested/new": str(box / "nested" / "new"),
            "existing_dir": str(box / "existing_dir"), "a_file": str(box / "a_file"), "long": str(box / ("o" * 300)),
            "file/sub": str(box / "a_file" / "sub")}.get(choice, choice)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(verb=st.one_of(_study(), _validate(), _sensitivity()), engine=_engine(),
       output=st.one_of(st.just(None), st.sampled_from(OUTPUT)), overrides=st.lists(st.sampled_from(OVERRIDES),
                                                                                    max_size=2))
def test_the_arguments_are_refused_in_one_line_or_all_checked_before_any_run(verb, engine, output, overrides):
    box = Path(tempfile.mkdtemp(prefix="fc-fuzz-args-"))
    old_cwd = os.getcwd()
    try:
        (box / "existing_dir").mkdir()
        (box / "a_file").write_text("mine")
        os.chdir(box)  # the default output directories land here
        argv = [*verb, *engine, *([] if output is None else ["-o", _output(box, output)]), *overrides]
        before = _files(box)
        stderr = io.StringIO()
        with mock.patch("foamcouple.studies.study.execute", _stop), contextlib.redirect_stderr(stderr), \
                contextlib.redirect_stdout(io.StringIO()):
            try:
                code = main(argv)  # any other exception is a traceback for the user: the test fails with it
            except Started:
                code = None
        if code is None:
            OUTCOMES["started"] = OUTCOMES.get("started", 0) + 1
        else:
            lines = stderr.getvalue().splitlines()
            assert code == 2, (argv, code, stderr.getvalue())
            assert len(lines) == 1 and lines[0].startswith("foamcouple: "), (argv, stderr.getvalue())
            OUTCOMES["refused"] = OUTCOMES.get("refused", 0) + 1
        OUTCOMES[verb[0]] = OUTCOMES.get(verb[0], 0) + 1
        assert _files(box) == before, (argv, _files(box) ^ before)
        assert (box / "a_file").read_text() == "mine"
    finally:
        os.chdir(old_cwd)
        shutil.rmtree(box, ignore_errors=True)


def test_the_fuzz_reached_every_verb_and_both_outcomes():
    """The fuzz above ran every verb, and both refused examples and examples that reached the first run."""
    if not OUTCOMES:
        pytest.skip("run together with test_the_arguments_are_refused_in_one_line_or_all_checked_before_any_run")
    assert all(OUTCOMES.get(key, 0) > 0 for key in ("refused", "started", "study", "validate", "sensitivity")), OUTCOMES
