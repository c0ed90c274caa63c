"""Issue 33, item 9: the gas reaches the tracker in double precision. A gas-only riser runs simpleFoam
(``writePrecision 12``); what :mod:`foamcouple.foam.fields` returns for U, k and epsilon equals the values
written in the latest time directory's ASCII files, parsed here by hand, to 1e-12 relative (foamToVTK's
float32, the former route, is off by up to 6e-8)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple import cli
from foamcouple.foam.fields import read_cell_fields, read_gas_field

pytestmark = pytest.mark.openfoam

LIST = re.compile(r"internalField\s+nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\((.*?)\n\)\s*;", re.DOTALL)


def written_values(path: Path) -> np.ndarray:
    """The internal field of an ASCII volField file as written: every number of its list, as text to float."""
    kind, count, body = LIST.search(path.read_text()).groups()
    numbers = np.array([float(x) for x in body.replace("(", " ").replace(")", " ").split()])
    return numbers.reshape(int(count), 3) if kind == "vector" else numbers


@pytest.fixture(scope="module")
def gas_case(tmp_path_factory) -> Path:
    case = tmp_path_factory.mktemp("issue33") / "riser"
    assert cli.main(["setup", "riser", "-o", str(case), "coupling.mode=off", "geometry.cells_radial=4",
                     "geometry.cells_axial=8"]) == 0
    assert cli.main(["run", str(case)]) == 0
    return case


def test_the_fields_are_the_written_digits(gas_case):
    time_dir = Case(gas_case).latest_time
    assert time_dir.name != "0"
    read = read_cell_fields(Case(gas_case), ["U", "k", "epsilon"])
    for name, values in read.items():
        written = written_values(time_dir / name)
        assert values.dtype == np.float64 and values.shape == written.shape
        np.testing.assert_allclose(values, written, rtol=1e-12, atol=0, err_msg=name)
        assert not np.array_equal(written.astype(np.float32), written)  # the test tells float32 apart


def test_the_tracker_gets_them(gas_case):
    gas = read_gas_field(Case(gas_case), Case(gas_case).scene)
    written = written_values(Case(gas_case).latest_time / "U")
    np.testing.assert_allclose(gas.u_z, written[:, 2], rtol=1e-12, atol=0)
    np.testing.assert_allclose(gas.u_r, written[:, 0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(gas.k, written_values(Case(gas_case).latest_time / "k"), rtol=1e-12, atol=0)
