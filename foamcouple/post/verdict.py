"""Whether the figures of a summary are final, in words (issue 33, item 1): the verdict every plot title, the
lines ``post`` ends with and report.html carry, and the headline figures with their standard errors.

A summary is final when its run finished (``run_state``) and, where the kind has convergence tests, met them
(``converged``); a box has none, so a finished box is final. ``post`` warns of any other (:func:`warn_if_not_final`).
"""

from __future__ import annotations

from pathlib import Path

from foamcouple.case import Case
from foamcouple.errors import one_line, warn

#: The headline figures: key of summary.json (dotted: nested), unit, key of its batch-means SE in the same
#: block's ``standard_errors`` (None: the figure has none). ``alpha_wall_over_core.<z>`` come from their table.
HEADLINE = (
    ("dp_total_Pa", "Pa", None),
    ("solids_holdup_mean_kg", "kg", "solids_holdup_mean_kg"),
    ("alpha_bottom_over_top", "–", "alpha_bottom_over_top"),
    ("measuring_section.gas_centre_over_bulk", "–", None),
    ("measuring_section.particle_centre_velocity", "m/s", "particle_centre_velocity"),
    ("Uc_over_Ub", "–", None),
    ("dp_dz", "Pa/m", None),
    ("collision_rate_measured", "1/(m³ s)", "collision_rate_measured"),
    ("collision_rate_ratio", "–", None),
    ("final_temperature", "m²/s²", None),
)
PARAVIEW = "paraview --script=paraview_scene.py"  # how a case's ParaView scene opens (its docstring)


def is_final(summary: dict) -> bool:
    """The run finished and met its convergence tests (a box has none)."""
    return summary.get("run_state", "finished") == "finished" and summary.get("converged", True) is True


def verdict(summary: dict, max_iterations: int) -> str:
    """"converged after N outer iterations", "NOT converged (after N of coupling.max_iterations = M; failed:
    ...)", "interrupted (...)", or "finished" for a box; ``max_iterations``: the scene's coupling.max_iterations."""
    if summary.get("run_state") == "interrupted":
        at = summary.get("outer_iteration")
        where = f"at outer iteration {at}, " if at is not None else ""
        return f"interrupted ({where}NOT converged: not final)"
    if "converged" not in summary:
        return "finished"
    done = summary.get("outer_iterations")
    if summary["converged"]:
        return f"converged after {done} outer iterations" if done is not None else "converged"
    if done is not None:
        why = f"after {done} of coupling.max_iterations = {max_iterations}"
    else:
        why = f"gas.tolerance not met in {summary.get('iterations')} SIMPLE iterations"
    failed = ", ".join(summary.get("convergence_failures") or {})
    return f"NOT converged ({why}" + (f"; failed: {failed})" if failed else ")")


def _leaf(summary: dict, dotted: str):
    block, _, key = dotted.rpartition(".")
    holder = summary.get(block) if block else summary
    return (holder or {}).get(key), (holder or {}).get("standard_errors") or {}


def headline(summary: dict) -> list[tuple[str, float, float | None, str]]:
    """(key, value, batch-means SE or None, unit) of each headline figure the summary holds (:data:`HEADLINE`,
    the wall-to-core ratios α_w/α_c at each height after the holdup)."""
    rows = []
    for key, unit, se_key in HEADLINE:
        value, errors = _leaf(summary, key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            rows.append((key, float(value), errors.get(se_key) if se_key else None, unit))
        if key == "solids_holdup_mean_kg":
            errors = summary.get("standard_errors") or {}
            rows += [(f"alpha_wall_over_core.{height}", float(value),
                      errors.get(f"alpha_wall_over_core_{height}"), "–") for height, value in (summary.get("alpha_wall_over_core") or {}).items()
                     if isinstance(value, (int, float))]
    return rows


def figure_text(value: float, se: float | None, unit: str) -> str:
    """``value ± SE unit`` (the SE's two digits fix the value's), or the value alone where there is no SE."""
    unit = "" if unit == "–" else f" {unit}"
    if se is None or not se > 0:
        return f"{value:.4g}{unit}" + (" (no batch-means SE)" if se is None else "")
    return f"{value:.4g} ± {se:.2g}{unit}"


def closing_lines(summary: dict, max_iterations: int, case: Case, report: Path, paraview: bool) -> list[str]:
    """What ``post`` ends with: the verdict, the headline figures with their SEs, the report page and (a case
    with a mesh, ``paraview``) how to open the case in ParaView."""
    shown = one_line(str(case))
    lines = [f"result: {verdict(summary, max_iterations)}"]
    figures = headline(summary)
    width = max((len(key) for key, *_ in figures), default=0)
    lines += [f"  {key:<{width}}  {figure_text(value, se, unit)}" for key, value, se, unit in figures]
    if any(se for _, _, se, _ in figures):
        lines.append("  (± one batch-means standard error)")
    lines.append(f"report: {one_line(str(report))}")
    if paraview:
        lines.append(f"open it in ParaView: {PARAVIEW} (in {shown})")
    return lines


def warn_if_not_final(summary: dict, max_iterations: int, case: Case) -> None:
    """A one-line warning when the summary is not final (:func:`is_final`): what it is and the way on."""
    if is_final(summary):
        return
    shown = one_line(str(case))
    if summary.get("run_state") == "interrupted":
        way = f"'foamcouple run {shown}' resumes the run, then post again"
    else:
        way = f"'foamcouple status {shown}' says what failed and what is left"
    warn(f"{shown}: {verdict(summary, max_iterations)}: its summary.json and plots are not final results; {way}")
