"""A case is code (issue 11): run warns when a case's dictionaries run more than foamcouple wrote."""

import warnings

import pytest

from foamcouple.foam.case import write_foam_case
from foamcouple.foam.runner import executable_entries, warn_executable_entries
from foamcouple.scene import Scene


def test_a_generated_case_runs_nothing_else(tmp_path):
    write_foam_case(Scene(), tmp_path)
    assert executable_entries(tmp_path) == []
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_executable_entries(tmp_path)


@pytest.mark.parametrize("entry", ['functions2 { x { type systemCall; executeCalls ("touch X"); } }',
                                   "x #codeStream { code #{ #}; };", "y #calc \"1+1\";",
                                   'libs ("libparticleSources.so" "libevil.so");'])
def test_an_edited_case_warns_naming_the_entry(tmp_path, entry):
    write_foam_case(Scene(), tmp_path)
    control = tmp_path / "system" / "controlDict"
    control.write_text(control.read_text() + "\n" + entry + "\n")
    assert executable_entries(tmp_path) and executable_entries(tmp_path)[0].startswith("system/controlDict")
    with pytest.warns(UserWarning, match="run only cases you trust"):
        warn_executable_entries(tmp_path)
