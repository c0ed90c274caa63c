"""Case generation: the files a scene needs are written, the ones it does not use are not."""

import os
import re

import pytest

from foamcouple.case import Case
from foamcouple.foam import library
from foamcouple.foam.case import inlet_turbulence, write_foam_case
from foamcouple.scene import load_scene

needs_library = pytest.mark.skipif(not library.is_current(), reason="fvOption library not built (make library)")


def _written(tmp_path, scene_name, *overrides):
    scene = load_scene(scene_name, list(overrides))
    write_foam_case(scene, Case(tmp_path))
    return scene, {str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file()}


def test_gas_only_riser_has_no_particle_sources(tmp_path):
    _, files = _written(tmp_path, "riser", "coupling.mode=off")
    assert {"system/blockMeshDict", "system/controlDict", "system/fvSchemes", "system/fvSolution",
            "system/decomposeParDict", "0/U", "0/p", "0/k", "0/epsilon", "0/nut", "constant/transportProperties",
            "constant/turbulenceProperties", "Allrun", "case.foam"} <= files
    assert "system/fvOptions" not in files and "0/particleForce" not in files
    assert "libs" not in (tmp_path / "system/controlDict").read_text()
    assert os.access(tmp_path / "Allrun", os.X_OK)


@needs_library
def test_two_way_riser_loads_the_library_and_zero_sources(tmp_path):
    _, files = _written(tmp_path, "riser")
    assert {"system/fvOptions", "0/particleForce", "0/particleSp"} <= files
    assert "type            particleSources;" in (tmp_path / "system/fvOptions").read_text()
    # by file name: the runner and Allrun put the library's directory on LD_LIBRARY_PATH (issue 11)
    assert f'libs ("{library.library_path().name}");' in (tmp_path / "system/controlDict").read_text()
    assert str(library.ROOT) not in "".join(p.read_text() for p in tmp_path.rglob("*") if p.is_file())


def test_residual_control_on_p_k_epsilon_not_u(tmp_path):
    _written(tmp_path, "riser", "coupling.mode=off", "gas.tolerance=1e-5")
    text = (tmp_path / "system/fvSolution").read_text()
    block = text[text.index("residualControl"):]
    block = block[: block.index("}")]
    assert re.findall(r"(\w+)\s+1e-05;", block) == ["p", "k", "epsilon"]


def test_inlet_turbulence_from_intensity_and_length(tmp_path):
    scene, _ = _written(tmp_path, "riser", "coupling.mode=off")
    k, epsilon = inlet_turbulence(scene)
    assert k == pytest.approx(1.5 * (0.05 * 8.0) ** 2)
    assert epsilon == pytest.approx(0.09**0.75 * k**1.5 / 0.0196)
    assert f"uniform {k:.12g};" in (tmp_path / "0/k").read_text()


def test_pipe_is_cyclic_and_driven_by_mean_velocity_force(tmp_path):
    _, files = _written(tmp_path, "pipe")
    mesh = (tmp_path / "system/blockMeshDict").read_text()
    assert "type cyclic; neighbourPatch outlet;" in mesh and "type cyclic; neighbourPatch inlet;" in mesh
    options = (tmp_path / "system/fvOptions").read_text()
    assert "meanVelocityForce" in options and "Ubar            (0 0 8);" in options
    assert "0/particleForce" not in files


def test_laminar_gas_writes_no_turbulence_fields(tmp_path):
    _, files = _written(tmp_path, "riser", "coupling.mode=off", "gas.model=laminar")
    assert not {"0/k", "0/epsilon", "0/nut"} & files
    assert "simulationType  laminar;" in (tmp_path / "constant/turbulenceProperties").read_text()


def test_parallel_allrun_uses_plain_openfoam_commands(tmp_path):
    _written(tmp_path, "riser", "coupling.mode=off", "run.np=2")
    allrun = (tmp_path / "Allrun").read_text()
    assert "mpirun -np 2 simpleFoam -parallel" in allrun and "decomposePar" in allrun
    assert "numberOfSubdomains 2;" in (tmp_path / "system/decomposeParDict").read_text()


def test_simplefoam_case_has_nothing_of_particle_simple_foam(tmp_path):
    _, files = _written(tmp_path, "riser", "coupling.mode=off")
    assert "0/alpha.particles" not in files
    assert "application     simpleFoam;" in (tmp_path / "system/controlDict").read_text()
    text = "".join((tmp_path / name).read_text() for name in ("system/fvSchemes", "system/fvSolution",
                                                               "constant/transportProperties", "Allrun"))
    assert "alphaPhic" not in text and "particlePhase" not in text and "alphaSmooth" not in text
    assert "FOAMCOUPLE_BINDIR" not in text and "simpleFoam > log.simpleFoam 2>&1" in text


@pytest.mark.skipif(not (library.is_current() and library.is_current(library.SOLVER)),
                    reason="fvOption library or particleSimpleFoam not built (make library)")
def test_particle_simple_foam_case(tmp_path):
    _, files = _written(tmp_path, "riser", "gas.solver=particleSimpleFoam", "gas.alpha_max=0.5",
                        "gas.alpha_smoothing=0.01", "run.np=2")
    assert "0/alpha.particles" in files
    assert "application     particleSimpleFoam;" in (tmp_path / "system/controlDict").read_text()
    transport = (tmp_path / "constant/transportProperties").read_text()
    assert re.search(r"alphaMax\s+0\.5;", transport) and re.search(r"smoothingLength\s+0\.01;", transport)
    allrun = (tmp_path / "Allrun").read_text()
    assert "foamcouple bindir" in allrun and "foamcouple libdir" in allrun
    assert "mpirun -np 2 particleSimpleFoam -parallel > log.particleSimpleFoam 2>&1" in allrun
    assert str(library.ROOT) not in "".join(p.read_text() for p in tmp_path.rglob("*") if p.is_file())
