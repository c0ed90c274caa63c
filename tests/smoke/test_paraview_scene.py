"""ParaView plays the gas and the particles on one time axis (issue 15, item 8): after real tiny coupled runs,
pvbatch runs the case's own ``paraview_scene.py`` (``--info``: what its readers deliver, no display needed) and at
every time value both readers share, the OpenFOAM reader has the particle fields of that outer iteration and the
particle reader that iteration's parcels, and the picture's annotation names the gas time, the outer iteration and
the particle time (issue 33, item 5). A gas-only case gets the gas part alone. The picture (``--screenshot``)
needs an X display: with DISPLAY unset the script starts an Xvfb of its own, and the test's own Xvfb serves the
pictures taken with DISPLAY set."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import foamcouple_cli, hang_guard

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(shutil.which("pvbatch") is None, reason="pvbatch is installed by 'make system'")]

TINY = ("particles.parcels=300", "coupling.max_iterations=2", "gas.max_iterations=60", "coupling.warmup_time=0.3",
        "coupling.rewarm_time=0.1", "coupling.averaging_time=0.3", "geometry.cells_axial=40",
        "geometry.cells_radial=8")


def _case(root: Path, mode: str) -> Path:
    case = root / mode
    assert foamcouple_cli("setup", "riser", "-o", str(case), *TINY, f'coupling.mode="{mode}"').returncode == 0
    proc = foamcouple_cli("run", str(case))
    assert proc.returncode in (0, 3), proc.stdout + proc.stderr  # 3: NOT converged, expected at this size
    return case


@pytest.fixture(scope="module")
def cases(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("paraview")
    return {mode: _case(root, mode) for mode in ("two-way", "one-way", "off")}


def _info(case: Path, *args: str) -> dict:
    proc = subprocess.run(["pvbatch", "paraview_scene.py", "--info", *args], cwd=case, capture_output=True,
                          text=True, timeout=hang_guard(10))  # hang guard: quiet 3-7 s measured (a test's --info calls)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _history(case: Path) -> list[dict]:
    return list(csv.DictReader(open(case / "postProcessing" / "foamcouple" / "history.csv")))


def test_two_way_gas_and_particles_share_every_outer_iteration(cases):
    case = cases["two-way"]
    history = _history(case)
    latest = _info(case)
    assert latest["particle_times"] == latest["shared_times"] == latest["gas_times"][-len(history):]
    assert len(latest["shared_times"]) == len(history) == 2
    particle_seconds = []
    for iteration, time in enumerate(latest["shared_times"]):
        found = _info(case, "--time", repr(time))
        assert found["time"] == time and found["outer_iteration"] == iteration
        assert "alpha.particles" in found["cell_arrays"] and found["cells"] == 320
        assert found["points"] == int(history[iteration]["parcels"]) > 0 and "speed" in found["point_arrays"]
        assert found["annotation"] == (f"gas time directory {time:g}   outer iteration {iteration}   particles at "
                                       f"{found['particle_time']:.3g} s")
        particle_seconds.append(found["particle_time"])
    assert particle_seconds == pytest.approx([0.6, 1.0])  # warm-up + window, then re-warm + window [s]


def test_one_way_lists_the_last_window_at_the_one_gas_time(cases):
    case = cases["one-way"]
    found = _info(case)
    assert found["gas_times"] == found["particle_times"] == found["shared_times"] == [found["time"]]
    assert found["outer_iteration"] == len(_history(case)) - 1 and found["points"] > 0
    assert "alpha.particles" in found["cell_arrays"]
    snapshots = case / "postProcessing" / "foamcouple" / "particles"
    assert sorted(p.name for p in snapshots.glob("*.vtp")) == [f"particles_{int(found['outer_iteration']):04d}.vtp"]


def test_gas_only_case_gets_the_gas_part_alone(cases):
    found = _info(cases["off"])
    assert found["shared_times"] == found["gas_times"] and found["gas_times"]
    assert "points" not in found and "particle_times" not in found
    assert "U" in found["cell_arrays"] and "alpha.particles" not in found["cell_arrays"]
    assert found["annotation"] == f"gas time directory {found['time']:g}"


@pytest.fixture(scope="module")
def display(tmp_path_factory):
    """An X display of our own: Xvfb picks a free display number and writes it to ``-displayfd`` once it accepts
    connections, so there is no race for a number nor a client started before the server is up (``xvfb-run -a``
    had both: "bad X server connection" when the previous test's server was still going away). ``-noreset``: by
    default an X server resets when its last client disconnects, so the second picture's pvbatch would connect to a
    server that is re-initialising after the first one's. Its messages go to a file: a pipe nobody reads would stall
    the server once its buffer filled."""
    if shutil.which("Xvfb") is None:
        pytest.skip("the picture needs an X display (apt-get install xvfb)")
    log = tmp_path_factory.mktemp("xvfb") / "Xvfb.log"
    read_end, write_end = os.pipe()
    with open(log, "wb") as messages:
        server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", "1280x1024x24", "-nolisten",
                                   "tcp", "-noreset"],
                                  pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=messages)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as ready:
        number = ready.readline().strip()  # empty: the server exited before it was ready
    if not number:
        server.wait(timeout=hang_guard(1))  # hang guard: it has exited already (quiet: 0 s)
        pytest.fail(f"Xvfb did not start: {log.read_text(errors='replace')[-500:]}")
    yield f":{number.decode()}"
    server.terminate()
    server.wait(timeout=hang_guard(1))  # hang guard: Xvfb stops on SIGTERM at once (quiet < 1 s)


@pytest.mark.parametrize("mode", ["two-way", "off"])
def test_screenshot(cases, mode, tmp_path, display):
    picture = tmp_path / "scene.png"
    proc = subprocess.run(["pvbatch", "paraview_scene.py", "--screenshot", str(picture)], cwd=cases[mode],
                          capture_output=True, text=True, env={**os.environ, "DISPLAY": display},
                          timeout=hang_guard(15))  # hang guard: quiet 7-9 s measured (pvbatch rendering the picture)
    assert proc.returncode == 0, proc.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 10_000


def test_screenshot_without_a_display_on_an_xvfb_of_its_own(cases, tmp_path):
    if shutil.which("Xvfb") is None:
        pytest.skip("the picture needs an X display (apt-get install xvfb)")
    picture = tmp_path / "scene.png"
    headless = {key: value for key, value in os.environ.items() if key not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run(["pvbatch", "paraview_scene.py", "--screenshot", str(picture)], cwd=cases["two-way"],
                          capture_output=True, text=True, timeout=120, env=headless)
    assert proc.returncode == 0, proc.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 10_000
