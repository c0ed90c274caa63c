"""A box that cannot collide (one parcel, or a cold box) says "no collisions", not "Z measured/theory = nan";
summary.json has null for the ratio and its tolerance (issue 9, item 8)."""

import json

import pytest

from foamcouple.case import Case
from foamcouple.box import run_box
from foamcouple.errors import FoamcoupleWarning
from foamcouple.scene import load_scene


@pytest.mark.parametrize(("overrides", "why"), [
    ({"particles.parcels": 1, "box.cells": 1}, "one parcel"),
    ({"particles.parcels": 200, "box.Txx": 0.0, "box.Tyy": 0.0, "box.Tzz": 0.0, "collisions.restitution": 0.9},
     "cold box: T = 0"),
])  # fmt: skip
def test_box_without_collisions_says_so(tmp_path, capsys, overrides, why):
    scene = load_scene("box").replace(**{"box.end_time": 0.01, **overrides})
    result = run_box(scene, Case(tmp_path))
    out = capsys.readouterr().out
    assert f"no collisions ({why})" in out and "nan" not in out
    assert result.summary["collision_rate_ratio"] is None and result.summary["collision_rate_tolerance"] is None
    assert "haff_tau_ratio" not in result.summary
    summary = json.loads((tmp_path / "postProcessing" / "foamcouple" / "summary.json").read_text())
    assert summary["collision_rate_ratio"] is None


def test_nanbu_box_prints_the_bias_warning(tmp_path, capsys):
    scene = load_scene("box").replace(**{
        "collisions.scheme": "nanbu_babovsky", "collisions.g0": "CarnahanStarling", "box.volume_fraction": 0.3,
        "particles.parcels": 1280, "box.cells": 4, "box.end_time": 0.002,
    })  # fmt: skip
    with pytest.warns(FoamcoupleWarning) as caught:  # the CLI prints it as one line "foamcouple: warning: ..."
        run_box(scene, Case(tmp_path))
    err = " ".join(str(w.message) for w in caught)
    assert "collisions.scheme = 'nanbu_babovsky' undercounts" in err and "collisions.scheme=babovsky_pairs" in err
