"""``report.html``: one self-contained page per case (``post``) and per study (``study``) (issue 33, item 7).

A case's page holds the verdict (:mod:`foamcouple.post.verdict`), the headline figures with their batch-means
standard errors, the budgets, every plot post drew and the provenance block; a study's (written by
:mod:`foamcouple.studies.study` with :func:`write_page`, :func:`table` and :func:`image`) holds the study table,
its plots and the provenance of its base scene. The PNGs are embedded as ``data:`` URIs and the style is inline:
no script, no external link, so the file opens in any browser, offline, and can be mailed on its own.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.post.verdict import figure_text, headline

REPORT = "report.html"
CSS = """
body { font-family: sans-serif; max-width: 62rem; margin: 1.5rem auto; padding: 0 1rem; color: #222; }
h1 { font-size: 1.4rem; margin-bottom: 0.3rem; } h2 { font-size: 1.1rem; margin-top: 1.6rem; }
.verdict { padding: 0.6rem 0.9rem; border-radius: 4px; font-weight: bold; }
.final { background: #e3f4e1; border: 1px solid #5a9e50; }
.not-final { background: #fdecd2; border: 1px solid #d08a1c; }
table { border-collapse: collapse; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1rem 0; } img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.85rem; color: #555; }
.note { font-size: 0.85rem; color: #555; } .wide { overflow-x: auto; }
"""


def _cell(value) -> str:
    """A table cell: numbers right-aligned (4 significant digits), None as a dash, everything else as text."""
    if isinstance(value, bool) or value is None:
        return f"<td>{'—' if value is None else ('yes' if value else 'no')}</td>"
    if isinstance(value, (int, float)):
        text = f"{value:.4g}" if isinstance(value, float) and math.isfinite(value) else str(value)
        return f'<td class="number">{text}</td>'
    return f"<td>{html.escape(str(value))}</td>"


def table(header: list[str], rows: list[list]) -> str:
    """An HTML table of ``rows`` under ``header``."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def image(path: Path) -> str:
    """``path`` (a PNG) embedded as a data URI, captioned with its file name."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    name = html.escape(Path(path).name)
    return f'<figure><img src="data:image/png;base64,{data}" alt="{name}"><figcaption>{name}</figcaption></figure>'


def flat_rows(block: dict, prefix: str = "") -> list[list]:
    """A nested dict as (dotted key, value) rows (the provenance table)."""
    rows = []
    for key, value in block.items():
        rows += flat_rows(value, f"{prefix}{key}.") if isinstance(value, dict) else [[prefix + key, value]]
    return rows


def write_page(path: Path, heading: str, verdict: str, final: bool, sections: list[tuple[str, str]]) -> Path:
    """Write the page: ``heading``, the ``verdict`` banner (green when ``final``), then each (title, HTML) section."""
    body = "".join(f"<h2>{html.escape(title)}</h2>{content}" for title, content in sections)
    banner = "final" if final else "not-final"
    text = (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(heading)}</title>'
            f"<style>{CSS}</style></head><body><h1>{html.escape(heading)}</h1>"
            f'<p class="verdict {banner}" id="verdict">{html.escape(verdict)}</p>{body}</body></html>\n')
    atomic.write_text(path, text)
    return path


def _is_budget(key: str) -> bool:
    return key.startswith(("dp_", "mass_")) or key.endswith("_budget_residual_Pa") or key == "solids_holdup_kg"


def case_page(case: Case, summary: dict, verdict: str, final: bool, settings: str, pngs: list[Path]) -> Path:
    """report.html of ``case`` (in its output directory): verdict, headline figures, budgets, plots, settings and
    provenance."""
    figures = [[key, figure_text(value, se, unit)] for key, value, se, unit in headline(summary)]
    sections = [("Headline figures", table(["figure", "value ± one batch-means standard error"], figures))]
    budgets = [[key, value] for key, value in summary.items() if _is_budget(key) and not isinstance(value, dict)]
    if budgets:
        sections.append(("Budgets", table(["term", "value (Pa, kg or –, as the key says)"], budgets)
                         + '<p class="note">The keys are those of summary.json (README, "summary.json").</p>'))
    if pngs:
        sections.append(("Plots", "".join(image(p) for p in pngs)))
    sections.append(("Settings", f"<p>{html.escape(settings)}</p>"))
    sections.append(("Provenance", table(["key", "value"], flat_rows(summary.get("provenance") or {}))))
    return write_page(case.result(REPORT), f"foamcouple: {case.root.resolve().name}", verdict, final, sections)
