"""The benchmark harness runs end to end and writes the keys scripts read (no assertion on speed: STYLE 10)."""

from __future__ import annotations

import importlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import hang_guard

BENCH = Path(__file__).resolve().parents[2] / "bench"
REQUIRED_KEYS = ("full_step_1thread", "full_step_1thread_cpu", "langevin_pieces_per_parcel_step", "full_step_2threads",
                 "speedup_2threads", "ratio_vs_dpmfoam", "ratio_full_step_vs_dpmfoam", "ratio_vs_dpmfoam_collisions",
                 "move_bandwidth_fraction", "cost_ratio_1e7_vs_1e5", "bytes_per_parcel", "box_1e5_1thread",
                 "box_1e6_1thread", "box_ratio_vs_sparta_1e5", "box_ratio_vs_sparta_1e6", "nproc", "cpu_model",
                 "date")
NU_DT = 0.14  # the box's collisions per parcel per step, as SPARTA's in.collide
#: schemes that conserve momentum and energy in every collision, so the elastic box keeps its temperature and its
#: rate stays nu dt / 2 (nanbu_babovsky conserves them on average only: at 640 parcels its box cools, -20 % in 100
#: steps, and its rate follows the temperature, not the initial nu)
CONSERVING_SCHEMES = ("babovsky_pairs", "ntc")


@pytest.fixture(scope="module")
def quick_bench(tmp_path_factory) -> tuple[subprocess.CompletedProcess, dict]:
    """``bench/run.py --quick --no-dpmfoam`` once for the module, without SPARTA's source (CI has none): (its
    process, its results.json)."""
    output = tmp_path_factory.mktemp("bench") / "results.json"
    env = {name: value for name, value in os.environ.items() if name != "SPARTA_SRC"}
    proc = subprocess.run([sys.executable, str(BENCH / "run.py"), "--quick", "--no-dpmfoam", "--output", str(output)],
                          capture_output=True, text=True, check=False, env=env,
                          timeout=hang_guard(48))  # hang guard: quiet 13-48 s measured (2 cores, kernels cached)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc, json.loads(output.read_text())


def test_quick_bench_writes_every_key_finite_or_explained(quick_bench):
    # Act
    proc, results = quick_bench
    # Assert
    for key in REQUIRED_KEYS:
        assert key in results, key
        value = results[key]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            assert math.isfinite(value) and value > 0, (key, value)
        elif key in ("cpu_model", "date"):
            assert isinstance(value, str) and value, key
        else:
            assert value is None and key in results["skipped"], (key, value)
    assert results["skipped"]["ratio_vs_dpmfoam"] and results["skipped"]["ratio_full_step_vs_dpmfoam"]
    assert results["bytes_per_parcel"] == 148
    assert results["full_step_1thread"] is not None, results["skipped"].get("full_step_1thread")
    assert all(v > 0 for v in results["bandwidth_GBps"].values())
    assert "full step" in proc.stdout and "SPARTA in.collide" in proc.stdout and "targets (issue 13)" in proc.stdout
    # the 2-thread figure: the median of the interleaved pairs, inside their spread
    low, high = results["speedup_2threads_spread"]
    assert results["thread_pairs"]["pairs"] >= 2 and low <= results["speedup_2threads"] <= high


def test_quick_box_measures_every_scheme_and_phase(quick_bench):
    # Act
    _, results = quick_bench
    # Assert
    for size in ("1e5", "1e6"):
        for scheme in results["schemes"]:
            # --quick: 2 threads for the default scheme only
            for threads in map(str, results["threads"] if scheme == results["full_step_scheme"] else [1]):
                figures = results["box"][size][scheme][threads]
                assert figures["parcels"] == 10 * figures["cells"] ** 3
                assert figures["steps"] % 10 == 0 and figures["threads"] == int(threads)
                assert all(math.isfinite(ns) and ns > 0 for ns in figures["ns_wall"].values()), figures
                assert figures["rate"] > 0 and figures["time_basis"] in ("cpu", "wall")


def test_quick_bench_without_sparta_gives_null_box_ratios_saying_how_to_provide_it(quick_bench):
    # Act
    proc, results = quick_bench
    # Assert: no stale figure stands in for a same-window SPARTA run
    for size in ("1e5", "1e6"):
        assert results[f"box_ratio_vs_sparta_{size}"] is None
        why = results["skipped"][f"box_ratio_vs_sparta_{size}"]
        assert "git clone https://github.com/sparta/sparta" in why and "SPARTA_SRC=" in why, why
    assert "not measured in this run" in proc.stdout


