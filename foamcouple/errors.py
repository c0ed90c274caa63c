"""The one error type users see: a one-line message naming the key or file and the fix (exit code 2); and the
one warning category, :class:`FoamcoupleWarning`, which the user reads as one line ``foamcouple: warning: ...``."""

from __future__ import annotations

import warnings


class FoamcoupleError(Exception):
    """Bad input or a failed external step; the CLI prints ``foamcouple: <message>`` and exits 2."""

    exit_code = 2


class FoamcoupleWarning(UserWarning):
    """A result to look at (a questionable case, a bias, a run past its limits); the run goes on.

    Issue it with :func:`warn`; :func:`format_warning` (``warnings.formatwarning`` of the CLI) prints it as one
    line without a source location. A subclass of UserWarning, so ``pytest.warns(UserWarning)`` catches it."""


def one_line(text: str) -> str:
    """``text`` with every non-printable character (newline included) escaped: one line on any terminal."""
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


WARNING_PREFIX = "foamcouple: warning: "  # how a warning reads (format_warning); texts built with it drop it


def format_warning(message, category, filename, lineno, line=None) -> str:
    """A warning as the user reads it: ``foamcouple: warning: <message>``, one line, no source location."""
    return f"{WARNING_PREFIX}{one_line(str(message))}\n"


def warn(message: str, stacklevel: int = 2) -> None:
    """Issue ``message`` as a :class:`FoamcoupleWarning` (``stacklevel`` as for :func:`warnings.warn`, counted
    from the caller of this function)."""
    warnings.warn(message, FoamcoupleWarning, stacklevel=stacklevel + 1)
