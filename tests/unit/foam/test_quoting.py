"""No scene input runs code (issue 11): the payloads that ran commands through ``scene.name`` are refused
by the scene, and even a name that got past it is neutralised by the one quoting function per target
(foamcouple/foam/quoting.py): every generated dictionary parses with ``foamDictionary`` to exactly what a
plain name gives, and ``Allrun`` runs only the OpenFOAM commands it lists.
"""

from __future__ import annotations

import dataclasses
import os
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

from foamcouple.errors import FoamcoupleError
from foamcouple.foam import library
from foamcouple.foam.case import write_foam_case
from foamcouple.foam.quoting import foam_comment, foam_number, foam_string, foam_word, shell_comment, shell_quote
from foamcouple.scene import SceneInfo, load_scene

PAYLOADS = [
    "x\ntouch PWNED\n#",
    'x */ functions { pwn { type systemCall; executeCalls ("touch PWNED"); writeCalls ("touch PWNED"); } } /* y',
    '#include "/etc/passwd"',
    'x */ #include "/etc/passwd" /* y',
    "x'; touch PWNED; echo '",
    "$(touch PWNED)`touch PWNED`",
    "a // b \\\n#calc \"system(\\\"touch PWNED\\\")\"",
    "#codeStream { code #{ system(\"touch PWNED\"); #}; }",
]
FOAM_DICTIONARY = Path("/usr/bin/foamDictionary")


@pytest.mark.parametrize("payload", PAYLOADS + ["a" * 65, "", "   ", "tab\there", "café"])
def test_scene_refuses_unsafe_names(payload):
    with pytest.raises(FoamcoupleError, match=r"scene\.name .*A-Z a-z 0-9 \. _ \+ - and space"):
        load_scene("riser", [f"scene.name={payload}"])


def test_scene_accepts_plain_names():
    assert load_scene("riser", ["scene.name=my riser-2.b_c+d"]).scene.name == "my riser-2.b_c+d"
    assert load_scene("riser", ["scene.name=" + "a" * 64]).scene.name == "a" * 64


@pytest.mark.parametrize("payload", PAYLOADS)
def test_quoting_functions_neutralise(payload):
    comment = foam_comment(payload)
    assert not {"*/", "/*", "//", "#", "\n", "\\"} & {s for s in ("*/", "/*", "//", "#", "\n", "\\") if s in comment}
    assert "\n" not in shell_comment(payload)
    assert shlex.split(shell_quote(payload)) == [payload]
    with pytest.raises(FoamcoupleError):
        foam_word(payload)


def test_foam_string_and_number():
    assert foam_string('a "b" \\c') == '"a \\"b\\" \\\\c"'
    for bad in ("a\nb", "$HOME/x", "\x00"):
        with pytest.raises(FoamcoupleError):
            foam_string(bad)
    assert foam_number(8.0, ".12g") == "8" and foam_number(3) == "3" and foam_number(1e-5, "g") == "1e-05"
    for bad in (float("nan"), float("inf"), True, "1"):
        with pytest.raises(FoamcoupleError):
            foam_number(bad)


def _case_with_name(tmp_path: Path, name: str, label: str) -> Path:
    """A riser case written for a scene whose name bypassed the scene's check (the quoting must hold)."""
    mode = "two-way" if library.is_current() else "off"
    scene = load_scene("riser", ["geometry.cells_axial=8", "geometry.cells_radial=4", f"coupling.mode={mode}",
                                 "run.np=2"])
    scene = dataclasses.replace(scene, scene=SceneInfo(name=name, kind="riser"))
    case = tmp_path / label
    write_foam_case(scene, case)
    return case


def _dictionaries(case: Path) -> list[Path]:
    return sorted(p for p in case.rglob("*") if p.is_file() and p.parent.name in ("system", "constant", "0"))


@pytest.mark.skipif(not FOAM_DICTIONARY.is_file(), reason="OpenFOAM's foamDictionary not installed (make system)")
@pytest.mark.parametrize("payload", PAYLOADS)
def test_dictionaries_parse_to_the_same_entries_as_a_plain_name(tmp_path, payload):
    plain = _case_with_name(tmp_path, "plain", "plain")
    hostile = _case_with_name(tmp_path, payload, "hostile")
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    files = _dictionaries(hostile)
    assert {p.name for p in files} >= {"controlDict", "fvSolution", "blockMeshDict", "decomposeParDict", "U"}
    for path in files:
        expanded = []
        for case in (plain, hostile):
            proc = subprocess.run([str(FOAM_DICTIONARY), "-expand", str(path.relative_to(hostile))],
                                  capture_output=True, text=True, env=env, cwd=case)
            assert proc.returncode == 0, (path, proc.stderr[-500:])
            expanded.append(proc.stdout)
        assert expanded[0] == expanded[1], path
        assert "systemCall" not in expanded[1] and "root:" not in expanded[1]
    assert not list(tmp_path.rglob("PWNED"))


@pytest.mark.parametrize("payload", PAYLOADS)
def test_allrun_runs_nothing_but_its_commands(tmp_path, payload):
    case = _case_with_name(tmp_path, payload, "hostile")
    stubs = tmp_path / "bin"
    stubs.mkdir()
    calls = tmp_path / "calls.txt"
    for name in ("blockMesh", "checkMesh", "simpleFoam", "decomposePar", "reconstructPar", "mpirun", "foamcouple",
                 "touch", "python3", "echo"):
        (stubs / name).write_text(f'#!/bin/sh\necho "{name} $*" >> "{calls}"\n'
                                  + ('echo /nonexistent/libdir\n' if name == "foamcouple" else ""))
        (stubs / name).chmod(0o755)
    sh = shutil.which("sh")
    env = {"PATH": f"{stubs}:/usr/bin:/bin", "HOME": str(tmp_path)}
    # /usr/bin has a real touch: a stub earlier on PATH records any attempt to run it
    found = ["foamcouple libdir"] if library.is_current() else []
    mesh, gas = ["blockMesh", "checkMesh"], ["decomposePar -force", "mpirun -np 2 simpleFoam -parallel",
                                            "reconstructPar -latestTime"]
    coupled = ["foamcouple run .", "foamcouple post ."] if library.is_current() else gas
    for step, expected in ((), found + mesh + coupled), (("gas",), found + mesh + gas):
        calls.unlink(missing_ok=True)
        proc = subprocess.run([sh, str(case / "Allrun"), *step], capture_output=True, text=True, env=env,
                              cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert [line.strip() for line in calls.read_text().splitlines()] == expected
    assert not list(tmp_path.rglob("PWNED"))
