"""The typed scene: built-in scenes, overrides, and bad keys/values named in one-line errors."""

import pytest

from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import builtin_scenes, load_scene, parse_override


def test_builtin_riser_is_the_seed_case():
    scene = load_scene("riser")
    assert (scene.geometry.length, scene.geometry.diameter, scene.gas.velocity) == (5.0, 0.28, 8.0)
    assert {"riser", "pipe"} <= set(builtin_scenes())


def test_pipe_is_periodic_gas_only():
    scene = load_scene("pipe")
    assert scene.scene.kind == "pipe" and scene.has_gas
    assert not scene.has_particles and not scene.has_particle_sources


def test_overrides_are_typed_and_applied():
    scene = load_scene("riser", ["coupling.mode=off", "geometry.cells_radial=10", "gas.velocity=6"])
    assert scene.coupling.mode == "off" and not scene.has_particles
    assert scene.geometry.cells_radial == 10 and scene.gas.velocity == 6.0


def test_parse_override_reads_toml_values():
    assert parse_override("gas.tolerance=1e-5") == ("gas.tolerance", 1e-5)
    assert parse_override("scene.name=my riser") == ("scene.name", "my riser")


@pytest.mark.parametrize(
    "override, named",
    [
        ("gas.velocty=8", "gas.velocty"),
        ("gass.velocity=8", "gass"),
        ("particles.diameter=-1e-3", "particles.diameter"),
        ("geometry.diameter=-0.28", "geometry.diameter"),
        ("gas.model=kOmega", "gas.model"),
        ("geometry.cells_radial=ten", "geometry.cells_radial"),
    ],
)
def test_bad_input_is_one_line_naming_the_key(override, named):
    with pytest.raises(FoamcoupleError) as info:
        load_scene("riser", [override])
    message = str(info.value)
    assert named in message and "\n" not in message


@pytest.mark.parametrize("override, hint", [
    ("gas.velocty=8", "did you mean 'gas.velocity'?"),  # the nearest of the section, as the whole key
    ("particles.parcles=3", "did you mean 'particles.parcels'?"),
    ("gas.parcels=3", "did you mean 'particles.parcels'?"),  # the same name in another section
    ("particles.zzzqqq=1", "valid: diameter, density, velocity"),
    ("parcels=3", "e.g. particles.parcels="),  # a key without its section
])
def test_unknown_key_suggests_the_nearest_whole_key(override, hint):
    with pytest.raises(FoamcoupleError) as info:
        load_scene("riser", [override])
    assert hint in str(info.value)


def test_bad_choice_lists_the_valid_ones():
    with pytest.raises(FoamcoupleError, match="kEpsilon, laminar, off"):
        load_scene("riser", ["gas.model=kOmega"])


def test_unknown_scene_name():
    with pytest.raises(FoamcoupleError, match="neither a built-in scene"):
        load_scene("no-such-scene")


def test_resolved_scene_round_trips_through_toml(tmp_path):
    scene = load_scene("pipe", ["gas.tolerance=1e-6"])
    (tmp_path / "scene.toml").write_text(scene.to_toml())
    assert Case(tmp_path).scene == scene


def test_directory_without_scene_is_not_a_case(tmp_path):
    with pytest.raises(FoamcoupleError, match="not a foamcouple case"):
        Case(tmp_path).scene


def test_particle_simple_foam_keys():
    scene = load_scene("riser", ["gas.solver=particleSimpleFoam", "gas.alpha_max=0.5", "gas.alpha_smoothing=0.01"])
    assert (scene.gas.solver, scene.gas.alpha_max, scene.gas.alpha_smoothing) == ("particleSimpleFoam", 0.5, 0.01)
    assert load_scene("riser").gas.solver == "simpleFoam"
    for bad in ("gas.alpha_max=1", "gas.alpha_max=0", "gas.alpha_smoothing=-1", "gas.solver=DPMFoam"):
        with pytest.raises(FoamcoupleError, match=bad.split("=")[0]):
            load_scene("riser", ["gas.solver=particleSimpleFoam", bad])


def test_particle_simple_foam_with_one_way_coupling_is_an_error():
    with pytest.raises(FoamcoupleError, match="needs coupling.mode = 'two-way'"):
        load_scene("riser", ["gas.solver=particleSimpleFoam", "coupling.mode=one-way"])
    assert load_scene("pipe", ["gas.solver=particleSimpleFoam"]).gas.solver == "particleSimpleFoam"  # alpha from 0/
