"""Sobol' indices through the executor (issue 14): Ishigami's function, whose indices are known in closed form,
within the bootstrap confidence intervals; the same function on a local Dask cluster gives the same indices
as in-process; the noise share and the below-noise flag; the command line's input errors.

Ishigami & Homma (1990), f = sin x1 + a sin² x2 + b x3⁴ sin x1 on [-π, π]³, a = 7, b = 0.1: S1 = 0.3139,
0.4424, 0; ST = 0.5576, 0.4424, 0.2437 (Saltelli et al. 2008, Global Sensitivity Analysis, §4.6 / SALib's
test functions). N = 1024 (5120 calls) and the fixed seed put every estimate inside its 95 % interval; the
intervals are 0.03–0.09 wide there.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.studies.executor import WORKER_ENVIRONMENT, Engine
from foamcouple.studies.sensitivity import Input, analyse, noise_share, parse_input, saltelli_sample, sobol_of_function

A, B = 7.0, 0.1
S1 = {"x1": 0.3139, "x2": 0.4424, "x3": 0.0}
ST = {"x1": 0.5576, "x2": 0.4424, "x3": 0.2437}
INPUTS = [Input(name, -math.pi, math.pi) for name in ("x1", "x2", "x3")]


def ishigami(parameters: dict) -> dict:
    """The executor's kind of function: a parameter dict in, an outputs dict out (picklable by reference)."""
    x1, x2, x3 = parameters["x1"], parameters["x2"], parameters["x3"]
    return {"y": math.sin(x1) + A * math.sin(x2) ** 2 + B * x3**4 * math.sin(x1), "y_se": 0.0}  # exact: no noise


def test_ishigami_indices_lie_within_their_bootstrap_intervals():
    rows = sobol_of_function(ishigami, INPUTS, ["y"], 1024, Engine(), seed=1)
    assert [r["input"] for r in rows] == ["x1", "x2", "x3"]
    for row in rows:
        assert abs(row["S1"] - S1[row["input"]]) <= row["S1_conf"], row
        assert abs(row["ST"] - ST[row["input"]]) <= row["ST_conf"], row
        assert row["S1_conf"] < 0.1 and row["ST_conf"] < 0.1  # intervals that say something
        assert row["noise_share"] == 0.0 and not row["S1_below_noise"] and not row["ST_below_noise"]
        assert row["runs"] == 1024 * 5


def test_ishigami_on_a_local_cluster_gives_the_in_process_indices():
    environment = dict(os.environ)
    here = sobol_of_function(ishigami, INPUTS, ["y"], 32, Engine(), seed=3, resamples=100)
    there = sobol_of_function(ishigami, INPUTS, ["y"], 32, Engine(workers=2), seed=3, resamples=100)
    assert there == here
    # the cluster's nannies set the workers' one-thread environment in this process: it is put back (a changed
    # NUMBA_NUM_THREADS makes Numba refuse to compile once its threads run)
    assert {k: os.environ.get(k) for k in WORKER_ENVIRONMENT} == {k: environment.get(k) for k in WORKER_ENVIRONMENT}


def test_an_unknown_standard_error_gives_no_noise_share():
    table = analyse(INPUTS, ["y"], [ishigami(p) | {"y_se": None} for p in _parameters(64)], resamples=50)
    assert all(math.isnan(r["noise_share"]) and not r["S1_below_noise"] and not r["ST_below_noise"] for r in table)


def _parameters(samples: int) -> list[dict]:
    return [{i.key: float(v) for i, v in zip(INPUTS, row)} for row in saltelli_sample(INPUTS, samples, 1)]


def test_noise_share_and_below_noise_flag():
    """Y = x1 + noise of SE σ: the noise share is σ²/Var(Y); an input that does nothing is below the noise
    (its ST ≈ the share, which noise alone gives), the one that does everything is not (ST ≈ 1)."""
    rng = np.random.default_rng(5)
    inputs = [Input("x1", 0.0, 1.0), Input("x2", 0.0, 1.0)]
    se = 0.15
    results = [{"y": row[0] + rng.normal(0.0, se), "y_se": se} for row in saltelli_sample(inputs, 256, 5)]
    table = analyse(inputs, ["y"], results, seed=5)
    values = np.array([r["y"] for r in results])
    share = noise_share(values, np.full(values.size, se))
    assert share == pytest.approx(se**2 / np.var(values, ddof=1))
    assert 0.15 < share < 0.30  # 0.0225 / (1/12 + 0.0225) = 0.21
    x1, x2 = table
    assert x1["noise_share"] == share and not x1["S1_below_noise"] and not x1["ST_below_noise"]
    assert x1["ST"] == pytest.approx(1.0, abs=x1["ST_conf"])
    assert x2["ST"] == pytest.approx(share, abs=x2["ST_conf"])  # ST = (1 - s) ST_f + s with ST_f = 0
    assert x2["S1_below_noise"] and x2["ST_below_noise"]


@pytest.mark.parametrize("text, says", [
    ("collisions.restitution=0.8", "must be section.key=LOW:HIGH"),
    ("collisions.restitution=a:b", "LOW and HIGH must be numbers"),
    ("collisions.restitution=0.9:0.8", "finite LOW < HIGH"),
    ("restitution=0.1:0.2", "section.key"),
])
def test_bad_inputs_are_one_line_errors(text, says):
    with pytest.raises(FoamcoupleError, match=says):
        parse_input(text)


@pytest.mark.parametrize("args, says", [
    (["--vary", "collisions.restitution=0.8:0.9", "--samples", "12"], "power of two"),
    (["--vary", "collisions.restitutio=0.8:0.9", "--samples", "2"], "restitution"),  # the nearest key
    ([], "at least one --vary"),
    (["--vary", "collisions.restitution=0.8:0.9", "--workers", "2", "--scheduler", "tcp://x:1"], "give one"),
])
def test_cli_refuses_bad_arguments_before_running(tmp_path, capsys, args, says):
    assert main(["sensitivity", "box", "-o", str(tmp_path / "s"), *args]) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "s").exists()