def test_sparta_source_is_a_tree_keyed_by_its_content_or_an_explained_absence(tmp_path):
    # Arrange
    peer_sparta = _bench_module("peer_sparta")
    (tmp_path / "src" / "STUBS").mkdir(parents=True)
    (tmp_path / "bench").mkdir()
    for name in ("src/sparta.cpp", "src/STUBS/mpi.c", "bench/in.collide", "bench/ar.species", "bench/ar.vss"):
        (tmp_path / name).write_text(name)
    # Act
    source = peer_sparta.resolve_source(tmp_path)
    (tmp_path / "src" / "Obj_serial").mkdir()  # build products do not change the key
    (tmp_path / "src" / "Obj_serial" / "sparta.o").write_text("object")
    same = peer_sparta.resolve_source(tmp_path)
    (tmp_path / "src" / "sparta.cpp").write_text("edited")
    edited = peer_sparta.resolve_source(tmp_path)
    # Assert
    assert source.kind == "tree" and source.key == same.key != edited.key
    with pytest.raises(peer_sparta.SpartaUnavailable, match="git clone https://github.com/sparta/sparta"):
        peer_sparta.resolve_source(tmp_path / "bench")


def test_collide_input_sets_the_timed_run_and_reorders_before_the_first_run():
    # Arrange
    peer_sparta = _bench_module("peer_sparta")
    text = "create_particles air n $n\ntimestep 7.00E-8\nrun                 30\ntimestep 7.00E-9\nrun \t\t    100\n"
    # Act
    plain, reordered = peer_sparta.collide_input(text, 50), peer_sparta.collide_input(text, 50, reorder=10)
    # Assert
    assert plain.splitlines()[2:] == ["run                 30", "timestep 7.00E-9", "run 50"]
    assert reordered.splitlines()[2] == "global particle/reorder 10" and reordered.endswith("run 50\n")


def test_sparta_in_collide_gives_its_cpu_time_and_breakdown_when_built(tmp_path):
    # Arrange: only where SPARTA_SRC names a source already built by make bench-peers (CI has none)
    peer_sparta = _bench_module("peer_sparta")
    if not os.environ.get("SPARTA_SRC"):
        pytest.skip("SPARTA_SRC not set (git clone https://github.com/sparta/sparta; SPARTA_SRC=... make bench-peers)")
    binary = peer_sparta.built(peer_sparta.resolve_source())
    if binary is None:
        pytest.skip("SPARTA not built for SPARTA_SRC (make bench-peers builds it)")
    # Act
    figures = peer_sparta.run_collide(binary, (4, 4, 4), 200, reorder=10, work=tmp_path)
    # Assert
    assert figures["particles"] == 640 and figures["steps"] == 200 and figures["cpu_s"] > 0
    assert set(figures["ns_wall"]) == set(peer_sparta.SECTIONS) and figures["rate_cpu"] > 0
    # in.collide's nu dt / 2 = 0.070 collisions per particle-step (~9 000 collisions: 4 SD ~ 4 %; loose: a parse check)
    assert abs(figures["collisions_per_particle_step"] / 0.070 - 1.0) < 0.15


@pytest.mark.parametrize("scheme", CONSERVING_SCHEMES)
def test_quick_box_collides_nu_dt_over_two_per_parcel_step(quick_bench, scheme):
    # Act
    _, results = quick_bench
    # Assert
    for size, by_scheme in results["box"].items():
        figures = by_scheme[scheme]["1"]
        parcels, parcel_steps = figures["parcels"], figures["parcels"] * figures["steps"]
        # dt = 0.14 / nu at the scene's T; the box's nu dt is at its sampled T: 3N degrees of freedom give T a
        # relative SD of sqrt(2 / 3N), nu ~ sqrt(T) half of it; 4 SD
        assert abs(figures["nu_dt"] / NU_DT - 1.0) <= 4.0 * 0.5 * math.sqrt(2.0 / (3.0 * parcels)), (size, figures)
        # the count of binary collisions is a sum of many weakly dependent Bernoulli trials: its SD is at most
        # sqrt(count) (binomial <= Poisson), so 4 SD is 4/sqrt(count) relative (false alarm ~6e-5); + 0.5 % for
        # the scheme's own bias at nu dt = 0.14 (below 0.1 % at 1e5 parcels) — the box's collision_rate_tolerance
        collisions = figures["collisions_per_parcel_step"] * parcel_steps
        tolerance = 4.0 / math.sqrt(collisions) + 0.005
        ratio = figures["collisions_per_parcel_step"] / (figures["nu_dt"] / 2.0)
        assert abs(ratio - 1.0) <= tolerance, (size, ratio, tolerance)
        # counter-based random streams: the same collisions on 2 threads (run for the default scheme)
        if scheme == results["full_step_scheme"]:
            assert by_scheme[scheme]["2"]["collisions_per_parcel_step"] == figures["collisions_per_parcel_step"]


