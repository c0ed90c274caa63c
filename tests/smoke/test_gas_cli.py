"""The gas side end to end through the CLI with real OpenFOAM, and bad input (one line, exit 2)."""

import os

import pytest

pytestmark = pytest.mark.openfoam


def _one_line_error(proc, *words):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foamcouple: "), proc.stderr
    assert all(word in lines[0] for word in words), lines[0]


def test_setup_and_run_writes_an_ordinary_case(riser_gas_case, summary_of):
    for name in ("Allrun", "case.foam", "scene.toml", "log.blockMesh", "log.checkMesh", "log.simpleFoam"):
        assert (riser_gas_case / name).is_file(), name
    assert not (riser_gas_case / "system" / "fvOptions").exists()
    summary = summary_of(riser_gas_case)
    assert {"converged", "iterations", "dp_total_Pa", "Uc_over_Ub", "wall_time_s"} <= set(summary)


def test_run_again_resumes_from_the_converged_time(riser_gas_case, summary_of, cli):
    before = summary_of(riser_gas_case)["iterations"]
    proc = cli("run", str(riser_gas_case))
    assert proc.returncode == 0, proc.stderr
    after = summary_of(riser_gas_case)
    assert after["converged"] and before <= after["iterations"] <= before + 5


@pytest.mark.parametrize(
    "override, named",
    [
        ("gas.velocty=8", "gas.velocty"),
        ("particles.diameter=-1e-3", "particles.diameter"),
        ("particles.diameter=0.01", "particles.diameter"),  # larger than the 3.6 mm wall cell
        ("particles.dt=0", "particles.dt"),
        ("particles.dt=-0.002", "particles.dt"),
        ("coupling.relaxation=0", "coupling.relaxation"),
        ("coupling.relaxation=1.5", "coupling.relaxation"),
        ("particles.mass_flux=-30", "particles.mass_flux"),
        ("collisions.restitution=1.2", "collisions.restitution"),
    ],
)
def test_bad_scene_input_writes_nothing(tmp_path, cli, override, named):
    out = tmp_path / "case"
    _one_line_error(cli("setup", "riser", "-o", str(out), override), named)
    assert list(tmp_path.iterdir()) == []


def test_missing_openfoam_is_one_line_and_writes_nothing(tmp_path, cli):
    case = tmp_path / "case"
    assert cli("setup", "riser", "-o", str(case), "coupling.mode=off").returncode == 0
    before = sorted(p.name for p in case.iterdir())
    env = dict(os.environ, FOAMCOUPLE_OPENFOAM_BIN=str(tmp_path / "empty"))
    _one_line_error(cli("run", str(case), env=env), "OpenFOAM not found", "make system")
    assert sorted(p.name for p in case.iterdir()) == before


def test_directory_that_is_not_a_case(tmp_path, cli):
    (tmp_path / "notes.txt").write_text("hello")
    _one_line_error(cli("run", str(tmp_path)), "not a foamcouple case")


def test_doctor_reports_everything_in_place(cli):
    proc = cli("doctor")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "OpenFOAM: 1912" in proc.stdout and "fvOption library" in proc.stdout


def test_failed_solver_quotes_its_log(tmp_path, cli):
    case = tmp_path / "case"
    assert cli("setup", "riser", "-o", str(case), "coupling.mode=off", "geometry.cells_axial=20").returncode == 0
    (case / "0" / "epsilon").unlink()
    _one_line_error(cli("run", str(case)), "simpleFoam failed", "log.simpleFoam", "epsilon")
    assert not (case / "postProcessing" / "foamcouple" / "summary.json").exists()
