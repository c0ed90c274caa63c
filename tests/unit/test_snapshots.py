"""The particle series on the gas time axis (issue 15, item 8): one snapshot per time value, the particle time
kept as field data, and a later snapshot at an earlier one's time (one-way: one gas solution) replacing it."""

from __future__ import annotations

import json

import numpy as np
import pyvista

from foamcouple.snapshots import write_snapshot


def _series(directory):
    return [(e["name"], e["time"]) for e in json.loads((directory / "particles.vtp.series").read_text())["files"]]


def test_snapshot_keeps_particle_time_as_field_data(tmp_path):
    write_snapshot(tmp_path, 0, 143.0, np.zeros((3, 3)), {"speed": np.ones(3)}, {"particle_time": 1.7})
    cloud = pyvista.read(tmp_path / "particles_0000.vtp")
    assert float(cloud.field_data["particle_time"][0]) == 1.7
    assert _series(tmp_path) == [("particles_0000.vtp", 143.0)]


def test_later_snapshot_at_the_same_time_replaces_the_earlier(tmp_path):
    for index, time in enumerate((60.0, 60.0, 93.0)):
        write_snapshot(tmp_path, index, time, np.zeros((2, 3)), {"speed": np.zeros(2)})
    assert _series(tmp_path) == [("particles_0001.vtp", 60.0), ("particles_0002.vtp", 93.0)]
    assert sorted(p.name for p in tmp_path.glob("*.vtp")) == ["particles_0001.vtp", "particles_0002.vtp"]


def test_rewritten_index_moves_to_its_new_time(tmp_path):
    # a resumed run writes the snapshot of the interrupted iteration again, perhaps with another gas time
    write_snapshot(tmp_path, 0, 60.0, np.zeros((2, 3)), {"speed": np.zeros(2)})
    write_snapshot(tmp_path, 1, 90.0, np.zeros((2, 3)), {"speed": np.zeros(2)})
    write_snapshot(tmp_path, 1, 93.0, np.zeros((2, 3)), {"speed": np.zeros(2)})
    assert _series(tmp_path) == [("particles_0000.vtp", 60.0), ("particles_0001.vtp", 93.0)]


def test_a_hand_edited_series_cannot_make_the_run_remove_other_files(tmp_path):
    outside = tmp_path / "scene.toml"
    outside.write_text("kept")
    directory = tmp_path / "particles"
    directory.mkdir()
    (directory / "particles.vtp.series").write_text(json.dumps({"files": [{"name": "../scene.toml", "time": 60}]}))
    write_snapshot(directory, 0, 60.0, np.zeros((2, 3)), {"speed": np.zeros(2)})
    assert outside.read_text() == "kept"
    assert _series(directory) == [("particles_0000.vtp", 60.0)]
