"""When a coupled riser run counts as converged, and what to tell the user when it does not (DESIGN §6).

Each outer iteration is judged by six tests; the run is converged when all hold (from the second iteration
on, so that there is a change to compare):

* ``gas``: relative L2 change of the gas velocity (ring-volume weighted) below ``coupling.tolerance``
  (two-way only: the one-way gas does not change);
* ``alpha``: relative change of the axial profile of alpha below the tolerance or within the noise
  2√2 × its batch-means standard error (two estimates of the same steady state differ by about √2 SE);
* ``source``: the axial profile of the new window's drag source against the (relaxed) one the gas was just
  solved with, the same way (two-way);
* ``source_noise``: the relative standard error of that source profile below ``SOURCE_NOISE_LIMIT`` —
  a source lost in Monte Carlo noise "settles" at any value, so its change proves nothing (two-way);
* ``pressure_budget`` and ``drag_budget``: |dp_budget_residual| and |drag_budget_residual|
  (:mod:`foamcouple.post.budget`) below ``BUDGET_LIMIT`` of the coupled pressure drop (two-way).

A failed test comes with the advice a user can act on (more parcels, a smaller Δt, more iterations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NOISE_FACTOR = 2.0 * math.sqrt(2.0)  # a change within this many SE of the window mean is noise
SOURCE_NOISE_LIMIT = 0.05  # relative SE of the axial drag-source profile
BUDGET_LIMIT = 0.05  # |budget residual| / |dp_total|

ADVICE = {
    "gas": "more outer iterations (coupling.max_iterations) or a smaller coupling.relaxation",
    "alpha": "more outer iterations (coupling.max_iterations) or a longer coupling.averaging_time",
    "source": "more outer iterations (coupling.max_iterations) or a smaller coupling.relaxation",
    "source_noise": "more parcels (particles.parcels) or a longer coupling.averaging_time",
    "pressure_budget": "more outer iterations, more parcels or a smaller particles.dt",
    "drag_budget": "more parcels or a smaller particles.dt",
}


def relative_change(new: np.ndarray, old: np.ndarray | None) -> float:
    """||new - old|| / ||new|| (L2); nan without an old value."""
    if old is None:
        return math.nan
    norm = float(np.linalg.norm(new))
    return float(np.linalg.norm(new - old)) / norm if norm > 0 else 0.0


def relative_noise(se: np.ndarray, values: np.ndarray, factor: float = NOISE_FACTOR) -> float:
    """``factor`` × ||se|| / ||values||: with the default, the relative change two independent estimates with
    standard error ``se`` typically differ by."""
    norm = float(np.linalg.norm(values))
    return factor * float(np.linalg.norm(se)) / norm if norm > 0 else 0.0


@dataclass(frozen=True)
class Verdict:
    """The tests of one outer iteration: ``failed`` maps a test's name to what was measured."""

    failed: dict[str, str]

    @property
    def converged(self) -> bool:
        return not self.failed

    def advice(self) -> str:
        """One line: which tests failed, with the figures and what to do."""
        return "; ".join(f"{name} ({measured}): try {ADVICE[name]}" for name, measured in self.failed.items())


def judge(row: dict, *, iteration: int, two_way: bool, tolerance: float, budget: dict | None) -> Verdict:
    """The convergence tests (module docstring) on the history ``row`` of outer iteration ``iteration``
    (0 the first) and, two-way, the pressure ``budget`` of :func:`foamcouple.post.budget.pressure_budget`."""
    failed: dict[str, str] = {}
    if iteration < 1:
        failed["alpha"] = "only one outer iteration, need 2"

    def settled(name: str, change: float, noise: float) -> None:
        if not (change < tolerance or change < noise):
            failed.setdefault(name, f"change {change:.3g} > tolerance {tolerance:g} and noise {noise:.3g}")

    settled("alpha", row["dalpha"], row["dalpha_noise"])
    if two_way:
        if not row["dU"] < tolerance:
            failed["gas"] = f"dU {row['dU']:.3g} > tolerance {tolerance:g}"
        settled("source", row["dsource"], row["dsource_noise"])
        noise = row["dsource_noise"] / NOISE_FACTOR
        if not noise < SOURCE_NOISE_LIMIT:
            failed["source_noise"] = f"relative SE {noise:.3g} > {SOURCE_NOISE_LIMIT:g}"
        if budget is not None:
            drop = abs(budget["dp_total_Pa"])
            for name, key in (("pressure_budget", "dp_budget_residual_Pa"), ("drag_budget", "drag_budget_residual_Pa")):
                residual = budget.get(key)
                if residual is not None and not abs(residual) <= BUDGET_LIMIT * drop:
                    failed[name] = f"|{key}| = {abs(residual):.4g} Pa > {BUDGET_LIMIT:g} × dp_total {drop:.4g} Pa"
    return Verdict(failed)
