"""The coupled gas ⇄ particle outer loop of a riser (DESIGN §1, §6).

Outer iteration k: the gas from the latest time (two-way: every iteration; one-way: only the first) →
read U, k, epsilon, nut → track (a warm-up, then the averaging window T_avg cut into batches) with
collisions when the scene has them → PSIC sources in semi-implicit form, under-relaxed
``S ← (1 − ω) S_old + ω S_new`` → write ``particleForce``/``particleSp`` (two-way only) and the particle
fields into the latest time directory → convergence test → checkpoint.

PSIC (Crowe's particle-source-in-cell): per cell β = Σ W m_p/τ_p · h / (T_avg V_ring) [kg/m³s] and the force
density on the gas F = −Σ (W m_p Δv − W m_p a h) / (T_avg V_ring), exactly the momentum the gas gave the parcels
along their paths (fluctuation seen included). The gas (kinematic) sees S = particleForce − particleSp·U with
particleForce = (F + β_t U_seen)/ρ_g and particleSp = β_t/ρ_g, β_t the residence-limited drag coefficient
(:mod:`foamcouple.psic`); the implicit part keeps it stable for any Φ.

Convergence (:mod:`foamcouple.convergence`): the changes of gas U, of the axial alpha profile and of the
drag source between outer iterations, the source's Monte Carlo noise and the pressure and drag budgets
(:mod:`foamcouple.post.budget`, passed in as ``budget``: this package does not import ``post``); a run that
ends without meeting them says which test failed and what to do, and ``foamcouple run`` exits with 3.

Resume: after each outer iteration the tracker state, the sources and the history are checkpointed
atomically; a restart removes time directories newer than the checkpoint and repeats only the interrupted
iteration.

The parts (issue 12, item 6):

* :mod:`~foamcouple.coupling.run`: :class:`CoupledRun`, the outer-iteration loop and its convergence, which
  sees the gas through the seam :class:`foamcouple.gas_step.GasStep` (simpleFoam in a case:
  :class:`foamcouple.foam.coupled_gas.FoamGasStep`; analytic: :class:`foamcouple.gas_step.UniformGas`);
  :func:`run_coupled`, the run in an OpenFOAM case;
* :mod:`~foamcouple.coupling.window`: one tracking window (warm-up, batches, PSIC sums);
* :mod:`~foamcouple.coupling.checkpoint`: checkpoint and iteration journal;
* :mod:`~foamcouple.coupling.files`: statistics, history, snapshots and summary files;
* :mod:`~foamcouple.coupling.console`: the console table;
* :mod:`~foamcouple.coupling.guards`: the range warnings and the alpha_max stop.
"""

from foamcouple.coupling.files import HISTORY_COLUMNS
from foamcouple.coupling.run import BudgetFunction, CoupledRun, run_coupled
from foamcouple.coupling.window import BATCHES, WindowResult

__all__ = ["BATCHES", "HISTORY_COLUMNS", "BudgetFunction", "CoupledRun", "WindowResult", "run_coupled"]
