"""Extreme ``particles.dt`` in the box (issue 11): ``particles.dt=1e300`` finished silently with no collisions.

The rules (``foamcouple/scenes/box.py`` ``Box.check``, ``foamcouple/box.py``):

* the box runs whole steps, round(box.end_time / particles.dt) of them: ``particles.dt`` must be at most
  ``box.end_time`` (before, dt = 1e300 ran ONE step of 1e300 s, dt = 1 ran 1 s for an end time of 0.2 s) and
  give at most ``MAX_STEPS`` steps (dt = 1e-300 never ended; end/dt may even be inf);
* the collision stage sub-cycles a step so that each cell's acceptance bound stays below
  ``collisions.max_probability``, at most ``MAX_SUB_CYCLES`` times a step: a larger nu0 dt is refused by
  ``setup`` (issue 32: the scene's check, nu0 at the scene's temperatures; it was the run's), and the kernel no
  longer turns a sub-cycle count beyond int64 into "no sub-cycle at all" (it did:
  ``particles.diameter=1e-30`` printed "no collisions (2.71e+31 parcel collisions expected)");
* one step's flight must stay within what a float position resolves (2**52 box lengths): ``setup`` refuses it
  from the scene's temperatures, the run from the drawn cloud's;
* a large nu0 dt within the cap is a correct result (the box is homogeneous, the sub-cycles are exact).

Each refusal is one line ``foamcouple: ...`` (exit code 2) naming the key and the fix, and writes nothing.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import tomli_w

from foamcouple.collider import MAX_SUB_CYCLES, collide
from foamcouple.box import _initial_cloud, simulate_box
from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.manifest import MANIFEST
from foamcouple.mesh import PeriodicBoxMesh
from foamcouple.physics import kinetic
from foamcouple.scene import MAX_BOX_ROWS, MAX_STEPS, load_scene, parse_override

SMALL = ("particles.parcels=2000", "box.cells=4")  # 31 parcels per cell


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foamcouple: "), err
    return lines[0]


@pytest.mark.parametrize(
    "overrides, words",
    [
        (["particles.dt=1e300"], ["particles.dt = 1e+300", "box.end_time = 0.2", "particles.dt <= 0.2"]),
        (["particles.dt=0.3"], ["particles.dt = 0.3", "box.end_time", "particles.dt <= 0.2"]),
        (["particles.dt=1e-300"], ["particles.dt = 1e-300", f"at most {MAX_STEPS:g}", "raise particles.dt"]),
        (["particles.dt=1e-12"], ["particles.dt = 1e-12", "2e+11 steps", "raise particles.dt to >= 2e-09"]),
        # end/dt = inf in float (int(round(inf)) raised OverflowError)
        (["box.end_time=1e300", "particles.dt=1e-300"], ["particles.dt = 1e-300", "inf steps", "raise particles.dt"]),
        (["particles.dt=1e-7", "box.output_interval=1"],
         ["box.output_interval = 1", f"at most {MAX_BOX_ROWS:g}", "raise box.output_interval to >= 2"]),
    ],
    ids=["1e300", "longer-than-end", "1e-300", "1e-12", "inf-steps", "rows"],
)
def test_setup_refuses_a_box_time_step_in_one_line(tmp_path, capsys, overrides, words):
    out = tmp_path / "box"
    assert main(["setup", "box", "-o", str(out), *overrides]) == 2
    line = _one_line(capsys)
    assert all(w in line for w in words), line
    assert not out.exists()


def test_run_refuses_a_case_whose_scene_was_edited_to_dt_1e300(tmp_path, capsys):
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), *SMALL]) == 0
    scene = case / "scene.toml"
    scene.write_text(scene.read_text().replace("dt = 0.001", "dt = 1e300"))
    assert "dt = 1e300" in scene.read_text()
    capsys.readouterr()
    assert main(["run", str(case)]) == 2
    line = _one_line(capsys)
    assert "particles.dt = 1e+300" in line and "box.end_time" in line
    assert sorted(p.name for p in case.iterdir()) == [MANIFEST, "scene.toml"]  # nothing written


@pytest.mark.parametrize(
    "overrides, words",
    [
        # one step of 1e300 s passes the step rules; its flight does not fit a float position (checked first)
        (["box.end_time=1e300", "particles.dt=1e300"], ["particles.dt = 1e+300", "2**52 box lengths",
                                                        "lower particles.dt"]),
        (["box.end_time=1e300", "particles.dt=1e300", "collisions.scheme=off"], ["particles.dt = 1e+300", "2**52"]),
        # nu0 dt = 3.3e5 > 0.5 * 1e5 sub-cycles
        (["box.end_time=1e4", "particles.dt=1e4"], ["particles.dt = 10000", "nu0 dt = 3.3",
                                                    f"{MAX_SUB_CYCLES} sub-cycles", "nu0 dt = 0.1 is particles.dt = 0.003"]),
        # nu0 dt = 1.4e25: the kernel's int(ceil(2.7e25)) sub-cycles once overflowed into no collision at all
        (["particles.diameter=1e-30"], ["particles.dt = 0.001", "nu0 dt = 1.", "e+25 collision times", "lower particles.dt"]),
        # d^3 underflows: 6 alpha/(pi d^3) was a ZeroDivisionError traceback
        (["particles.diameter=1e-300"], ["particles.diameter = 1e-300", "number density", "raise particles.diameter"]),
        (["particles.diameter=1e-100"], ["particles.diameter = 1e-100", "raise particles.diameter"]),
    ],
    ids=["flight", "flight-no-collisions", "sub-cycles", "sub-cycles-int64", "d3-underflow", "n2-overflow"],
)
def test_setup_refuses_what_the_box_cannot_resolve_in_one_line(tmp_path, capsys, overrides, words):
    """Refused by the scene's check (issue 32: these passed setup and were refused only by run); a case whose
    scene.toml was edited to them is refused by ``run --dry-run`` and ``run`` alike, before anything is written."""
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), *SMALL, *overrides]) == 2
    line = _one_line(capsys)
    assert all(w in line for w in words), line
    assert not case.exists()
    assert main(["setup", "box", "-o", str(case), *SMALL]) == 0
    edited = load_scene("box", SMALL).to_dict()
    for override in overrides:
        dotted, value = parse_override(override)
        section, key = dotted.split(".")
        edited[section][key] = value
    (case / "scene.toml").write_text(tomli_w.dumps(edited))
    for verb in (["run", "--dry-run"], ["run"]):
        capsys.readouterr()
        assert main([*verb, str(case)]) == 2
        assert _one_line(capsys) == line
    assert sorted(p.name for p in case.iterdir()) == [MANIFEST, "scene.toml"]  # nothing written


def test_one_step_as_long_as_the_run_is_a_correct_sub_cycled_result(tmp_path, capsys):
    """dt = end_time = 1 s: nu0 dt ~ 34 collision times in one step, sub-cycled; the elastic box's rate is
    kinetic theory's within the test's tolerance, and the summary says 1 step of 1 s."""
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), *SMALL, "box.end_time=1", "particles.dt=1"]) == 0
    assert main(["run", str(case)]) == 0
    out = capsys.readouterr().out
    summary = json.loads((case / "postProcessing" / "foamcouple" / "summary.json").read_text())
    assert summary["steps"] == 1 and summary["end_time"] == 1.0 and summary["nu_dt"] > 20
    assert summary["mean_sub_cycles"] > 20 and summary["counters"]["invalid_probabilities"] == 0
    assert abs(summary["collision_rate_ratio"] - 1.0) < summary["collision_rate_tolerance"], summary
    assert "Z measured/theory" in out and "nan" not in out


def test_a_tiny_but_runnable_step_says_how_many_collisions_were_expected(tmp_path, capsys):
    """dt = end_time = 1e-9 s: one honest step; "no collisions (... expected in 1e-09 s)", not garbage."""
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), *SMALL, "box.end_time=1e-9", "particles.dt=1e-9"]) == 0
    assert main(["run", str(case)]) == 0
    out = capsys.readouterr().out
    assert "no collisions (" in out and "expected in 1e-09 s)" in out and "nan" not in out


def test_an_underflowing_collision_rate_is_not_called_a_cold_box(tmp_path, capsys):
    case = tmp_path / "box"
    assert main(["setup", "box", "-o", str(case), *SMALL, "box.volume_fraction=1e-300", "box.end_time=0.01"]) == 0
    assert main(["run", str(case)]) == 0
    out = capsys.readouterr().out
    assert "no collisions (the collision rate underflows" in out and "cold box" not in out


def test_riser_particle_steps_are_bounded_too(tmp_path, capsys):
    out = tmp_path / "riser"
    assert main(["setup", "riser", "-o", str(out), "particles.dt=1e-300"]) == 2
    line = _one_line(capsys)
    assert "particles.dt = 1e-300" in line and "per outer iteration" in line
    assert not out.exists()


def test_the_kernel_refuses_a_sub_cycle_count_beyond_int64():
    """collide() with nu dt ~ 1e25: the cells need ~1e26 sub-cycles; before, int(ceil(..)) wrapped to a
    negative count, no sub-cycle ran and the step returned no collisions and no error."""
    scene = load_scene("box").replace(**{"particles.parcels": 2000, "box.cells": 4})
    mesh = PeriodicBoxMesh(scene.box.length, scene.box.cells)
    n = kinetic.number_density(scene.box.volume_fraction, scene.particles.diameter)
    cloud = _initial_cloud(scene, mesh, n * scene.box.length**3 / 2000, np.random.default_rng(1))
    velocity = cloud.velocity.copy()
    with pytest.raises(FoamcoupleError, match=r"64 cell\(s\) need up to [\d.]+e\+2\d sub-cycles .*lower particles\.dt"):
        collide("babovsky_pairs", cloud.velocity, cloud.omega, cloud.diameter, cloud.density, cloud.weight,
                cloud.cell_start, mesh.ring_volumes(), 1e24, restitution=1.0, friction=0.0)
    assert np.array_equal(cloud.velocity, velocity)  # every cell refused, none half-collided


def test_simulate_box_runs_a_heavily_sub_cycled_step_and_refuses_beyond_the_cap():
    """The pre-check's boundary is nu0 dt / max_probability = MAX_SUB_CYCLES, nu0 at the scene's temperature
    (the scene's check, since issue 32: setup refuses it): 1/20 of it runs (thousands of sub-cycles, the rate
    still kinetic theory's), 1.01 times it is refused before any step."""
    base = load_scene("box").replace(**{"particles.parcels": 200, "box.cells": 1, "box.end_time": 1.0,
                                        "particles.dt": 1.0})
    b = base.box
    nu0 = kinetic.collision_frequency(kinetic.number_density(b.volume_fraction, base.particles.diameter),
                                      base.particles.diameter, (b.Txx + b.Tyy + b.Tzz) / 3.0)
    limit = MAX_SUB_CYCLES * base.collisions.max_probability / nu0
    with pytest.raises(FoamcoupleError, match="sub-cycles of collisions.max_probability"):
        simulate_box(base.replace(**{"particles.dt": 1.01 * limit, "box.end_time": 1.01 * limit}))
    ok = simulate_box(base.replace(**{"particles.dt": 0.05 * limit, "box.end_time": 0.05 * limit})).summary
    assert ok["steps"] == 1 and ok["mean_sub_cycles"] > 1000 and ok["counters"]["invalid_probabilities"] == 0
    assert abs(ok["collision_rate_ratio"] - 1.0) < ok["collision_rate_tolerance"], ok
