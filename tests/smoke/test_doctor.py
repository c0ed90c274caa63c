"""``foamcouple doctor`` checks function, not presence (issue 15, item 9): in throw-away cases it runs simpleFoam
with the fvOption, particleSimpleFoam, and pvbatch on the case's paraview_scene.py. It passes on this machine and
leaves nothing behind; each functional check, broken on purpose through the environment (a cache with a damaged
copy of a build, an empty cache, a PATH without pvbatch), fails with its fix. The checkout's own cache is only
read (copied), never changed."""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest

from foamcouple.foam import library
from tests.conftest import foamcouple_cli

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not (library.is_current(library.FVOPTION) and library.is_current(library.SOLVER)),
                                 reason="the fvOption and particleSimpleFoam are not built (make library)"),
              pytest.mark.skipif(shutil.which("pvbatch") is None, reason="pvbatch is installed by 'make system'")]

LINE = re.compile(r"^  \[(ok|--|MISSING|FAILED)\] ([^:]+): (.*)$")
FORCE = "run 'python -m foamcouple.foam.library build --force'"


@pytest.fixture
def doctor(tmp_path, monkeypatch):
    """Runs ``foamcouple doctor`` in an empty directory with a private TMPDIR and the given environment overrides:
    (exit code, {what: (mark, detail)}); asserts that it left no file in either."""
    cwd, tmp = tmp_path / "cwd", tmp_path / "tmp"
    cwd.mkdir()
    tmp.mkdir()
    monkeypatch.chdir(cwd)

    def run(**env: str) -> tuple[int, dict[str, tuple[str, str]]]:
        proc = foamcouple_cli("doctor", env=dict(os.environ, TMPDIR=str(tmp), **env))
        lines = [LINE.match(line) for line in proc.stdout.splitlines()[1:]]
        assert all(lines), proc.stdout + proc.stderr
        assert list(cwd.iterdir()) == []
        # PyFoam keeps its parser table in $TMPDIR/PyFoam_<user> (every foamcouple run does): nothing else stays
        assert [p.name for p in tmp.iterdir() if not p.name.startswith("PyFoam_")] == []
        return proc.returncode, {m.group(2): (m.group(1), m.group(3)) for m in lines}

    return run
def _cache_copy(tmp_path: Path, damaged: library.Target | None = None) -> Path:
    """A cache with copies of this checkout's builds (stamps included); ``damaged``: that build cut in half."""
    cache = tmp_path / "cache"
    for target in library.TARGETS:
        copy = cache / target.cache_dir.name
        shutil.copytree(target.cache_dir, copy)
        if target is damaged:
            built = copy / target.output_file().name
            built.write_bytes(built.read_bytes()[: built.stat().st_size // 2])
    return cache


def test_doctor_passes_here_and_leaves_nothing(doctor):
    code, found = doctor()
    assert code == 0, found
    assert {mark for mark, _ in found.values()} == {"ok"}, found
    assert "applied particleSources" in found["fvOption library works"][1]
    assert "one iteration" in found["particleSimpleFoam solver works"][1]
    assert "4 cells" in found["ParaView reads a case"][1]
    assert "foam/solver_log.py" in found["python PyFoam"][1]  # required: the runner parses its logs with it


def test_damaged_fvoption_fails_with_its_fix(doctor, tmp_path):
    code, found = doctor(FOAMCOUPLE_CACHE=str(_cache_copy(tmp_path, library.FVOPTION)))
    assert code == 2
    assert found["fvOption library"][0] == "ok"  # its stamp is current: presence alone would pass it
    mark, detail = found["fvOption library works"]
    assert mark == "FAILED" and "OpenFOAM with it loaded failed" in detail and detail.endswith(FORCE + " (its stamp "
                                                                                          "is current, but it does not work)")
    assert found["particleSimpleFoam solver works"][0] == "ok"
    assert found["ParaView reads a case"][0] == "ok"  # the test case's mesh is there


def test_damaged_solver_fails_with_its_fix(doctor, tmp_path):
    code, found = doctor(FOAMCOUPLE_CACHE=str(_cache_copy(tmp_path, library.SOLVER)))
    assert code == 2
    assert found["particleSimpleFoam solver"][0] == "ok"
    mark, detail = found["particleSimpleFoam solver works"]
    assert mark == "FAILED" and FORCE in detail
    assert found["fvOption library works"][0] == "ok"


def test_empty_cache_says_build_and_still_checks_paraview(doctor, tmp_path):
    (tmp_path / "empty").mkdir()
    code, found = doctor(FOAMCOUPLE_CACHE=str(tmp_path / "empty"))
    assert code == 2
    assert found["fvOption library"] == ("MISSING", f"not built in {tmp_path / 'empty' / 'fvoption'}: {library.FIX}")
    assert found["fvOption library works"][0] == "--" and "simpleFoam alone ran" in found["fvOption library works"][1]
    assert found["particleSimpleFoam solver works"] == ("--", "not tried (the solver is not built)")
    assert found["ParaView reads a case"][0] == "ok"


def test_path_without_pvbatch_says_install_paraview(doctor, tmp_path):
    # PATH: every program of /usr/bin and /bin but pvbatch (OpenFOAM, dpkg-query, mpirun stay)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for directory in ("/usr/bin", "/bin"):
        for program in Path(directory).iterdir():
            if program.name != "pvbatch" and not (bin_dir / program.name).exists():
                (bin_dir / program.name).symlink_to(program)
    code, found = doctor(PATH=str(bin_dir))
    assert code == 2
    mark, detail = found["ParaView pvbatch"]
    assert mark == "MISSING" and "apt-get install paraview" in detail
    assert found["ParaView reads a case"] == ("--", "not tried (needs pvbatch)")
    assert found["fvOption library works"][0] == "ok"
