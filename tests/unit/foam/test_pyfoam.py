"""PyFoam does the dictionary and log work (issue 12, item 8): ParsedParameterFile reads polyMesh/boundary,
PyFoam's log analysers read the solver log, with the figures the regexes gave before; controlDict's endTime is
edited in place, its layout kept (issue 33, item 2)."""

from __future__ import annotations

import difflib
import shutil
import subprocess

import pytest

from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.case import write_foam_case
from foamcouple.foam.dictionary import boundary_patches, read_dictionary, set_entries
from foamcouple.foam.runner import _set_end_time
from foamcouple.foam.solver_log import SolverLogAnalyzer, analyze_log_file
from foamcouple.scene import load_scene

LOG = """\
Create time

Create mesh for time = 0

    Initial pressure gradient = 0

Starting time loop

Time = 1

smoothSolver:  Solving for Ux, Initial residual = 1, Final residual = 0.04, No Iterations 4
GAMG:  Solving for p, Initial residual = 0.5, Final residual = 0.001, No Iterations 20
GAMG:  Solving for p, Initial residual = 0.25, Final residual = 0.001, No Iterations 20
time step continuity errors : sum local = 8.4e-06, global = -4.1e-07, cumulative = 0.0003
Pressure gradient source: uncorrected Ubar = 7.95, pressure gradient = 15.04
ExecutionTime = 0.34 s  ClockTime = 0 s

Time = 2

smoothSolver:  Solving for Ux, Initial residual = 0.1, Final residual = 0.004, No Iterations 3
GAMG:  Solving for p, Initial residual = 0.05, Final residual = 0.0001, No Iterations 20
time step continuity errors : sum local = 7.4e-06, global = -4.0e-07, cumulative = 0.0003
Pressure gradient source: uncorrected Ubar = 7.99, pressure gradient = 1.93
ExecutionTime = 0.35 s  ClockTime = 0 s


SIMPLE solution converged in 2 iterations

End
"""


def _analysed(text: str) -> SolverLogAnalyzer:
    log = SolverLogAnalyzer()
    for line in text.splitlines(keepends=True):
        log.analyzeLine(line)
    log.close()
    return log


def test_the_log_analyser_gives_iterations_residuals_and_convergence():
    log = _analysed(LOG)
    assert log.iterations == 2 and log.end_time == "2" and log.converged and log.diverged is None
    assert log.residuals == {"Ux": 0.1, "p": 0.05}
    assert log.pressure_gradient == 1.93
    history = log.residual_history()
    assert history["time"] == [1.0, 2.0] and history["Ux"] == [1.0, 0.1] and history["p"][1] == 0.05
    assert not _analysed(LOG.replace("SIMPLE solution converged in 2 iterations", "")).converged


@pytest.mark.parametrize("line, reason", [
    ("smoothSolver:  Solving for Ux, Initial residual = nan, Final residual = nan, No Iterations 1000",
     "diverged (residual of Ux is nan)"),
    ("GAMG:  Solving for p, Initial residual = inf, Final residual = 1, No Iterations 3",
     "diverged (residual of p is inf)"),
    ("time step continuity errors : sum local = 2134.5, global = 3, cumulative = 4",
     "diverged (continuity error 2134.5)"),
])
def test_the_log_analyser_marks_a_diverged_solve(line, reason):
    assert _analysed(f"Time = 1\n\n{line}\n").diverged == reason


def test_a_log_file_is_analysed_the_same(tmp_path):
    (tmp_path / "log.simpleFoam").write_text(LOG)
    log = analyze_log_file(tmp_path / "log.simpleFoam")
    assert log.iterations == 2 and log.pressure_gradient == 1.93


