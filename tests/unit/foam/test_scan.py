"""The scan of a case for code OpenFOAM would run (issue 32; issue 11 before it): each way a case can make
OpenFOAM run code is named, including the four a hostile tester used to sidestep the regex scan it replaces
(a subfolder include, ``$FOAM_CASE``, a file past 1 MB, ``libs`` through a macro); every case foamcouple writes
scans clean."""

import os
import re
import shutil
import warnings

import pytest

from foamcouple.case import Case
from foamcouple import verbs
from foamcouple.foam.scan import executable_entries, warn_executable_entries
from foamcouple.scene import load_scene

#: The environment OpenFOAM runs with (the runner sets WM_PROJECT_DIR the same way).
ENV = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
HEADER = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object %s;\n}\n"
CODED = "evil { type coded; libs (\"libutilityFunctionObjects.so\"); name evil; codeExecute #{ system(\"touch X\"); #}; }"
SYSTEM_CALL = 'evil { type systemCall; executeCalls ("touch X"); }'


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    """The built-in riser as ``foamcouple setup`` writes it (two-way: controlDict loads the fvOption)."""
    case = tmp_path_factory.mktemp("template") / "riser"
    verbs.setup(load_scene("riser", ["geometry.cells_radial=4", "geometry.cells_axial=8"]), case)
    return case


@pytest.fixture
def case(template, tmp_path):
    """A fresh copy of the riser case to edit."""
    return shutil.copytree(template, tmp_path / "case", symlinks=True)


def scan(case):
    return executable_entries(Case(case), ENV)


def append(path, text):
    path.write_text(path.read_text() + "\n" + text + "\n")


def into_boundary_field(field, text):
    """``text`` as the first entry of the field file's boundaryField."""
    field.write_text(field.read_text().replace("boundaryField\n{", "boundaryField\n{\n" + text + "\n", 1))


def set_libs(case, text):
    """controlDict's ``libs`` entry (foamcouple's fvOption) replaced by ``text``."""
    control = case / "system" / "controlDict"
    control.write_text(control.read_text().replace('libs ("libparticleSources.so");', text, 1))


def add_function(case, text):
    """``text`` as one more entry of controlDict's ``functions`` (the case's system/functions file)."""
    append(case / "system" / "functions", text)


def only(found, file):
    """The one finding of ``file``: a single, precise report."""
    mine = [line for line in found if line.startswith(f"{file}: ")]
    assert len(mine) == 1, found
    return mine[0]


# -- the four sidesteps of the regex scan ------------------------------------------------------------------------

def test_a_subfolder_file_pulled_in_by_include(case):
    (case / "system" / "sub").mkdir()
    (case / "system" / "sub" / "calls").write_text(SYSTEM_CALL)  # no header: OpenFOAM reads it only as an include
    add_function(case, '#include "sub/calls"')
    assert "evil.type systemCall" in only(scan(case), "system/sub/calls")


@pytest.mark.parametrize("name", ['"$FOAM_CASE/extra/calls"', '"<case>/extra/calls"', '"${FOAM_CASE}/extra/calls"',
                                  '"../extra/calls"'])
def test_an_include_outside_the_scanned_directories(case, name):
    (case / "extra").mkdir()
    (case / "extra" / "calls").write_text(SYSTEM_CALL)
    add_function(case, f"#include {name}")
    assert "evil.type systemCall" in only(scan(case), "extra/calls")


def test_a_file_past_1_mb_with_the_entry_at_its_end(case):
    control = case / "system" / "controlDict"
    append(control, "// " + "x" * 1_200_000 + "\n" + 'functions2 { x { libs ("libevil.so"); } }')
    assert control.stat().st_size > 1_000_000
    assert "functions2.x.libs loads libevil.so" in only(scan(case), "system/controlDict")


def test_a_second_libs_entry_is_named_and_the_first_counted_as_unread(case):
    append(case / "system" / "controlDict", 'libs ("libevil.so");')
    found = scan(case)
    assert "system/controlDict: libs loads libevil.so" in found
    assert any(line.startswith("system/controlDict: could not be checked (Duplicate") for line in found), found


