"""MPI that pays or says why not (issue 33, item 4): a ``--np 2`` coupled run decomposes the case once (later outer
iterations take only the latest fields to the ranks), leaves no ``processor*`` behind and system/decomposeParDict as
setup wrote it, and says in one line that a mesh this small does not gain from MPI."""

from __future__ import annotations

import pytest

from foamcouple.foam.runner import NO_GAIN_CELLS_PER_RANK
from tests.conftest import foamcouple_cli

pytestmark = pytest.mark.openfoam

TINY = ("geometry.cells_radial=4", "geometry.cells_axial=8", "particles.parcels=200", "coupling.max_iterations=2",
        "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1", "coupling.averaging_time=0.2")


def test_np2_decomposes_once_cleans_up_and_hints_that_the_mesh_is_too_small(tmp_path):
    case = tmp_path / "riser"
    assert foamcouple_cli("setup", "riser", "-o", str(case), *TINY).returncode == 0
    set_up = (case / "system" / "decomposeParDict").read_text()
    proc = foamcouple_cli("run", str(case), "--np", "2")
    assert proc.returncode in (0, 3), proc.stderr[-2000:]
    log = (case / "log.foamcouple").read_text()
    assert log.count("decomposePar: the mesh and the latest fields to 2 ranks") == 1
    assert log.count("decomposePar -fields: the latest fields to 2 ranks") == 1  # the second outer iteration
    assert log.count("reconstructPar -latestTime") == 2
    assert not list(case.glob("processor*"))
    assert (case / "system" / "decomposeParDict").read_text() == set_up
    hints = [line for line in proc.stderr.splitlines() if "cells per rank" in line]
    assert hints == [f"foamcouple: warning: run.np = 2 gives 16 cells per rank: at {NO_GAIN_CELLS_PER_RANK} cells "
                     "per rank and fewer the gas solve was measured slower in parallel than on one rank (MPI, "
                     "decomposePar and reconstructPar cost more than they save): use --np 1"]
