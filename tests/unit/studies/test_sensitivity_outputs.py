"""``sensitivity --outputs`` is checked before the first run (issue 32: a typo was found only after all the
runs, 66 of 192 had run after a minute): each name must be a number the scene's kind of summary.json may hold,
:data:`foamcouple.studies.sensitivity.SUMMARY_NUMBERS`. That table is held here against the README's summary.json
table (which tests/smoke/test_summary_keys.py holds against real runs' summaries)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from foamcouple.post.profiles import WALL_CORE_HEIGHTS
from foamcouple.studies.sensitivity import SUMMARY_NUMBERS, check_outputs, summary_kind
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import load_scene

README = Path(__file__).resolve().parents[3] / "README.md"
#: README rows that are lists of numbers, not a number (their unit column does not say so)
LISTS = {"alpha_mean_axial", "alpha_mean_axial_se"}


def readme_numbers() -> dict[str, set[str]]:
    """kind -> the README's top-level keys of that kind of summary whose unit is not text, bool or a list;
    ``alpha_wall_over_core.<z>`` as the study's flat figures ``alpha_wall_over_core_<z>``."""
    text = README.read_text().split("### summary.json", 1)[1]
    found: dict[str, set[str]] = {kind: set() for kind in SUMMARY_NUMBERS}
    for line in text.splitlines():
        if not line.startswith("| `"):
            if any(found.values()) and not line.startswith("|"):
                break
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        key, unit, where = cells[0].strip("`"), cells[1], cells[2].split("(")[0]
        if key == "alpha_wall_over_core.<z>":
            names = {f"alpha_wall_over_core_{h:g}" for h in WALL_CORE_HEIGHTS}
        elif "." in key or key in LISTS or unit in ("text", "bool") or unit.startswith(("text", "[")):
            continue
        else:
            names = {key}
        for kind in found:
            if re.search(rf"\b{kind}\b", where):
                found[kind] |= names
    return found


def test_the_outputs_are_the_readme_numbers():
    assert {kind: set(names) for kind, names in SUMMARY_NUMBERS.items()} == readme_numbers()


@pytest.mark.parametrize("scene, overrides, kind", [("box", [], "box"), ("riser", [], "riser"),
                                                    ("riser", ["coupling.mode=off"], "gas"), ("pipe", [], "gas"),
                                                    ("tsuji-eta1", [], "riser")])
def test_each_scene_writes_its_kind_of_summary(scene, overrides, kind):
    assert summary_kind(load_scene(scene, overrides)) == kind


@pytest.mark.parametrize("names, words", [(["typo"], ["--outputs 'typo'", "a box summary.json has no such number",
                                                      "collision_rate_measured"]),
                                          ([], ["--outputs: give comma-separated"]),
                                          (["parcels", "parcels"], ["--outputs: parcels named twice"]),
                                          (["dp_total_Pa"], ["--outputs 'dp_total_Pa'"])])
def test_a_box_refuses_outputs_it_has_not(names, words):
    with pytest.raises(FoamcoupleError) as refused:
        check_outputs(names, load_scene("box"))
    assert all(w in str(refused.value) for w in words), refused.value


def test_defaults_and_valid_outputs_pass():
    assert check_outputs(None, load_scene("box")) == ["collision_rate_measured"]
    assert check_outputs(["alpha_wall_over_core_4", "dp_total_Pa"], load_scene("riser")) == ["alpha_wall_over_core_4",
                                                                                          "dp_total_Pa"]
