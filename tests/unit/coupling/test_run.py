"""The coupled loop (:class:`foamcouple.coupling.CoupledRun`) against an analytic gas, without OpenFOAM (issue 12,
item 6): the seam :class:`foamcouple.gas_step.GasStep`, answered by :class:`foamcouple.uniform_gas.UniformGas`.

A 1 m riser, 4 x 10 cells, 2000 parcels, no dispersion and no collisions (deterministic for the seed). The
two-way gas is held at u0 = 5 m/s with a response time τ and answers the sources analytically,
u = (u0 + τ particleForce_z)/(1 + τ particleSp); τ = 4 ms slows it by ~0.5 m/s under the ~140 N/m³ of drag,
so the loop has something to converge. What is checked:

- the loop converges (every test of :func:`foamcouple.convergence.judge` passes) within 8 outer iterations
  with relaxation 0.7, the changes of the gas and of the source falling from one iteration to the next;
- the history (in memory, in ``history.csv``, in ``coupling.json``'s verdict) says so: one row per
  iteration, nan changes in the first, the verdict only on the last row;
- the seam's contract: the gas solved once per iteration with the relaxed sources the loop published, and at
  the converged state the gas the parcels saw balances their drag, ρ (u − u0)/τ = F, to the dsource
  tolerance (2 %) plus noise: within 5 % cross-section mean;
- one-way against a fixed gas: one solve, converged on the second iteration's alpha; a run cut at
  ``coupling.max_iterations = 1`` ends unconverged and says why.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from foamcouple.coupling import HISTORY_COLUMNS, CoupledRun
from foamcouple.coupling.files import RunFiles
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.uniform_gas import UniformGas

U0 = 5.0  # [m/s]
TAU = 0.004  # [s]
GRADIENT = 50.0  # [Pa/m] the gas-only pressure gradient

# the analytic gas has no wall layer (k = 0), so the wall-function y+ check says it is out of range
pytestmark = pytest.mark.filterwarnings("ignore:wall-cell y\\+:UserWarning")


def _scene(**overrides) -> Scene:
    return Scene().replace(**{
        "geometry.length": 1.0, "geometry.cells_axial": 10, "geometry.cells_radial": 4,
        "geometry.radial_grading": 1.0, "dispersion.model": "off", "collisions.scheme": "off",
        "particles.parcels": 2000, "coupling.warmup_time": 0.6, "coupling.rewarm_time": 0.1,
        "coupling.averaging_time": 0.5, "coupling.max_iterations": 8, **overrides})


def _budget(mesh, scene, alpha, mass_flux, axial_velocity, axial_gas_force, dp_total, dp_gas_only, **_):
    """A stand-in for :func:`foamcouple.post.budget.pressure_budget`: the drag budget only, without the wall and
    pressure-force terms (the pressure the particles added against their drag on the gas over the cross-section)."""
    volumes = mesh.ring_volumes()
    drag = -float(np.sum(axial_gas_force * volumes)) / (math.pi * mesh.radius**2)
    residual = (dp_total - dp_gas_only) - drag if dp_gas_only is not None else math.nan
    return {"dp_total_Pa": dp_total, "dp_budget_residual_Pa": 0.0, "drag_budget_residual_Pa": residual}


class RecordingGas(UniformGas):
    """The analytic gas, recording the sources of each solve and the velocity it gave."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.log: list[tuple[object, np.ndarray]] = []

    def solve(self):
        result = super().solve()
        self.log.append((self.solved_with, self.field().u_z.copy()))
        return result


def _run(scene: Scene, tmp_path, response_time: float):
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    gas = RecordingGas(mesh, u_z=U0, response_time=response_time, density=scene.gas.density,
                       viscosity=scene.gas.density * scene.gas.kinematic_viscosity, pressure_gradient=GRADIENT)
    run = CoupledRun(scene, gas, budget=_budget, files=RunFiles(tmp_path))
    return run, gas, run.run(), mesh


@pytest.fixture(scope="module")
def two_way(tmp_path_factory):
    out = tmp_path_factory.mktemp("two-way")
    return (*_run(_scene(), out, TAU), out)


def test_two_way_converges_against_the_analytic_gas(two_way):
    run, gas, summary, mesh, out = two_way
    assert summary["converged"] and run.verdict.failed == {}
    n = summary["outer_iterations"]
    assert 2 <= n < 8
    dU = [row["dU"] for row in run.history[1:]]
    dsource = [row["dsource"] for row in run.history]
    assert all(b < a for a, b in zip(dU, dU[1:])), dU  # relaxation 0.7: a geometric approach, no oscillation
    assert all(b < a for a, b in zip(dsource, dsource[1:])), dsource
    assert run.history[-1]["dU"] < run.scene.coupling.tolerance


