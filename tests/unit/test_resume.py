"""Resume is right or refuses (issue 11): checkpoint validation, the journal, the lock, --restart, and the
pressure read by the rows' times. Every corrupt or foreign state is one FoamcoupleError naming the file."""

import numpy as np
import pytest

from foamcouple.backends.numba.move import N_COUNTERS

from foamcouple import resume
from foamcouple.case import Case
from foamcouple.coupling.checkpoint import Checkpoint
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.summary import patch_average_pressure
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

N_CELLS = 6


def _case(tmp_path):
    case = tmp_path / "case"
    for name in ("0", "143"):
        (case / name).mkdir(parents=True)
    out = case / "postProcessing" / "foamcouple"
    out.mkdir(parents=True)
    return case, out


def _arrays(parcels=3):
    arrays = {name: np.zeros((parcels, 3)) for name in Tracker.state_names() if name.startswith("cloud_")}
    arrays |= {"cloud_cell": np.arange(parcels, dtype=np.int32), "cloud_ident": np.arange(parcels),
               "cloud_weight": np.ones(parcels), "counters": np.zeros(N_COUNTERS), "scalars": np.zeros(6),
               "force": np.zeros((N_CELLS, 3)), "sp": np.zeros(N_CELLS), "mean_slip": np.zeros((N_CELLS, 3)),
               "volume_fraction": np.zeros(N_CELLS)}
    for name in ("cloud_diameter", "cloud_density", "cloud_eddy_age", "cloud_eddy_lifetime"):
        arrays[name] = np.ones(parcels)
    return arrays


def _meta(**changes):
    meta = {"iteration": 1, "gas_time": "143", "gas_only_dp": 12.9, "wall_time": 1.0, "converged": False,
            "history": [], "failed": {}, "budget": None, "fingerprint": resume.scene_fingerprint(Scene()),
            "n_counters": N_COUNTERS}
    return meta | changes


def _read(case, out):
    return Case(case).read_checkpoint(fingerprint=resume.scene_fingerprint(Scene()),
                                      n_cells=N_CELLS, array_names=set(Tracker.state_names()) | {"force", "sp"})


def test_a_valid_checkpoint_round_trips(tmp_path):
    case, out = _case(tmp_path)
    Case(case).write_checkpoint(_meta(), _arrays())
    meta, arrays = _read(case, out)
    assert meta["gas_time"] == "143" and arrays["cloud_cell"].tolist() == [0, 1, 2]


@pytest.mark.parametrize("meta, arrays, says", [
    (_meta(gas_time="-1"), _arrays(), "gas_time"),
    (_meta(gas_time="999"), _arrays(), "gas_time"),
    (_meta(iteration="1"), _arrays(), "iteration"),
    (_meta(fingerprint="0" * 64), _arrays(), "another scene"),
    (_meta(), _arrays() | {"cloud_cell": np.array([0, 1, 100_000_000], dtype=np.int32)}, "cell ids"),
    (_meta(), _arrays() | {"force": np.full((N_CELLS, 3), np.nan)}, "NaN"),
    (_meta(), _arrays() | {"cloud_weight": np.ones(2)}, "lengths"),
    (_meta(), _arrays() | {"sp": np.zeros(N_CELLS + 1)}, "source arrays"),
    (_meta(), _arrays() | {"surprise": np.zeros(1)}, "unknown arrays"),
    ({key: value for key, value in _meta().items() if key != "n_counters"}, _arrays(), "meta 'n_counters'"),
    (_meta(n_counters=N_COUNTERS + 1), _arrays(), "the counters do not fit the tracker"),
])
def test_a_corrupt_or_foreign_checkpoint_is_one_line_naming_restart(tmp_path, meta, arrays, says):
    case, out = _case(tmp_path)
    Case(case).write_checkpoint(meta, arrays)
    with pytest.raises(FoamcoupleError, match=says) as error:
        _read(case, out)
    assert "\n" not in str(error.value) and "--restart" in str(error.value)


