"""One look for every progress bar (solver iterations, tracking steps): rich, on stderr, transient,
and off when stderr is not a terminal (logs and CI stay clean)."""

from __future__ import annotations

import sys

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn


def progress_bar(label: str, enabled: bool | None = None) -> Progress:
    """A transient bar ``label ━━━━ n/total elapsed``; ``enabled=None`` means: if stderr is a terminal."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    console=Console(stderr=True), disable=not enabled, transient=True)
