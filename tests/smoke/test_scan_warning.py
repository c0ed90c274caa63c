"""``foamcouple run`` warns before OpenFOAM runs code that a case's dictionaries hide where the regex scan of
issue 11 did not look (issue 32): a ``systemCall`` function object in a ``system/`` subfolder file that
controlDict pulls in by ``#include``. The warning comes on stderr and the run goes on (a warning, not a
refusal; simpleFoam itself declines a systemCall when run as root, as CI is, and runs it otherwise)."""

import pytest

pytestmark = pytest.mark.openfoam

CALLS = """calls
{
    type            systemCall;
    libs            ("libutilityFunctionObjects.so");
    executeCalls    ("touch ran-by-systemCall");
    writeCalls      ();
    endCalls        ();
}
"""


def test_run_warns_of_a_system_call_in_an_included_subfolder_file(tmp_path, cli):
    case = tmp_path / "case"
    proc = cli("setup", "riser", "-o", str(case), "coupling.mode=off", "geometry.cells_radial=4",
               "geometry.cells_axial=8", "gas.max_iterations=2")
    assert proc.returncode == 0, proc.stderr
    (case / "system" / "extra").mkdir()
    (case / "system" / "extra" / "calls").write_text(CALLS)
    control = case / "system" / "controlDict"
    control.write_text(control.read_text().replace('#include "functions"',
                                                   '#include "functions"\n    #include "extra/calls"'))

    proc = cli("run", str(case))

    assert proc.returncode == 0, proc.stderr
    warning = [line for line in proc.stderr.splitlines() if "run only cases you trust" in line]
    assert len(warning) == 1, proc.stderr
    assert warning[0].startswith("foamcouple: warning: ")
    assert "system/extra/calls: calls.type systemCall" in warning[0]
    assert "calls.libs loads libutilityFunctionObjects.so" in warning[0]
