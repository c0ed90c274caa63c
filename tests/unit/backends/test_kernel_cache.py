"""The kernels' on-disk cache (``foamcouple/backends/numba/cache.py``): keyed on every file they compile from, not
only the kernel's own file; prepared at the first compile of a process, not at import; loaded warm by the next."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import foamcouple

_FIRST_CALL = """
import json, sys
from pathlib import Path
import numba, numpy as np
from foamcouple.backends.numba import cache, streams
roots = [Path(p) for p in sys.argv[1:]]
def digests():
    return sorted(str(p) for root in roots for p in root.rglob("kernels-*"))
imported = digests()
streams.stream(np.uint64(1), np.uint64(2), np.uint64(3))
print(json.dumps(dict(imported=imported, compiled=digests(), cache=str(cache.kernel_cache_dir()),
                      config=numba.config.CACHE_DIR, hits=len(streams.stream.stats.cache_hits),
                      misses=len(streams.stream.stats.cache_misses))))
"""


def _copy_of_the_package(root: Path) -> Path:
    package = root / "foamcouple"
    shutil.copytree(Path(foamcouple.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return package


def _first_call(root: Path, *watched: Path, **env: str) -> dict:
    """What a fresh interpreter importing the package under ``root`` and calling one kernel once saw: the digest
    directories under ``watched`` (and ``root``) after the import and after the call, the cache directory, Numba's
    CACHE_DIR setting, and the kernel's cache hits and misses."""
    environment = {key: value for key, value in os.environ.items() if key not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    environment.update(PYTHONPATH=str(root), **env)
    out = subprocess.run([sys.executable, "-c", _FIRST_CALL, str(root), *map(str, watched)], env=environment,
                         cwd=root, capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_the_cache_is_prepared_at_the_first_compile_and_loaded_warm_by_the_next_process(tmp_path):
    # Arrange: a private copy of the package, no cache yet
    package = _copy_of_the_package(tmp_path)

    # Act
    cold = _first_call(tmp_path)
    warm = _first_call(tmp_path)

    # Assert: nothing at import, the digest directory at the first call (compiled, saved there), loaded by the next
    assert cold["imported"] == [] and cold["compiled"] == [cold["cache"]]
    assert Path(cold["cache"]).parent == package / "backends" / "numba" / "__pycache__"
    assert (cold["hits"], cold["misses"]) == (0, 1)
    assert warm["imported"] == [cold["cache"]] and warm["cache"] == cold["cache"]
    assert (warm["hits"], warm["misses"]) == (1, 0)
    assert cold["config"] == warm["config"] == ""  # Numba's own setting is left alone (other packages' caches)


def test_an_edit_of_a_file_the_kernels_call_into_moves_the_cache_and_removes_the_stale_one(tmp_path):
    # Arrange: a private copy of the package, its kernel cache made once
    package = _copy_of_the_package(tmp_path)
    first = Path(_first_call(tmp_path)["cache"])

    # Act: an edit of a file that is not a kernel's own (Numba's stamp check misses it), then of a file outside
    with open(package / "physics" / "drag.py", "a") as drag:
        drag.write("\n# edited\n")
    second = _first_call(tmp_path)
    with open(package / "cli.py", "a") as cli:
        cli.write("\n# edited\n")
    third = _first_call(tmp_path)

    # Assert: the registry's edit gives a new directory, compiled afresh, and the old one is gone only then;
    # the CLI's edit changes nothing
    assert second["imported"] == [str(first)] and second["misses"] == 1
    assert Path(second["cache"]) != first and Path(second["cache"]).is_dir() and not first.exists()
    assert third["cache"] == second["cache"] and third["hits"] == 1


def test_under_numba_cache_dir_the_earlier_digests_are_kept(tmp_path):
    # Arrange: a shared cache directory (another install may use the other digest)
    _copy_of_the_package(tmp_path / "src")
    shared = tmp_path / "shared"
    first = _first_call(tmp_path / "src", shared, NUMBA_CACHE_DIR=str(shared))

    # Act
    with open(tmp_path / "src" / "foamcouple" / "backends" / "numba" / "conf.py", "a") as conf:
        conf.write("\n# edited\n")
    second = _first_call(tmp_path / "src", shared, NUMBA_CACHE_DIR=str(shared))

    # Assert: made at the first call, beside the earlier one, which stays
    assert first["imported"] == [] and second["imported"] == [first["cache"]]
    assert Path(first["cache"]).parent == Path(second["cache"]).parent == shared / "foamcouple"
    assert second["cache"] != first["cache"] and Path(first["cache"]).is_dir() and Path(second["cache"]).is_dir()


def test_where_nothing_can_be_written_the_kernels_compile_in_memory(tmp_path):
    # Arrange: no place for a cache, even for root: the backend's __pycache__ and the home directory are files
    package = _copy_of_the_package(tmp_path / "src")
    (package / "backends" / "numba" / "__pycache__").write_text("")
    home = tmp_path / "home"
    home.write_text("")

    # Act
    seen = _first_call(tmp_path / "src", HOME=str(home), PYTHONDONTWRITEBYTECODE="1")

    # Assert: no cache, no error, the kernel ran (a miss)
    assert seen["cache"] == "None" and seen["compiled"] == [] and seen["misses"] == 1
