"""Reading a case's result files without trusting them (issue 11): the bytes as UTF-8 text, a JSON object, a
CSV table with the columns it needs, a number of a cell, the arrays of an npz archive. Each failure is a
:class:`Damaged` saying why in a few words, which the reader of that file turns into the one-line
:class:`~foamcouple.errors.FoamcoupleError` naming the file and its way out (:func:`failure`)."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from foamcouple.errors import FoamcoupleError


class Damaged(Exception):
    """Why a file cannot be used (turned into a FoamcoupleError with the file's way out)."""


def failure(path: Path, why: str, fix: str) -> FoamcoupleError:
    """The one line of a damaged ``path``: where, why, the way out."""
    return FoamcoupleError(f"{path}: {why}: {fix}")


def text(path: Path) -> str:
    """The UTF-8 text of ``path``."""
    if not path.exists():
        raise Damaged("missing")
    try:
        return path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise Damaged(f"cannot read it ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise Damaged(f"not UTF-8 text (byte offset {exc.start})") from None


def json_object(path: Path) -> dict:
    """The JSON object in ``path``."""
    try:
        value = json.loads(text(path))
    except (ValueError, RecursionError) as exc:  # json.JSONDecodeError, int digit limit, deep nesting
        raise Damaged(f"not valid JSON ({type(exc).__name__}: {str(exc)[:80]})") from None
    if not isinstance(value, dict):
        raise Damaged(f"a JSON {type(value).__name__}, not an object")
    return value


def json_or_none(path: Path) -> dict | None:
    """The JSON object in ``path``, or None when it is absent or damaged: for the files read while a run may be
    rewriting them, or that may predate them (status, the journal, the manifest), which never fail on one."""
    try:
        return json_object(path)
    except Damaged:
        return None


def number(cell, where: str) -> float:
    """A CSV cell as a float; '' and 'nan' are nan (a row without that figure)."""
    if cell is None:
        raise Damaged(f"{where} is missing (a short row)")
    if cell.strip() in ("", "nan"):
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise Damaged(f"{where} = {cell[:20]!r} is not a number") from None


def csv_rows(path: Path, columns: tuple[str, ...]) -> list[dict]:
    """The rows of the CSV table in ``path`` (cells as text), which has ``columns`` and at least one row."""
    try:
        reader = csv.DictReader(io.StringIO(text(path), newline=""))
        rows = list(reader)
    except csv.Error as exc:
        raise Damaged(f"not a CSV table ({exc})") from None
    missing = [c for c in columns if c not in (reader.fieldnames or [])]
    if missing:
        raise Damaged(f"no column {', '.join(missing)}")
    if not rows:
        raise Damaged("no rows")
    return rows


def read_npz(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an ``np.savez`` archive; ValueError (naming the cause) for anything else: a missing,
    truncated or garbage file, a directory, a bad CRC, a zip member compressed or encrypted by flipped flag bits
    (zlib.error, NotImplementedError, RuntimeError), a bare ``.npy``, pickled objects, a header claiming an
    array larger than its data."""
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise ValueError("a single array, not an npz archive")
        with data:
            return {name: data[name] for name in data.files}
    except Exception as exc:  # noqa: BLE001 - parsing untrusted bytes: every failure means a damaged file
        raise ValueError(f"{type(exc).__name__}: {str(exc)[:80]}") from None
