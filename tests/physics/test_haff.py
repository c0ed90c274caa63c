"""Haff's law for smooth inelastic spheres, e = 0.94 and 0.8: T = T0/(1 + t/tau)^2 with
1/tau = (2/3)(1 - e^2) n d^2 g0 sqrt(pi T0), T0 the measured initial temperature (DESIGN §8).

Tolerances. Fitting y = sqrt(T0/T) - 1 = t/tau up to y = Y: for the energy-conserving pair schemes
the noise is that of the collision losses, Var(y_Y) ~ 0.5 (1 - e^2)(Y + Y^2/2)/N (0.2 % at
N = 3e4, Y = 2); the homogeneous-cooling a2 (about -0.012, van Noije & Ernst 1998) lengthens tau by
~0.2 %, and dt (nu0 dt = 0.1) adds ~0.3 %: within 1 %. The one-sided nanbu_babovsky update conserves
energy only on average: its total energy random-walks, Var(y_Y) ~ 1.5 nu0 tau (Y + Y^2/2)/(9 N)
(1.5 (m T)^2 per update), i.e. 1 % at N = 2e4 for e = 0.8. That test adds 3 such sigma at its
default size; FOAMCOUPLE_FULL=1 runs 1e6 parcels."""

import math

import pytest

from tests.physics.box_common import FULL, box_scene, nu0

Y = 2.0


def _run(scheme, restitution, parcels, nu_dt=0.1):
    from foamcouple.box import simulate_box

    tau_nu0 = 6.0 / (1.0 - restitution**2)
    dt = nu_dt / nu0(0.01)
    scene = box_scene(**{
        "collisions.scheme": scheme, "collisions.restitution": restitution, "collisions.friction": 0.0,
        "box.cells": max(4, round((parcels / 20) ** (1 / 3))), "box.volume_fraction": 0.01,
        "particles.parcels": parcels, "particles.dt": dt, "box.end_time": Y * tau_nu0 / nu0(0.01),
        "box.output_interval": 10, "run.seed": 11,
    })  # fmt: skip
    return simulate_box(scene).summary


@pytest.mark.parametrize("restitution", [0.94, 0.8])
@pytest.mark.parametrize("scheme", ["babovsky_pairs", "ntc"])
def test_haff_pair_schemes(scheme, restitution):
    summary = _run(scheme, restitution, 30_000)
    assert summary["haff_tau_fit"] / summary["haff_tau_theory"] == pytest.approx(1.0, abs=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("restitution", [0.94, 0.8])
def test_haff_nanbu_babovsky(restitution):
    parcels = 1_000_000 if FULL else 20_000
    tau_nu0 = 6.0 / (1.0 - restitution**2)
    random_walk = math.sqrt(1.5 * tau_nu0 * (Y + Y * Y / 2) / (9 * parcels)) / Y
    summary = _run("nanbu_babovsky", restitution, parcels)
    ratio = summary["haff_tau_fit"] / summary["haff_tau_theory"]
    assert ratio == pytest.approx(1.0, abs=0.01 + 3 * random_walk), (ratio, random_walk)
