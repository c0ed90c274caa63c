"""A case holds no path into the checkout (issue 11, shared and portable): controlDict loads the fvOption
by file name, and ``Allrun`` and foamcouple's runner put the library's directory on LD_LIBRARY_PATH, found
at run time. A set-up two-way riser copied to another directory runs its gas solve both ways.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from foamcouple.cli import main
from foamcouple.foam import library
from foamcouple.foam.runner import mesh_case, run_gas_solver
from foamcouple.scene import read_case_scene

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not library.is_current(), reason="fvOption library not built (make library)")]
SMALL = ["geometry.cells_radial=6", "geometry.cells_axial=20", "gas.max_iterations=15"]


@pytest.fixture(scope="module")
def set_up_case(tmp_path_factory) -> Path:
    case = tmp_path_factory.mktemp("origin") / "riser"
    assert main(["setup", "riser", "-o", str(case), *SMALL]) == 0
    return case


def _env_without_library_paths() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "FOAMCOUPLE_LIBDIR")}
    env["PATH"] = f"{Path(sys.executable).parent}:/usr/bin:/bin"  # foamcouple on PATH, as installed
    return env


def _copied(case: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "elsewhere" / "copied-riser"
    shutil.copytree(case, copy, symlinks=True)
    return copy


def test_case_names_no_checkout_path(set_up_case):
    text = "".join(p.read_text() for p in set_up_case.rglob("*") if p.is_file())
    assert str(library.ROOT) not in text and str(library.CACHE_DIR) not in text
    assert 'libs ("libparticleSources.so");' in (set_up_case / "system" / "controlDict").read_text()


def test_copied_case_runs_its_allrun_gas_step(set_up_case, tmp_path):
    copy = _copied(set_up_case, tmp_path)
    proc = subprocess.run(["./Allrun", "gas"], cwd=copy, capture_output=True, text=True,
                          env=_env_without_library_paths())
    log = (copy / "log.simpleFoam").read_text()
    assert proc.returncode == 0, proc.stderr + log[-2000:]
    assert "Selecting finite volume options type particleSources" in log and "Unknown" not in log
    assert "End" in log


def test_copied_case_runs_with_the_runner(set_up_case, tmp_path):
    copy = _copied(set_up_case, tmp_path)
    scene = read_case_scene(copy)
    env = _env_without_library_paths()
    old = dict(os.environ)
    os.environ.clear()
    os.environ.update(env)
    try:
        mesh_case(copy)
        result = run_gas_solver(copy, scene, progress=False)
    finally:
        os.environ.clear()
        os.environ.update(old)
    assert result.iterations > 0
    assert "Selecting finite volume options type particleSources" in (copy / "log.simpleFoam").read_text()


def test_allrun_without_foamcouple_says_how_to_fix(set_up_case, tmp_path):
    copy = _copied(set_up_case, tmp_path)
    env = dict(_env_without_library_paths(), PATH="/usr/bin:/bin")
    proc = subprocess.run(["./Allrun"], cwd=copy, capture_output=True, text=True, env=env)
    assert proc.returncode == 1 and "cannot find the particleSources library" in proc.stderr
    assert not (copy / "log.blockMesh").exists()


def test_library_dir_from_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "foamcouple.cli", "libdir"], capture_output=True, text=True)
    assert proc.returncode == 0 and Path(proc.stdout.strip()) == library.library_file().resolve().parent
    proc = subprocess.run([sys.executable, "-m", "foamcouple.foam.library", "path"], capture_output=True, text=True)
    assert proc.returncode == 0 and Path(proc.stdout.strip()) == library.library_file().resolve().parent
