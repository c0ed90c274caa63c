"""Regression tests for what tests/smoke/test_fuzz_run_files.py found (issue 11): damaged result files that
ended in a traceback or wrote half of post's output. Synthetic files, no OpenFOAM: each is one FoamcoupleError
naming the file and the way out, and a refused post writes nothing."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from foamcouple.backends.numba.move import N_COUNTERS

from foamcouple import resume
from foamcouple.case import Case
from foamcouple.case.reading import read_npz
from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.post import inputs
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker
from tests.unit.test_resume import _case

N_CELLS = 6


def _npz(**arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _central_directory_byte(raw: bytes, offset: int, value: int) -> bytes:
    """Flip one field of the zip central directory: +8 flags (bit 0: encrypted), +10 compression method."""
    data = bytearray(raw)
    data[raw.index(b"PK\x01\x02") + offset] = value
    return bytes(data)


@pytest.mark.parametrize("content, cause", [
    (b"", "EOFError"),
    (b"garbage", "pickled"),
    (_npz(a=np.zeros(3))[:40], "BadZipFile"),
    (_central_directory_byte(_npz(a=np.zeros(3)), 10, 99), "NotImplementedError"),  # was a traceback
    (_central_directory_byte(_npz(a=np.zeros(3)), 8, 1), "RuntimeError"),  # "encrypted": was a traceback
    (_npz(a=np.array([None, 1], dtype=object)), "allow_pickle"),
])  # fmt: skip
def test_read_npz_turns_every_damaged_archive_into_a_value_error(tmp_path, content, cause):
    path = tmp_path / "x.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=cause):
        read_npz(path)


def test_read_npz_refuses_a_bare_npy_and_a_directory(tmp_path):
    np.save(tmp_path / "a.npy", np.zeros(3))
    with pytest.raises(ValueError, match="not an npz archive"):
        read_npz(tmp_path / "a.npy")
    (tmp_path / "d.npz").mkdir()
    with pytest.raises(ValueError, match="IsADirectoryError"):
        read_npz(tmp_path / "d.npz")


# --- the checkpoint: what coupling.py and Tracker.restore use beyond the first validation ------------------------

def _arrays(parcels=3):
    arrays = {name: np.zeros((parcels, 3)) for name in Tracker.state_names() if name.startswith("cloud_")}
    arrays |= {"cloud_cell": np.arange(parcels, dtype=np.int32), "cloud_ident": np.arange(parcels),
               "counters": np.zeros(N_COUNTERS), "scalars": np.array([1.0, 3, 10, 0.5, 0.2, 3]),
               "force": np.zeros((N_CELLS, 3)), "sp": np.zeros(N_CELLS), "mean_slip": np.zeros((N_CELLS, 3)),
               "volume_fraction": np.zeros(N_CELLS),
               "previous_U": np.zeros((N_CELLS, 2)), "previous_alpha": np.zeros(N_CELLS),
               "previous_alpha_rows": np.zeros(2)}
    for name in ("cloud_weight", "cloud_diameter", "cloud_density", "cloud_eddy_age", "cloud_eddy_lifetime"):
        arrays[name] = np.ones(parcels)
    return arrays


def _meta(**changes):
    meta = {"iteration": 1, "gas_time": "143", "gas_only_dp": 12.9, "wall_time": 1.0, "converged": False,
            "history": [{"iteration": 0}], "failed": {"alpha": "only one outer iteration, need 2"}, "budget": None,
            "fingerprint": resume.scene_fingerprint(Scene()), "n_counters": N_COUNTERS}
    return meta | changes


def _read(case, out):
    return Case(case).read_checkpoint(fingerprint=resume.scene_fingerprint(Scene()),
                                      n_cells=N_CELLS, array_names=set(Tracker.state_names()) | {"force", "sp"}, n_rows=2)


def test_the_checkpoint_of_a_real_layout_is_accepted(tmp_path):
    case, out = _case(tmp_path)
    Case(case).write_checkpoint(_meta(), _arrays())
    meta, arrays = _read(case, out)
    assert meta["failed"] and arrays["previous_U"].shape == (N_CELLS, 2)


def _without(key):
    meta = _meta()
    meta.pop(key)
    return meta


@pytest.mark.parametrize("meta, arrays, says", [
    (_without("budget"), _arrays(), "meta 'budget'"),  # was KeyError in CoupledRun._load_checkpoint
    (_without("gas_only_dp"), _arrays(), "meta 'gas_only_dp'"),  # idem
    (_meta(budget=[1]), _arrays(), "meta 'budget'"),  # was TypeError: 'list' object is not a mapping
    (_meta(failed={"nosuch": "x"}), _arrays(), "unknown convergence tests"),  # was KeyError in Verdict.advice
    (_meta(history=["x"]), _arrays(), "history"),  # csv.DictWriter of a str row
    (_meta(wall_time=float("inf")), _arrays(), "wall_time"),
    (_meta(), _arrays() | {"cloud_position": np.zeros(3)}, "shape"),  # was a broadcast ValueError in restore
    (_meta(), _arrays() | {"cloud_weight": np.zeros((3, 3))}, "shape"),
    (_meta(), _arrays() | {"cloud_cell": np.array([0.0, 1.0, 2.0])}, "not integer"),
    (_meta(), _arrays() | {"cloud_position": np.zeros((3, 3), dtype=bool)}, "not floating point"),
    (_meta(), _arrays() | {"cloud_diameter": np.array([1.0, 0.0, 1.0])}, "<= 0"),
    (_meta(), _arrays() | {"counters": np.zeros(4)}, "counters"),
    (_meta(), _arrays() | {"scalars": np.array([1.0, 3, 10, 0.5, 0.2, 1e30])}, "out of range"),  # OverflowError
    (_meta(), _arrays() | {"previous_alpha": np.zeros(N_CELLS + 1)}, "previous_alpha"),  # read out of bounds
    (_meta(), _arrays() | {"previous_alpha_rows": np.zeros(5)}, "previous_alpha_rows"),
    (_meta(), _arrays() | {"previous_surprise": np.zeros(1)}, "unknown arrays"),
])  # fmt: skip
def test_a_checkpoint_the_run_cannot_use_is_one_line(tmp_path, meta, arrays, says):
    case, out = _case(tmp_path)
    Case(case).write_checkpoint(meta, arrays)
    with pytest.raises(FoamcoupleError, match=says) as error:
        _read(case, out)
    assert "\n" not in str(error.value) and "--restart" in str(error.value) and "checkpoint.npz" in str(error.value)


@pytest.mark.parametrize("meta_text", ["[" * 5000, "1" * 5000, "{"])  # RecursionError was a traceback
def test_a_checkpoint_whose_meta_is_not_json_is_one_line(tmp_path, meta_text):
    case, out = _case(tmp_path)
    (out / "checkpoint.npz").write_bytes(_npz(meta=np.array(meta_text), **_arrays()))
    with pytest.raises(FoamcoupleError, match="not a readable checkpoint"):
        _read(case, out)


# --- post's readers ------------------------------------------------------------------------------------------

def test_statistics_missing_on_a_finished_run_names_restart(tmp_path):
    out = tmp_path / "postProcessing" / "foamcouple"
    out.mkdir(parents=True)
    with pytest.raises(FoamcoupleError, match=r"statistics.npz: missing: .*'foamcouple run --restart ") as error:
        inputs.read_statistics(Case(tmp_path), N_CELLS)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("arrays, says", [
    ({"alpha": np.zeros(N_CELLS)}, "no array 'alpha_batches'"),
    ({"alpha": np.zeros(N_CELLS + 1), "alpha_batches": np.zeros((8, N_CELLS))}, "expected floats of shape"),
    ({"alpha": np.full(N_CELLS, np.nan), "alpha_batches": np.zeros((8, N_CELLS))}, "NaN"),
    ({"alpha": np.full(N_CELLS, -1.0), "alpha_batches": np.zeros((8, N_CELLS))}, "outside"),
    ({"alpha": np.zeros(N_CELLS), "alpha_batches": np.zeros((0, N_CELLS))}, "no batch"),
    ({"alpha": np.full(N_CELLS, "x"), "alpha_batches": np.zeros((8, N_CELLS))}, "expected floats"),
])  # fmt: skip
def test_statistics_of_the_wrong_shape_or_range_are_one_line(tmp_path, arrays, says):
    out = tmp_path / "postProcessing" / "foamcouple"
    out.mkdir(parents=True)
    (out / "statistics.npz").write_bytes(_npz(**arrays))
    with pytest.raises(FoamcoupleError, match=says):
        inputs.read_statistics(Case(tmp_path), N_CELLS)


@pytest.mark.parametrize("series, says", [
    ({"files": [{"name": "../../../../scene.toml", "time": 0}]}, "not a .vtp file of its directory"),
    ({"files": [{"name": "/etc/passwd.vtp", "time": 0}]}, "not a .vtp file of its directory"),
    ({"files": [{"name": "particles_0009.vtp", "time": 0}]}, "missing"),
    ({"files": []}, "no 'files' list"),
    ([1, 2], "not an object"),
])  # fmt: skip
def test_a_series_naming_another_file_is_one_line(tmp_path, series, says):
    out = tmp_path / "postProcessing" / "foamcouple"
    (out / "particles").mkdir(parents=True)
    (out / "particles" / "particles.vtp.series").write_text(json.dumps(series))
    with pytest.raises(FoamcoupleError, match=says) as error:
        inputs.read_snapshot(Case(tmp_path))
    assert "post then draws no particle snapshot" in str(error.value)


def test_no_series_is_no_snapshot(tmp_path):
    assert inputs.read_snapshot(Case(tmp_path)) is None


@pytest.mark.parametrize("csv_text, says", [
    ("t,T,Txx,Tyy,Tzz,Trot\n0,1,1,1,1,\x00\n", "is not a number"),  # was ValueError: '\x00'
    ("t,T,Txx,Tyy,Tzz,Trot\n0,1,1\n", "missing (a short row)"),  # was TypeError: float(None)
    ("T,Txx,Tyy,Tzz,Trot\n1,1,1,1,0\n", "no column t"),  # was KeyError: 't'
    ("t,T,Txx,Tyy,Tzz,Trot\n", "no rows"),
    ("t,T,Txx,Tyy,Tzz,Trot\n0,inf,1,1,1,0\n", "nan or inf"),
])  # fmt: skip
def test_post_of_a_box_with_a_damaged_csv_is_one_line_and_writes_nothing(tmp_path, capsys, csv_text, says):
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case)]) == 0
    out = case / "postProcessing" / "foamcouple"
    out.mkdir(parents=True)
    (out / "box.csv").write_text(csv_text)
    (out / "summary.json").write_text("{}")
    capsys.readouterr()
    assert main(["post", str(case)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("foamcouple: ") and says in err[0] and "box.csv" in err[0], err
    assert f"'foamcouple run {case}' runs the box again" in err[0]
    assert sorted(p.name for p in out.iterdir()) == ["box.csv", "summary.json"]  # no box_temperature.png


def test_post_of_a_box_without_summary_writes_no_plot(tmp_path, capsys):
    # before, post drew box_temperature.png and only then found summary.json missing
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case)]) == 0
    out = case / "postProcessing" / "foamcouple"
    out.mkdir(parents=True)
    (out / "box.csv").write_text("t,T,Txx,Tyy,Tzz,Trot\n0,1,1,1,1,0\n")
    capsys.readouterr()
    assert main(["post", str(case)]) == 2
    assert "summary.json: missing" in capsys.readouterr().err
    assert not (out / "box_temperature.png").exists()


def test_a_result_path_that_is_a_directory_is_one_line(tmp_path, capsys):
    # an OSError while reading or writing a case's file (IsADirectoryError of os.replace) was a traceback
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), "particles.parcels=100", "box.cells=1", "box.end_time=0.002"]) == 0
    (case / "postProcessing" / "foamcouple" / "summary.json").mkdir(parents=True)
    capsys.readouterr()
    assert main(["run", str(case)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"foamcouple: {case / 'postProcessing' / 'foamcouple' / 'summary.json'}")
    assert "foamcouple run --restart" in err[0]
    assert not [p for p in (case / "postProcessing" / "foamcouple").iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("content", [b"[1]", b"{", b'{"files": [{"name": 5, "time": 0}]}', b"\xff"])
def test_a_resumed_run_meeting_a_damaged_series_is_one_line(tmp_path, content):
    # the run adds each outer iteration's snapshot to the series: a damaged one was a traceback
    from foamcouple.snapshots import write_snapshot

    (tmp_path / "particles.vtp.series").write_bytes(content)
    with pytest.raises(FoamcoupleError, match="particles.vtp.series: damaged .* --restart"):
        write_snapshot(tmp_path, 1, 0.5, np.zeros((2, 3)), {"speed": np.zeros(2)})
    assert (tmp_path / "particles.vtp.series").read_bytes() == content
