"""Transitional (issue 31): the one function of the former case layout module that the study modules
(``foamcouple/post/study.py``, ``validation.py``; moving to ``foamcouple/studies/`` on another branch) still import.
Everything else asks a :class:`foamcouple.case.Case`; remove this module when those modules take a case."""

from __future__ import annotations

from pathlib import Path

from foamcouple.case import Case


def output_dir(case: str | Path) -> Path:
    """The output directory of the case in directory ``case``: :attr:`foamcouple.case.Case.output`."""
    return Case(case).output
