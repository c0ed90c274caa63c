"""The coupled run's console: one table row per outer iteration (the header before the first row of every
run invocation; a change not known yet, as at outer iteration 0, is ``-`` in its column), the resume and the
final lines; through the run's report, so ``log.foamcouple`` holds them too
(:class:`foamcouple.progress.RunReport`)."""

from __future__ import annotations

import math

from foamcouple.progress import RunReport

HEADER = ("  it  gasIt  res_p     dU        dalpha    (noise)   dsource   (noise)   parcels  collisions"
          "  gas[s] move[s] coll[s] write[s]")


class ConsoleTable:
    """Lines about the coupled run of case ``name``, said by ``report`` (default: printed only)."""

    def __init__(self, name, report: RunReport | None = None) -> None:
        self.name = name
        self.report = report if report is not None else RunReport()
        self._header_said = False

    def row(self, row: dict) -> None:
        if not self._header_said:
            self.report.say(HEADER)
            self._header_said = True
        self.report.say(
            f"{row['iteration']:4d} {row['gas_iterations']:6d}  {_e(row['res_p'])}  {_e(row['dU'])}  "
            f"{_e(row['dalpha'])}  {_e(row['dalpha_noise'])}  {_e(row['dsource'])}  {_e(row['dsource_noise'])}  "
            f"{row['parcels']:7d}  {row['collisions']:10.3g}  {row['t_gas']:6.1f}  {row['t_move']:6.1f}  "
            f"{row['t_collide']:6.1f}  {row['t_write']:6.1f}")

    def resumed(self, iteration: int) -> None:
        self.report.say(f"foamcouple: resuming {self.name} after outer iteration {iteration - 1}")

    def finished(self, *, converged: bool, iterations: int, wall_time: float, max_iterations: int,
                 advice: str) -> None:
        if converged:
            self.report.say(f"foamcouple: converged after {iterations} outer iterations, {wall_time:.0f} s; "
                            f"'foamcouple post {self.name}' makes the plots")
        else:
            self.report.say(f"foamcouple: NOT converged after {iterations} outer iterations (coupling.max_iterations "
                            f"= {max_iterations}), {wall_time:.0f} s: {advice}; change a key with 'foamcouple run "
                            f"{self.name} key=value' (more outer iterations resume: coupling.max_iterations="
                            f"{2 * max_iterations})", error=True)


def _e(value: float) -> str:
    """``1.23e-04`` in 8 characters; a value not known yet (outer iteration 0 has no change: nan) as ``-`` in the
    same width."""
    return f"{value:8.2e}" if math.isfinite(value) else f"{'-':>8}"
