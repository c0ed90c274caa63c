"""A plain (non-editable) ``pip install .`` ships what the checkout has (issue 12, item 7): the built-in
scenes and the templates are package data, and the fvOption cache is not the checkout's ``.cache``.

The install goes into a fresh venv that borrows this venv's site-packages through a ``.pth`` file (numpy,
numba, setuptools, pip ...), so nothing is downloaded: ``pip install --no-deps --no-build-isolation
--no-index`` from a copy of the source tree (the checkout gets no ``build/`` or ``*.egg-info``). Every
command then runs from a directory outside the checkout, so only the installed copy can be imported.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from foamcouple.foam import library
from tests.conftest import hang_guard

CHECKOUT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("setuptools.command.bdist_wheel") is None and importlib.util.find_spec("wheel") is None,
    reason="this venv's setuptools cannot build a wheel offline (needs setuptools>=70.1): run 'make venv'")


def _run(cmd: list[str], cwd: Path, env: dict[str, str], quiet_s: float = 3) -> subprocess.CompletedProcess:
    """``cmd`` under a hang guard of its quiet time ``quiet_s`` (python -c, setup: < 1 s measured; doctor: 14 s)."""
    return subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=hang_guard(quiet_s))


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> dict:
    """A fresh venv with foamcouple installed non-editable; returns its paths and a clean environment."""
    root = tmp_path_factory.mktemp("packaging")
    source = root / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(CHECKOUT / name, source / name)
    shutil.copytree(CHECKOUT / "foamcouple", source / "foamcouple",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=hang_guard(3))  # hang guard: quiet < 3 s (with the pip install below: 2.9 s measured)
    python = venv / "bin" / "python"
    site = Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    (site / "_foamcouple_test_parent.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PYTHON", "PIP_", "VIRTUAL_ENV", "FOAMCOUPLE_", "XDG_CACHE"))}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{os.environ.get('PATH', '/usr/bin:/bin')}"
    elsewhere = root / "elsewhere"
    elsewhere.mkdir()
    proc = _run([python, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
                 "--ignore-installed", "--disable-pip-version-check", source], elsewhere, env,
                quiet_s=3)  # pip builds and installs the wheel: < 3 s
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return {"venv": venv, "python": python, "site": site, "env": env, "cwd": elsewhere, "root": root}


def test_the_install_is_not_the_checkout(installed):
    proc = _run([installed["python"], "-c", "import foamcouple.data as d, foamcouple.foam.library as l; "
                 "print(d.data_path()); print(l.in_checkout())"], installed["cwd"], installed["env"])
    assert proc.returncode == 0, proc.stderr
    data_dir, in_checkout = proc.stdout.split()
    assert Path(data_dir).is_relative_to(installed["site"]) and in_checkout == "False"
    assert (Path(data_dir) / "templates" / "fvoption" / "particleSources" / "particleSources.C").is_file()


def test_setup_riser_from_the_install(installed):
    env = dict(installed["env"])
    if library.is_current():  # the two-way riser needs the fvOption: this checkout's build, named by the env
        env["FOAMCOUPLE_CACHE"] = str(library.cache_root())
        overrides = []
    else:
        overrides = ["coupling.mode=off"]
    case = installed["cwd"] / "X"
    proc = _run(["foamcouple", "setup", "riser", "-o", "X", *overrides], installed["cwd"], env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (case / "scene.toml").is_file() and (case / "system" / "controlDict").is_file()
    assert (case / "system" / "fvOptions").is_file() == library.is_current()
    assert str(CHECKOUT) not in "".join(p.read_text() for p in case.rglob("*") if p.is_file())


def test_doctor_from_the_install(installed):
    env = dict(installed["env"], XDG_CACHE_HOME=str(installed["root"] / "xdg"))
    proc = _run(["foamcouple", "doctor"], installed["cwd"], env, quiet_s=15)
    assert "[ok] package data: scenes box, pipe, riser, riser-nocollisions" in proc.stdout, proc.stdout
    assert str(installed["site"]) in proc.stdout and "[ok] python PyFoam" in proc.stdout
    # a plain install keeps its fvOption in the user's cache, and says how to build it there
    cache = installed["root"] / "xdg" / "foamcouple" / "fvoption"
    assert f"[MISSING] fvOption library: not built in {cache}: run 'python -m foamcouple.foam.library build'" \
        in proc.stdout, proc.stdout
    assert proc.returncode == 2 and proc.stderr.startswith("foamcouple: some pieces are missing")
    if library.is_current():
        env["FOAMCOUPLE_CACHE"] = str(library.cache_root())
        proc = _run(["foamcouple", "doctor"], installed["cwd"], env, quiet_s=15)
        assert "[ok] fvOption library" in proc.stdout and "[ok] package data" in proc.stdout, proc.stdout
        assert proc.returncode == (2 if "MISSING" in proc.stdout else 0), proc.stdout + proc.stderr
        proc = _run(["foamcouple", "libdir"], installed["cwd"], env)
        assert proc.returncode == 0 and Path(proc.stdout.strip()) == library.library_file().resolve().parent