def test_a_large_field_with_a_coded_patch_after_its_values(case):
    field = case / "0" / "U"
    values = "\n".join("(0.123456 0.123456 1.23456)" for _ in range(60_000))
    text = re.sub(r"^internalField.*$", f"internalField nonuniform List<vector> 60000\n(\n{values}\n);",
                  field.read_text(), count=1, flags=re.M)
    field.write_text(text)
    into_boundary_field(field, "spare { type codedFixedValue; value uniform (0 0 0); name w; "
                               "code #{ operator==(vector::zero); #}; }")
    assert field.stat().st_size > 1_000_000
    found = scan(case)
    assert any(line.startswith("0/U: boundaryField.spare.type codedFixedValue") for line in found), found


@pytest.mark.parametrize("libs", ['myLibs ("libevil.so");\nlibs $myLibs;',
                                  'sub { inner ("libevil.so"); }\nlibs $sub.inner;',
                                  'sub { inner ("libevil.so"); }\nlibs $:sub.inner;',
                                  'libs ($extra "libparticleSources.so");\nextra "libevil.so";',
                                  "libs $undefined;"])
def test_libs_through_a_macro(case, libs):
    set_libs(case, libs)
    assert "libs loads" in only(scan(case), "system/controlDict")


def test_libs_through_a_macro_naming_foamcouple_s_own_library_is_clean(case):
    set_libs(case, 'mine ("libparticleSources.so");\nlibs $mine;')
    assert scan(case) == []


# -- the other ways to run code ----------------------------------------------------------------------------------

@pytest.mark.parametrize("file, text, expected", [
    ("system/controlDict", 'functions2 { x { libs libevil.so; } }', "x.libs loads libevil.so"),
    ("system/controlDict", 'functions2 { x { libs ("libparticleSources.so" "libevil.so"); } }', "x.libs loads"),
    ("system/controlDict", '".*" ("libevil.so");', '".*" loads libevil.so'),
    ("system/controlDict", 'x #calc "1 + 1";', "x #calc"),
    ("system/controlDict", "two #calc \"2\";", "two #calc"),
    ("system/functions", CODED, "evil.type coded"),
    ("system/functions", SYSTEM_CALL, "evil.type systemCall"),
    ("system/functions", "#includeFunc streamlines(libs=(libevil.so))", "argument libs="),
    ("system/fvOptions", "heat { type scalarCodedSource; selectionMode all; fields (k); name heat; "
                         "codeAddSup #{ #}; }", "heat.type scalarCodedSource"),
    ("constant/transportProperties", 'extra { libs ("libevil.so"); }', "extra.libs loads libevil.so"),
    ("0/p", 'spare { type fixedValue; value uniform 0; libs ("libevil.so"); }', "boundaryField.spare.libs loads"),
])
def test_an_entry_that_runs_code_is_named(case, file, text, expected):
    path = case / file
    if file.startswith("0/"):
        into_boundary_field(path, text)
    else:
        append(path, text)
    found = scan(case)
    assert any(line.startswith(f"{file}: ") and expected in line for line in found), found


def test_codestream_in_0_is_reported_with_its_line(case):
    field = case / "0" / "U"
    field.write_text(re.sub(r"^internalField.*$", 'internalField #codeStream { code #{ os << "uniform (0 0 0)"; #}; };',
                            field.read_text(), count=1, flags=re.M))
    line = only(scan(case), "0/U")
    assert "could not be checked" in line and "#codeStream" in line


def test_the_latest_time_directory_is_read_too(case):
    (case / "143").mkdir()
    field = (case / "0" / "p").read_text().replace("uniform 0;", 'uniform #calc "0";', 1)
    (case / "143" / "p").write_text(field)
    assert "#calc" in only(scan(case), "143/p")


