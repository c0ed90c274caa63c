"""Files and directories follow the umask (issue 11, shared machines): the case directory (once 0700 from
mkdtemp) and every file written atomically (once 0600 from mkstemp) get 0777/0666 & ~umask; Allrun and Allclean are
executable as far as the umask allows; rewriting a file keeps the mode it has.
"""

from __future__ import annotations

import os
import stat

import pytest

from foamcouple import atomic
from foamcouple.foam.case import SCRIPTS
from foamcouple.cli import main


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.fixture
def umask():
    old = os.umask(0o022)
    os.umask(old)

    def set_mask(mask):
        os.umask(mask)

    yield set_mask
    os.umask(old)


@pytest.mark.parametrize("mask", [0o002, 0o022, 0o077])
def test_case_follows_the_umask(tmp_path, capsys, umask, mask):
    umask(mask)
    assert atomic.current_umask() == mask
    case = tmp_path / "shared" / "case"
    assert main(["setup", "riser", "-o", str(case), "coupling.mode=off", "geometry.cells_axial=8"]) == 0
    dirs = [case, case.parent, *(p for p in case.rglob("*") if p.is_dir())]
    files = [p for p in case.rglob("*") if p.is_file() and p.name not in SCRIPTS]
    assert {_mode(p) for p in dirs} == {0o777 & ~mask}
    assert {_mode(p) for p in files} == {0o666 & ~mask}
    assert {_mode(case / script) for script in SCRIPTS} == {0o777 & ~mask}


def test_rewrite_keeps_the_files_mode(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "controlDict"
    atomic.write_text(path, "a")
    assert _mode(path) == 0o644
    path.chmod(0o640)
    atomic.write_text(path, "b")
    assert _mode(path) == 0o640 and path.read_text() == "b"
