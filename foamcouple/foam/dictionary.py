"""OpenFOAM dictionaries read with PyFoam's :class:`ParsedParameterFile` (``constant/polyMesh/boundary``, the
entries clean compares), and top-level ``key value;`` entries edited in place in the file's text (controlDict's
``endTime`` and ``writeInterval``), in place of regular expressions over their text.

An edit (:func:`set_entries`) changes only the value token of each entry, so the file keeps its layout, its
comments and its ``#include`` lines, and a diff against setup's shows only the values changed; it is written
back atomically (:func:`foamcouple.atomic.write_text`). Measured on OpenFOAM 1912's own tools: ``foamDictionary
-set`` writes the whole file again (its banner, aligned columns, blank lines between entries, the ``#include``
expanded), and PyFoam's writer lays it out its own way (``off`` becomes ``no``), foamlib's assignment too (a
blank line before the entry, the value's column lost). An entry that is not a plain top-level ``key value;``
(a sub-dictionary, a list, a ``#calc``, set twice) is a :class:`FoamcoupleError` naming the file, and so is a
dictionary PyFoam cannot parse where one is read.

Large fields never come here: they stay on the fast path (:mod:`foamcouple.foam.fields`: foamlib's reader, its own writer).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from PyFoam.RunDictionary.ParsedParameterFile import ParsedBoundaryDict, ParsedParameterFile

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError, one_line

def read_dictionary(path: str | Path, *, boundary: bool = False) -> ParsedParameterFile:
    """The parsed dictionary at ``path`` (``boundary=True``: a ``polyMesh/boundary`` list); raises with the file."""
    path = Path(path)
    if not path.is_file():
        raise FoamcoupleError(f"{path} is missing")
    try:
        return (ParsedBoundaryDict if boundary else ParsedParameterFile)(str(path))
    except Exception as exc:  # PyFoam raises its own parser errors, and plain ones on odd input
        raise FoamcoupleError(f"{path}: PyFoam cannot parse it ({one_line(str(exc))[:200]}): write it as "
                              "'foamcouple setup' does, or set the case up again") from None


#: One token of an OpenFOAM dictionary, or the gap between two (whitespace and comments): a ``//`` comment (a
#: trailing backslash continues it), a ``/* */`` comment, a string, a ``#{ #}`` verbatim block, punctuation, a
#: word (parentheses inside a word, as in ``div(phi,U)``, belong to it).
_TOKEN = re.compile(r"""
    (?P<gap>(?:\s+|//(?:[^\n\\]|\\.|\\\n)*|/\*.*?\*/)+)
  | (?P<token>"(?:[^"\\]|\\.)*"|\#\{.*?\#\}|[;{}()\[\]]|(?:[^\s;{}()\[\]"/]|/(?![/*])|\((?:[^\s;{}()"]*)\))+)
""", re.VERBOSE | re.DOTALL)


def _tokens(text: str, path: Path) -> list[tuple[str, int, int]]:
    """The tokens of ``text`` as (token, start, end), comments and whitespace dropped; raises on an unclosed
    comment or string."""
    found, at = [], 0
    while at < len(text):
        match = _TOKEN.match(text, at)
        if match is None or match.end() == at:
            raise FoamcoupleError(f"{path}: cannot read it at offset {at} (an unclosed comment or string?)")
        if match.group("token") is not None:
            found.append((match.group("token"), match.start(), match.end()))
        at = match.end()
    return found


def _top_level(text: str, path: Path) -> dict[str, list[tuple[int, int] | None]]:
    """Keyword -> the span of its value for every top-level entry of ``text``, one item per occurrence: the
    span for a plain ``key value;``, None for anything else (a sub-dictionary, a list, several tokens).
    A directive (``#include "file"``) ends with its line."""
    entries: dict[str, list[tuple[int, int] | None]] = {}
    tokens = _tokens(text, path)
    i = 0
    while i < len(tokens):
        key, start, _ = tokens[i]
        if key.startswith("#") and not key.startswith("#{"):
            line_end = text.find("\n", start) % (len(text) + 1)
            i += 1
            while i < len(tokens) and tokens[i][1] < line_end:
                i += 1
            continue
        depth, j = 0, i + 1
        while j < len(tokens):
            token = tokens[j][0]
            depth += token in "{([" and len(token) == 1
            depth -= token in "})]" and len(token) == 1
            if depth == 0 and (token == ";" or token == "}"):
                break
            j += 1
        body = tokens[i + 1:j]
        plain = len(body) == 1 and j < len(tokens) and tokens[j][0] == ";" and body[0][0] not in "{}()[]"
        entries.setdefault(key, []).append((body[0][1], body[0][2]) if plain else None)
        i = j + 1
    return entries


def _read_text(path: Path) -> str:
    if not path.is_file():
        raise FoamcoupleError(f"{path} is missing")
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise FoamcoupleError(f"{path}: cannot read it ({one_line(str(exc))[:200]})") from None


def _value_token(value: Any, path: Path, key: str) -> str:
    """``value`` as one OpenFOAM token (ints and floats formatted, a string that is a single word or quoted
    string as it is)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise FoamcoupleError(f"{path}: {key} = {value!r} is not a number or a word")
    token = str(value) if isinstance(value, (int, str)) else format(value, ".17g")
    parsed = _tokens(token, path) if token else []
    if len(parsed) != 1 or parsed[0][0] != token or (len(token) == 1 and token in "{}()[];"):
        raise FoamcoupleError(f"{path}: {key} = {one_line(token)!r} is not one OpenFOAM token")
    return token


def set_entries(path: str | Path, entries: dict[str, Any], *, required: tuple[str, ...] = ()) -> None:
    """Set top-level ``entries`` of the dictionary at ``path``, changing only their value tokens in the file's
    text; the ``required`` ones must exist already, the others are set only where they exist (as a regex
    replacement would). An entry that is not a plain ``key value;`` set once is an error naming it."""
    path = Path(path)
    text = _read_text(path)
    found = _top_level(text, path)
    for key in required:
        if key not in found:
            raise FoamcoupleError(f"{path}: no {key} entry")
    edits = []
    for key, value in entries.items():
        spans = found.get(key)
        if spans is None:
            continue
        if len(spans) != 1 or spans[0] is None:
            why = "set more than once" if len(spans) > 1 else "not a plain top-level 'key value;' entry"
            raise FoamcoupleError(f"{path}: {key} is {why}: write it as 'foamcouple setup' does "
                                  f"('{key} <value>;'), or set the case up again")
        edits.append((*spans[0], _value_token(value, path, key)))
    for start, end, token in sorted(edits, reverse=True):
        text = text[:start] + token + text[end:]
    atomic.write_text(path, text)


#: boundary_patches' last answers by (path, inode, size, mtime): the coupling loop asks once per outer iteration
#: for a file blockMesh wrote once (a parse costs ~25 ms).
_BOUNDARY_CACHE: dict[tuple, dict[str, str]] = {}


def boundary_patches(path: str | Path) -> dict[str, str]:
    """Patch name -> type of a ``constant/polyMesh/boundary`` file, in the file's order."""
    path = Path(path)
    try:
        stat = path.stat()
        key = (str(path.resolve()), stat.st_ino, stat.st_size, stat.st_mtime_ns)
    except OSError:
        key = None
    if key in _BOUNDARY_CACHE:
        return dict(_BOUNDARY_CACHE[key])
    parsed = read_dictionary(path, boundary=True)
    try:
        patches = {str(name): str(entry["type"]) for name, entry in parsed.content.items()}
    except (KeyError, TypeError, AttributeError):
        raise FoamcoupleError(f"{path}: a patch without a type (is it a polyMesh/boundary file?)") from None
    if key is not None:
        if len(_BOUNDARY_CACHE) > 64:
            _BOUNDARY_CACHE.clear()
        _BOUNDARY_CACHE[key] = dict(patches)
    return patches
