"""particleSimpleFoam, foamcouple's volume-fraction-weighted steady gas solver (model A: continuity
div(alpha_c U) = 0, momentum div(alpha_c phi U) - Sp(div(alpha_c phi)) U + div(alpha_c R) = -alpha_c grad(p) + S),
against what its equations say, on small wedge meshes with real OpenFOAM:

* uniform alpha_p with no particle force: every term but the source carries the same alpha_c, so U, k and epsilon
  are simpleFoam's, and in the periodic pipe meanVelocityForce's driving gradient (per unit mixture volume) is
  alpha_c times simpleFoam's;
* a suspension held at rest by drag: the pressure gradient carries the whole mixture's weight;
* serial and two MPI ranks agree.
"""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.foam import library
from foamcouple.foam.case import PATCHES, write_foam_case
from foamcouple.foam.fields import read_cell_fields, write_cell_field
from foamcouple.foam.gas import run_gas_case
from foamcouple.foam.runner import mesh_case, run_gas_solver
from foamcouple.foam.summary import kinematic_pressure_drop, pipe_pressure_gradient
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.drag import STANDARD_GRAVITY, drag_model, response_time, terminal_velocity
from foamcouple.scene import load_scene

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not (library.is_current(library.FVOPTION) and library.is_current(library.SOLVER)),
                                 reason="fvOption library or particleSimpleFoam not built (make library)")]

SOLVER = "gas.solver=particleSimpleFoam"


def _cell_centres(mesh: AxisymmetricMesh) -> tuple[np.ndarray, np.ndarray]:
    """(r, z) of every cell in OpenFOAM's order (radial index fastest)."""
    r = 0.5 * (mesh.r_faces[1:] + mesh.r_faces[:-1])
    z = 0.5 * (mesh.z_faces[1:] + mesh.z_faces[:-1])
    return np.tile(r, len(z)), np.repeat(z, len(r))


def test_uniform_alpha_without_slip_is_simplefoam_scaled(tmp_path):
    """Pipe (20 x 1 cells, k-epsilon), alpha_p = 0.2, 400 SIMPLE iterations each (residualControl out of reach):
    U_z, k, epsilon equal simpleFoam's to 1e-5 (relative to each field's maximum), the
    meanVelocityForce gradient is alpha_c = 0.8 times simpleFoam's to 1e-6."""
    alpha_p, overrides = 0.2, ["gas.max_iterations=400", "gas.tolerance=1e-14"]
    results = {}
    for solver in ("simpleFoam", "particleSimpleFoam"):
        scene = load_scene("pipe", [*overrides, f"gas.solver={solver}"])
        case = Case(tmp_path / solver)
        write_foam_case(scene, case)
        if solver == "particleSimpleFoam":
            write_cell_field(case.path("0"), "alpha.particles",
                             np.full(AxisymmetricMesh.from_geometry(scene.geometry).n_cells, alpha_p), PATCHES["pipe"])
        run_gas_case(scene, case)
        fields = read_cell_fields(case, ["U", "k", "epsilon"])
        results[solver] = ({"U_z": fields["U"][:, 2], "k": fields["k"], "epsilon": fields["epsilon"]},
                           pipe_pressure_gradient(case, solver))
    (plain, gradient), (weighted, weighted_gradient) = results["simpleFoam"], results["particleSimpleFoam"]
    errors = {name: float(np.max(np.abs(weighted[name] - plain[name])) / np.max(np.abs(plain[name]))) for name in plain}
    ratio = weighted_gradient / gradient
    print(f"uniform alpha: field errors {errors}, gradient ratio {ratio:.9f} (expected {1 - alpha_p})")
    assert max(errors.values()) < 1e-5
    assert ratio == pytest.approx(1 - alpha_p, rel=1e-6)


