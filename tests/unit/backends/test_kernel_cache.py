"""The kernels' on-disk cache is keyed on every file they compile from, not only the kernel's own file."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import foamcouple

_PRINT_CACHE = "import foamcouple.backends.numba as b, numba; print(b.KERNEL_CACHE); print(numba.config.CACHE_DIR)"


def _copy_of_the_package(root: Path) -> Path:
    package = root / "foamcouple"
    shutil.copytree(Path(foamcouple.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return package


def _cache_directory(root: Path, **env: str) -> Path:
    """The kernel cache a fresh interpreter importing the package under ``root`` picks (and Numba's setting)."""
    environment = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}
    environment.update(PYTHONPATH=str(root), **env)
    out = subprocess.run([sys.executable, "-c", _PRINT_CACHE], env=environment, cwd=root, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out[0] == out[1], "Numba's CACHE_DIR is not the digest directory"
    return Path(out[0])


def test_an_edit_of_a_file_the_kernels_call_into_moves_the_cache_and_removes_the_stale_one(tmp_path):
    # Arrange: a private copy of the package, its kernel cache picked once
    package = _copy_of_the_package(tmp_path)
    first = _cache_directory(tmp_path)
    assert first.parent == package / "backends" / "numba" / "__pycache__" and first.is_dir()

    # Act: an edit of a file that is not a kernel's own (Numba's stamp check misses it), then of a file outside
    with open(package / "physics" / "drag.py", "a") as drag:
        drag.write("\n# edited\n")
    second = _cache_directory(tmp_path)
    with open(package / "cli.py", "a") as cli:
        cli.write("\n# edited\n")
    third = _cache_directory(tmp_path)

    # Assert: the registry's edit gives a new directory and the old one is gone; the CLI's edit changes nothing
    assert second != first and second.is_dir() and not first.exists()
    assert third == second


def test_under_numba_cache_dir_the_earlier_digests_are_kept(tmp_path):
    # Arrange: a shared cache directory (another install may use the other digest)
    _copy_of_the_package(tmp_path / "src")
    shared = tmp_path / "shared"
    first = _cache_directory(tmp_path / "src", NUMBA_CACHE_DIR=str(shared))

    # Act
    with open(tmp_path / "src" / "foamcouple" / "backends" / "numba" / "conf.py", "a") as conf:
        conf.write("\n# edited\n")
    second = _cache_directory(tmp_path / "src", NUMBA_CACHE_DIR=str(shared))

    # Assert
    assert first.parent == second.parent == shared / "foamcouple"
    assert second != first and first.is_dir() and second.is_dir()
