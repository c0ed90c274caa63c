"""The arguments of ``study``, ``validate`` and ``sensitivity`` are checked before the first run (issue 32), each
refusal one line ``foamcouple: ...`` with exit code 2, and no run started (the executor is replaced by one that
fails the test if it is called): ``--scheduler tls://…`` and ``ucx://…`` were TypeError tracebacks from Dask,
``--scheduler ""`` ran in-process, ``validate --loadings ""`` was a traceback after resolving nothing, and
``sensitivity --outputs typo`` was refused only after all of its runs. The fuzz of these arguments is
tests/unit/studies/test_study_arguments_fuzz.py."""

from __future__ import annotations

from unittest import mock

import pytest

from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.studies.executor import Engine

BOX = ["box.end_time=0.01", "box.cells=2", "particles.parcels=100"]
VARY = ["--vary", "collisions.restitution=0.8:0.99"]


def _no_run(*args, **kwargs):
    raise AssertionError("a run started")


@pytest.fixture()
def refused(tmp_path, capsys, monkeypatch):
    """Calls main and returns its one line; asserts exit code 2 and that nothing ran or was written."""
    monkeypatch.chdir(tmp_path)

    def call(*argv: str) -> str:
        with mock.patch("foamcouple.studies.study.execute", _no_run):
            code = main(list(argv))
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and lines[0].startswith("foamcouple: "), err
        assert "Traceback" not in err and list(tmp_path.iterdir()) == []
        return lines[0]
    return call


@pytest.mark.parametrize("verb", [["study", "box", *BOX], ["validate"], ["sensitivity", "box", *VARY, *BOX]],
                         ids=["study", "validate", "sensitivity"])
@pytest.mark.parametrize("address, words", [
    ("tls://127.0.0.1:8786", ["tls://", "certificates"]), ("ucx://127.0.0.1:8786", ["ucx://", "UCX"]),
    ("wss://h:1", ["wss://", "certificates"]), ("inproc://x", ["inproc://", "--workers"]),
    ("", ["--scheduler ''", "tcp://HOST:PORT"]), ("  ", ["--scheduler '  '"]), ("\t", ["--scheduler '\\t'"]),
    ("tcp://host", ["not a Dask scheduler address"]), ("host:0", ["port 0"]), ("host:65536", ["port 65536"]),
    ("http://host:80", ["not a Dask scheduler address"]),
], ids=["tls", "ucx", "wss", "inproc", "empty", "spaces", "tab", "no-port", "port-0", "port-65536", "http"])
def test_a_bad_scheduler_is_refused_before_any_run(refused, verb, address, words):
    line = refused(*verb, "--scheduler", address)
    assert all(w in line for w in words), line


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "127.0.0.1:8786", "tcp://[::1]:8786",
                                     "ws://scheduler.example.org:8786", "my-host.local:1"])
def test_scheduler_addresses_dask_takes_without_more_configuration(address):
    assert Engine(scheduler=address).distributed


@pytest.mark.parametrize("argv, words", [
    (["validate", "--loadings", ""], ["--loadings: give comma-separated validation scenes"]),
    (["validate", "--loadings", "tsuji-eta1,tsuji-eta1"], ["--loadings: tsuji-eta1 named twice"]),
    (["validate", "--loadings", "tsuji-eta1", "--switch-loadings", "tsuji-eta4"], ["not among --loadings"]),
    (["validate", "--switches", ""], ["--switches: give"]),
    (["validate", "--switches", "none,one-way"], ["--switches 'none'"]),
    (["validate", "-o", ""], ["-o ''"]),
    (["sensitivity", "box", *VARY, "--outputs", "typo", *BOX], ["--outputs 'typo'", "collision_rate_measured"]),
    (["sensitivity", "box", *VARY, "--outputs", "", *BOX], ["--outputs: give"]),
    (["sensitivity", "box", *VARY, "--seed", "-1", *BOX], ["--seed -1"]),
    (["sensitivity", "box", *VARY, "--samples", str(2**40), *BOX], ["runs", "at most 100000"]),
    (["sensitivity", "box", *VARY, "--resamples", str(10**12), *BOX], ["bootstrap draws"]),
    (["sensitivity", "box", *VARY, "--workers", "100000", *BOX], ["--workers 100000"]),
    (["sensitivity", "box", *VARY, *VARY, *BOX], ["each key at most once"]),
    (["study", "box", "--parcels", "", *BOX], ["--parcels: give at least one value"]),
    (["study", "box", "--parcels", "100", "--vary", "particles.parcels=1,2", *BOX], ["swept twice"]),
    (["study", "box", "--vary", "box.Txx=" + ",".join(["1"] * 400), "--vary", "run.seed=" + ",".join(["1"] * 400),
      *BOX], ["1.6e+05 runs", "at most 100000"]),
    (["study", "box", "particles.dt=1e300", "box.end_time=1e300"], ["particles.dt = 1e+300", "2**52"]),
    (["study", "box", "-o", "/proc/foamcouple-test", *BOX], ["-o /proc/foamcouple-test"]),
], ids=["loadings-empty", "loadings-twice", "switch-loadings-outside", "switches-empty", "switches-none-and",
        "validate-o-empty", "outputs-typo", "outputs-empty", "seed", "samples", "resamples", "workers", "vary-twice",
        "parcels-empty", "swept-twice", "too-many-runs", "box-flight", "o-proc"])
def test_verb_arguments_are_refused_before_any_run(refused, argv, words):
    line = refused(*argv)
    assert all(w in line for w in words), line


def test_a_file_as_output_is_refused(tmp_path, capsys):
    (tmp_path / "a_file").write_text("mine")
    with mock.patch("foamcouple.studies.study.execute", _no_run):
        assert main(["study", "box", "-o", str(tmp_path / "a_file"), *BOX]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert (tmp_path / "a_file").read_text() == "mine"


def test_engine_refuses_workers_and_scheduler_together():
    with pytest.raises(FoamcoupleError, match="give one"):
        Engine(workers=2, scheduler="tcp://127.0.0.1:8786")
