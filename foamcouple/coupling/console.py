"""The coupled run's console: one table row per outer iteration, the resume and the final lines."""

from __future__ import annotations

import sys

HEADER = ("  it  gasIt  res_p     dU        dalpha    (noise)   dsource   (noise)   parcels  collisions"
          "  gas[s] move[s] coll[s] write[s]")


class ConsoleTable:
    """Lines about the coupled run of case ``name``."""

    def __init__(self, name) -> None:
        self.name = name

    def row(self, row: dict, *, header: bool) -> None:
        if header:
            print(HEADER)
        print(f"{row['iteration']:4d} {row['gas_iterations']:6d}  {row['res_p']:.2e}  {row['dU']:.2e}  "
              f"{row['dalpha']:.2e}  {row['dalpha_noise']:.2e}  {row['dsource']:.2e}  {row['dsource_noise']:.2e}  "
              f"{row['parcels']:7d}  {row['collisions']:10.3g}  {row['t_gas']:6.1f}  {row['t_move']:6.1f}  "
              f"{row['t_collide']:6.1f}  {row['t_write']:6.1f}", flush=True)

    def resumed(self, iteration: int) -> None:
        print(f"foamcouple: resuming {self.name} after outer iteration {iteration - 1}")

    def finished(self, *, converged: bool, iterations: int, wall_time: float, max_iterations: int,
                 advice: str) -> None:
        if converged:
            print(f"foamcouple: converged after {iterations} outer iterations, {wall_time:.0f} s; "
                  f"'foamcouple post {self.name}' makes the plots")
        else:
            print(f"foamcouple: NOT converged after {iterations} outer iterations (coupling.max_iterations = "
                  f"{max_iterations}), {wall_time:.0f} s: {advice}", file=sys.stderr)
