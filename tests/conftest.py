"""Shared fixtures: OpenFOAM cases run once per test session through the real CLI (no mocks)."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# No periodic progress lines in tests (their own tests set a short interval): an assertion that an error is one
# line must not depend on how long a phase took on a loaded machine. Subprocesses inherit it.
os.environ.setdefault("FOAMCOUPLE_PROGRESS_INTERVAL", "3600")

# Fixed seeds everywhere: property-based tests draw the same examples on every run (CI included).
settings.register_profile("foamcouple", derandomize=True)
settings.load_profile("foamcouple")


#: Hang guards, not time limits (issue 32: the quick bench's 120 s subprocess timeout failed four tests on a
#: machine at load 8-20): a test that must not wait forever waits hang_guard(quiet time), where the quiet time is
#: the wait on an idle machine, measured and written beside the call.
HANG_GUARD_FACTOR = 20
HANG_GUARD_MIN_S = 600.0


def hang_guard(quiet_s: float) -> float:
    """Seconds a wait whose quiet time is ``quiet_s`` may take before the test calls it hung: 20 times the
    quiet time, at least 10 minutes (only a hang, never a busy machine, reaches it)."""
    return max(HANG_GUARD_MIN_S, HANG_GUARD_FACTOR * quiet_s)


def tree_state(root: Path) -> dict[bytes, tuple]:
    """Every entry below ``root`` (its path as bytes, undecodable names too) -> ("link", target), ("dir",) or
    ("file", sha256): two states are equal when nothing below ``root`` was written, moved or removed."""
    state = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            rel = os.fsencode(path.relative_to(root))
            if path.is_symlink():
                state[rel] = ("link", os.readlink(path))
            elif path.is_dir():
                state[rel] = ("dir",)
            else:
                state[rel] = ("file", hashlib.sha256(path.read_bytes()).hexdigest())
    return state


def foamcouple_cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """``python -m foamcouple.cli ARGS`` as a user runs it."""
    return subprocess.run([sys.executable, "-m", "foamcouple.cli", *args], capture_output=True, text=True, env=env)


def _run_case(root: Path, scene: str, *overrides: str) -> Path:
    case = root / scene
    for args in (("setup", scene, "-o", str(case), *overrides), ("run", str(case))):
        proc = foamcouple_cli(*args)
        assert proc.returncode == 0, proc.stderr
    return case


@pytest.fixture(scope="session")
def riser_gas_case(tmp_path_factory) -> Path:
    """The built-in riser, gas only (coupling.mode=off), converged once for the whole session."""
    return _run_case(tmp_path_factory.mktemp("cases"), "riser", "coupling.mode=off")


@pytest.fixture(scope="session")
def pipe_case(tmp_path_factory) -> Path:
    """The built-in periodic pipe, converged once for the whole session."""
    return _run_case(tmp_path_factory.mktemp("cases"), "pipe")


def read_summary(case: Path) -> dict:
    return json.loads((case / "postProcessing" / "foamcouple" / "summary.json").read_text())


@pytest.fixture(scope="session")
def cli():
    """Runs ``python -m foamcouple.cli`` in a subprocess; returns the CompletedProcess."""
    return foamcouple_cli


@pytest.fixture(scope="session")
def summary_of():
    """Reads a case's ``postProcessing/foamcouple/summary.json``."""
    return read_summary
