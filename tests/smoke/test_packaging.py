"""A plain (non-editable) ``pip install .`` ships what the checkout has (issue 12, item 7): the built-in
scenes and the templates are package data, and the fvOption cache is not the checkout's ``.cache``. Without
the ``[studies]`` extra (issue 33, item 8) it runs setup, run, post and an in-process study, and the verbs
that need the extra say how to install it; the wheel carries the licence, the metadata and the one version.

A wheel is built from a copy of the source tree (the checkout gets no ``build/`` or ``*.egg-info``) and
installed into a fresh venv that borrows this venv's site-packages (numpy, numba, setuptools, pip ...)
through a ``.pth`` file naming a directory of links to them, less the extra's packages (Dask, bokeh, SALib)
and foamcouple itself, so nothing is downloaded: ``pip wheel`` / ``pip install --no-deps
--no-build-isolation --no-index``. Every command then runs from a directory outside the checkout, so only
the installed copy can be imported.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

import foamcouple
from foamcouple.extras import INSTALL
from foamcouple.foam import library
from tests.conftest import hang_guard

CHECKOUT = Path(__file__).resolve().parents[2]
#: entries of this venv's site-packages the fresh venv does not see: the [studies] extra and foamcouple
NOT_BORROWED = re.compile(r"^(dask|distributed|bokeh|salib|foamcouple|__editable__)", re.IGNORECASE)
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
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(CHECKOUT / name, source / name)
    shutil.copytree(CHECKOUT / "foamcouple", source / "foamcouple",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=hang_guard(3))  # hang guard: quiet < 3 s (with the pip install below: 2.9 s measured)
    python = venv / "bin" / "python"
    site = Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    borrowed = root / "borrowed"
    borrowed.mkdir()
    for entry in Path(sysconfig.get_paths()["purelib"]).iterdir():
        if not NOT_BORROWED.match(entry.name):
            (borrowed / entry.name).symlink_to(entry)
    (site / "_foamcouple_test_parent.pth").write_text(f"{borrowed}\n")
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PYTHON", "PIP_", "VIRTUAL_ENV", "FOAMCOUPLE_", "XDG_CACHE"))}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{os.environ.get('PATH', '/usr/bin:/bin')}"
    elsewhere = root / "elsewhere"
    elsewhere.mkdir()
    offline = ["--quiet", "--no-deps", "--no-build-isolation", "--no-index", "--disable-pip-version-check"]
    proc = _run([python, "-m", "pip", "wheel", *offline, "-w", root / "dist", source], elsewhere, env,
                quiet_s=3)  # pip builds the wheel: < 3 s
    assert proc.returncode == 0, proc.stdout + proc.stderr
    wheel, = (root / "dist").glob("foamcouple-*.whl")
    proc = _run([python, "-m", "pip", "install", *offline, "--ignore-installed", wheel], elsewhere, env,
                quiet_s=3)  # and installs it: < 3 s
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return {"venv": venv, "python": python, "site": site, "env": env, "cwd": elsewhere, "root": root, "wheel": wheel}


def test_the_wheel_carries_the_licence_the_metadata_and_the_one_version(installed):
    dist_info, = installed["site"].glob("foamcouple-*.dist-info")
    metadata = (dist_info / "METADATA").read_text()
    assert installed["wheel"].name.startswith(f"foamcouple-{foamcouple.__version__}-")
    assert f"\nVersion: {foamcouple.__version__}\n" in metadata
    assert "\nLicense-Expression: GPL-3.0-or-later\n" in metadata and "\nLicense-File: LICENSE\n" in metadata
    licence = next(dist_info.rglob("LICENSE")).read_text()
    assert licence == (CHECKOUT / "LICENSE").read_text() and "GNU GENERAL PUBLIC LICENSE\n" in licence
    assert "Version 3, 29 June 2007" in licence
    assert "\nAuthor: foamcouple developers\n" in metadata
    for classifier in ("Programming Language :: Python :: 3.11", "Operating System :: POSIX :: Linux",
                       "Intended Audience :: Science/Research", "Topic :: Scientific/Engineering :: Physics"):
        assert f"\nClassifier: {classifier}\n" in metadata
    requires = [line for line in metadata.splitlines() if line.startswith("Requires-Dist: ")]
    for name in ("dask", "bokeh", "SALib"):  # only with the extra
        found = [line for line in requires if re.match(rf"Requires-Dist: {name}\b", line, re.IGNORECASE)]
        assert found and all('extra == "studies"' in line for line in found), requires
    assert not any("scipy" in line.lower() for line in requires)


def test_version_from_the_install(installed):
    proc = _run(["foamcouple", "--version"], installed["cwd"], installed["env"])
    assert proc.returncode == 0 and proc.stdout == f"foamcouple {foamcouple.__version__}\n", proc.stdout + proc.stderr


def test_setup_run_post_and_study_without_the_studies_extra(installed):
    proc = _run([installed["python"], "-c", "import importlib.util as u; print(u.find_spec('dask'), u.find_spec('SALib'))"],
                installed["cwd"], installed["env"])
    assert proc.stdout == "None None\n", proc.stdout + proc.stderr  # the extra really is not there
    tiny = ["box.cells=2", "particles.parcels=100", "box.end_time=0.01"]
    for argv in (["setup", "box", "-o", "box", *tiny], ["run", "box"], ["post", "box"],
                 ["study", "box", "-o", "study", "--parcels", "100", "box.cells=2", "box.end_time=0.01"]):
        proc = _run(["foamcouple", *argv], installed["cwd"], installed["env"],
                    quiet_s=30)  # a tiny box's setup, run (Numba compiles: ~20 s) and post
        assert proc.returncode == 0, f"{argv}: {proc.stdout}{proc.stderr}"
    assert (installed["cwd"] / "box" / "postProcessing" / "foamcouple" / "summary.json").is_file()
    assert (installed["cwd"] / "study" / "study.csv").is_file()


@pytest.mark.parametrize(("argv", "needs"), [
    (["sensitivity", "box", "--vary", "collisions.restitution=0.8:0.99"], "sensitivity needs SALib"),
    (["study", "box", "--workers", "2", "--parcels", "100"], "--workers needs dask"),
])
def test_a_verb_that_needs_the_studies_extra_says_how_to_install_it(installed, argv, needs):
    proc = _run(["foamcouple", *argv, "-o", "needs-extra"], installed["cwd"], installed["env"])
    assert proc.returncode == 2 and proc.stderr == f"foamcouple: {needs}, which is not installed (no module named " \
        f"'{needs.split()[-1]}'): {INSTALL}\n", proc.stderr
    assert not (installed["cwd"] / "needs-extra").exists()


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
    assert f"[--] python SALib: not installed (the [studies] extra, for Saltelli sampling and Sobol' indices " \
           f"(foamcouple sensitivity)): {INSTALL}" in proc.stdout, proc.stdout  # said, not a failure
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