def test_the_history_says_so(two_way):
    run, gas, summary, mesh, out = two_way
    n = summary["outer_iterations"]
    assert [row["iteration"] for row in run.history] == list(range(n))
    assert [row["converged"] for row in run.history] == [False] * (n - 1) + [True]
    first = run.history[0]
    assert math.isnan(first["dU"]) and math.isnan(first["dalpha"])
    assert first["dsource"] == 1.0  # against the zero source the first gas saw
    assert all(row["gas_iterations"] == 1 and row["gas_converged"] is True for row in run.history)
    assert all(math.isnan(row["res_p"]) for row in run.history)  # the analytic gas reports no residuals
    with open(out / "history.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == HISTORY_COLUMNS
    assert [int(row["iteration"]) for row in rows] == list(range(n))
    assert [row["converged"] for row in rows] == ["False"] * (n - 1) + ["True"]
    assert [float(row["dsource"]) for row in rows] == [row["dsource"] for row in run.history]
    coupling = json.loads((out / "coupling.json").read_text())
    assert coupling["converged"] is True and coupling["convergence_failures"] == {}
    assert coupling["outer_iterations"] == n and coupling["coupling_mode"] == "two-way"
    assert coupling["dp_gas_only_Pa"] == pytest.approx(GRADIENT * mesh.length)
    assert coupling["dp_total_Pa"] > coupling["dp_gas_only_Pa"]  # the particles' drag costs pressure
    assert (out / "statistics.npz").is_file() and (out / "particles").is_dir()


def test_the_gas_step_sees_the_relaxed_sources(two_way):
    run, gas, summary, mesh, out = two_way
    n = summary["outer_iterations"]
    assert gas.solves == n and len(gas.log) == n
    assert gas.log[0][0] is None and np.all(gas.log[0][1] == U0)  # the first solve: no particles yet
    for sources, u in gas.log[1:]:
        assert np.array_equal(u, (U0 + TAU * sources.force[:, 2]) / (1.0 + TAU * sources.sp))
    # the last published sources are the loop's relaxed ones; the parcels' fields came with them
    assert np.array_equal(gas.sources.force, run.force) and np.array_equal(gas.sources.sp, run.sp)
    assert set(gas.published) == {"alpha.particles", "U.particles", "n.particles", "Theta.particles", "collisionRate"}


def test_the_converged_gas_balances_the_drag(two_way):
    run, gas, summary, mesh, out = two_way
    volumes = mesh.ring_volumes()
    statistics = np.load(out / "statistics.npz")
    drag = float(np.sum(statistics["gas_force"][:, 1] * volumes) / volumes.sum())  # [N/m^3]
    u = gas.field().u_z
    response = float(np.sum(run.scene.gas.density * (u - U0) / TAU * volumes) / volumes.sum())
    assert drag < -50.0  # the particles hold the gas back
    assert response == pytest.approx(drag, rel=0.05)
    assert np.array_equal(statistics["gas_velocity"][:, 1], u)  # the window was tracked in the latest gas


def test_one_way_against_a_fixed_gas(tmp_path):
    run, gas, summary, mesh = _run(_scene(**{"coupling.mode": "one-way"}), tmp_path, 0.0)[:4]
    assert gas.solves == 1  # one-way: the gas is solved once
    assert summary["converged"] and summary["outer_iterations"] == 2
    second = run.history[1]
    assert second["gas_iterations"] == 0 and second["gas_converged"] == ""
    assert math.isnan(second["dsource"]) and second["dU"] == 0.0
    assert "drag_budget_residual_Pa" not in summary
    assert gas.published and all(np.all(np.isfinite(v)) for v in gas.published.values())


def test_a_run_cut_short_says_why(tmp_path):
    run, gas, summary, mesh = _run(_scene(**{"coupling.mode": "one-way", "coupling.max_iterations": 1}),
                                   tmp_path, 0.0)[:4]
    assert not summary["converged"] and summary["outer_iterations"] == 1
    assert summary["convergence_failures"] == {"alpha": "only one outer iteration, need 2"}
    assert "coupling.max_iterations" in run.verdict.advice()
    assert json.loads((tmp_path / "coupling.json").read_text())["converged"] is False
