"""PhaseTimers: wall seconds as before, and process CPU seconds that tell computing from waiting."""

from __future__ import annotations

import time

from foamcouple.timers import PhaseTimers

BUSY_CPU_S = 0.1  # CPU seconds the busy phase burns
SLEEP_S = 0.2  # wall seconds the waiting phase sleeps


def _busy(cpu_seconds: float) -> None:
    """Compute until this process has used ``cpu_seconds`` of CPU (however long a loaded machine makes it)."""
    began = time.process_time()
    while time.process_time() - began < cpu_seconds:
        sum(i * i for i in range(1000))


def test_busy_phase_counts_its_cpu_and_a_sleep_counts_almost_none():
    # Arrange
    timers = PhaseTimers()
    # Act
    with timers("busy"):
        _busy(BUSY_CPU_S)
    with timers("sleep"):
        time.sleep(SLEEP_S)
    # Assert: one thread computing: CPU = the burnt seconds, never more than wall (a few ms of clock slack)
    assert timers.cpu_seconds["busy"] >= BUSY_CPU_S
    assert timers.cpu_seconds["busy"] <= timers.seconds["busy"] + 0.01
    # waiting: wall at least the sleep, CPU a small fraction of it
    assert timers.seconds["sleep"] >= SLEEP_S
    assert timers.cpu_seconds["sleep"] < 0.1 * timers.seconds["sleep"]


def test_wall_api_is_unchanged_and_cpu_has_its_own_dict():
    # Arrange
    timers = PhaseTimers()
    # Act
    for phase in ("move", "sort", "move"):
        with timers(phase):
            _busy(0.005)
    # Assert
    assert list(timers.as_dict()) == ["move", "sort"] == list(timers.cpu_as_dict())
    assert timers.as_dict() == dict(timers.seconds)
    assert timers.cpu_as_dict() == dict(timers.cpu_seconds)
    assert timers.cpu_as_dict()["move"] >= 0.01
    timers.reset()
    assert timers.as_dict() == {} == timers.cpu_as_dict()


def test_a_phase_that_raises_is_still_timed():
    # Arrange
    timers = PhaseTimers()
    # Act
    try:
        with timers("collide"):
            _busy(0.005)
            raise RuntimeError("kernel failed")
    except RuntimeError:
        pass
    # Assert
    assert timers.seconds["collide"] > 0.0 and timers.cpu_seconds["collide"] >= 0.005
