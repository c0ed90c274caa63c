"""What a user sees on a terminal (issue 33, item 3): a tiny coupled riser (4 x 8 cells, 200 parcels, two outer
iterations) run by the CLI in a pseudo-terminal, its output played on a small screen model (the scrollback as
the user reads it after the run): the phase lines stay above the bars, each bar stays once done, the particle
bar counts simulated seconds with a rate and the time left, the outer iteration is said once per line and the
table's rows are aligned, outer iteration 0's unknown changes included."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import struct
import sys
import termios

import pytest

from foamcouple.coupling.console import HEADER
from tests.conftest import foamcouple_cli

pytestmark = pytest.mark.openfoam

TINY = ("geometry.cells_radial=4", "geometry.cells_axial=8", "particles.parcels=200", "coupling.max_iterations=2",
        "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1", "coupling.averaging_time=0.2")
ROWS, COLUMNS = 50, 200
_CONTROL = re.compile(r"\x1b\[([?0-9;]*)([A-Za-z])|\x1b[()][0-9A-Za-z]|[\r\n\x07\x08]")


def run_in_terminal(*args: str) -> tuple[int, str]:
    """``python -m foamcouple.cli ARGS`` with stdout and stderr a terminal of ROWS x COLUMNS: (exit status,
    everything it wrote)."""
    pid, fd = pty.fork()
    if pid == 0:  # the child (fds 0-2 the terminal): the terminal's size, then the CLI; never back into pytest
        try:
            fcntl.ioctl(1, termios.TIOCSWINSZ, struct.pack("HHHH", ROWS, COLUMNS, 0, 0))
            env = {key: value for key, value in os.environ.items() if key not in ("COLUMNS", "LINES")}
            os.execve(sys.executable, [sys.executable, "-m", "foamcouple.cli", *args], env | {"TERM": "xterm-256color"})
        finally:
            os._exit(127)
    chunks = []
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(fd)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), b"".join(chunks).decode("utf-8", "replace")


def screen(output: str) -> list[str]:
    """The lines a terminal of COLUMNS shows (its scrollback included) after ``output``: text overwrites at the
    cursor and wraps at the margin, carriage return, line feed, cursor up (``ESC [ n A``) and erase line
    (``ESC [ 2 K``, ``ESC [ K``) move and clear; colours and other controls draw nothing."""
    lines, row, column = [[]], 0, 0
    position = 0
    for match in [*_CONTROL.finditer(output), None]:
        for char in output[position:match.start() if match else len(output)]:
            if column == COLUMNS:
                row, column = row + 1, 0
            while len(lines) <= row:
                lines.append([])
            line = lines[row]
            line.extend(" " * (column + 1 - len(line)))
            line[column] = char
            column += 1
        if match is None:
            break
        position = match.end()
        code = match.group(0)
        if code == "\r":
            column = 0
        elif code == "\n":
            row += 1
            while len(lines) <= row:
                lines.append([])
        elif match.group(2) == "A":
            row = max(0, row - int(match.group(1) or 1))
        elif match.group(2) == "K":
            lines[row] = [] if match.group(1) == "2" else lines[row][:column]
    return ["".join(line).rstrip() for line in lines]


def _token_ends(row: str) -> list[int]:
    """Where each of a table row's fields ends."""
    return [m.end() for m in re.finditer(r"\S+", row)]


@pytest.fixture(scope="module")
def output(tmp_path_factory) -> str:
    """Everything the tiny riser's run wrote to its terminal."""
    case = tmp_path_factory.mktemp("terminal") / "riser"
    proc = foamcouple_cli("setup", "riser", "-o", str(case), *TINY)
    assert proc.returncode == 0, proc.stderr
    code, output = run_in_terminal("run", str(case))
    assert code in (0, 3), output
    return output


@pytest.fixture(scope="module")
def seen(output) -> list[str]:
    return screen(output)


def test_the_phase_lines_stay_with_the_logs_path(seen):
    text = "\n".join(seen)
    for iteration in (0, 1):
        prefix = f"foamcouple: iteration {iteration}: "
        started = next(line for line in seen if line.startswith(prefix + "simpleFoam started"))
        assert f"log.simpleFoam.{iteration})" in started, started
        assert re.search(rf"foamcouple: iteration {iteration}: simpleFoam (converged|stopped without meeting "
                         rf"residualControl) after \d+ iterations", text), text
        assert f"foamcouple: iteration {iteration}: tracking started: " in text, text
        assert f"foamcouple: iteration {iteration}: tracking finished: " in text, text


def test_each_gas_bar_stays_where_its_solve_ended(seen):
    for iteration in (0, 1):
        bar = next(line for line in seen if line.startswith(f"iteration {iteration}: simpleFoam [riser] "))
        end = next(line for line in seen if line.startswith(f"foamcouple: iteration {iteration}: simpleFoam ")
                   and " after " in line)
        done = re.search(r" after (\d+) iterations \(p (\S+) ", end)
        assert f" it {done[1]}  p {done[2]} " in bar, (bar, end)
        assert (" 100 % " in bar) == (" converged after " in end), (bar, end)


def test_the_particle_bar_counts_simulated_seconds_and_stays(seen):
    bars = [line for line in seen if line.startswith("iteration ") and ": particles " in line]
    assert [line.split(":")[0] for line in bars] == ["iteration 0", "iteration 1"], "\n".join(seen)
    assert " 0.400/0.400 s (100 %) " in bars[0] and " 0.300/0.300 s (100 %) " in bars[1], bars
    assert all(re.search(r"\d:\d\d:\d\d$", line) for line in bars), bars  # the time it took, once done


def test_the_live_particle_bar_shows_its_rate_and_the_time_left(output):
    """The bar while tracking, as rich draws it (each redraw overwritten on the screen, but in the output; the
    rate and time left are '?' until rich has timed two updates: their figures in tests/unit/test_progress.py)."""
    drawn = re.sub(r"\x1b\[[?0-9;]*[A-Za-z]", "", output).split("\r")
    live = [line for line in drawn if line.startswith("iteration 0: particles ") and " left" in line]
    pattern = r" 0\.\d{3}/0\.400 s \(\d+ %\) +(\?|\d[0-9.e+-]*) s/s  (\?|\d:\d\d:\d\d) left$"
    assert live and all(re.search(pattern, line.rstrip()) for line in live), live


def test_each_line_names_the_outer_iteration_once(seen):
    for line in seen:
        assert len(re.findall(r"\biteration \d", line)) <= 1, line


def test_the_table_rows_are_aligned(seen):
    header = seen.index(HEADER)
    rows = [line for line in seen[header + 1:] if re.match(r" {3}\d ", line)]
    assert [row.split()[0] for row in rows] == ["0", "1"], "\n".join(seen)
    assert "nan" not in rows[0] and " - " in rows[0]
    assert _token_ends(rows[0]) == _token_ends(rows[1]), rows
