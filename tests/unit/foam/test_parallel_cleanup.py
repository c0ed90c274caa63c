"""A run with ``run.np`` > 1 removes ``processor*`` however it ends, and hints once when its mesh is too small for
MPI to gain (issue 33, item 4); a serial run leaves another run's ``processor*`` and says nothing."""

from __future__ import annotations

import warnings
from contextlib import nullcontext

import pytest

from foamcouple.case import Case
from foamcouple.errors import FoamcoupleWarning
from foamcouple.foam.runner import NO_GAIN_CELLS_PER_RANK, processors_removed
from foamcouple.scene import load_scene


def _decomposed(case):
    for rank in (0, 1):
        (case / f"processor{rank}" / "0").mkdir(parents=True)
        (case / f"processor{rank}" / "0" / "U").write_text("U")


@pytest.mark.parametrize("ending", [None, KeyboardInterrupt, RuntimeError])
def test_processor_dirs_go_when_the_run_ends_however_it_ends(tmp_path, ending):
    scene = load_scene("riser", ["run.np=2"])
    outside = tmp_path / "shared"
    outside.mkdir()
    (outside / "keep").write_text("not the case's")
    case = tmp_path / "case"
    case.mkdir()
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        with pytest.raises(ending) if ending else nullcontext():
            with processors_removed(Case(case), scene):
                _decomposed(case)
                (case / "processor9").symlink_to(outside)
                if ending:
                    raise ending
    assert sorted(case.iterdir()) == []
    assert (outside / "keep").read_text() == "not the case's"


def test_the_hint_names_the_cells_per_rank_and_a_large_mesh_gets_none(tmp_path):
    small = load_scene("riser", ["run.np=2"])  # 20 x 200 cells: the seed mesh
    large = load_scene("riser", ["run.np=2", "geometry.cells_radial=100", "geometry.cells_axial=1000"])
    with pytest.warns(FoamcoupleWarning, match=f"run.np = 2 gives 2000 cells per rank: at {NO_GAIN_CELLS_PER_RANK} "
                                               "cells per rank and fewer"):
        with processors_removed(Case(tmp_path), small):
            pass
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with processors_removed(Case(tmp_path), large):
            pass
        _decomposed(tmp_path)
        with processors_removed(Case(tmp_path), load_scene("riser", [])):
            pass
    assert (tmp_path / "processor0" / "0" / "U").is_file()
