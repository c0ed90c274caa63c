"""Haff's law for smooth inelastic spheres, e = 0.94 and 0.8: T = T0/(1 + t/tau)^2 with
1/tau = (2/3)(1 - e^2) n d^2 g0 sqrt(pi T0), T0 the measured initial temperature (DESIGN §8).

Tolerances. Fitting y = sqrt(T0/T) - 1 = t/tau up to y = Y: for the energy-conserving pair schemes
the noise is that of the collision losses, Var(y_Y) ~ 0.5 (1 - e^2)(Y + Y^2/2)/N (0.2 % at
N = 3e4, Y = 2); the homogeneous-cooling a2 (about -0.012, van Noije & Ernst 1998) lengthens tau by
~0.2 %, and dt (nu0 dt = 0.1) adds ~0.3 %: within 1 %.

nanbu_babovsky is held to the same 1 %. Its one-sided update conserves energy only on average, so
the total energy random-walks: ~2 (m T)^2 per update, i.e. relative kicks of variance
(2/3) nu dt/N to T; mapped to y (dy = -(1 + y)/2 dT/T, nu = nu0/(1 + y)) they accumulate to
q (Y + Y^2/2) with q = nu0 tau/(6 N), and the least-squares slope through the origin over [0, Y = 2]
has Var(tau_fit/tau) = q int_0^Y (1 + u)((Y^2 - u^2)/2)^2 du / (Y^3/3)^2 = 0.975 q (an upper bound:
measured spreads are smaller). For sigma <= 1/3 % (a third of the acceptance): N >= 0.975 nu0 tau/(6 (1/300)^2)
= 2.5e5 at e = 0.8 (nu0 tau = 6/(1 - e^2) = 16.7, ~7 s) and 7.6e5 (run: 8e5) at e = 0.94 (nu0 tau = 51.5, ~1 min).
CI runs e = 0.8 (the same bound at a third of the cost); FOAMCOUPLE_FULL=1 adds e = 0.94.

Measured (nu0 dt = 0.1, ~20 parcels per cell unless said). Before the fix, partners were read
in place (updated earlier in the same sub-cycle): tau_fit/tau = 0.9823 (e = 0.94, 1e6 parcels),
0.9824 (2e4), 0.9849 (1e5), 0.9810 (1e5, 80 per cell), 0.9980 (1e5, nu0 dt = 0.05); the partner
population then is on average half a step cooler than i, which adds (1/6)(1 + e) nu dt (1 - 3(1 - e)/4)
to the cooling rate (3.1 % at t = 0 for e = 0.94), i.e. tau_fit/tau ~ 1 - 0.62 x 3.1 % = 0.981
with nu dt falling as 1/(1 + y). With Nanbu's start-of-sub-cycle partner velocities (collide.py):
1.0081 (1e5, e = 0.94), 0.9979 (2.5e5, e = 0.8)."""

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


NANBU_PARCELS = {0.8: 250_000, 0.94: 800_000}  # sigma(tau_fit/tau) <= 1/3 % (docstring)


@pytest.mark.slow
@pytest.mark.parametrize("restitution", [0.94, 0.8] if FULL else [0.8])  # CI: e = 0.8 (~30 s; 0.94 takes ~2 min)
def test_haff_nanbu_babovsky(restitution):
    parcels = NANBU_PARCELS[restitution]
    tau_nu0 = 6.0 / (1.0 - restitution**2)
    sigma = math.sqrt(0.975 * tau_nu0 / (6 * parcels))
    assert sigma <= 0.01 / 3
    summary = _run("nanbu_babovsky", restitution, parcels)
    ratio = summary["haff_tau_fit"] / summary["haff_tau_theory"]
    assert ratio == pytest.approx(1.0, abs=0.01), (ratio, sigma)