def test_include_func_of_a_case_file_holding_a_coded_object(case):
    (case / "outside").mkdir()
    (case / "outside" / "evilFunc").write_text(CODED)
    (case / "system" / "localFunc").write_text(CODED)
    add_function(case, '#includeFunc localFunc\n#includeFunc "../outside/evilFunc"')
    found = scan(case)
    assert "evil.type coded" in only([f for f in found if "type" in f], "system/localFunc")
    assert "evil.type coded" in only([f for f in found if "type" in f], "outside/evilFunc")


def test_include_etc_of_an_installed_file_is_clean(case):
    into_boundary_field(case / "0" / "U", '#includeEtc "caseDicts/setConstraintTypes"')
    add_function(case, "#includeFunc streamlines")
    assert scan(case) == []


def test_a_file_that_includes_itself_is_read_once(case):
    (case / "extra").mkdir()
    (case / "extra" / "loop").write_text('#include "loop"\n' + SYSTEM_CALL)
    add_function(case, '#include "$FOAM_CASE/extra/loop"')
    append(case / "system" / "controlDict", '#includeIfPresent "controlDict"')
    assert "evil.type systemCall" in only(scan(case), "extra/loop")


def test_an_include_of_a_missing_file_is_left_out(case):
    add_function(case, '#include "missing"\n#includeIfPresent "$FOAM_CASE/nothing/here"')
    assert scan(case) == []


def test_a_dictionary_that_is_not_utf8_could_not_be_checked(case):
    path = case / "constant" / "transportProperties"
    path.write_bytes(path.read_bytes() + b'\nnote "caf\xe9";\n')
    assert "could not be checked" in only(scan(case), "constant/transportProperties")


def test_binary_data_is_checked_where_openfoam_reads_it_as_a_dictionary(case):
    blob = bytes(range(256)) * 64
    (case / "constant" / "triSurface").mkdir()
    (case / "constant" / "triSurface" / "part.stl").write_bytes(blob)  # a surface: never a dictionary
    assert scan(case) == []
    (case / "system" / "blob").write_bytes(blob)
    add_function(case, '#include "blob"')
    assert "could not be checked" in only(scan(case), "system/blob")


@pytest.mark.parametrize("text", ["broken { type fixedValue;", "#ifeq $a b\nlibs (x);\n#endif",
                                  'libs ("libparticleSources.so");\nlibs ("libparticleSources.so");'])
def test_an_unparsable_dictionary_could_not_be_checked(case, text):
    append(case / "system" / "controlDict", text)
    found = scan(case)
    assert any(line.startswith("system/controlDict: could not be checked") for line in found), found


def test_a_symlinked_subdirectory_is_followed(case, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "calls").write_text(HEADER % "calls" + SYSTEM_CALL)
    (case / "system" / "linked").symlink_to(elsewhere)
    (elsewhere / "loop").symlink_to(elsewhere)  # a directory cycle: each directory once
    assert "evil.type systemCall" in only(scan(case), "system/linked/calls")


# -- the warning, and the cases foamcouple writes ----------------------------------------------------------------

def test_the_warning_names_the_entries(case):
    append(case / "system" / "controlDict", 'libs ("libevil.so");')
    with pytest.warns(UserWarning, match=r"system/controlDict: libs loads libevil\.so.*run only cases you trust"):
        warn_executable_entries(Case(case), ENV)


@pytest.mark.parametrize("name, overrides", [
    ("riser", []),  # two-way: fvOptions and controlDict's libs
    ("riser", ["coupling.mode=off"]),
    ("riser", ["coupling.mode=one-way"]),
    ("riser", ["gas.solver=particleSimpleFoam"]),
    ("pipe", []),
    ("tsuji-eta1", []),  # the vertical_pipe kind
])
def test_every_case_foamcouple_writes_scans_clean(tmp_path, name, overrides):
    case = tmp_path / "case"
    verbs.setup(load_scene(name, ["geometry.cells_radial=4", "geometry.cells_axial=8", *overrides]), case)
    assert scan(case) == []
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_executable_entries(Case(case), ENV)

