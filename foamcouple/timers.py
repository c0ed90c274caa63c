"""Time per phase (SPARTA's per-phase timing table): ``with timers("move"): ...``.

Wall time (``time.perf_counter``) is what a user waits; process CPU time (``time.process_time``: the CPU of
every thread of this process, Numba's workers and BLAS's included) is what a phase costs the machine. On a
loaded machine wall time also counts the waits for a core, so figures compared with another code (SPARTA times
itself in CPU time) are CPU time; a "1-thread" phase whose CPU exceeds its wall ran a second thread.
"""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager


class PhaseTimers:
    """Accumulated seconds per named phase, in first-use order: wall in ``seconds``, process CPU in
    ``cpu_seconds``."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.cpu_seconds: dict[str, float] = defaultdict(float)

    @contextmanager
    def __call__(self, phase: str):
        began, began_cpu = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            self.seconds[phase] += time.perf_counter() - began
            self.cpu_seconds[phase] += time.process_time() - began_cpu

    def reset(self) -> None:
        self.seconds.clear()
        self.cpu_seconds.clear()

    def as_dict(self) -> dict[str, float]:
        """Wall seconds per phase."""
        return dict(self.seconds)

    def cpu_as_dict(self) -> dict[str, float]:
        """Process CPU seconds per phase (every thread summed)."""
        return dict(self.cpu_seconds)
