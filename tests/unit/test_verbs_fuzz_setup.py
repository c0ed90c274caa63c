"""Property-based fuzz of ``foamcouple setup`` through ``foamcouple.cli.main`` in-process (issue 11).

Whatever the scene file (typed values, NaN/inf, huge and negative numbers, unicode, non-UTF-8 bytes, a
BOM, TOML syntax errors, deep nesting, 5000-digit ints), the overrides and the ``-o`` path (a file,
``/dev/null``, symlinks, a read-only parent, ``/proc/x``, a 300-character name, an undecodable name, the
current directory and its parent, $HOME, a case, a directory of someone's files), with or without
``--force``, ``main`` must

- return 0 or 2 and never raise (zero tracebacks);
- on 2, print exactly one line ``foamcouple: ...`` on stderr;
- leave no staging or moved-aside directory anywhere;
- on 2, leave every file and directory exactly as it was; on 0, change nothing outside ``-o`` (and the
  parents it created), and ``-o`` holds a ``scene.toml``.

Derandomized (tests/conftest.py): the same examples on every run. FOAMCOUPLE_FUZZ_EXAMPLES sets the count
(default 500).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
import tempfile
from dataclasses import fields
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foamcouple.cli import main
from foamcouple.verbs import ASIDE_PREFIX, STAGING_PREFIX
from foamcouple.scene import SECTIONS
from tests.conftest import tree_state

EXAMPLES = int(os.environ.get("FOAMCOUPLE_FUZZ_EXAMPLES", "500"))
SHM = Path("/dev/shm")
SANDBOX_PARENT = SHM if SHM.is_dir() and os.access(SHM, os.W_OK) else Path(tempfile.gettempdir())
CALLS = {"n": 0, "exit": {}}

KEYS = [f"{s}.{f.name}" for s, cls in SECTIONS.items() for f in fields(cls)]
BOGUS_KEYS = ["gas.velocty", "nosuch.key", "scene", "a.b.c", ".x", "scene.", "gas.é", "gas.\udcff", "x\ny.z"]

# Cheap scenes so that a valid example writes a small case (the riser defaults write 4000-cell fields).
SMALL = ["geometry.cells_radial=4", "geometry.cells_axial=8", "box.cells=2"]

SPECIAL_VALUES = [
    "10**12", "1e12", "1000000000000", "100000000000000000000000", str(2**63), str(2**63 - 1), str(-(2**63)),
    "1e308", "1e400", "-1e400", "nan", "inf", "-inf", "+nan", "0", "-0", "-1", "1", "2", "0.5", "1e-320",
    "true", "false", "[1, 2]", "{a = 1}", '"x"', "'x'", '"riser"', "box", "pipe", "riser", "off", "two-way",
    "babovsky_pairs", "9" * 5000, "1" + "0" * 400, "-1" + "0" * 400, "[" * 3000, '"\\u0000"', "x\ntouch PWNED\n#", '"a */ functions { systemCall }"',
    '#include "/etc/passwd"', "\udcff", "é", "🙂", "", " ", "1979-05-27", '"' + "a" * 65 + '"', "my riser 2",
]

value_text = st.one_of(
    st.sampled_from(SPECIAL_VALUES),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=12),
)
override = st.one_of(
    st.tuples(st.sampled_from(KEYS), value_text).map(lambda kv: f"{kv[0]}={kv[1]}"),
    st.tuples(st.sampled_from(BOGUS_KEYS), value_text).map(lambda kv: f"{kv[0]}={kv[1]}"),
    st.text(max_size=10),
).filter(lambda text: not text.startswith("-"))  # an argv item starting with '-' is an option, not an override

toml_value = st.one_of(
    st.integers(min_value=-(2**80), max_value=2**80),
    st.sampled_from([10**400, -(10**400), 2**1024, 10**4000]),  # beyond the float range (issue 32)
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["riser", "pipe", "box", "off", "one-way", "laminar", "x\ntouch PWNED\n#", "a */ b"]),
    st.lists(st.integers(), max_size=3),
)


@st.composite
def scene_file_bytes(draw) -> bytes:
    """A scene file: a typed TOML table (sometimes mangled), or raw bytes."""
    data: dict = {"scene": {"kind": draw(st.sampled_from(["box", "riser", "pipe", "nosuch"]))}}
    for key in draw(st.lists(st.sampled_from(KEYS + ["gas.velocty", "nosuch.key"]), max_size=4)):
        section, name = key.split(".")
        data.setdefault(section, {})[name] = draw(toml_value)
    data["geometry"] = {**data.get("geometry", {}), "cells_axial": 8}
    text = tomli_w.dumps(data).encode()
    mangle = draw(st.sampled_from(["none", "none", "bom", "utf16", "latin1", "truncate", "syntax", "binary",
                                   "deep", "digits", "section_is_value"]))
    if mangle == "bom":
        return b"\xef\xbb\xbf" + text
    if mangle == "utf16":
        return text.decode().encode("utf-16")
    if mangle == "latin1":
        return text + '[scene]\nname = "caf\xe9"\n'.encode("latin-1")
    if mangle == "truncate":
        return text[: draw(st.integers(0, max(0, len(text) - 1)))]
    if mangle == "syntax":
        return text + draw(st.sampled_from([b"[scene\n", b"x = = 1\n", b"[scene]\nkind = 'box'\n", b"\x00", b"a.b\n"]))
    if mangle == "binary":
        return draw(st.binary(max_size=64))
    if mangle == "deep":
        return b"v = " + b"[" * 3000 + b"]" * 3000 + b"\n"
    if mangle == "digits":
        return b"[run]\nseed = " + b"9" * 5000 + b"\n"
    if mangle == "section_is_value":
        return b'scene = "box"\n'
    return text


OUTPUTS = ["fresh", "new/nested/case", "empty", "case", "precious", "a_file", "/dev/null", "link_to_dir",
           "link_to_case", "dangling", "long", "file/sub", "/proc/foamcouple-fuzz", ".", "..", "home", "readonly",
           "undecodable", "unicode", "path_too_long"]
SCENES = ["box", "riser", "pipe", "riser-nocollisions", "file", "file", "file", "missing.toml", "a_dir",
          "link_to_file", "long.toml", "nosuch"]


@pytest.fixture(scope="module")
def readonly_dir():
    """A directory nobody can write into, also root: a read-only tmpfs mount (root) or mode 0555."""
    path = Path(tempfile.mkdtemp(prefix="fc-ro-", dir=SANDBOX_PARENT))
    mounted = False
    if os.geteuid() == 0:
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(path)],
                                 capture_output=True).returncode == 0
    else:
        path.chmod(0o555)
    try:
        yield path if (mounted or os.geteuid() != 0) else None
    finally:
        if mounted:
            subprocess.run(["umount", str(path)], capture_output=True)
        path.chmod(0o755)
        shutil.rmtree(path, ignore_errors=True)


def _populate(box: Path, scene_bytes: bytes) -> None:
    (box / "work").mkdir()
    (box / "work" / "notes.txt").write_text("mine")
    (box / "home").mkdir()
    (box / "home" / ".profile").write_text("mine")
    (box / "empty").mkdir()
    (box / "case").mkdir()
    (box / "case" / "scene.toml").write_text('[scene]\nkind = "box"\n')
    (box / "case" / "results.txt").write_text("old results")
    (box / "precious").mkdir()
    (box / "precious" / "thesis.tex").write_text("years of work")
    (box / "a_file").write_text("a file")
    (box / "link_to_dir").symlink_to(box / "empty")
    (box / "link_to_case").symlink_to(box / "case")
    (box / "dangling").symlink_to(box / "nowhere")
    (box / "a_dir").mkdir()
    (box / "scene.toml").write_bytes(scene_bytes)
    (box / "link_to_file").symlink_to(box / "scene.toml")


def _output_path(box: Path, choice: str, readonly: Path | None) -> str:
    return {
        "fresh": str(box / "fresh"),
        "new/nested/case": str(box / "new" / "nested" / "case"),
        "empty": str(box / "empty"),
        "case": str(box / "case"),
        "precious": str(box / "precious"),
        "a_file": str(box / "a_file"),
        "/dev/null": "/dev/null",
        "link_to_dir": str(box / "link_to_dir"),
        "link_to_case": str(box / "link_to_case"),
        "dangling": str(box / "dangling"),
        "long": str(box / ("c" * 300)),
        "file/sub": str(box / "a_file" / "sub"),
        "/proc/foamcouple-fuzz": "/proc/foamcouple-fuzz",
        ".": ".",
        "..": "..",
        "home": str(box / "home"),
        "readonly": str((readonly or box / "empty") / "case"),
        "undecodable": str(box / "caf\udce9"),
        "unicode": str(box / "café 🙂"),
        "path_too_long": str(box / "/".join(["d" * 250] * 20) / "case"),
    }[choice]


def _scene_arg(box: Path, choice: str) -> str:
    return {"file": str(box / "scene.toml"), "missing.toml": str(box / "missing.toml"), "a_dir": str(box / "a_dir"),
            "link_to_file": str(box / "link_to_file"), "long.toml": str(box / ("s" * 300 + ".toml"))}.get(choice, choice)


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
@given(scene_bytes=scene_file_bytes(), scene_choice=st.sampled_from(SCENES), output=st.sampled_from(OUTPUTS),
       force=st.booleans(), small=st.booleans(), overrides=st.lists(override, max_size=4))
def test_setup_never_tracebacks_and_never_half_writes(readonly_dir, scene_bytes, scene_choice, output, force, small,
                                                      overrides):
    box = Path(tempfile.mkdtemp(prefix="fc-fuzz-", dir=SANDBOX_PARENT))
    old_cwd, old_home = os.getcwd(), os.environ.get("HOME")
    try:
        _populate(box, scene_bytes)
        os.chdir(box / "work")
        os.environ["HOME"] = str(box / "home")
        out = _output_path(box, output, readonly_dir)
        argv = ["setup", _scene_arg(box, scene_choice), "-o", out, *(["--force"] if force else []),
                *(SMALL if small else []), *overrides]
        before = tree_state(box)
        ro_before = sorted(os.listdir(readonly_dir)) if readonly_dir else []
        stderr, stdout = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(stdout):
            code = main(argv)  # an exception here is a traceback for the user: the test fails with it
        CALLS["n"] += 1
        CALLS["exit"][code] = CALLS["exit"].get(code, 0) + 1
        after = tree_state(box)

        assert code in (0, 2), (argv, code, stderr.getvalue())
        leftovers = [k for k in after if os.path.basename(k).startswith((os.fsencode(STAGING_PREFIX),
                                                                          os.fsencode(ASIDE_PREFIX)))]
        assert not leftovers, (argv, leftovers)
        assert (box / "precious" / "thesis.tex").read_text() == "years of work"
        assert (box / "work" / "notes.txt").read_text() == "mine"
        assert (box / "home" / ".profile").read_text() == "mine"
        if readonly_dir:
            assert sorted(os.listdir(readonly_dir)) == ro_before
        if code == 2:
            lines = stderr.getvalue().splitlines()
            assert len(lines) == 1 and lines[0].startswith("foamcouple: "), (argv, stderr.getvalue())
            assert after == before, (argv, stderr.getvalue(), set(after) ^ set(before))
        else:
            target = Path(out).absolute()
            assert (target / "scene.toml").is_file(), argv
            rel_out = os.fsencode(os.path.relpath(target, box))
            for key in set(before) | set(after):
                if before.get(key) != after.get(key):
                    inside = key == rel_out or key.startswith(rel_out + b"/") or rel_out.startswith(key + b"/")
                    assert inside, (argv, key)
    finally:
        os.chdir(old_cwd)
        if old_home is None:
            os.environ.pop("HOME", None)
        else:
            os.environ["HOME"] = old_home
        shutil.rmtree(box, ignore_errors=True)


def test_fuzz_reached_both_outcomes():
    """The fuzz above ran its examples and exercised both successful and refused setups (runs after it)."""
    if CALLS["n"] == 0:
        pytest.skip("run together with test_setup_never_tracebacks_and_never_half_writes")
    assert CALLS["n"] >= min(EXAMPLES, 500) and set(CALLS["exit"]) == {0, 2}, CALLS
