"""Coupled momentum box (DESIGN §8): slip decays as exp(-(1+Φ)t/τ_p), momentum conserved, no oscillation.

The box runs the riser's coupling path (move kernel + PSIC accumulation + semi-implicit sources + implicit
gas update). Tolerances:
- per-step slip ratio equals the scheme's own r = e^{-x}/(1+Φ(1-e^{-x})) to 1e-9 (deterministic; the
  inner iteration stops at ~1e-13);
- the continuous rate: the scheme is first order, ln r / x = -(1+Φ)(1 - Φ x/2 + O(x²)), so at
  Δt = τ/((1+Φ)·100) the rate is low by at most 0.5 %: test within 1 %;
- total momentum to 1e-10 relative (round-off accumulates over 500 steps at ~1e-14 each).
"""

import numpy as np
import pytest

from foamcouple.momentum_box import run_momentum_box


@pytest.mark.parametrize("phi", [0.1, 10.0, 100.0])
def test_slip_decay_and_momentum(phi):
    result = run_momentum_box(phi, tau_steps=100.0, decay_times=5.0)

    slip = result.slip
    dt = result.time[1] - result.time[0]
    ratio = slip[1:] / slip[:-1]
    rate = -np.log(ratio) / dt

    assert np.max(np.abs(ratio / result.discrete_ratio(dt) - 1.0)) < 1e-9
    assert np.max(np.abs(rate * result.tau / (1.0 + phi) - 1.0)) < 0.01
    assert np.all(slip > 0) and np.all(np.diff(slip) < 0), "slip must decay monotonically (no oscillation)"
    assert np.max(np.abs(result.total_momentum / result.total_momentum[0] - 1.0)) < 1e-10
    common = (result.gas_velocity[0] + phi * result.particle_velocity[0]) / (1.0 + phi)
    final = (result.gas_velocity[-1] + phi * result.particle_velocity[-1]) / (1.0 + phi)
    assert final == pytest.approx(common, rel=1e-10)
    assert result.gas_velocity[-1] == pytest.approx(common, abs=slip[0] * np.exp(-4.9) / (1 + 1 / phi) * 1.01)
    assert result.wall_hits == 0


def test_large_step_stays_monotone():
    """Δt = 5 τ/(1+Φ) at Φ = 100: an explicit lagged source would oscillate and blow up; this must not."""
    result = run_momentum_box(100.0, tau_steps=0.2, decay_times=3.0)
    assert np.all(result.slip > 0) and np.all(np.diff(result.slip) < 0)
    assert np.max(np.abs(result.total_momentum / result.total_momentum[0] - 1.0)) < 1e-10
