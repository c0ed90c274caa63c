"""The one error type users see: a one-line message naming the key or file and the fix (exit code 2)."""


class FoamcoupleError(Exception):
    """Bad input or a failed external step; the CLI prints ``foamcouple: <message>`` and exits 2."""

    exit_code = 2