def test_a_checkpoint_is_checked_against_its_own_counts_without_loading_a_kernel(tmp_path):
    """Item 3 of issue 31: reading a checkpoint takes the counters' count from its meta data, so a checkpoint check
    (and status) imports no kernel."""
    import subprocess
    import sys

    case, out = _case(tmp_path)
    Case(case).write_checkpoint(_meta(), _arrays())
    code = ("import sys; from foamcouple.case import Case; from foamcouple.resume import scene_fingerprint; "
            "from foamcouple.scene import Scene; "
            f"names = {sorted(set(Tracker.state_names()) | {'force', 'sp'})!r}; "
            f"assert Case({str(case)!r}).read_checkpoint(fingerprint=scene_fingerprint(Scene()), n_cells={N_CELLS}, "
            "array_names=set(names)) is not None; "
            "import foamcouple.status; "
            "assert not [m for m in sys.modules if m.startswith(('foamcouple.backends', 'numba'))], 'loaded a kernel'")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_a_checkpoint_whose_counters_are_not_the_trackers_is_refused(tmp_path):
    """Its own counts agree (the case's check passes), the tracker counts otherwise: the coupled run refuses it."""
    case, out = _case(tmp_path)
    scene = Scene()
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    arrays = _arrays() | {"force": np.zeros((mesh.n_cells, 3)), "sp": np.zeros(mesh.n_cells),
                          "mean_slip": np.zeros((mesh.n_cells, 3)), "volume_fraction": np.zeros(mesh.n_cells),
                          "counters": np.zeros(N_COUNTERS + 1)}
    Case(case).write_checkpoint(_meta(n_counters=N_COUNTERS + 1), arrays)
    with pytest.raises(FoamcoupleError, match="checkpoint.npz: the counters do not fit the tracker: .*--restart"):
        Checkpoint(scene, Case(case), mesh).load()


@pytest.mark.parametrize("content", [b"", b"garbage", b"PK\x03\x04truncated"])
def test_a_truncated_or_garbage_checkpoint_is_one_line(tmp_path, content):
    case, out = _case(tmp_path)
    (out / "checkpoint.npz").write_bytes(content)
    with pytest.raises(FoamcoupleError, match="not a readable checkpoint"):
        _read(case, out)


def test_time_directories_of_an_interrupted_iteration_go_others_are_refused(tmp_path):
    case, out = _case(tmp_path)
    (case / "200").mkdir()
    with pytest.raises(FoamcoupleError, match="200"):  # no journal: not ours (e.g. simpleFoam run by hand)
        resume.clean_interrupted(Case(case), "143")
    assert (case / "200").is_dir()
    Case(case).begin_iteration(1, "143")
    resume.clean_interrupted(Case(case), "143")
    assert not (case / "200").exists() and (case / "143").is_dir() and (case / "0").is_dir()
    assert not Case(case).journal_file.exists()


def test_coupled_results_without_a_checkpoint_are_refused(tmp_path):
    case, _ = _case(tmp_path)
    (case / "143" / "alpha.particles").write_text("")
    with pytest.raises(FoamcoupleError, match="no checkpoint"):
        resume.refuse_orphan_results(Case(case))


def test_restart_moves_results_aside_and_deletes_nothing(tmp_path):
    case, out = _case(tmp_path)
    (out / "checkpoint.npz").write_bytes(b"x")
    (case / "143" / "U").write_text("kept")
    aside = resume.restart(Case(case))
    assert (aside / "143" / "U").read_text() == "kept"
    assert (aside / "postProcessing" / "foamcouple" / "checkpoint.npz").is_file()
    assert (case / "0").is_dir() and not (case / "143").exists()


def test_pressure_comes_from_the_newest_row_not_the_newest_file(tmp_path):
    # after a kill inside simpleFoam OpenFOAM keeps the old file beside the new one
    (tmp_path / "0").mkdir()
    (tmp_path / "286").mkdir()
    function = tmp_path / "postProcessing" / "inletPressure"
    (function / "0").mkdir(parents=True)
    (function / "143").mkdir()
    (function / "143" / "surfaceFieldValue.dat").write_text("# Time areaAverage(p)\n150 1.0\n286 2.0\n")
    (function / "0" / "surfaceFieldValue_0.dat").write_text("# Time areaAverage(p)\n1 9.0\n143 8.0\n")
    assert patch_average_pressure(Case(tmp_path), "inletPressure") == 2.0


def test_rows_past_the_latest_time_directory_are_an_interrupted_solve(tmp_path):
    (tmp_path / "0").mkdir()
    (tmp_path / "143").mkdir()
    function = tmp_path / "postProcessing" / "inletPressure" / "0"
    function.mkdir(parents=True)
    (function / "surfaceFieldValue.dat").write_text("1 9.0\n143 8.0\n144 7.0\n400 6.0\n")
    assert patch_average_pressure(Case(tmp_path), "inletPressure") == 8.0