def test_end_time_is_set_in_place_and_the_rest_of_controldict_keeps_its_layout(tmp_path):
    write_foam_case(load_scene("riser", ["coupling.mode=off"]), Case(tmp_path))
    control = tmp_path / "system" / "controlDict"
    set_up = control.read_text().splitlines(keepends=True)
    for end in (176.0, 2176.0):
        _set_end_time(Case(tmp_path), end)
        parsed = read_dictionary(control)
        assert parsed["endTime"] == int(end) and parsed["writeInterval"] == int(end)
        assert parsed["application"] == "simpleFoam" and parsed["startFrom"] == "latestTime"
    changed = [line for line in difflib.unified_diff(set_up, control.read_text().splitlines(keepends=True), n=0)
               if line[:1] in "+-" and line[:3] not in ("+++", "---")]
    assert changed == [
        "-endTime         2000;         // iterations; the runner moves it on for each restart\n",
        "+endTime         2176;         // iterations; the runner moves it on for each restart\n",
        "-writeInterval   2000;         // simpleFoam also writes when residualControl is met\n",
        "+writeInterval   2176;         // simpleFoam also writes when residualControl is met\n",
    ]
    foam_dictionary = shutil.which("foamDictionary")
    if foam_dictionary:  # OpenFOAM reads what was written
        env = {"WM_PROJECT_DIR": "/usr/share/openfoam", "PATH": "/usr/bin:/bin", "PWD": str(tmp_path)}
        proc = subprocess.run([foam_dictionary, "-entry", "endTime", "-value", "system/controlDict"], cwd=tmp_path,
                              capture_output=True, text=True, env=env)
        assert proc.returncode == 0 and proc.stdout.strip().splitlines()[-1] == "2176", proc.stdout + proc.stderr


def test_only_the_value_token_of_a_top_level_entry_changes(tmp_path):
    path = tmp_path / "dict"
    path.write_text('FoamFile { object x; }\n/* endTime 1; */ // endTime 2;\nsub { endTime 3; }\n'
                    '#include "other"\nname "a;b";  endTime\t\t4 ;// four\nlist (1 2);\nfunc div(phi,U);\n')
    set_entries(path, {"endTime": 5, "name": '"c d"', "func": "grad(U)", "absent": 1})
    assert path.read_text() == ('FoamFile { object x; }\n/* endTime 1; */ // endTime 2;\nsub { endTime 3; }\n'
                                '#include "other"\nname "c d";  endTime\t\t5 ;// four\nlist (1 2);\nfunc grad(U);\n')


@pytest.mark.parametrize("text, why", [
    ('endTime #calc "1+1";\n', "not a plain top-level"),
    ("endTime (1 2);\n", "not a plain top-level"),
    ("endTime { a 1; }\n", "not a plain top-level"),
    ("endTime 1 2;\n", "not a plain top-level"),
    ("endTime 1;\nendTime 2;\n", "set more than once"),
    ("endTime 1; /* unclosed\n", "unclosed comment or string"),
])
def test_an_entry_that_is_not_plain_is_a_one_line_error(tmp_path, text, why):
    path = tmp_path / "controlDict"
    path.write_text("FoamFile { version 2.0; object controlDict; }\n" + text)
    with pytest.raises(FoamcoupleError, match=why) as error:
        set_entries(path, {"endTime": 5}, required=("endTime",))
    assert "\n" not in str(error.value) and path.read_text().endswith(text)


def test_a_missing_end_time_and_a_value_that_is_not_one_token_are_one_line_errors(tmp_path):
    path = tmp_path / "system" / "controlDict"
    path.parent.mkdir()
    path.write_text("FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\ndeltaT 1;\n")
    with pytest.raises(FoamcoupleError, match="no endTime entry"):
        set_entries(path, {"endTime": 5}, required=("endTime",))
    with pytest.raises(FoamcoupleError, match="not one OpenFOAM token"):
        set_entries(path, {"deltaT": "1; endTime 2"})


def test_boundary_patches_in_file_order(tmp_path):
    path = tmp_path / "boundary"
    path.write_text("""FoamFile { version 2.0; format ascii; class polyBoundaryMesh; location "constant/polyMesh";
object boundary; }
3
(
    inlet { type patch; nFaces 6; startFace 100; }
    walls { type wall; inGroups 1(wall); nFaces 20; startFace 106; }
    front { type wedge; inGroups 1(wedge); nFaces 120; startFace 126; }
)
""")
    assert boundary_patches(path) == {"inlet": "patch", "walls": "wall", "front": "wedge"}
    assert list(boundary_patches(path)) == ["inlet", "walls", "front"]
    path.write_text(path.read_text().replace("inlet", "bottom").replace("3\n(", "3 (", 1))  # a new mesh
    assert list(boundary_patches(path)) == ["bottom", "walls", "front"]
