"""history.csv read by one parser in two modes (:mod:`foamcouple.case.history`): strict for post, with one line
naming the file, the line and the way out; lenient for status and monitor, which read a file a run rewrites."""

from __future__ import annotations

import math

import pytest

from foamcouple.case import Case
from foamcouple.case.history import HISTORY_PLOTTED, plotted
from foamcouple.errors import FoamcoupleError

HEADER = "iteration,gas_iterations,dU,dalpha,dsource,dalpha_noise,dsource_noise,converged\n"


def _case(tmp_path, text: str | None) -> Case:
    case = Case(tmp_path / "case")
    if text is not None:
        case.output.mkdir(parents=True)
        case.history_file.write_text(text)
    return case


def test_both_modes_read_a_good_history_alike(tmp_path):
    case = _case(tmp_path, HEADER + "0,12,nan,,1.0,0.1,0.2,False\n1,8,0.05,0.02,0.3,0.1,0.2,True\n")
    strict, lenient = case.history(strict=True), case.history(strict=False)
    assert [row["iteration"] for row in strict] == [0.0, 1.0] and [row["converged"] for row in strict] == [0.0, 1.0]
    assert all(math.isnan(row["dU"]) for row in (strict[0], lenient[0])) and math.isnan(strict[0]["dalpha"])
    assert [{k: v for k, v in row.items() if not math.isnan(v)} for row in strict] == \
        [{k: v for k, v in row.items() if not math.isnan(v)} for row in lenient]
    iterations, values = plotted(strict)
    assert iterations == [0, 1] and set(values) == set(HISTORY_PLOTTED) and values["dsource"] == [1.0, 0.3]


@pytest.mark.parametrize("text, says", [
    (None, "history.csv: missing: 'foamcouple run "),
    ("", "history.csv: no column iteration, dU, dalpha, dsource, dalpha_noise, dsource_noise"),
    ("iteration,dU\n0,1\n", "no column dalpha"),
    (HEADER, "history.csv: no rows"),
    (HEADER + "x,1,1,1,1,1,1,False\n", "line 2: iteration = 'x' is not an integer"),
    (HEADER + "0,1,1,1,1,1,1,False\n1,1,1,abc,1,1,1,False\n", "line 3: dalpha = 'abc' is not a number"),
    (HEADER + "0,1,1\n", r"line 2: dalpha is missing \(a short row\)"),
    (b"\xff\xfe", "not UTF-8 text"),
])  # fmt: skip
def test_the_strict_mode_names_the_file_the_line_and_the_way_out(tmp_path, text, says):
    case = Case(tmp_path / "case")
    if text is not None:
        case.output.mkdir(parents=True)
        case.history_file.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(FoamcoupleError, match=says) as error:
        case.history(strict=True)
    message = str(error.value)
    assert "\n" not in message and message.startswith(str(case.history_file))
    assert message.endswith(f"'foamcouple run {case}' writes it again (a finished run from its checkpoint, without "
                            "new iterations)")


@pytest.mark.parametrize("text", [None, "", HEADER, b"\xff\xfe"])
def test_the_lenient_mode_reads_no_rows_from_a_missing_or_damaged_file(tmp_path, text):
    case = Case(tmp_path / "case")
    if text is not None:
        case.output.mkdir(parents=True)
        case.history_file.write_bytes(text if isinstance(text, bytes) else text.encode())
    assert case.history(strict=False) == []


def test_the_lenient_mode_keeps_what_it_can_read(tmp_path):
    rows = _case(tmp_path, HEADER + "0,1,1,abc,1,1,1,True\n1,2\n").history(strict=False)
    assert math.isnan(rows[0]["dalpha"]) and rows[0]["dU"] == 1.0 and rows[0]["converged"] == 1.0
    assert rows[1]["gas_iterations"] == 2.0 and math.isnan(rows[1]["dU"])
    assert plotted(rows)[0] == [0, 1]
    assert plotted([{"dU": 1.0}])[0] == []  # a row without an iteration is not drawn