def test_suspension_at_rest_carries_the_mixture_weight(tmp_path):
    """A column of particles (alpha_p = 0.3) held at rest by the gas rising through it.

    Model A (z up, P the total pressure, p the solver's kinematic pressure without the gas's own weight,
    P = rho_g p - rho_g g z): per unit volume the gas balances 0 = -alpha_c dP/dz - alpha_c rho_g g - D, the
    particles 0 = D - alpha_p dP/dz - alpha_p rho_p g, with D = n F_drag the drag on the particles. Their sum is
    -dP/dz = (alpha_p rho_p + alpha_c rho_g) g, and per particle F_drag = alpha_c V_p (rho_p - rho_g) g, which
    Schiller-Naumann meets at the interstitial slip u_t (the gas's inlet velocity; superficial alpha_c u_t).
    The solver gets particleForce = -D / rho_g (axial) and its p gives -dP/dz = rho_g (p_in - p_out) / L + rho_g g:
    checked within 0.5 % (simpleFoam's unweighted pressure equation would miss the particles' share by the
    factor alpha_c, 30 %). Laminar, slip walls: plug flow, 4 x 20 cells, 0.5 m, 300 iterations (the
    residuals of a uniform field are round-off: no residualControl)."""
    alpha_p = 0.3
    alpha_c = 1 - alpha_p
    base = load_scene("riser", ["coupling.mode=two-way", "gas.model=laminar", SOLVER, "geometry.length=0.5",
                                "geometry.cells_radial=4", "geometry.cells_axial=20", "gas.max_iterations=300"])
    p, g_ = base.particles, base.gas
    law = drag_model("SchillerNaumann")
    u_t = terminal_velocity(law, p.diameter, p.density, g_.density, g_.viscosity, gravity=alpha_c * STANDARD_GRAVITY)
    tau = response_time(law, u_t, p.diameter, p.density, g_.density, g_.viscosity)
    drag = alpha_p * p.density * u_t / tau  # D = n m_p u_t / tau_p per unit volume [N/m^3]
    scene = base.replace(**{"gas.velocity": u_t})
    case = Case(tmp_path / "column")
    write_foam_case(scene, case)
    u_file = case.path("0/U")
    u_file.write_text(u_file.read_text().replace("noSlip;", "slip;"))
    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    write_cell_field(case.path("0"), "alpha.particles", np.full(n, alpha_p), PATCHES["riser"])
    write_cell_field(case.path("0"), "particleForce", np.tile([0.0, 0.0, -drag / g_.density], (n, 1)), PATCHES["riser"])
    mesh_case(case)
    run_gas_solver(case, scene, progress=False)  # plug flow: U's residuals are round-off, the p balance is reached
    rho_g, g = g_.density, STANDARD_GRAVITY
    measured = rho_g * kinematic_pressure_drop(case) / scene.geometry.length + rho_g * g
    expected = (alpha_p * p.density + alpha_c * rho_g) * g
    print(f"suspension: u_t = {u_t:.4f} m/s, D = {drag:.2f} N/m^3, -dP/dz = {measured:.4f} Pa/m, "
          f"mixture weight {expected:.4f} Pa/m, relative error {measured / expected - 1:.2e}")
    assert measured == pytest.approx(expected, rel=0.005)


def test_serial_and_two_ranks_agree(tmp_path):
    """Riser, 6 x 24 cells, k-epsilon, no-slip walls, a non-uniform alpha_p (0.05 to 0.3) smoothed over 2 cm and a
    uniform particle force: serial and mpirun -np 2 (decomposePar, reconstructPar) give the same pressure drop to
    1e-5 and U_z, k to 1e-4 of their maxima (residualControl 1e-7)."""
    results = {}
    for ranks in (1, 2):
        scene = load_scene("riser", ["coupling.mode=two-way", SOLVER, "geometry.length=0.6", "geometry.cells_radial=6",
                                     "geometry.cells_axial=24", "gas.tolerance=1e-7", "gas.alpha_smoothing=0.02",
                                     f"run.np={ranks}"])
        case = Case(tmp_path / f"np{ranks}")
        write_foam_case(scene, case)
        mesh = AxisymmetricMesh.from_geometry(scene.geometry)
        r, z = _cell_centres(mesh)
        alpha_p = 0.05 + 0.25 * (r / mesh.radius) ** 2 * (z / mesh.length)
        write_cell_field(case.path("0"), "alpha.particles", alpha_p, PATCHES["riser"])
        write_cell_field(case.path("0"), "particleForce", np.tile([0.0, 0.0, -5.0], (mesh.n_cells, 1)), PATCHES["riser"])
        assert run_gas_case(scene, case)["converged"]
        fields = read_cell_fields(case, ["U", "k"])
        results[ranks] = (kinematic_pressure_drop(case), fields["U"][:, 2], fields["k"])
    (dp1, u1, k1), (dp2, u2, k2) = results[1], results[2]
    errors = {"dp": abs(dp2 / dp1 - 1), "U_z": float(np.max(np.abs(u2 - u1)) / np.max(np.abs(u1))),
              "k": float(np.max(np.abs(k2 - k1)) / np.max(np.abs(k1)))}
    print(f"serial vs np 2: {errors} (dp {dp1:.6g})")
    assert errors["dp"] < 1e-5 and errors["U_z"] < 1e-4 and errors["k"] < 1e-4
