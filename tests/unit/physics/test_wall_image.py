"""The wall's image of the fluid velocity seen (:func:`foamcouple.physics.wall.reflect_fluid_seen`), its kernel
copy, and the move kernel applying it at every contact, inward fluid seen included (issue 30)."""

import math

import numpy as np
import pytest

from foamcouple.backends.numba.move import _reflect, wall_rebound
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.wall import reflect_fluid_seen
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker


@pytest.mark.parametrize("q", [(0.3, -0.2, 0.7), (-0.3, 0.2, -0.7), (0.0, 0.0, 1.0)])
@pytest.mark.parametrize("angle", [0.0, 0.7, 2.5, -1.9])
def test_reflection_reverses_the_normal_component_whatever_its_sign_and_the_kernel_copies_it(q, angle):
    n = (math.cos(angle), math.sin(angle), 0.0)
    image = reflect_fluid_seen(q, n)
    assert np.dot(image, n) == pytest.approx(-np.dot(q, n), abs=1e-15)
    assert np.linalg.norm(image) == pytest.approx(np.linalg.norm(q), rel=1e-15)
    assert reflect_fluid_seen(image, n) == pytest.approx(q, abs=1e-15)
    assert _reflect(*q, n[0], n[1]) == pytest.approx(image, abs=0.0)


def test_elastic_frictionless_rebound_is_the_same_mirror_image():
    # e = 1, mu = 0: the parcel's rebound is R v, so the joint (v, u') state is mapped by one reflection
    n = (math.cos(0.4), math.sin(0.4), 0.0)
    v = np.array([0.9, 0.2, -0.3])
    out = wall_rebound(*v, 0.0, 0.0, 0.0, *n, 4e-4, 1.0, 0.0)
    assert out[:3] == pytest.approx(reflect_fluid_seen(tuple(v), n), abs=1e-15)


@pytest.mark.parametrize("inward", [True, False])
def test_an_eddy_seen_is_mirrored_at_the_contact_inward_or_outward(inward):
    # a heavy parcel flying at the wall inside a long-lived eddy: after the contact the eddy's radial velocity is
    # reversed even when it pointed inward (before issue 30 only an outward one was: every parcel left the wall
    # with an inward fluid seen)
    scene = Scene().replace(**{"dispersion.model": "eddy", "particles.wall_restitution": 1.0,
                               "particles.wall_friction": 0.0, "collisions.scheme": "off"})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    tracker = Tracker(scene, GasField.uniform(mesh, u_z=0.0, k=0.1, epsilon=0.5), parcel_weight=1.0,
                      inject=False, gravity=(0.0, 0.0, 0.0))
    d = 4.06e-4
    x0 = mesh.radius - 0.5 * d - 2e-4
    slots = tracker.add_parcels(np.array([[x0, 0.0, 2.0]]), np.array([[0.5, 0.0, 0.0]]), diameter=d, density=1038.0)
    u_r = -0.2 if inward else 0.2
    tracker.cloud.eddy_velocity[slots] = (u_r, 0.05, 0.0)
    tracker.cloud.eddy_lifetime[slots] = 10.0  # no new eddy within the step
    tracker.run(1, 0.002)
    assert tracker.balance.counters[4] == 1  # one wall contact
    position = tracker.cloud.live("position")[0]
    velocity = tracker.cloud.live("velocity")[0]
    seen = tracker.cloud.live("eddy_velocity")[0]
    assert np.hypot(*position[:2]) < mesh.radius - 0.5 * d and velocity[0] < 0.0
    assert seen == pytest.approx((-u_r, 0.05, 0.0), abs=1e-5)  # the contact's normal: the parcel drifted ~1e-8 m in y


@pytest.mark.parametrize("outward", [True, False])
def test_a_mirrored_end_state_is_the_image_of_position_and_velocity(outward):
    # the rescue path (a piece integrated whole, its end beyond the wall surface): e = 1, mu = 0 gives the mirror
    # image of the end state whether the parcel still moves outward there or already comes back
    from foamcouple.backends.numba.move import WALL_SMOOTH, _mirror
    from foamcouple.backends.numba.streams import stream
    r_wall, angle = 0.1, 0.3
    n = np.array([math.cos(angle), math.sin(angle), 0.0])
    end = (r_wall + 1e-4) * n
    v = np.array([0.4 if outward else -0.4, 0.1, 0.2]) @ np.array([n, [-n[1], n[0], 0.0], [0.0, 0.0, 1.0]])
    out = _mirror(stream(1, 2, 3), end[0], end[1], r_wall, *v, 0.0, 0.0, 0.0, 4e-4, 1.0, 0.0, WALL_SMOOTH, 0.0)
    assert (out[1], out[2]) == pytest.approx(tuple((r_wall - 1e-4) * n[:2]), abs=1e-15)
    assert out[3:6] == pytest.approx(reflect_fluid_seen(tuple(v), tuple(n)), abs=1e-15)
    assert (out[9], out[10]) == pytest.approx((n[0], n[1]), abs=1e-15)  # where the caller mirrors the fluid seen
