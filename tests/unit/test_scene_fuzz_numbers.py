"""Property-based fuzz of every numeric scene key with integers far beyond the float and int64 ranges (issue 32:
``geometry.length=1`` followed by 400 zeros was an ``OverflowError`` traceback).

Each example puts an integer of 300 to 5000 digits, either sign, into one int or float key, through one way in:
a ``section.key=value`` override of ``setup``, a scene file given to ``setup``, or a case's ``scene.toml`` read by
``run --dry-run`` and ``run``. Through ``foamcouple.cli.main`` in-process, each call must never raise; a value
beyond the float range (over 308 digits) or in an int key (beyond 2**63) must return 2, print exactly one line
``foamcouple: ...`` naming the key (a scene file of a number over 4300 digits, which TOML cannot read: naming
the file), and write nothing. Derandomized (tests/conftest.py);
FOAMCOUPLE_FUZZ_EXAMPLES sets the count (default 500).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
import warnings
from dataclasses import fields
from pathlib import Path
from typing import get_type_hints

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foamcouple.cli import main
from foamcouple.scene import SECTIONS

EXAMPLES = int(os.environ.get("FOAMCOUPLE_FUZZ_EXAMPLES", "500"))
NUMERIC_KEYS = [f"{section}.{f.name}" for section, cls in SECTIONS.items() for f in fields(cls)
                if get_type_hints(cls)[f.name] in (int, float)]
INT_KEYS = {f"{section}.{f.name}" for section, cls in SECTIONS.items() for f in fields(cls)
            if get_type_hints(cls)[f.name] is int}
TOML_DIGITS = 4300  # Python's int() digit limit, which tomllib meets
SEEN: dict[str, set] = {"ways": set(), "signs": set(), "over_toml": set()}
OUTCOMES: dict[int, int] = {}  # exit code -> calls


@st.composite
def huge_integer(draw) -> str:
    """An integer's text of 300 to 5000 digits, either sign, of a few digit patterns."""
    digits = draw(st.one_of(st.sampled_from([300, 308, 309, 310, 400, TOML_DIGITS, TOML_DIGITS + 1, 5000]),
                            st.integers(min_value=300, max_value=5000)))  # the edges, and any between
    body = draw(st.sampled_from(["0", "9", "123456789", "31415926535897932384626"]))
    text = str(draw(st.integers(1, 9))) + (body * (digits // len(body) + 1))[: digits - 1]
    return draw(st.sampled_from(["", "-", "+"])) + text


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _beyond_float(value: str) -> bool:
    digits = value.lstrip("+-")
    return len(digits) > 309 or (len(digits) == 309 and int(digits) >= 2**1024)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.data_too_large])
@given(key=st.sampled_from(NUMERIC_KEYS), value=huge_integer(), way=st.sampled_from(["override", "file", "case"]),
       kind=st.sampled_from(["box", "riser", "pipe"]))
def test_a_huge_integer_in_any_numeric_key_is_one_line(key, value, way, kind):
    """Refused (2, one line, nothing written) unless the key is a float key and the number within the float
    range (300 to 308 digits: 1e300 is a float; a key the scene does not use may take it); then 0, and only
    ``setup`` writes, its case."""
    box = Path(tempfile.mkdtemp(prefix="fc-fuzz-numbers-"))
    try:
        section, name = key.split(".")
        must_refuse = key in INT_KEYS or _beyond_float(value)
        toml = (f'[scene]\nkind = "{kind}"\n' if section != "scene" else "") + f"\n[{section}]\n{name} = {value}\n"
        if way == "override":
            calls = [["setup", kind, "-o", str(box / "case"), f"{key}={value}"]]
        elif way == "file":
            (box / "scene.toml").write_text(toml)
            calls = [["setup", str(box / "scene.toml"), "-o", str(box / "case")]]
        else:
            (box / "case").mkdir()
            (box / "case" / "scene.toml").write_text(toml)
            calls = [["run", "--dry-run", str(box / "case")], ["run", str(box / "case")]]
        before = _files(box)
        for argv in calls:
            stderr = io.StringIO()
            with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()), \
                    warnings.catch_warnings():
                warnings.simplefilter("error", RuntimeWarning)  # numpy's overflow warnings would reach the user
                code = main(argv)  # an exception here is a traceback for the user: the test fails with it
            OUTCOMES[code] = OUTCOMES.get(code, 0) + 1
            if code == 0:
                assert not must_refuse, (argv[:2], key, value[:20], len(value))
                if argv[0] == "run":  # --dry-run accepted it: a real run is not this test's business
                    break
                assert (box / "case" / "scene.toml").is_file()
                continue
            lines = stderr.getvalue().splitlines()
            assert code == 2 and len(lines) == 1 and lines[0].startswith("foamcouple: "), (argv[:2], key, lines)
            over_toml = len(value.lstrip("+-")) > TOML_DIGITS and way != "override"
            if must_refuse:  # refused for this very value (else any one line: a check across keys, say)
                assert ("not valid TOML" in lines[0]) if over_toml else (f"{key} = " in lines[0]), (key, lines[0][:200])
                SEEN["over_toml"].add(over_toml)
            assert len(lines[0]) < 1000, lines[0][:200]
            assert _files(box) == before, argv[:2]
        SEEN["ways"].add(way)
        SEEN["signs"].add(value[0] if value[0] in "+-" else "")
    finally:
        shutil.rmtree(box, ignore_errors=True)


def test_the_fuzz_reached_every_way_in():
    """The fuzz above tried every way in, sign, and numbers both under and over TOML's digit limit."""
    if not SEEN["ways"]:
        pytest.skip("run together with test_a_huge_integer_in_any_numeric_key_is_one_line")
    assert SEEN == {"ways": {"override", "file", "case"}, "signs": {"", "-", "+"}, "over_toml": {True, False}}, SEEN
