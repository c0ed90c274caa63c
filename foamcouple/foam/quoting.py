"""One quoting function per target: every value foamcouple writes into an OpenFOAM dictionary or into
a shell script (``Allrun``) goes through one of these, so no scene value can end a comment, open a
directive (``#include``, ``#codeStream``, ``#calc``), add an entry (``functions { systemCall ... }``) or
run a shell command.

- OpenFOAM dictionaries: :func:`foam_word` (a bare keyword/word value, checked, never altered),
  :func:`foam_string` (a double-quoted string token), :func:`foam_comment` (text inside ``/* */`` or
  after ``//``);
- shell: :func:`shell_quote` (one argument, :func:`shlex.quote`), :func:`shell_comment` (text after
  ``#``).

Numbers are formatted by the callers (``:g``/``.17g`` of finite floats, ``str`` of ints), which cannot
produce anything but ``[0-9eE+-.]``; :func:`foam_number` checks that.
"""

from __future__ import annotations

import math
import re
import shlex

from foamcouple.errors import FoamcoupleError

#: Characters of an OpenFOAM word (Foam::word::valid rejects whitespace, quotes, / ; { } and more).
_WORD = re.compile(r"[A-Za-z0-9_.:+-]+")
#: What may stand in a comment, of either kind: printable ASCII without '*' and '/' (no '*/', '/*', '//'),
#: without '\\' (a trailing backslash continues a '//' comment onto the next line) and without '#'.
_COMMENT_UNSAFE = re.compile(r"[^ !\"$-)+-.0-9:-\[\]-~]")
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def foam_word(value: str) -> str:
    """``value`` as an OpenFOAM word (a keyword or a bare value); raises if it is not one."""
    if not isinstance(value, str) or not _WORD.fullmatch(value):
        raise FoamcoupleError(f"{value!r} is not a valid OpenFOAM word (allowed: A-Z a-z 0-9 _ . : + -)")
    return value


def foam_number(value: int | float, fmt: str = ".17g") -> str:
    """A finite int or float as an OpenFOAM scalar token (floats in format ``fmt``); raises on NaN/inf."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise FoamcoupleError(f"{value!r} is not a finite number")
    text = str(value) if isinstance(value, int) else format(value, fmt)
    if not _NUMBER.fullmatch(text):  # pragma: no cover - format() cannot produce anything else
        raise FoamcoupleError(f"{value!r} does not format as an OpenFOAM number")
    return text


def foam_string(value: str) -> str:
    """``value`` as one double-quoted OpenFOAM string token. Backslash and double quote are escaped;
    control characters (a newline ends nothing inside a string, but a reader splits lines) and '$'
    (expanded in file names such as ``libs`` entries and ``#include``) are refused."""
    if not isinstance(value, str) or any(ord(c) < 32 or ord(c) == 127 for c in value) or "$" in value:
        raise FoamcoupleError(f"{value!r} cannot be written as an OpenFOAM string (control character or '$')")
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def foam_comment(text: str) -> str:
    """``text`` made safe inside an OpenFOAM ``/* */`` block or after ``//``: every character outside
    printable ASCII, and every '*', '/', '\\' and '#', becomes '?'. One line, never ends the comment."""
    return _COMMENT_UNSAFE.sub("?", str(text))


def shell_quote(value: str) -> str:
    """``value`` as exactly one POSIX shell word (single-quoted unless it is plainly safe)."""
    text = str(value)
    if "\0" in text:
        raise FoamcoupleError(f"{value!r} cannot be passed to a shell (NUL byte)")
    return shlex.quote(text)


def shell_comment(text: str) -> str:
    """``text`` made safe after ``#`` in a shell script: one line of printable ASCII (others become '?')."""
    return re.sub(r"[^ -~]", "?", str(text))
