"""Issue 33, items 1 and 7: what ``post`` writes says whether it is final, and the one-page report renders.

One tiny two-way riser (4 × 8 cells, 600 parcels, two outer iterations: NOT converged) is run once; ``post`` of it
and of a copy whose status says the run was still going (a killed run: its lock is free) must stamp
``run_state``, ``outer_iteration`` and ``converged``, end with the verdict and the headline figures with their
SEs, and warn. A study of one run (the posted case, reused) writes its report.html. Both pages are opened in
Debian's Chromium, headless: the verdict is in the DOM, every image loaded, no console message, and the page
names nothing outside itself.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import foamcouple_cli, read_summary

pytestmark = pytest.mark.openfoam

TINY = ("particles.parcels=600", "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1",
        "coupling.averaging_time=0.2", "coupling.max_iterations=2", "geometry.cells_radial=4",
        "geometry.cells_axial=8")
CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="no chromium here (.ci/install-system.sh installs it)")
#: appended to a copy of the page: once loaded, whether each image decoded, into the DOM --dump-dom prints
PROBE = ("<script>window.addEventListener('load', () => document.body.setAttribute('data-images', "
         "Array.from(document.images, i => (i.complete && i.naturalWidth > 0) ? 'ok' : 'broken').join(' ')));"
         "</script>")


def _cli(*args: str, codes: tuple[int, ...] = (0,)) -> subprocess.CompletedProcess:
    proc = foamcouple_cli(*args)
    assert proc.returncode in codes, proc.stdout + proc.stderr
    return proc


@pytest.fixture(scope="module")
def posted(tmp_path_factory) -> dict:
    """The run case posted, an 'interrupted' copy posted, and a study of the case: their paths and posts."""
    root = tmp_path_factory.mktemp("issue33")
    case = root / "riser"
    _cli("setup", "riser", "-o", str(case), *TINY)
    _cli("run", str(case), codes=(3,))
    killed = root / "killed"
    shutil.copytree(case, killed, symlinks=True)
    status = killed / "postProcessing" / "foamcouple" / "status.json"
    status.write_text(json.dumps(json.loads(status.read_text()) | {"state": "running"}))  # as a SIGKILL leaves it
    study = root / "study"
    shutil.copytree(case, study / "run000_parcels=600", symlinks=True)
    return {"case": case, "post": _cli("post", str(case)), "killed": killed, "killed_post": _cli("post", str(killed)),
            "study": study, "study_run": _cli("study", "riser", "-o", str(study), "--parcels", "600", *TINY[1:])}


def test_the_summary_says_its_run_finished_its_iteration_and_not_converged(posted):
    summary = read_summary(posted["case"])
    assert summary["run_state"] == "finished"
    assert summary["outer_iteration"] == 1 and summary["outer_iterations"] == 2
    assert summary["converged"] is False


def test_post_ends_with_the_verdict_the_figures_with_their_se_and_paraview_and_warns(posted):
    out = posted["post"].stdout
    assert re.search(r"result: NOT converged \(after 2 of coupling\.max_iterations = 2", out), out
    assert re.search(r"solids_holdup_mean_kg +[\d.e+-]+ ± [\d.e+-]+ kg", out), out
    assert "dp_total_Pa" in out and "alpha_wall_over_core.2.5" in out
    assert f"paraview --script=paraview_scene.py (in {posted['case']})" in out
    assert out.rstrip().splitlines()[-1].startswith("foamcouple: open it in ParaView")
    warned = [line for line in posted["post"].stderr.splitlines() if "NOT converged" in line]
    assert len(warned) == 1 and warned[0].startswith("foamcouple: warning: "), posted["post"].stderr


def test_a_killed_run_is_posted_as_interrupted(posted):
    summary = read_summary(posted["killed"])
    assert summary["run_state"] == "interrupted" and summary["converged"] is False
    assert summary["outer_iteration"] == 1
    assert "result: interrupted (at outer iteration 1, NOT converged" in posted["killed_post"].stdout
    assert re.search(r"foamcouple: warning: .*interrupted.*'foamcouple run .*' resumes the run",
                     posted["killed_post"].stderr), posted["killed_post"].stderr


def _browse(page: Path, tmp_path: Path) -> tuple[str, str]:
    """(DOM after load, Chromium's stderr) of a copy of ``page`` with :data:`PROBE`; a screenshot beside it."""
    probed = tmp_path / f"probed-{page.parent.name}.html"
    probed.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
    flags = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0",
             "--virtual-time-budget=5000", "--window-size=1100,2000"]
    dom = subprocess.run([*flags, "--dump-dom", probed.as_uri()], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr
    shot = subprocess.run([*flags, f"--screenshot={tmp_path / (probed.stem + '.png')}", page.as_uri()],
                          capture_output=True, text=True, timeout=120)
    assert shot.returncode == 0 and (tmp_path / (probed.stem + ".png")).stat().st_size > 10_000, shot.stderr
    return dom.stdout, dom.stderr + shot.stderr


@needs_chromium
@pytest.mark.parametrize("which, images", [("case", 4), ("study", 1)])
def test_the_report_renders_in_chromium_with_every_image_and_no_console_error(posted, tmp_path, which, images):
    page = (posted[which] / "postProcessing" / "foamcouple" if which == "case" else posted[which]) / "report.html"
    text = page.read_text()
    assert "<script" not in text and not re.search(r"""(src|href)\s*=\s*["'](?!data:)""", text)
    dom, log = _browse(page, tmp_path)
    assert re.search(r'id="verdict">[^<]*NOT converged', dom), dom[:2000]
    loaded = re.search(r'data-images="([^"]*)"', dom)
    assert loaded and loaded.group(1).split() == ["ok"] * images, loaded and loaded.group(1)
    console = [line for line in log.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert not console, console
