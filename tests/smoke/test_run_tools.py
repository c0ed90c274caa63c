"""``foamcouple clean``, ``status`` and ``monitor`` on a real coupled run (issue 15, item 3), through the CLI
with real OpenFOAM, at a tiny size."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from foamcouple.foam.dictionary import read_dictionary, set_entries
from foamcouple.case import Case
from tests.conftest import foamcouple_cli, hang_guard

pytestmark = pytest.mark.openfoam

TINY = ("particles.parcels=600", "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1",
        "coupling.averaging_time=0.2", "coupling.max_iterations=2")


def _files(case: Path) -> dict[str, str]:
    """Case-relative path -> sha256 of every file (links as their target text)."""
    found = {}
    for path in sorted(case.rglob("*")):
        if path.is_symlink():
            found[str(path.relative_to(case))] = "link:" + os.readlink(path)
        elif path.is_file():
            found[str(path.relative_to(case))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


def _cli_ok(*args: str, codes=(0,)):
    proc = foamcouple_cli(*args)
    assert proc.returncode in codes, proc.stdout + proc.stderr
    return proc


@pytest.fixture(scope="module")
def ran(tmp_path_factory) -> tuple[Path, Path]:
    """(a tiny riser run for 2 outer iterations, the same scene only set up)."""
    root = tmp_path_factory.mktemp("tools")
    case, fresh = root / "ran", root / "fresh"
    _cli_ok("setup", "riser", "-o", str(fresh), *TINY)
    _cli_ok("setup", "riser", "-o", str(case), *TINY)
    _cli_ok("run", str(case), codes=(0, 3))
    return case, fresh


def test_clean_leaves_exactly_what_setup_wrote_and_the_case_runs_again(ran, tmp_path):
    case, fresh = ran
    copy = tmp_path / "copy"
    _cli_ok("setup", "riser", "-o", str(copy), *TINY)
    _cli_ok("run", str(copy), codes=(0, 3))
    outside = tmp_path / "outside.txt"
    outside.write_text("not the case's")
    (copy / "log.mine").symlink_to(outside)  # a link among the outputs goes as a link, its target stays
    listed = _cli_ok("clean", str(copy), "--dry-run").stdout
    assert "would remove" in listed and "would restore system/controlDict" in listed and "postProcessing" in listed and "log.simpleFoam" in listed
    assert (copy / "postProcessing").is_dir()  # a dry run removes nothing
    out = _cli_ok("clean", str(copy)).stdout
    assert out.startswith(f"foamcouple: {copy}: removed ")
    assert _files(copy) == _files(fresh)
    assert outside.read_text() == "not the case's"
    assert "nothing to clean" in _cli_ok("clean", str(copy)).stdout
    _cli_ok("run", str(copy), codes=(0, 3))
    assert (copy / "postProcessing" / "foamcouple" / "coupling.json").is_file()


def test_allclean_leaves_the_tree_foamcouple_clean_leaves(ran, tmp_path):
    case, fresh = ran
    by_script, by_verb = tmp_path / "script", tmp_path / "verb"
    for copy in (by_script, by_verb):
        shutil.copytree(case, copy, symlinks=True)
    (by_script / "7.5e+02").mkdir()  # a time directory in OpenFOAM's scientific format
    (by_verb / "7.5e+02").mkdir()
    (by_script / "0.orig").mkdir()  # not a time directory: both keep it
    (by_verb / "0.orig").mkdir()
    proc = subprocess.run(["sh", str(by_script / "Allclean")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    _cli_ok("clean", str(by_verb))
    assert _files(by_script) == _files(by_verb) == _files(fresh)  # controlDict's endTime put back by both
    assert (by_script / "0.orig").is_dir() and not (by_script / "7.5e+02").exists()


def test_a_run_changes_only_the_end_time_and_write_interval_lines_of_controldict(ran):
    case, fresh = ran
    run, set_up = ((path / "system" / "controlDict").read_text().splitlines() for path in (case, fresh))
    changed = [(a, b) for a, b in zip(set_up, run) if a != b]
    assert len(run) == len(set_up) and [a.split()[0] for a, _ in changed] == ["endTime", "writeInterval"]
    assert all(a.split()[1] != b.split()[1] and a.split()[2:] == b.split()[2:] for a, b in changed)


def test_clean_keeps_a_users_own_controldict_edits(ran, tmp_path):
    case, fresh = ran
    copy = tmp_path / "edited"
    shutil.copytree(case, copy, symlinks=True)
    set_entries(copy / "system" / "controlDict", {"writePrecision": 10})
    _cli_ok("clean", str(copy))
    cleaned, set_up = read_dictionary(copy / "system" / "controlDict"), read_dictionary(fresh / "system" / "controlDict")
    assert cleaned["writePrecision"] == 10
    assert (cleaned["endTime"], cleaned["writeInterval"]) == (set_up["endTime"], set_up["writeInterval"])


def test_clean_refuses_a_running_case_and_a_directory_that_is_no_case(ran, tmp_path):
    case, _ = ran
    with Case(case).lock("run"):
        proc = foamcouple_cli("clean", str(case))
    assert proc.returncode == 2 and "being run by another" in proc.stderr
    assert (case / "postProcessing" / "foamcouple" / "coupling.json").is_file()
    other = tmp_path / "notes"
    other.mkdir()
    (other / "log.keep").write_text("mine")
    proc = foamcouple_cli("clean", str(other))
    assert proc.returncode == 2 and "not a foamcouple case" in proc.stderr
    assert (other / "log.keep").read_text() == "mine"


def _status(case: Path) -> dict:
    return json.loads(_cli_ok("status", str(case), "--json").stdout)


def test_status_of_a_case_not_run_and_of_a_finished_run(ran):
    case, fresh = ran
    text = _cli_ok("status", str(fresh)).stdout
    assert "not run yet" in text and f"foamcouple run {fresh}" in text
    assert "wall time" not in text  # nothing ran (issue 33, item 10)
    summary = json.loads((case / "postProcessing" / "foamcouple" / "coupling.json").read_text())
    status = _status(case)
    assert status["state"] == "finished" and status["phase"] is None
    assert status["iterations_done"] == summary["outer_iterations"] == 2
    assert status["converged"] == summary["converged"]
    assert status["wall_time_s"] == pytest.approx(summary["wall_time_s"], rel=1e-6)
    assert set(status["residuals"]) >= {"p"} and set(status["changes"]) >= {"dalpha", "dalpha_noise"}
    text = _cli_ok("status", str(case)).stdout
    assert "finished after 2 outer iterations" in text
    assert "so far" not in text and "wall time  " in text
    assert ("converged  yes" in text) == summary["converged"]
    assert "coupling.tolerance" in text and "per outer iteration" in text


def _wait(predicate, proc, quiet_s: float = 20.0):
    """Until ``predicate()``, while ``proc`` runs, under a hang guard of the quiet time ``quiet_s`` (the tiny
    riser reaching a phase or its first checkpoint: seconds to ~20 s; the whole test: 59 s measured)."""
    deadline = time.monotonic() + hang_guard(quiet_s)
    while time.monotonic() < deadline:
        if predicate():
            return
        assert proc.poll() is None, "the run ended before the test saw what it waits for"
        time.sleep(0.2)
    raise AssertionError("timed out")


def test_status_and_monitor_follow_a_running_run_and_see_it_killed_and_resumed(tmp_path):
    case = tmp_path / "live"
    _cli_ok("setup", "riser", "-o", str(case), *TINY[:-1], "coupling.max_iterations=3")
    proc = subprocess.Popen([sys.executable, "-m", "foamcouple.cli", "run", str(case)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait(lambda: (case / "postProcessing" / "foamcouple" / "status.json").is_file() and
              _status(case)["state"] == "running", proc)
        status = _status(case)
        assert status["pid"] == proc.pid and status["phase"] in ("prepare", "gas", "track", "write", "post-iteration")
        png = tmp_path / "live.png"
        monitor = subprocess.Popen([sys.executable, "-m", "foamcouple.cli", "monitor", str(case), "--png", str(png),
                                    "--interval", "0.5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # the resume point: a run killed before its first checkpoint has nothing to resume from
        _wait(lambda: (case / "postProcessing" / "foamcouple" / "checkpoint.npz").is_file(), proc)
        _wait(png.is_file, proc)
        assert monitor.poll() is None  # it follows the run while the run runs
        proc.kill()  # as a crash or a killed batch job would
        proc.wait()
        out, err = monitor.communicate(timeout=hang_guard(2))  # hang guard: it stops within an interval (0.5 s)
        assert monitor.returncode == 0, err  # ... and stops when nobody holds the run's lock
        assert png.read_bytes().startswith(b"\x89PNG")
    finally:
        proc.kill()
    status = _status(case)
    assert status["state"] == "interrupted" and status["iterations_done"] >= 1
    assert "resumes from the last finished outer iteration" in _cli_ok("status", str(case)).stdout
    _cli_ok("run", str(case), codes=(0, 3))
    status = _status(case)
    assert status["state"] == "finished" and status["iterations_done"] == 3


def test_monitor_draws_a_finished_run_once_as_png_and_as_text(ran, tmp_path):
    case, _ = ran
    png = tmp_path / "convergence.png"
    _cli_ok("monitor", str(case), "--png", str(png))
    assert png.read_bytes().startswith(b"\x89PNG")
    headless = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = foamcouple_cli("monitor", str(case), env=headless)  # no terminal, no display: the table, once
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    rows = [line for line in text.splitlines() if line[:4].strip().isdigit()]
    assert [int(line.split()[0]) for line in rows] == [0, 1]


def test_a_run_drops_the_summary_of_the_run_it_continues(ran, tmp_path):
    case, _ = ran
    copy = tmp_path / "copy"
    shutil.copytree(case, copy, symlinks=True)
    _cli_ok("post", str(copy))
    summary = copy / "postProcessing" / "foamcouple" / "summary.json"
    assert summary.is_file()
    _cli_ok("run", str(copy), codes=(0, 3))  # a finished run: it writes its state again, and post is due again
    assert not summary.exists()
    _cli_ok("post", str(copy))
    assert summary.is_file()


def test_run_with_overrides_resumes_when_the_checkpoint_fits_and_starts_over_when_not(ran, tmp_path):
    case, _ = ran
    copy = tmp_path / "copy"
    shutil.copytree(case, copy, symlinks=True)
    history = copy / "postProcessing" / "foamcouple" / "history.csv"
    rows = len(history.read_text().splitlines())
    proc = _cli_ok("run", str(copy), "coupling.max_iterations=3", codes=(0, 3))
    said = proc.stdout + proc.stderr
    assert "coupling.max_iterations=3 recorded in scene.toml" in said and "starts over" not in said, said
    assert "resuming" in said and len(history.read_text().splitlines()) == rows + 1  # one more outer iteration
    assert not list(copy.glob("foamcouple-aside-*"))
    proc = _cli_ok("run", str(copy), "coupling.max_iterations=1", "particles.parcels=700", codes=(0, 3))
    said = proc.stdout + proc.stderr
    assert "the run starts over" in said and list(copy.glob("foamcouple-aside-*")), said
    assert "parcels = 700" in (copy / "scene.toml").read_text()
    assert len(history.read_text().splitlines()) == 2  # the header and the new run's one outer iteration
