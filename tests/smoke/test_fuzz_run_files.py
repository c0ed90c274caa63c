"""Property-based fuzz of ``foamcouple post`` and ``foamcouple run`` over a finished case's damaged files (issue 11).

One tiny coupled riser (4 x 10 cells, 300 parcels, two outer iterations: about 3 s with real OpenFOAM) and one
tiny box are run to the end once per module. Each example copies the finished case (into /dev/shm), damages one
to three of the files these commands read back, and calls ``foamcouple.cli.main`` in-process:

* riser: ``checkpoint.npz``, ``statistics.npz`` (also missing on a finished case), ``coupling.json``,
  ``history.csv``, ``particles/particles.vtp.series``, and (removed whole: issue 32) what setup wrote that a run
  needs, ``0/``, ``system/controlDict``, ``system/blockMeshDict``; box: ``box.csv``, ``summary.json``;
* damage: delete, empty, truncate at a drawn offset, drawn random bytes, flipped bytes, appended bytes, a
  directory in its place, and valid-but-wrong content: an npz with an array dropped, of the wrong shape or
  dtype (strings, pickled objects, complex), NaN/inf/negative values, cell ids out of range, the checkpoint's
  meta data of the wrong type or out of range; JSON of the wrong type or with a key of the wrong type; a CSV
  with a column missing, a non-numeric cell, ragged rows, non-UTF-8 or NUL bytes; a series naming a missing,
  foreign or path-escaping file;
* commands: ``post``, ``run`` (a finished case runs no outer iteration: it validates the checkpoint, reads the
  gas back and writes ``coupling.json`` and ``history.csv`` again from the checkpoint), or
  ``run`` then ``post``.

Asserted for every command: ``main`` returns 0 or 2 (``run`` also 3, the documented NOT-converged exit of this
two-iteration riser) and never raises (zero tracebacks); no temp or staging file (``.NAME.*.tmp`` of
``foamcouple/atomic.py``, ``.tmp_*`` of the particle writer) is left. On 2: exactly one stderr line
``foamcouple: ...`` naming the damaged file (or, for a checkpoint pointing at an older time, the newer time
directories) and the way out (``foamcouple run ...`` or ``--restart``), and the case byte for byte unchanged but
for what the command documents it writes (post: nothing, it checks every file before writing; run: its
``run.lock``, the ``summary.json`` it supersedes (deleted when it starts), and ``coupling.json``/``history.csv``
when writing the other one failed). On success: nothing changed but the command's outputs (post: its
``summary.json``, a JSON object, the PNGs and ``report.html``, a box's summary.json too, with its provenance; run:
``coupling.json``, ``history.csv`` and ``run.lock``).

Example count: 500 by default, the issue's CI minimum (FOAMCOUPLE_FUZZ_EXAMPLES overrides it). Refused
examples cost ~20 ms, those that get through draw five plots (~0.5 s) or read the gas back (~0.4 s with foamToVTK before issue 33): measured on
the 2-core test machine, 250 examples (312 commands: post 0/2 = 56/145, run 2/3 = 41/70) took 55-63 s plus
8 s for the two cases, so 500 take about 2 minutes. Derandomized
(tests/conftest.py): the same examples on every run.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from foamcouple.cli import main
from tests.conftest import foamcouple_cli

pytestmark = pytest.mark.openfoam

EXAMPLES = int(os.environ.get("FOAMCOUPLE_FUZZ_EXAMPLES", "500"))
SHM = Path("/dev/shm")
SANDBOX_PARENT = SHM if SHM.is_dir() and os.access(SHM, os.W_OK) else Path(tempfile.gettempdir())
OUT = "postProcessing/foamcouple"
TINY_RISER = ("geometry.cells_radial=4", "geometry.cells_axial=10", "particles.parcels=300",
              "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1", "coupling.averaging_time=0.2",
              "coupling.max_iterations=2", "gas.max_iterations=300")
TINY_BOX = ("particles.parcels=400", "box.cells=2", "box.end_time=0.01", "box.output_interval=2")
RISER_FILES = [f"{OUT}/checkpoint.npz", f"{OUT}/statistics.npz", f"{OUT}/coupling.json", f"{OUT}/history.csv",
               f"{OUT}/particles/particles.vtp.series"]
#: what setup wrote that a run needs (issue 32: a removed 0/ was an IndexError in the coupled run): removed whole
SETUP_TARGETS = ["0", "system/controlDict", "system/blockMeshDict"]
BOX_FILES = [f"{OUT}/box.csv", f"{OUT}/summary.json"]
POST_WRITES = {"riser": {f"{OUT}/{n}" for n in ("summary.json", "alpha_axial.png", "alpha_radial.png",
                                                 "convergence.png", "particles_snapshot.png", "report.html")},
               "box": {f"{OUT}/box_temperature.png", f"{OUT}/summary.json", f"{OUT}/report.html"}}  # + provenance
RUN_READ_BACK = re.compile(rf"^{OUT}/run\.lock$")
# a finished run writes the first two again (checkpoint); every run, refused ones too, appends to its log and
# ends its status (issue 15)
RUN_WRITES = {f"{OUT}/coupling.json", f"{OUT}/history.csv", "log.foamcouple", f"{OUT}/status.json",
              f"{OUT}/summary.json"}  # every run deletes the summary it supersedes when it starts (README, Safety)
TEMP = re.compile(r"^\..*\.tmp$|^\.tmp_|^\.foamcouple-(staging|old)-")
STATS = {"examples": 0, "codes": {}}


def _build(root: Path, scene: str, overrides, run_code) -> Path:
    case = root / scene
    assert foamcouple_cli("setup", scene, "-o", str(case), *overrides).returncode == 0
    proc = foamcouple_cli("run", str(case))
    assert proc.returncode == run_code, proc.stdout + proc.stderr
    proc = foamcouple_cli("post", str(case))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return case


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> dict[str, Path]:
    """The two finished cases: a riser NOT converged after its two outer iterations (exit 3), and a box."""
    root = tmp_path_factory.mktemp("finished")
    return {"riser": _build(root, "riser", TINY_RISER, 3), "box": _build(root, "box", TINY_BOX, 0)}


# --- damage -----------------------------------------------------------------------------------------------------

JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**70), 2**70) | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=6,
)
WRONG_ARRAYS = ["drop", "truncate", "extend", "flatten", "add_axis", "scalar", "nan", "inf", "negative", "strings",
                "objects", "complex", "bool", "float32", "extra", "empty_batches"]
META_EDITS = {
    "gas_time": ["-1", "0", "1e400", "nan", "..", "", "51", "92.0", 92, None],
    "iteration": [0, -1, True, "2", 1.5, None],
    "converged": ["yes", None, 1, True],
    "history": ["x", {}, None, [1, 2]],
    "failed": [[], "x", {"nosuch": "x"}, {"alpha": 5}, {}],
    "fingerprint": ["", 5, "0" * 64],
    "wall_time": ["1", None, [1]],
    "gas_only_dp": ["x", [1], {}],
    "budget": [[1], "x", 5],
}


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def _savez(path: Path, arrays: dict) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())


def _wrong_array(draw, arrays: dict[str, np.ndarray]) -> dict:
    names = sorted(k for k in arrays if k != "meta")
    name = draw(st.sampled_from(names))
    how = draw(st.sampled_from(WRONG_ARRAYS))
    a = arrays[name]
    index = draw(st.integers(0, max(0, a.size - 1)))
    if how == "drop":
        arrays.pop(name)
    elif how == "truncate":
        arrays[name] = a[: draw(st.integers(0, max(0, len(a) - 1)))] if a.ndim else a
    elif how == "extend":
        arrays[name] = np.concatenate([a, a[:1]]) if a.ndim and len(a) else np.zeros(3)
    elif how == "flatten":
        arrays[name] = a.reshape(-1)
    elif how == "add_axis":
        arrays[name] = a[..., None]
    elif how == "scalar":
        arrays[name] = np.array(draw(st.floats(allow_nan=True, allow_infinity=True)))
    elif how in ("nan", "inf", "negative"):
        b = a.astype(float).copy()
        if b.size:
            b.flat[index] = {"nan": np.nan, "inf": np.inf, "negative": -1e30}[how]
        arrays[name] = b.astype(a.dtype) if how == "negative" and a.dtype.kind in "iu" else b
    elif how == "strings":
        arrays[name] = np.full(a.shape, "x")
    elif how == "objects":
        arrays[name] = np.array([None, {"a": 1}], dtype=object)  # pickled: np.load(allow_pickle=False) refuses
    elif how == "complex":
        arrays[name] = a.astype(complex)
    elif how == "bool":
        arrays[name] = a.astype(bool)
    elif how == "float32":
        arrays[name] = a.astype(np.float32)
    elif how == "extra":
        arrays["surprise"] = np.zeros(3)
    elif how == "empty_batches":
        arrays[name] = np.zeros((0, *a.shape[1:])) if a.ndim else a
    if name == "cloud_cell" and draw(st.booleans()):
        cells = a.copy()
        if cells.size:
            cells.flat[index] = draw(st.sampled_from([40, 10**8, -2, 2**31 - 1, -(2**31)]))
        arrays[name] = cells
    return arrays


def _damage_checkpoint(draw, path: Path) -> str:
    arrays = _arrays(path)
    meta = json.loads(str(arrays["meta"]))
    what = draw(st.sampled_from(["meta", "meta", "arrays", "meta_text", "meta_type", "no_meta"]))
    if what == "meta":
        key = draw(st.sampled_from(sorted(META_EDITS)))
        if draw(st.integers(0, 5)) == 0:
            meta.pop(key)
        else:
            meta[key] = draw(st.sampled_from(META_EDITS[key]))
        arrays["meta"] = np.array(json.dumps(meta))
    elif what == "arrays":
        arrays = _wrong_array(draw, arrays)
    elif what == "meta_text":
        arrays["meta"] = np.array(draw(st.sampled_from(["{", "", "NaN", "[]", '"x"', "{}", "1" * 5000])))
    elif what == "meta_type":
        arrays["meta"] = np.zeros(3)
    else:
        arrays.pop("meta")
    _savez(path, arrays)
    return f"checkpoint {what}"


def _damage_statistics(draw, path: Path) -> str:
    arrays = _wrong_array(draw, _arrays(path))
    _savez(path, arrays)
    return "statistics arrays"


def _damage_json(draw, path: Path, kind: str) -> str:
    data = json.loads(path.read_text())
    what = draw(st.sampled_from(["value", "key", "drop", "whole", "text"]))
    if kind == "series":
        what = draw(st.sampled_from([what, "name", "name", "entries"]))
    if what == "value" and isinstance(data, dict) and data:
        data[draw(st.sampled_from(sorted(data)))] = draw(JSON_VALUES)
    elif what == "key":
        data[draw(st.text(max_size=6))] = draw(JSON_VALUES)
    elif what == "drop" and isinstance(data, dict) and data:
        data.pop(draw(st.sampled_from(sorted(data))))
    elif what == "whole":
        data = draw(JSON_VALUES)
    elif what == "text":
        path.write_bytes(draw(st.sampled_from([b"{", b"[" * 5000, b"NaN", b"\xff\xfe{}", b"{}\x00", b'{"a": 1e99999}',
                                               b"1" * 5000])))
        return f"{kind} text"
    elif what == "name":
        entry = {"name": draw(st.sampled_from(["particles_9999.vtp", "../checkpoint.npz", "../../../../scene.toml",
                                               "/etc/passwd", "", ".", "..", "particles.vtp.series", 5, None,
                                               "particles_0000.vtp"])),
                 "time": draw(st.sampled_from([0.1, "x", None, float("nan")]))}
        data = {"file-series-version": "1.0", "files": [entry]}
    elif what == "entries":
        data = {"file-series-version": "1.0", "files": draw(st.sampled_from([[], {}, "x", [1], [{}], [None]]))}
    path.write_text(json.dumps(data))
    return f"{kind} {what}"


def _damage_csv(draw, path: Path) -> str:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    what = draw(st.sampled_from(["drop_column", "cell", "ragged", "header_only", "extra_column", "bytes",
                                 "reorder"]))
    header = rows[0]
    column = draw(st.integers(0, len(header) - 1))
    if what == "drop_column":
        rows = [r[:column] + r[column + 1:] for r in rows]
    elif what == "cell" and len(rows) > 1:
        row = draw(st.integers(1, len(rows) - 1))
        rows[row][column] = draw(st.sampled_from(["abc", "", "nan", "inf", "1e999", "1.5", "-1", "True", "\u00e9",
                                                  "0x10", "1,2"]))
    elif what == "ragged" and len(rows) > 1:
        row = draw(st.integers(1, len(rows) - 1))
        rows[row] = rows[row][: draw(st.integers(0, len(rows[row]) - 1))]
    elif what == "header_only":
        rows = rows[:1]
    elif what == "extra_column":
        rows = [r + ["x"] for r in rows]
    elif what == "reorder":
        order = draw(st.permutations(range(len(header))))
        rows = [[r[i] for i in order] if len(r) == len(header) else r for r in rows]
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    data = buffer.getvalue().encode()
    if what == "bytes":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.sampled_from([b"\x00", b"\xff", b"\xe9", b"\r", b'"'])) + data[at:]
    path.write_bytes(data)
    return f"csv {what}"


def _damage(draw, path: Path) -> str:
    """Damage one file; returns a word for the failure message."""
    raw = path.read_bytes()
    how = draw(st.sampled_from(["delete", "empty", "truncate", "random", "flip", "append", "directory",
                                "valid_but_wrong", "valid_but_wrong", "valid_but_wrong"]))
    if how == "delete":
        path.unlink()
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "truncate":
        path.write_bytes(raw[: draw(st.integers(0, max(0, len(raw) - 1)))])
    elif how == "random":
        path.write_bytes(draw(st.binary(max_size=256)))
    elif how == "flip":
        data = bytearray(raw)
        for _ in range(draw(st.integers(1, 4))):
            data[draw(st.integers(0, len(data) - 1))] ^= draw(st.integers(1, 255))
        path.write_bytes(bytes(data))
    elif how == "append":
        path.write_bytes(raw + draw(st.binary(min_size=1, max_size=64)))
    elif how == "directory":
        path.unlink()
        path.mkdir()
    else:
        name = path.name
        if name == "checkpoint.npz":
            return _damage_checkpoint(draw, path)
        if name == "statistics.npz":
            return _damage_statistics(draw, path)
        if name.endswith(".csv"):
            return _damage_csv(draw, path)
        return _damage_json(draw, path, "series" if name.endswith(".series") else "json")
    return how


def _remove(path: Path) -> str:
    """Remove what setup wrote (a directory or a file)."""
    if path.is_dir():
        shutil.rmtree(path)
    else:
        path.unlink()
    return "removed"


# --- the property -------------------------------------------------------------------------------------------------

def _snapshot(root: Path) -> dict[str, str]:
    state = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            rel = path.relative_to(root).as_posix()
            if path.is_symlink():
                state[rel] = "link:" + os.readlink(path)
            elif path.is_dir():
                state[rel] = "dir"
            else:
                state[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
    return state


def _call(argv: list[str]) -> tuple[int, str, str]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)  # an exception here is a traceback for the user: the test fails with it
    return code, stdout.getvalue(), stderr.getvalue()


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_damaged_run_files_never_traceback_or_half_write(finished, data):
    kind = data.draw(st.sampled_from(["riser", "riser", "riser", "box"]), label="kind")
    files = RISER_FILES + SETUP_TARGETS if kind == "riser" else BOX_FILES
    targets = data.draw(st.lists(st.sampled_from(files), min_size=1, max_size=3, unique=True), label="targets")
    commands = data.draw(st.sampled_from([["post"], ["run"], ["run", "post"]]) if kind == "riser"
                         else st.just(["post"]), label="commands")
    sandbox = Path(tempfile.mkdtemp(prefix="fc-runfuzz-", dir=SANDBOX_PARENT))
    case = sandbox / kind
    try:
        shutil.copytree(finished[kind], case, symlinks=True)
        damage = {t: _remove(case / t) if t in SETUP_TARGETS else _damage(data.draw, case / t) for t in targets}
        note(f"damage: {damage}")
        for verb in commands:
            before = _snapshot(case)
            code, out, err = _call([verb, str(case)])
            STATS["examples"] += 1
            STATS["codes"][(kind, verb, code)] = STATS["codes"].get((kind, verb, code), 0) + 1
            after = _snapshot(case)
            changed = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
            context = (verb, damage, code, err[-2000:])
            assert code in ((0, 2, 3) if verb == "run" else (0, 2)), context
            leftovers = [k for k in after if TEMP.search(k.rsplit("/", 1)[-1])]
            assert not leftovers, (context, leftovers)
            if code == 2:
                lines = err.splitlines()
                assert len(lines) == 1 and lines[0].startswith("foamcouple: "), context
                removed = set(targets) & set(SETUP_TARGETS)  # the way back: set the case up again
                fixes = ("foamcouple run", "--restart") + (("foamcouple setup",) if removed else ())
                assert str(case) in lines[0] and any(fix in lines[0] for fix in fixes), context
                # it names the damaged file (or, for a checkpoint naming an older time, the newer time directories)
                assert any(Path(t).name in lines[0] for t in targets) or "time directories" in lines[0], context
                allowed = {k for k in changed if verb == "run" and (RUN_READ_BACK.match(k) or k in RUN_WRITES)}
                assert changed == allowed, (context, sorted(changed - allowed))
            elif verb == "post":
                assert changed <= POST_WRITES[kind], (context, sorted(changed - POST_WRITES[kind]))
                if kind == "riser":
                    assert isinstance(json.loads((case / OUT / "summary.json").read_text()), dict), context
            elif "gasIt" not in out:  # a finished case runs no outer iteration (the table header would say)
                extra = {k for k in changed if not RUN_READ_BACK.match(k) and k not in RUN_WRITES}
                assert not extra, (context, sorted(extra))
    finally:
        shutil.rmtree(sandbox, ignore_errors=True)


def test_the_intact_cases_post_and_the_fuzz_reached_both_outcomes(finished):
    """Runs after the fuzz: both outcomes of post were exercised, on both kinds (the baseline cases are sound)."""
    if STATS["examples"] == 0:
        pytest.skip("run together with test_damaged_run_files_never_traceback_or_half_write")
    codes = STATS["codes"]
    for kind in ("riser", "box"):
        assert codes.get((kind, "post", 0)) and codes.get((kind, "post", 2)), codes
    assert codes.get(("riser", "run", 2)) and (codes.get(("riser", "run", 3)) or codes.get(("riser", "run", 0))), codes