@pytest.mark.parametrize("script, arguments", [
    ("bench_step.py", ["--parcels", "4000", "--threads", "1", "--steps", "2", "--repeats", "1"]),
    ("bench_move.py", ["--parcels", "4000", "--steps", "2"]),
    ("bench_collide.py", ["4000", "2"]),
])
def test_entry_point_prints_its_figures_from_the_shared_problem(script, arguments):
    # Act
    proc = subprocess.run([sys.executable, str(BENCH / script), *arguments], capture_output=True, text=True,
                          timeout=hang_guard(1.4), check=False)  # hang guard: quiet 1.3-1.4 s (kernels cached)
    # Assert
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "parcel-steps/s" in proc.stdout


def _bench_module(name: str):
    """The bench/ script ``name`` imported as a module (bench/ is on sys.path only while it imports)."""
    sys.path.insert(0, str(BENCH))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(BENCH))


def _require_dpmfoam() -> None:
    if shutil.which("DPMFoam") is None:
        pytest.skip("DPMFoam not installed (make system)")


@pytest.mark.openfoam
def test_dpmfoam_peer_gives_a_positive_particle_throughput(tmp_path):
    # Arrange
    _require_dpmfoam()
    peer = _bench_module("peer_dpmfoam")
    PeerProblem, particle_throughput = peer.PeerProblem, peer.particle_throughput
    # Act
    drag = particle_throughput(PeerProblem(parcels=4000, steps=12), tmp_path)
    dem = particle_throughput(PeerProblem(parcels=400, steps=4, dt=2e-5, collisions=True), tmp_path)
    # Assert
    assert abs(drag["cells"] - 200) <= 20 and drag["step_s_with_parcels"] > drag["step_s_empty"]
    assert math.isfinite(drag["parcel_steps_per_s"]) and drag["parcel_steps_per_s"] > 0
    assert math.isfinite(dem["parcel_steps_per_s"]) and dem["parcel_steps_per_s"] > 0
    assert dem["dem_subcycles_per_step"] >= 1


def test_ideal_piece_stand_ins_are_exp_log_and_sincos_to_round_off_over_their_ranges():
    # Arrange: the estimate times these polynomials in place of libm's, so they must be the same functions
    module = _bench_module("ideal_piece")
    x = np.concatenate((np.linspace(-700.0, 700.0, 4001), np.linspace(-1e-3, 1e-3, 101)))
    y = np.geomspace(1e-300, 1e300, 4001)
    out, scratch = np.empty_like(x), np.empty_like(x)
    log_out, mantissa = np.empty_like(y), np.empty_like(y)
    u = np.linspace(0.0, 1.0, 4001, endpoint=False)
    cosine, sine = np.empty_like(u), np.empty_like(u)
    # Act
    module.exp_polynomial(x, out, scratch)
    module.log_polynomial(y, log_out, mantissa)
    module.sincos_polynomial(u, cosine, sine)
    # Assert: a few ulp (Horner to r^12 on |r| <= ln2/2 truncates at ~1e-16; the split ln2 keeps r exact)
    np.testing.assert_allclose(out, np.exp(x), rtol=1e-13)
    np.testing.assert_allclose(log_out, np.log(y), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(cosine, np.cos(2.0 * np.pi * u), atol=1e-14)
    np.testing.assert_allclose(sine, np.sin(2.0 * np.pi * u), atol=1e-14)


def test_ideal_piece_prints_the_estimate_beside_the_kernels_piece():
    # Act
    proc = subprocess.run([sys.executable, str(BENCH / "ideal_piece.py"), "--parcels", "4000", "--drag-parcels", "2000",
                           "--elements", "512", "--dpmfoam", "3.76e5"], capture_output=True, text=True,
                          timeout=hang_guard(4), check=False)  # hang guard: quiet 4 s
    # Assert
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "vectorised piece, optimistic estimate" in proc.stdout and "the kernel's piece" in proc.stdout
    assert "parcel-steps/s leaves the move" in proc.stdout
    assert "drag-only piece, optimistic estimate" in proc.stdout and "x DPMFoam's" in proc.stdout
