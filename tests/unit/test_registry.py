"""The registries (``foamcouple/registry.py``; issue 12 item 1, issue 31 item 4): a scene key's choices are its
registry's names, ``pick`` returns the model or a one-line error naming the key and the valid names, the kernels'
codes come from the entries, and an ordered registry (the scene kinds') lists by order, then registration."""

import dataclasses

import pytest

from foamcouple.backends.numba import collide as collide_kernel
from foamcouple.backends.numba import move
from foamcouple.errors import FoamcoupleError
from foamcouple.physics.collision import COLLISION_SCHEMES
from foamcouple.physics.dispersion import DISPERSION_MODELS, LIFETIME_RULES, dispersion_code
from foamcouple.physics.drag import DRAG_LAWS, drag_model
from foamcouple.physics.g0 import CLOSURES
from foamcouple.physics.interpolation import GAS_INTERPOLATIONS
from foamcouple.registry import Registry
from foamcouple.scene import Collisions, Dispersion, Particles, Scene


@dataclasses.dataclass(frozen=True)
class ConstantDrag:
    """A toy law: C_d = 0.44 at every Re_p, f = 0.44 Re_p / 24."""

    name: str = "ConstantCd"
    code: int = 99

    @staticmethod
    def factor(re: float) -> float:
        return 0.44 * re / 24.0


@pytest.fixture
def toy_drag_law():
    law = DRAG_LAWS.register("ConstantCd", ConstantDrag())
    yield law
    DRAG_LAWS.unregister("ConstantCd")


def test_a_drag_law_added_through_the_registry_only_is_a_valid_scene_choice(toy_drag_law):
    scene = Scene().replace(**{"particles.drag": "ConstantCd"})  # scene validation accepts it
    assert scene.particles.drag == "ConstantCd"
    assert drag_model("ConstantCd") is toy_drag_law and DRAG_LAWS.pick("ConstantCd") is toy_drag_law
    assert drag_model(scene.particles.drag).factor(240.0) == pytest.approx(4.4)
    assert "ConstantCd" in DRAG_LAWS.names()


def test_the_toy_law_leaves_with_its_test():
    assert DRAG_LAWS.names() == ("SchillerNaumann", "Stokes", "WenYu", "DiFelice", "Gidaspow")
    with pytest.raises(FoamcoupleError, match="valid choices are SchillerNaumann, Stokes, WenYu, DiFelice, Gidaspow"):
        Scene().replace(**{"particles.drag": "ConstantCd"})


def test_unknown_name_is_a_one_line_error_naming_the_key_and_the_valid_names():
    with pytest.raises(FoamcoupleError) as error:
        drag_model("Ergun")
    assert str(error.value) == ("unknown drag law 'Ergun' (particles.drag): valid are SchillerNaumann, Stokes, WenYu, "
                                "DiFelice, Gidaspow")
    for registry, key in ((DISPERSION_MODELS, "dispersion.model"), (LIFETIME_RULES, "dispersion.lifetime"),
                          (CLOSURES, "collisions.g0"), (COLLISION_SCHEMES, "collisions.scheme"),
                          (GAS_INTERPOLATIONS, "particles.gas_interpolation")):
        with pytest.raises(FoamcoupleError) as error:
            registry.pick("nonsense")
        text = str(error.value)
        assert "\n" not in text and f"({key})" in text and text.endswith(", ".join(registry.names()))


def test_registering_a_name_or_a_code_twice_is_an_error():
    registry = Registry("toy model", "toy.key")
    registry.register("a", code=0)
    with pytest.raises(FoamcoupleError, match="already registered"):
        registry.register("a", code=1)
    with pytest.raises(FoamcoupleError, match="code 0 is taken"):
        registry.register("b", code=0)


def test_an_ordered_registry_lists_by_order_then_registration():
    # Arrange: the scene kinds' case, entries registered in another order than they are listed
    ordered = Registry("toy kind", "toy.kind", order=lambda entry: int(entry.doc))
    plain = Registry("toy kind", "toy.kind")

    # Act
    for name, order in (("late", 30), ("first", 10), ("also_late", 30), ("middle", 20)):
        ordered.register(name, doc=str(order))
        plain.register(name, doc=str(order))

    # Assert: ties keep their registration order; without an order a registry keeps the registration order
    assert ordered.names() == ("first", "middle", "late", "also_late") == tuple(ordered)
    assert plain.names() == ("late", "first", "also_late", "middle")


@pytest.mark.parametrize("cls, key, registry", [
    (Particles, "drag", DRAG_LAWS), (Dispersion, "model", DISPERSION_MODELS), (Dispersion, "lifetime", LIFETIME_RULES),
    (Collisions, "g0", CLOSURES), (Collisions, "scheme", COLLISION_SCHEMES),
    (Particles, "gas_interpolation", GAS_INTERPOLATIONS)])
def test_the_scene_takes_its_choices_from_the_registry(cls, key, registry):
    assert {f.name: f for f in dataclasses.fields(cls)}[key].metadata["choices"] is registry


def test_every_registered_drag_code_has_its_own_kernel_branch():
    assert sorted(move.DRAG_CODES) == sorted(DRAG_LAWS.codes().values())
    for name in DRAG_LAWS:
        law = DRAG_LAWS.pick(name)
        for re in (0.5, 45.6, 2000.0):
            assert move.drag_factor(law.code, re, 1.0) == law.factor(re)
            if law.voidage:
                assert move.drag_factor(law.code, re, 0.7) == law.factor(re, 0.7)
    assert move.drag_factor(99, 45.6, 1.0) != move.drag_factor(99, 45.6, 1.0)  # a code without a branch: NaN


def test_the_gas_interpolation_codes_come_from_the_registry():
    assert (move.INTERPOLATION_CELL, move.INTERPOLATION_CONSERVATIVE) == (
        GAS_INTERPOLATIONS.pick("cell").code, GAS_INTERPOLATIONS.pick("conservative").code)
    assert GAS_INTERPOLATIONS.names() == ("conservative", "cell")  # the default first, as the README lists them


def test_dispersion_and_collision_kernel_codes_come_from_the_registries():
    assert (move.DISPERSION_OFF, move.DISPERSION_FIXED, move.DISPERSION_EXPONENTIAL, move.DISPERSION_LANGEVIN) == (
        dispersion_code("off", "fixed"), dispersion_code("eddy", "fixed"), dispersion_code("eddy", "exponential"),
        dispersion_code("langevin", "fixed"))
    assert sorted(collide_kernel.KERNEL_CODES) == sorted(COLLISION_SCHEMES.codes().values())
    assert COLLISION_SCHEMES.pick("off").code is None  # "off" never reaches a kernel branch


def test_collision_scheme_off_runs_no_kernel(monkeypatch):
    import numpy as np

    from foamcouple import collider

    def no_kernel(*args):
        raise AssertionError("'off' reached the collision kernel")

    monkeypatch.setattr(collider, "collide_cells", no_kernel)
    v = np.ones((4, 3))
    counters = collider.collide("off", v, np.zeros((4, 3)), np.full(4, 1e-3), np.full(4, 1e3), np.ones(4),
                                np.array([0, 4]), np.ones(1), 1.0, restitution=1.0, friction=0.0)
    assert counters.steps == 1 and counters.candidates == 0 and np.all(v == 1.0)
