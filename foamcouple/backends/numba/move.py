"""The move kernel: drag, gravity with buoyancy, turbulent dispersion, walls, inlet and outlet, and the
time integrals along each parcel's path (PSIC sources, cell statistics).

One call advances every live parcel (``cell >= 0``) by ``dt`` on the axisymmetric (r, z) mesh, parcels
moving in 3-D Cartesian (x, y, z), z the axis (DESIGN §3–4). A parcel injected during the step
(slot ``i >= first_new``) waits ``entry_delay[i - first_new]`` of the step at the inlet before it moves.

* **Pieces.** A step is cut into pieces, each inside one cell with frozen coefficients: at every
  expiry of an eddy (``eddy``), every ``TRACER_FRACTION`` (T_L + tau_p) or ``CROSSING_FRACTION`` T_perp of
  the fluid seen (``langevin``), every cell face the straight chord of the piece crosses (time cut at the chord
  fraction; up to ``MAX_FACE_CUTS`` per step, after which a piece stays in its cell), every wall contact
  and the inlet/outlet. The gas, the drag and the deposits of a piece belong to the cell it is in.
* **Gas at the parcel** (:func:`gas_at`): ``conservative`` — the mean velocity is the divergence-free field
  of the finite-volume cells (Pollock 1988's face-flux interpolation in cylindrical form): in ring cell
  (ir, iz) u_z is linear in z between its axial-face velocities w (the mean of the two cells, rescaled so
  that every cross-section carries the inlet's flow), and r u_r = q_in - (dw/dz)(r^2 - r_in^2)/2 with q_in
  from continuity summed from the axis (0 on the axis, 0 at the wall), so (1/r) d(r u_r)/dr + du_z/dz = 0
  everywhere; sigma = sqrt(2k/3) and T_L are bilinear between cell centres, constant beyond the first and last
  centres (the axis, the wall functions' log layer where k is constant, the ends). ``cell`` — the values of
  the parcel's cell. Velocity (u_r x/r, u_r y/r, u_z).
* **Exponential integrator** (DESIGN §4), coefficients frozen over a piece of length h:
  ``v_inf = u_s + a tau``, ``v <- v_inf + (v - v_inf) e^{-h/tau}``,
  ``x <- x + v_inf h + (v - v_inf) tau (1 - e^{-h/tau})`` with u_s the fluid velocity seen,
  ``a = g (1 - rho_g/rho_p)`` and tau from the drag law at the slip of the piece's start (and at the gas
  volume fraction alpha_c of the parcel, for a law that reads it: bilinear like sigma between the cells'
  1 - alpha of the previous statistics window, capped at 1 - ``gas.alpha_max``; not computed otherwise).
* **Pressure-gradient force** (``pressure_force``, on with the alpha_c gas solver ``particleSimpleFoam``):
  Anderson & Jackson's (1967) model A gives the gas -alpha_c grad p and the particle -V_p grad p besides the
  drag. With OpenFOAM's kinematic p, which excludes the gas's hydrostatic weight, the particle's body force per
  unit mass is ``a = g (1 - rho_g/rho_p) - (rho_g/rho_p) grad p_kin`` (the hydrostatic part is the buoyancy),
  grad p_kin constant per cell (:meth:`foamcouple.gas_field.GasField.pressure_gradient`). With ``simpleFoam``
  (the gas fills the cell, alpha_c = 1 in its equations) it stays off: the gas's -grad p and the drag source
  then conserve the mixture's momentum, and -V_p grad p on the particles would count the gas pressure twice.
* **Eddy interaction** (Gosman & Ioannides 1983, :mod:`foamcouple.physics.dispersion`): u_s = u + u',
  u' redrawn when it expires (fixed or exponential lifetimes, crossing time).
* **Langevin** (:mod:`foamcouple.physics.dispersion`): u_s = u + sigma(x) w with w the normalised
  fluctuation of the fluid seen, dw_i = (-w_i/T_i + d(sigma a_i)/d x_i) dt + sqrt(2/T_i) dW_i,
  a_i = T_i/(T_i + tau), integrated exactly over each piece with the drift and time scales of its start
  (Thomson 1987's well-mixed solution for tracers, a = 1; the inertial drift keeps the mean fluid seen
  unbiased). sigma and T_L bilinear (:func:`gas_at`); T_i: T_L shortened along and across the cell's
  mean slip ``mean_slip[c] = (radial, axial, measured)`` (where not measured, measured = 0: the parcel's
  settling slip a tau) by Csanady's crossing-trajectory factors (1963):
  T_par = T_L/sqrt(1 + (beta s/sigma)^2), T_perp = T_L/sqrt(1 + 4 (beta s/sigma)^2). A new parcel starts
  with w ~ N(0, I).
* **Walls**: the wall surface for a parcel centre is r = R - d/2. A piece whose chord crosses it ends at
  the crossing (the parcel put on the surface), :func:`wall_rebound` acts on the velocity there (``rough``
  walls: :func:`rough_rebound`, the normal tilted by a random roughness angle, :mod:`foamcouple.physics.wall`), and the
  normal component of the fluctuation seen (u' or w, after its update over the piece) is reversed, inward or
  outward alike: the joint (v, u') state mapped by the wall's mirror image, which keeps its stationary density
  for any tau_p/T_L (Wilson & Flesch 1993's perfect reflection; derived in :mod:`foamcouple.physics.wall`).
  When the velocity at contact points inward (the path curved outward within the piece) or after
  ``MAX_BOUNCES`` contacts in a step, the piece is integrated whole and its end state mirrored in the wall
  surface instead (v rebounded while it still points outward, else R v); these are counted in ``RESCUED``.
* **Inlet and outlet**: a parcel whose chord reaches z = L (outlet) or z < 0 (back through the inlet)
  leaves: ``cell = -1``, its real mass and count go to the counters.
* **Cell lookup**: :func:`locate_cell`, O(1) arithmetic on the graded radial faces (the reference is
  :meth:`foamcouple.mesh.AxisymmetricMesh.locate`); at the end of the step the cell is the position's.

**Deposits** (DESIGN §6), per piece in its cell, when asked for:

* PSIC: ``psic_time[c] += W m_p/tau_p h`` [kg] (the implicit coefficient) and
  ``psic_momentum[c] += W m_p (v_end - v_start) - W m_p a h`` [kg m/s] (radial at the piece's mid-point,
  axial): the momentum the gas gave the parcels by drag, the fluctuation seen included, exact to round-off
  (a holds the pressure-gradient force too, so the source stays drag only: the gas has its own grad p); the
  drag work for turbulence modulation (:mod:`foamcouple.physics.modulation`) ``psic_work[c, FLUCTUATION_WORK]
  += j . u'`` (j that momentum, u' the fluctuation seen, constant over the piece) and ``psic_work[c, SLIP_WORK]
  += W (m_p/tau_p) integral |U - v|^2 dt`` [J] (U the mean gas at the piece's start; exact for the exponential path).
* Statistics ``stats[c, column]``: ``NUMBER`` W h, ``VOLUME`` W V_p h, ``MASS`` W m_p h, ``MOMENTUM_R/T/Z``
  W m_p (Delta x) projected on (r, theta, z) at the mid-point (the time integral of v), ``ENERGY``
  W m_p integral |v|^2 dt (exact for the exponential path). Divided by the window length and the ring
  volume they are time averages, not samples at the end of a step.

Random numbers: each parcel draws from its own stream keyed by (seed, step, parcel id)
(:mod:`foamcouple.backends.numba.streams`), so the result is reproducible and the same for any number of
threads and any order of the parcels.

Arguments are grouped in tuples, each built once by :mod:`foamcouple.tracker`:
``parcels`` (position, velocity, omega, fluctuation, eddy_age, eddy_lifetime, weight, diameter, density,
cell, ident), ``mesh`` (:func:`foamcouple.tracker.mesh_arguments`), ``gas``
(:func:`foamcouple.tracker.gas_arguments`, the tracker's ``mean_slip``, ``continuous_fraction`` (n_cells,) the capped
alpha_c per cell and ``pressure_gradient`` (n_cells, 2) the kinematic grad p, radial and axial), ``physics`` (gx, gy,
gz, gas_density, viscosity, drag, dispersion, interpolation, restitution, friction, crossing_beta, voidage: the
drag law reads alpha_c, pressure_force, wall_model, wall_roughness [rad]).
"""

import math

import numba
import numpy as np

from foamcouple.backends.numba.conf import kernel
from foamcouple.backends.numba.streams import next_exponential, next_normal, stream
from foamcouple.physics.dispersion import DISPERSION_MODELS, LIFETIME_RULES
from foamcouple.physics.drag import DRAG_LAWS
from foamcouple.physics.interpolation import GAS_INTERPOLATIONS
from foamcouple.physics.wall import ROUGH_IMPACTS, WALL_MODELS

# Layout of the counters array (float64; masses in kg are of real particles).
# WALL_IMPULSE: the axial momentum the wall took from the real particles at their rebounds [kg m/s].
(OUTLET_MASS, OUTLET_COUNT, INLET_MASS, INLET_COUNT, WALL_HITS, RESCUED, SUBSTEPS, EDDIES,
 FACE_CROSSINGS, WALL_IMPULSE) = range(10)
N_COUNTERS = 10
COUNTER_NAMES = ("outlet_mass", "outlet_parcels", "inlet_mass", "inlet_parcels", "wall_hits", "rescued",
                 "substeps", "eddies", "face_crossings", "wall_axial_impulse")
MAX_BOUNCES = 16
MAX_FACE_CUTS = 64
TRACER_FRACTION = 0.02  # langevin: pieces no longer than this fraction of T_L + tau_p (the drift's lag) ...
CROSSING_FRACTION = 0.5  # ... nor of T_perp (the piecewise-constant fluid seen: +2 % in D_perp)
# ... unless the turbulence is negligible: sigma below this fraction of the mean gas speed (T_perp -> 0 as k -> 0,
# e.g. where turbulence modulation damps k out, would cut a step into ever more pieces). The fluid seen is then held
# over the whole step (its exact OU update still runs); holding it moves a parcel by at most ~3 sigma h, 0.3 % of the
# mean flow's displacement.
LAMINAR_INTENSITY = 1e-3

# columns of the statistics sums
NUMBER, VOLUME, MASS, MOMENTUM_R, MOMENTUM_T, MOMENTUM_Z, ENERGY = range(7)
N_STATISTICS = 7
# columns of the drag-work sums (turbulence modulation)
FLUCTUATION_WORK, SLIP_WORK = range(2)
N_WORK = 2

# the kernel codes of the model registries (foamcouple/physics: the names and their codes are defined there)
DRAG_STOKES = DRAG_LAWS.pick("Stokes").code
DRAG_SCHILLER_NAUMANN = DRAG_LAWS.pick("SchillerNaumann").code
DRAG_WEN_YU = DRAG_LAWS.pick("WenYu").code
DRAG_DI_FELICE = DRAG_LAWS.pick("DiFelice").code
DRAG_GIDASPOW = DRAG_LAWS.pick("Gidaspow").code
DRAG_CODES = (DRAG_STOKES, DRAG_SCHILLER_NAUMANN, DRAG_WEN_YU, DRAG_DI_FELICE, DRAG_GIDASPOW)  # drag_factor's branches
DISPERSION_OFF = DISPERSION_MODELS.pick("off").code
DISPERSION_FIXED = LIFETIME_RULES.pick("fixed").code
DISPERSION_EXPONENTIAL = LIFETIME_RULES.pick("exponential").code
DISPERSION_LANGEVIN = DISPERSION_MODELS.pick("langevin").code
INTERPOLATION_CELL = GAS_INTERPOLATIONS.pick("cell").code
INTERPOLATION_CONSERVATIVE = GAS_INTERPOLATIONS.pick("conservative").code
WALL_SMOOTH = WALL_MODELS.pick("smooth").code
WALL_ROUGH = WALL_MODELS.pick("rough").code
PIECE_WHOLE, PIECE_LEAVES, PIECE_WALL, PIECE_MIRRORED, PIECE_FACE = range(5)  # what ends a piece



def dummy_accumulators(chunks: int = 0):
    """(psic_time, psic_momentum, psic_work, stats) to pass when nothing is accumulated: for :func:`move`
    (``chunks = 0``) or with one row per chunk for :func:`move_threaded`."""
    if chunks:
        return (np.zeros((chunks, 1)), np.zeros((chunks, 1, 2)), np.zeros((chunks, 1, N_WORK)),
                np.zeros((chunks, 1, N_STATISTICS)))
    return np.zeros(1), np.zeros((1, 2)), np.zeros((1, N_WORK)), np.zeros((1, N_STATISTICS))


@kernel
def stokes_factor(re):
    """Stokes: f = 1 (physics.drag.Stokes)."""
    return 1.0


@kernel
def schiller_naumann_factor(re):
    """Schiller–Naumann: f = 1 + 0.15 Re^0.687 below Re 1000, C_d = 0.44 above (physics.drag.SchillerNaumann)."""
    if re < 1000.0:
        return 1.0 + 0.15 * re**0.687
    return 0.44 * re / 24.0


@kernel
def wen_yu_factor(re, alpha_c):
    """Wen–Yu (model A): f = f_SN(alpha_c Re) alpha_c^-2.65 (physics.drag.WenYu)."""
    return schiller_naumann_factor(alpha_c * re) * alpha_c**-2.65


@kernel
def di_felice_factor(re, alpha_c):
    """Di Felice (model A): f = (0.63 Re_c^0.5 + 4.8)^2/24 alpha_c^(1 - chi), Re_c = alpha_c Re (physics.drag.DiFelice)."""
    re_c = alpha_c * re
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re_c)) ** 2) if re_c > 0.0 else 3.7
    return (0.63 * math.sqrt(re_c) + 4.8) ** 2 / 24.0 * alpha_c ** (1.0 - chi)


@kernel
def gidaspow_factor(re, alpha_c):
    """Gidaspow: Ergun f = (150 (1 - alpha_c)/alpha_c + 1.75 Re)/18 for alpha_c <= 0.8, Wen–Yu above
    (physics.drag.Gidaspow)."""
    if alpha_c <= 0.8:
        return (150.0 * (1.0 - alpha_c) / alpha_c + 1.75 * re) / 18.0
    return wen_yu_factor(re, alpha_c)


@kernel(inline="always")
def drag_factor(code, re, alpha_c):
    """f(Re_p, alpha_c) = F / (3 pi mu d |u - v|) of the drag law with that registry code (physics.drag.DRAG_LAWS):
    one branch per registered law (DRAG_CODES; tests/unit/test_registry.py checks every registered code has
    one); a code without a branch gives NaN, never another law's value. Stokes and Schiller–Naumann ignore
    alpha_c. Inlined: a call per piece made the move spill its live registers around it (−2 % per Langevin
    piece, bench/RESULTS.md; the same arithmetic, results bitwise unchanged)."""
    if code == DRAG_STOKES:
        return stokes_factor(re)
    if code == DRAG_SCHILLER_NAUMANN:
        return schiller_naumann_factor(re)
    if code == DRAG_WEN_YU:
        return wen_yu_factor(re, alpha_c)
    if code == DRAG_DI_FELICE:
        return di_felice_factor(re, alpha_c)
    if code == DRAG_GIDASPOW:
        return gidaspow_factor(re, alpha_c)
    return math.nan


@kernel(inline="always")
def locate_cell(r, z, mesh):
    """Cell id ``iz * nr + ir`` of the point (r, z), -1 outside; O(1) (see ``AxisymmetricMesh.locate``)."""
    radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces, _ = mesh
    if r < 0.0 or r >= radius or z < 0.0 or z >= length:
        return -1
    if abs(growth - 1.0) < 1e-12:
        ir = int(math.floor(r / dr0))
    else:
        ir = int(math.floor(math.log1p(r / dr0 * (growth - 1.0)) / log_growth))
    ir = min(max(ir, 0), nr - 1)
    if r < r_faces[ir]:
        ir -= 1
    elif r >= r_faces[ir + 1]:
        ir += 1
    ir = min(max(ir, 0), nr - 1)
    iz = min(max(int(math.floor(z / dz)), 0), nz - 1)
    return iz * nr + ir


@kernel
def locate_cells(position, n, cell, mesh):
    """cell[i] for the first n parcels from their positions."""
    for i in range(n):
        r = math.sqrt(position[i, 0] ** 2 + position[i, 1] ** 2)
        cell[i] = locate_cell(r, position[i, 2], mesh)


@kernel(inline="always")
def relocate(r, z, ir, mesh):
    """Cell of (r, z) for a parcel last in radial ring ``ir``: while r stays inside that ring's faces only
    the axial index is computed (no log); the result is :func:`locate_cell`'s."""
    _, length, nr, nz, _, _, _, dz, r_faces, _ = mesh
    if r_faces[ir] <= r < r_faces[ir + 1] and 0.0 <= z < length:
        return min(int(z / dz), nz - 1) * nr + ir
    return locate_cell(r, z, mesh)


@kernel
def wall_rebound(vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction):
    """Hard-sphere impact on a wall of infinite mass with restitution e and Coulomb friction mu.

    n is the unit normal from the parcel centre to the contact point. Contact velocity
    g_c = v + (d/2) omega x n, tangential part g_t; impulse per unit mass j_n = -(1 + e) v_n n;
    sticking if |g_t| <= (7/2) mu (1 + e) v_n, then j_t = -(2/7) g_t (contact slip stops), else sliding
    j_t = -mu (1 + e) v_n g_t/|g_t|; omega += (d/2)(n x j)/(d^2/10) (I = m d^2/10).
    (Crowe, Sommerfeld & Tsuji 1998, §5.4; the wall limit m_j -> inf of DESIGN §5.)
    Returns the new (v, omega); a parcel moving away from the wall (v_n <= 0) is unchanged.
    """
    vn = vx * nx + vy * ny + vz * nz
    if vn <= 0.0:
        return vx, vy, vz, wx, wy, wz
    half = 0.5 * diameter
    cx = vx + half * (wy * nz - wz * ny)
    cy = vy + half * (wz * nx - wx * nz)
    cz = vz + half * (wx * ny - wy * nx)
    cn = cx * nx + cy * ny + cz * nz
    tx, ty, tz = cx - cn * nx, cy - cn * ny, cz - cn * nz
    gt = math.sqrt(tx * tx + ty * ty + tz * tz)
    jn = -(1.0 + restitution) * vn
    if gt <= 3.5 * friction * (1.0 + restitution) * vn:
        s = -2.0 / 7.0
    else:
        s = -friction * (1.0 + restitution) * vn / gt
    jx, jy, jz = s * tx, s * ty, s * tz
    spin = 5.0 / diameter
    return (vx + jn * nx + jx, vy + jn * ny + jy, vz + jn * nz + jz,
            wx + spin * (ny * jz - nz * jy), wy + spin * (nz * jx - nx * jz), wz + spin * (nx * jy - ny * jx))


@kernel
def rough_rebound(state, vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction, roughness):
    """Sommerfeld & Huber's (1999) rough wall (:mod:`foamcouple.physics.wall`): per impact a roughness angle
    gamma ~ N(0, roughness) [rad], drawn again while gamma <= -alpha (the shadow effect; alpha the impact
    angle between v and the wall), and :func:`wall_rebound` on n' = cos(gamma) n + sin(gamma) t, t the
    direction of the tangential velocity (the axis for a normal impact). While the parcel still moves into
    the wall a new impact follows, at most ``ROUGH_IMPACTS``, then one smooth rebound.
    Returns (state, v, omega); a parcel moving away from the wall is unchanged and draws nothing."""
    for _ in range(ROUGH_IMPACTS):
        vn = vx * nx + vy * ny + vz * nz
        if vn <= 0.0:
            return state, vx, vy, vz, wx, wy, wz
        tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
        vt = math.sqrt(tx * tx + ty * ty + tz * tz)
        if vt <= 1e-12 * vn:  # normal impact: tilt along the axis (or x for an axial normal)
            tx, ty, tz = -nz * nx, -nz * ny, 1.0 - nz * nz
            if tx * tx + ty * ty + tz * tz < 1e-6:
                tx, ty, tz = 1.0 - nx * nx, -nx * ny, -nx * nz
            vt = math.sqrt(tx * tx + ty * ty + tz * tz)
        tx, ty, tz = tx / vt, ty / vt, tz / vt
        alpha = math.atan2(vn, vt)
        while True:
            state, xi = next_normal(state)
            gamma = roughness * xi
            if gamma > -alpha:
                break
        cg, sg = math.cos(gamma), math.sin(gamma)
        vx, vy, vz, wx, wy, wz = wall_rebound(vx, vy, vz, wx, wy, wz, cg * nx + sg * tx, cg * ny + sg * ty,
                                              cg * nz + sg * tz, diameter, restitution, friction)
    vx, vy, vz, wx, wy, wz = wall_rebound(vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction)
    return state, vx, vy, vz, wx, wy, wz


@kernel(inline="always")
def _wall_impact(state, wall_model, roughness, vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction):
    """The wall model's rebound: (state, v, omega)."""
    if wall_model == WALL_ROUGH:
        return rough_rebound(state, vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction, roughness)
    vx, vy, vz, wx, wy, wz = wall_rebound(vx, vy, vz, wx, wy, wz, nx, ny, nz, diameter, restitution, friction)
    return state, vx, vy, vz, wx, wy, wz


@kernel
def eddy_scales(k, epsilon, c_mu, scales):
    """Per cell the eddy scales of Gosman & Ioannides (1983), computed once per gas field:
    ``scales[c] = (sigma, l_e, t_e)`` with sigma = sqrt(2k/3), l_e = C_mu^{3/4} k^{3/2}/epsilon,
    t_e = l_e/sigma; all zero where k <= 0 or epsilon <= 0 (no turbulence: u' = 0)."""
    length_factor = c_mu**0.75
    for c in range(k.shape[0]):
        kc, ec = k[c], epsilon[c]
        if kc > 0.0 and ec > 0.0:
            sigma = math.sqrt(2.0 * kc / 3.0)
            size = length_factor * kc * math.sqrt(kc) / ec
            scales[c, 0], scales[c, 1], scales[c, 2] = sigma, size, size / sigma
        else:
            scales[c, 0], scales[c, 1], scales[c, 2] = 0.0, 0.0, 0.0


@kernel(inline="always")
def _bilinear(a0, b0, a1, b1, tr, tz, dr, dz, across):
    """(value, d/dr, d/dz) between the cell-centre values a0 = (j0, i0), b0 = (j0, i1), a1 = (j1, i0),
    b1 = (j1, i1) at radial weight tr (spacing dr; ``across`` False: j0 == j1, constant in r) and axial weight tz."""
    s0, s1 = a0 + tz * (b0 - a0), a1 + tz * (b1 - a1)
    d_dr = (s1 - s0) / dr if across else 0.0
    return s0 + tr * (s1 - s0), d_dr, ((b0 - a0) + tr * ((b1 - b0) - (a1 - a0))) / dz


@kernel(inline="always")
def _gas_in_cell(c, gas, with_voidage):
    """gas_at's ``cell`` interpolation: the values of cell c."""
    u_r, u_z, scales, lagrangian_time, _, _, _, continuous_fraction, _ = gas
    alpha_cell = continuous_fraction[c]
    return u_r[c], u_z[c], scales[c, 0], 0.0, 0.0, lagrangian_time[c], 0.0, 0.0, alpha_cell if with_voidage else 1.0


@kernel(inline="always")
def _gas_conservative(r, z, c, mesh, gas, with_time_scale, with_voidage):
    """gas_at's ``conservative`` interpolation. Every array is read before the first branch, with the stencil
    indices from min/max alone: an array still live across a branch costs two atomic reference counts per call
    (Numba prunes them only within a basic block)."""
    _, _, scales, lagrangian_time, axial_face_velocity, radial_face_flux, _, continuous_fraction, _ = gas
    _, _, nr, nz, _, _, _, dz, r_faces, r_centres = mesh
    ir, iz = c % nr, c // nr
    w_low, w_high = axial_face_velocity[iz, ir], axial_face_velocity[iz + 1, ir]
    flux_in, r_in = radial_face_flux[iz, ir], r_faces[ir]
    # sigma, T_L and alpha_c: bilinear between cell centres, constant beyond the first/last centres (axis, wall,
    # ends: there both indices are the end's and the weight's value does not matter)
    i0 = min(max(iz - 1 + int(z >= (iz + 0.5) * dz), 0), nz - 1)
    i1 = min(iz + int(z >= (iz + 0.5) * dz), nz - 1)
    j_low = ir - 1 + int(r >= r_centres[ir])
    j0, j1 = min(max(j_low, 0), nr - 1), min(max(j_low + 1, 0), nr - 1)
    r0, r1 = r_centres[j0], r_centres[j1]
    c00, c01, c10, c11 = i0 * nr + j0, i1 * nr + j0, i0 * nr + j1, i1 * nr + j1
    sig00, sig01, sig10, sig11 = scales[c00, 0], scales[c01, 0], scales[c10, 0], scales[c11, 0]
    tl00, tl01, tl10, tl11 = lagrangian_time[c00], lagrangian_time[c01], lagrangian_time[c10], lagrangian_time[c11]
    al00, al01, al10, al11 = (continuous_fraction[c00], continuous_fraction[c01], continuous_fraction[c10],
                              continuous_fraction[c11])
    # mean velocity: divergence-free reconstruction from the axial face velocities
    dw_dz = (w_high - w_low) / dz
    ugz = w_low + min(max(z - iz * dz, 0.0), dz) * dw_dz
    ugr = (flux_in - 0.5 * dw_dz * (r * r - r_in * r_in)) / r if r > 0.0 else 0.0
    tz = min(max((z - (i0 + 0.5) * dz) / dz, 0.0), 1.0) if i1 != i0 else 0.0
    across = j1 != j0
    dr = r1 - r0 if across else 1.0
    tr = min(max((r - r0) / dr, 0.0), 1.0) if across else 0.0
    sig, dsig_dr, dsig_dz = _bilinear(sig00, sig01, sig10, sig11, tr, tz, dr, dz, across)
    alpha_c = _bilinear(al00, al01, al10, al11, tr, tz, dr, dz, across)[0] if with_voidage else 1.0
    if not with_time_scale:
        return ugr, ugz, sig, dsig_dr, dsig_dz, 0.0, 0.0, 0.0, alpha_c
    t_l, dt_dr, dt_dz = _bilinear(tl00, tl01, tl10, tl11, tr, tz, dr, dz, across)
    return ugr, ugz, sig, dsig_dr, dsig_dz, t_l, dt_dr, dt_dz, alpha_c


@kernel
def gas_at(r, z, c, mesh, gas, interpolation, with_time_scale, with_voidage):
    """(u_r, u_z, sigma, d sigma/dr, d sigma/dz, T_L, d T_L/dr, d T_L/dz, alpha_c) at (r, z) for a parcel in cell
    c (module docstring); T_L and its gradient only ``with_time_scale`` (langevin), else zero; the gas volume
    fraction alpha_c (bilinear like sigma, of the capped cell values) only ``with_voidage``, else 1. (The move
    kernel branches on the interpolation itself: a tuple of arrays bound before a branch is reference-counted.)"""
    if interpolation == INTERPOLATION_CELL:
        return _gas_in_cell(c, gas, with_voidage)
    return _gas_conservative(r, z, c, mesh, gas, with_time_scale, with_voidage)


@kernel(inline="always")
def _count_leaving(counters, through_outlet, real_mass):
    """A parcel left the domain: through the outlet (top) or back through the inlet (bottom)."""
    if through_outlet:
        counters[OUTLET_MASS] += real_mass
        counters[OUTLET_COUNT] += 1.0
    else:
        counters[INLET_MASS] += real_mass
        counters[INLET_COUNT] += 1.0


@kernel(inline="always")
def _circle_exit(x, y, dx, dy, radius2):
    """Chord fraction s in [0, 1] where (x, y) + s (dx, dy) leaves the circle r^2 = radius2 (start inside)."""
    qa = dx * dx + dy * dy
    if qa <= 0.0:
        return 0.0
    qb = 2.0 * (x * dx + y * dy)
    qc = x * x + y * y - radius2
    disc = max(qb * qb - 4.0 * qa * qc, 0.0)
    return min(max((-qb + math.sqrt(disc)) / (2.0 * qa), 0.0), 1.0)


@kernel(inline="always")
def _face_crossing(x, y, z, xe, ye, ze, c, ir, iz, nr, nz, dz, r_in, r_out):
    """(chord fraction, neighbour cell) of the first face of cell c = iz nr + ir (radial faces r_in, r_out) that
    the chord (x, y, z) -> (xe, ye, ze) crosses into another cell; (2, c) when it stays (faces on the wall, inlet or
    outlet do not count)."""
    s, neighbour = 2.0, c
    if ze >= (iz + 1) * dz and iz < nz - 1:
        s, neighbour = max((iz + 1) * dz - z, 0.0) / (ze - z), c + nr
    elif ze < iz * dz and iz > 0:
        s, neighbour = max(z - iz * dz, 0.0) / (z - ze), c - nr
    dx, dy = xe - x, ye - y
    if ir < nr - 1:
        outer2 = r_out * r_out
        if xe * xe + ye * ye >= outer2:
            s_out = _circle_exit(x, y, dx, dy, outer2)
            if s_out < s:
                s, neighbour = s_out, c + 1
    if ir > 0:
        inner2 = r_in * r_in
        qa = dx * dx + dy * dy
        if qa > 0.0:
            qb = 2.0 * (x * dx + y * dy)
            qc = x * x + y * y - inner2
            disc = qb * qb - 4.0 * qa * qc
            if disc >= 0.0:
                s_in = max((-qb - math.sqrt(disc)) / (2.0 * qa), 0.0)
                if s_in <= 1.0 and (qc <= 0.0 or qb < 0.0) and s_in < s:
                    s, neighbour = s_in, c - 1
    return s, neighbour


@kernel(inline="always")
def _piece_integrals(weight, particle_mass, particle_volume, drag_rate, h, x, y, dx, dy, dz, vx, vy, vz, ex, ey, ez,
                     fx, fy, fz, reach, reach2, ax, ay, az, ux, uy, uz, px, py, pz):
    """The time integrals of one piece (duration h, drag rate 1/tau, displacement d, velocity v -> e, v_inf f, mean
    gas u, fluctuation seen p), to be added to its cell: (psic_time, psic_momentum radial, axial, psic_work
    FLUCTUATION_WORK, SLIP_WORK, stats NUMBER, VOLUME, MASS, MOMENTUM_R, MOMENTUM_T, MOMENTUM_Z, ENERGY).
    Scalars in, scalars out: the caller adds them to its arrays (an array passed into an inlined function
    costs a reference count per piece). (At most 30 arguments: CPython passes more as *args, which Numba
    cannot inline.)"""
    mx, my = x + 0.5 * dx, y + 0.5 * dy
    mr = math.sqrt(mx * mx + my * my)
    cr, sr = (mx / mr, my / mr) if mr > 0.0 else (1.0, 0.0)
    real_mass = weight * particle_mass
    rate = real_mass * drag_rate
    jx = real_mass * (ex - vx - ax * h)
    jy = real_mass * (ey - vy - ay * h)
    jz = real_mass * (ez - vz - az * h)
    # integral |u - v|^2 dt of u - v = (u - f) - (v0 - f) e^{-t/tau}
    bx, by, bz = ux - fx, uy - fy, uz - fz
    lx, ly, lz = vx - fx, vy - fy, vz - fz
    slip_work = rate * ((bx * bx + by * by + bz * bz) * h - 2.0 * (bx * lx + by * ly + bz * lz) * reach
                        + (lx * lx + ly * ly + lz * lz) * reach2)
    # integral |v|^2 dt of v = f + (v0 - f) e^{-t/tau}: |f|^2 h + 2 f.(v0 - f) reach + |v0 - f|^2 reach2
    energy = ((fx * fx + fy * fy + fz * fz) * h + 2.0 * (fx * lx + fy * ly + fz * lz) * reach
              + (lx * lx + ly * ly + lz * lz) * reach2)
    return (rate * h, jx * cr + jy * sr, jz, jx * px + jy * py + jz * pz, slip_work,
            weight * h, weight * particle_volume * h, real_mass * h, real_mass * (dx * cr + dy * sr),
            real_mass * (dy * cr - dx * sr), real_mass * dz, real_mass * energy)


@kernel(inline="always")
def _reflect(qx, qy, qz, nx, ny):
    """The fluctuation seen mirrored in the wall's tangent plane (normal (nx, ny, 0)): its normal component
    reversed, inward or outward alike, the image of the joint (v, u') state that keeps its stationary density for
    any tau_p/T_L (hand copy of :func:`foamcouple.physics.wall.reflect_fluid_seen`, whose module docstring derives
    it)."""
    qn = qx * nx + qy * ny
    return qx - 2.0 * qn * nx, qy - 2.0 * qn * ny, qz


@kernel(inline="always")
def _crossing_times(t_l, sigma, sx, sy, sz, beta):
    """(T_par, T_perp, unit slip) of the fluid seen by a parcel with slip s (Csanady 1963)."""
    slip = math.sqrt(sx * sx + sy * sy + sz * sz)
    if slip <= 0.0 or sigma <= 0.0:
        return t_l, t_l, 0.0, 0.0, 0.0
    ratio = beta * slip / sigma
    inv_slip = 1.0 / slip
    return (t_l / math.sqrt(1.0 + ratio * ratio), t_l / math.sqrt(1.0 + 4.0 * ratio * ratio),
            sx * inv_slip, sy * inv_slip, sz * inv_slip)


@kernel(inline="always")
def _seen_drift(a, sig, ds_dx, ds_dy, ds_dz, t_ratio, dlt_dx, dlt_dy, dlt_dz):
    """grad(sigma a) = a (grad sigma + sigma (1 - a) grad ln T) for a = T/(T + tau), the drift of w for one
    time scale T = T_L f with Csanady's factor f = t_ratio: grad ln T = grad ln T_L + (1 - f^2) grad ln sigma."""
    q = 1.0 - t_ratio * t_ratio
    scale = sig * (1.0 - a)
    return (a * (ds_dx + scale * dlt_dx + (1.0 - a) * q * ds_dx),
            a * (ds_dy + scale * dlt_dy + (1.0 - a) * q * ds_dy),
            a * (ds_dz + scale * dlt_dz + (1.0 - a) * q * ds_dz))


@kernel(inline="always")
def _langevin_update(state, qx, qy, qz, h, t_par, t_perp, nx, ny, nz, px, py, pz, gx, gy, gz):
    """Exact update over h of dw = (-w/T + G) dt + sqrt(2/T) dW with T = T_par and drift G = g along the
    unit vector n, T = T_perp and G = p across it (n = 0: isotropic T_perp, drift p)."""
    m_perp = math.expm1(-h / t_perp)  # e^{-h/T} - 1: a = 1 + m, d = -T m, b^2 = 1 - e^{-2h/T} = -m (2 + m)
    m_par = math.expm1(-h / t_par)
    a_perp, a_par = 1.0 + m_perp, 1.0 + m_par
    b_perp = math.sqrt(-m_perp * (2.0 + m_perp))
    b_par = math.sqrt(-m_par * (2.0 + m_par))
    d_perp, d_par = -t_perp * m_perp, -t_par * m_par
    state, xi_x = next_normal(state)
    state, xi_y = next_normal(state)
    state, xi_z = next_normal(state)
    q_n = qx * nx + qy * ny + qz * nz
    xi_n = xi_x * nx + xi_y * ny + xi_z * nz
    along = ((a_par - a_perp) * q_n + d_par * (gx * nx + gy * ny + gz * nz) - d_perp * (px * nx + py * ny + pz * nz)
             + (b_par - b_perp) * xi_n)
    return (state,
            a_perp * qx + d_perp * px + b_perp * xi_x + along * nx,
            a_perp * qy + d_perp * py + b_perp * xi_y + along * ny,
            a_perp * qz + d_perp * pz + b_perp * xi_z + along * nz)


@kernel(inline="always")
def _draw_eddy(state, sigma_cell, eddy_time, dispersion_code, remaining):
    """A new eddy in a cell of rms fluctuation sigma_cell and eddy time t_e (Gosman & Ioannides): (state, u',
    lifetime, drawn); none without turbulence."""
    if sigma_cell <= 0.0:
        return state, 0.0, 0.0, 0.0, remaining, False
    state, qx = next_normal(state)
    state, qy = next_normal(state)
    state, qz = next_normal(state)
    if dispersion_code == DISPERSION_EXPONENTIAL:
        state, life = next_exponential(state, eddy_time)
    else:
        life = eddy_time
    return state, sigma_cell * qx, sigma_cell * qy, sigma_cell * qz, life, True


@kernel(inline="always")
def _eddy_crossing_life(eddy_size, tau, slip, life):
    """The lifetime cut to the crossing time t_r = -tau ln(1 - l_e/(tau |slip|)) when l_e < tau |slip|; since
    t_r >= l_e/|slip|, it can shorten the lifetime only when l_e < |slip| life."""
    reach = tau * slip
    if eddy_size < reach and eddy_size < slip * life:
        return min(life, -tau * math.log1p(-eddy_size / reach))
    return life


@kernel(inline="always")
def _langevin_time_scales(mean_slip, c, cx, cy, ax, ay, az, tau, t_l, sig, beta):
    """(T_par, T_perp, unit slip) from the cell's measured mean slip, or the parcel's settling slip a tau."""
    if mean_slip[c, 2] > 0.0:
        slip_x, slip_y, slip_z = mean_slip[c, 0] * cx, mean_slip[c, 0] * cy, mean_slip[c, 1]
    else:
        slip_x, slip_y, slip_z = ax * tau, ay * tau, az * tau
    return _crossing_times(t_l, sig, slip_x, slip_y, slip_z, beta)


@kernel(inline="always")
def _langevin_advance(state, qx, qy, qz, elapsed, t_par, t_perp, nx, ny, nz, tau, sig, dsig_dr, dsig_dz, t_l,
                      dtl_dr, dtl_dz, cx, cy):
    """w over a piece of length ``elapsed``, with the drift grad(sigma a) per time scale, a = T/(T + tau)."""
    ds_x, ds_y = dsig_dr * cx, dsig_dr * cy
    inv_tl = 1.0 / t_l
    dl_r, dl_z = dtl_dr * inv_tl, dtl_dz * inv_tl
    a_perp, a_par = t_perp / (t_perp + tau), t_par / (t_par + tau)
    px, py, pz = _seen_drift(a_perp, sig, ds_x, ds_y, dsig_dz, t_perp * inv_tl, dl_r * cx, dl_r * cy, dl_z)
    gx, gy, gz = _seen_drift(a_par, sig, ds_x, ds_y, dsig_dz, t_par * inv_tl, dl_r * cx, dl_r * cy, dl_z)
    return _langevin_update(state, qx, qy, qz, elapsed, t_par, t_perp, nx, ny, nz, px, py, pz, gx, gy, gz)


@kernel(inline="always")
def _piece_end(x, y, z, xe, ye, ze, c, cell_geometry, length, r_wall2, can_cut, h, rate, fx, fy, vx, vy, may_bounce):
    """What ends the piece (x, y, z) -> (xe, ye, ze) in cell c (``cell_geometry`` = (ir, iz, nr, nz, dz, r_in, r_out),
    :func:`_face_crossing`) first — leaving through the inlet/outlet, the wall, a cell face, or nothing: (kind,
    chord fraction s, neighbour cell, s of the inlet/outlet, wall contact point)."""
    s_wall = 2.0
    if xe * xe + ye * ye >= r_wall2:
        s_wall = _circle_exit(x, y, xe - x, ye - y, r_wall2)
    s_end = 2.0
    if ze >= length:
        s_end = (length - z) / (ze - z)
    elif ze < 0.0:
        s_end = z / (z - ze)
    s_face, neighbour = 2.0, c
    if can_cut:
        ir, iz, nr, nz, dz, r_in, r_out = cell_geometry
        s_face, neighbour = _face_crossing(x, y, z, xe, ye, ze, c, ir, iz, nr, nz, dz, r_in, r_out)
    xc, yc = x, y
    if s_end <= 1.0 and s_end <= s_wall and s_end <= s_face:
        return PIECE_LEAVES, s_end, neighbour, s_end, xc, yc
    if s_wall <= 1.0 and s_wall <= s_face:
        s = s_wall
        decay_c = math.exp(-s * h * rate)
        xc, yc = x + s * (xe - x), y + s * (ye - y)
        vcx, vcy = fx + (vx - fx) * decay_c, fy + (vy - fy) * decay_c
        if vcx * xc + vcy * yc <= 0.0 or not may_bounce:
            return PIECE_MIRRORED, 1.0, neighbour, s_end, xc, yc
        return PIECE_WALL, s, neighbour, s_end, xc, yc
    if s_face <= 1.0:
        return PIECE_FACE, s_face, neighbour, s_end, xc, yc
    return PIECE_WHOLE, 1.0, neighbour, s_end, xc, yc


@kernel(inline="always")
def _mirror(state, xm, ym, r_wall, vx, vy, vz, wx, wy, wz, d, restitution, friction, wall_model, roughness):
    """An end point (xm, ym) beyond the wall surface mirrored in it: (state, x, y, v, omega, normal) with the
    normal (nx, ny) at which the caller reflects the fluctuation seen (after its update over the piece: the image
    of the end state); inside, all unchanged and the normal (0, 0). A parcel still moving outward there rebounds
    (the wall model's rebound); one already coming back (v_n <= 0: it passed the wall within the piece) takes
    the specular image R v, the elastic rebound's (no impact model can act on a contact already passed)."""
    re = math.sqrt(xm * xm + ym * ym)
    if re <= r_wall:
        return state, xm, ym, vx, vy, vz, wx, wy, wz, 0.0, 0.0
    nxw, nyw = xm / re, ym / re
    rm = max(2.0 * r_wall - re, 0.0)
    vn = vx * nxw + vy * nyw
    if vn > 0.0:
        state, vx, vy, vz, wx, wy, wz = _wall_impact(state, wall_model, roughness, vx, vy, vz, wx, wy, wz, nxw, nyw,
                                                     0.0, d, restitution, friction)
    else:
        vx, vy = vx - 2.0 * vn * nxw, vy - 2.0 * vn * nyw
    return state, nxw * rm, nyw * rm, vx, vy, vz, wx, wy, wz, nxw, nyw


@kernel
def advance_range(start, stop, parcels, mesh, gas, physics, dt, seed, step, first_new, entry_delay, counters,
                  psic, accumulate_psic, stats, accumulate_stats):
    """Advance parcels [start, stop) by dt (see the module docstring); counters and accumulators are added to.
    One call per range, not per parcel: a call passing arrays costs reference counting per array."""
    position, velocity, omega, fluctuation, eddy_age, eddy_lifetime, weight, diameter, density, cell, ident = parcels
    radius, length, nr, axial_cells, _, _, _, dz, r_faces, _ = mesh
    _, _, scales, _, _, _, mean_slip, _, pressure_gradient = gas
    psic_time, psic_momentum, psic_work = psic
    (gx, gy, gz, gas_density, viscosity, drag_code, dispersion_code, interpolation, restitution, friction,
     crossing_beta, voidage, pressure_force, wall_model, wall_roughness) = physics
    eddy = dispersion_code == DISPERSION_FIXED or dispersion_code == DISPERSION_EXPONENTIAL
    langevin = dispersion_code == DISPERSION_LANGEVIN
    substeps = 0.0
    eddies = 0.0
    crossings = 0.0
    for i in range(start, stop):
        c = cell[i]
        if c < 0:
            continue
        d = diameter[i]
        rho_p = density[i]
        x, y, z = position[i, 0], position[i, 1], position[i, 2]
        vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        qx, qy, qz = fluctuation[i, 0], fluctuation[i, 1], fluctuation[i, 2]
        age, life = eddy_age[i], eddy_lifetime[i]
        buoyancy = 1.0 - gas_density / rho_p
        bx, by, bz = gx * buoyancy, gy * buoyancy, gz * buoyancy
        ax, ay, az = bx, by, bz  # the body force per unit mass (with the pressure gradient's, per piece)
        density_ratio = gas_density / rho_p
        stokes_rate = 18.0 * viscosity / (rho_p * d * d)  # 1/tau of Stokes drag
        re_per_slip = gas_density * d / viscosity
        particle_volume = math.pi * d * d * d / 6.0
        particle_mass = rho_p * particle_volume
        w_i = weight[i]
        real_mass = w_i * particle_mass
        r_wall = radius - 0.5 * d
        r_wall2 = r_wall * r_wall
        state = stream(seed, step, ident[i])
        if langevin and life == 0.0:  # a new parcel: the fluid it sees is already turbulent
            state, qx = next_normal(state)
            state, qy = next_normal(state)
            state, qz = next_normal(state)
            life = 1.0
        remaining = dt - entry_delay[i - first_new] if i >= first_new else dt
        left = False
        bounces = 0
        cuts = 0
        while remaining > 0.0:
            r = math.sqrt(x * x + y * y)
            if interpolation == INTERPOLATION_CELL:
                ugr, ugz, sig, dsig_dr, dsig_dz, t_l, dtl_dr, dtl_dz, alpha_c = _gas_in_cell(c, gas, voidage)
            else:
                ugr, ugz, sig, dsig_dr, dsig_dz, t_l, dtl_dr, dtl_dz, alpha_c = _gas_conservative(r, z, c, mesh, gas,
                                                                                                  langevin, voidage)
            inv_r = 1.0 / r if r > 0.0 else 0.0
            cx, cy = x * inv_r, y * inv_r
            if pressure_force:  # model A: -V_p grad p, the cell's kinematic grad p (radial, axial)
                dp_dr = pressure_gradient[c, 0]
                ax = bx - density_ratio * dp_dr * cx
                ay = by - density_ratio * dp_dr * cy
                az = bz - density_ratio * pressure_gradient[c, 1]
            ugx, ugy = ugr * cx, ugr * cy
            new_eddy = False
            t_par, t_perp, nx, ny, nz = 0.0, 0.0, 0.0, 0.0, 0.0
            h = remaining
            if eddy:
                if age >= life:
                    state, qx, qy, qz, life, new_eddy = _draw_eddy(state, scales[c, 0], scales[c, 2],
                                                                   dispersion_code, remaining)
                    if new_eddy:
                        eddies += 1.0
                    age = 0.0
                ex, ey, ez = qx, qy, qz
            elif langevin:
                ex, ey, ez = sig * qx, sig * qy, sig * qz
            else:
                ex, ey, ez = 0.0, 0.0, 0.0
            substeps += 1.0
            # frozen coefficients over the piece, from the slip at its start
            sx, sy, sz = ugx + ex - vx, ugy + ey - vy, ugz + ez - vz
            slip = math.sqrt(sx * sx + sy * sy + sz * sz)
            rate = stokes_rate * drag_factor(drag_code, re_per_slip * slip, alpha_c)  # 1/tau
            tau = 1.0 / rate
            if eddy:
                if new_eddy:
                    life = _eddy_crossing_life(scales[c, 1], tau, slip, life)
                h = min(remaining, life - age)
            elif langevin and t_l > 0.0 and sig > 0.0:
                t_par, t_perp, nx, ny, nz = _langevin_time_scales(mean_slip, c, cx, cy, ax, ay, az, tau, t_l, sig,
                                                                  crossing_beta)
                if sig >= LAMINAR_INTENSITY * math.sqrt(ugr * ugr + ugz * ugz):
                    h = min(remaining, TRACER_FRACTION * (t_l + tau), CROSSING_FRACTION * t_perp)
            fx, fy, fz = ugx + ex + ax * tau, ugy + ey + ay * tau, ugz + ez + az * tau  # v_inf
            decay_m1 = math.expm1(-h * rate)  # e^{-h/tau} - 1
            reach = -decay_m1 * tau
            xe = x + fx * h + (vx - fx) * reach
            ye = y + fy * h + (vy - fy) * reach
            ze = z + fz * h + (vz - fz) * reach
            ir, iz = c % nr, c // nr
            cell_geometry = (ir, iz, nr, axial_cells, dz, r_faces[ir], r_faces[ir + 1])
            wall_nx, wall_ny = 0.0, 0.0
            kind, s, neighbour, s_end, xc, yc = _piece_end(x, y, z, xe, ye, ze, c, cell_geometry, length, r_wall2,
                                                           cuts < MAX_FACE_CUTS, h, rate, fx, fy, vx, vy,
                                                           bounces < MAX_BOUNCES)
            elapsed = s * h
            if s < 1.0:
                decay_m1 = math.expm1(-elapsed * rate)
                reach = -decay_m1 * tau
            decay = 1.0 + decay_m1
            dxe = fx * elapsed + (vx - fx) * reach
            dye = fy * elapsed + (vy - fy) * reach
            dze = fz * elapsed + (vz - fz) * reach
            nvx, nvy, nvz = fx + (vx - fx) * decay, fy + (vy - fy) * decay, fz + (vz - fz) * decay
            if accumulate_psic or accumulate_stats:
                reach2 = -0.5 * tau * decay_m1 * (2.0 + decay_m1)  # tau (1 - e^{-2 h/tau})/2
                (t_psic, j_r, j_z, w_fluctuation, w_slip, s_number, s_volume, s_mass, s_r, s_t, s_z,
                 s_energy) = _piece_integrals(w_i, particle_mass, particle_volume, rate, elapsed, x, y, dxe, dye, dze,
                                              vx, vy, vz, nvx, nvy, nvz, fx, fy, fz, reach, reach2, ax, ay, az, ugx,
                                              ugy, ugz, ex, ey, ez)
                if accumulate_psic:
                    psic_time[c] += t_psic
                    psic_momentum[c, 0] += j_r
                    psic_momentum[c, 1] += j_z
                    psic_work[c, FLUCTUATION_WORK] += w_fluctuation
                    psic_work[c, SLIP_WORK] += w_slip
                if accumulate_stats:
                    stats[c, NUMBER] += s_number
                    stats[c, VOLUME] += s_volume
                    stats[c, MASS] += s_mass
                    stats[c, MOMENTUM_R] += s_r
                    stats[c, MOMENTUM_T] += s_t
                    stats[c, MOMENTUM_Z] += s_z
                    stats[c, ENERGY] += s_energy
            vx, vy, vz = nvx, nvy, nvz
            if kind == PIECE_LEAVES:
                _count_leaving(counters, ze >= length, real_mass)
                x, y, z = x + dxe, y + dye, z + dze
                left = True
                break
            if kind == PIECE_WALL:
                # on the wall surface: rebound, reflect the fluctuation seen, go on with a new piece
                rc = math.sqrt(xc * xc + yc * yc)
                if rc > r_wall:
                    xc, yc = xc * (r_wall / rc), yc * (r_wall / rc)
                    rc = r_wall
                counters[WALL_HITS] += 1.0
                counters[WALL_IMPULSE] += real_mass * vz
                state, vx, vy, vz, wx, wy, wz = _wall_impact(state, wall_model, wall_roughness, vx, vy, vz, wx, wy,
                                                             wz, xc / rc, yc / rc, 0.0, d, restitution, friction)
                counters[WALL_IMPULSE] -= real_mass * vz
                wall_nx, wall_ny = xc / rc, yc / rc
                x, y, z = xc, yc, z + dze
                bounces += 1
            elif kind == PIECE_MIRRORED:
                # the end state mirrored in the wall surface and rebounded there
                counters[RESCUED] += 1.0
                counters[WALL_IMPULSE] += real_mass * vz
                state, x, y, vx, vy, vz, wx, wy, wz, wall_nx, wall_ny = _mirror(state, x + dxe, y + dye, r_wall, vx,
                                                                                vy, vz, wx, wy, wz, d, restitution,
                                                                                friction, wall_model, wall_roughness)
                counters[WALL_IMPULSE] -= real_mass * vz
                z = z + dze
                if s_end <= 1.0:
                    _count_leaving(counters, z >= length, real_mass)
                    left = True
                    break
            else:
                x, y, z = x + dxe, y + dye, z + dze
                if kind == PIECE_FACE:
                    c = neighbour
                    cuts += 1
                    crossings += 1.0
            if eddy:
                age += elapsed
            elif langevin and t_perp > 0.0 and elapsed > 0.0:
                state, qx, qy, qz = _langevin_advance(state, qx, qy, qz, elapsed, t_par, t_perp, nx, ny, nz, tau, sig,
                                                      dsig_dr, dsig_dz, t_l, dtl_dr, dtl_dz, cx, cy)
            if wall_nx != 0.0 or wall_ny != 0.0:  # the wall's image of the fluid seen at the contact (or piece end)
                qx, qy, qz = _reflect(qx, qy, qz, wall_nx, wall_ny)
            remaining -= elapsed
        if not left:
            r = math.sqrt(x * x + y * y)
            ir = min(max(c % nr, 0), nr - 1)
            c = relocate(r, z, ir, mesh)
            if c < 0:  # round-off put it outside: bring it back and count it, never delete it
                counters[RESCUED] += 1.0
                z = min(max(z, 0.0), length * (1.0 - 1e-15))
                if r >= r_wall:
                    x, y = x * (r_wall / r) * (1.0 - 1e-15), y * (r_wall / r) * (1.0 - 1e-15)
                r = math.sqrt(x * x + y * y)
                c = locate_cell(r, z, mesh)
        position[i, 0], position[i, 1], position[i, 2] = x, y, z
        velocity[i, 0], velocity[i, 1], velocity[i, 2] = vx, vy, vz
        omega[i, 0], omega[i, 1], omega[i, 2] = wx, wy, wz
        fluctuation[i, 0], fluctuation[i, 1], fluctuation[i, 2] = qx, qy, qz
        eddy_age[i], eddy_lifetime[i] = age, life
        cell[i] = -1 if left else c
    counters[SUBSTEPS] += substeps
    counters[EDDIES] += eddies
    counters[FACE_CROSSINGS] += crossings


@kernel
def move(n, parcels, mesh, gas, physics, dt, seed, step, first_new, entry_delay, counters, psic, accumulate_psic,
         stats, accumulate_stats):
    """Advance parcels [0, n) by dt, serially. counters: (N_COUNTERS,); psic = (psic_time (n_cells,),
    psic_momentum (n_cells, 2), psic_work (n_cells, N_WORK)) and stats (n_cells, N_STATISTICS) when accumulated, else from
    ``dummy_accumulators()``."""
    advance_range(0, n, parcels, mesh, gas, physics, dt, seed, step, first_new, entry_delay, counters, psic,
                  accumulate_psic, stats, accumulate_stats)


@kernel(parallel=True)
def move_threaded(n, parcels, mesh, gas, physics, dt, seed, step, first_new, entry_delay, counters, psic,
                  accumulate_psic, stats, accumulate_stats):
    """As :func:`move`, parcels split into ``counters.shape[0]`` chunks run in parallel; each chunk adds to
    its own row of counters (chunks, N_COUNTERS), psic_time (chunks, n_cells), psic_momentum
    (chunks, n_cells, 2), psic_work (chunks, n_cells, N_WORK) and stats (chunks, n_cells, N_STATISTICS). The caller sums the rows.
    The parcels' states are the serial kernel's to the bit; the sums differ from its by round-off only."""
    chunks = counters.shape[0]
    psic_time, psic_momentum, psic_work = psic
    for j in numba.prange(chunks):
        advance_range(j * n // chunks, (j + 1) * n // chunks, parcels, mesh, gas, physics, dt, seed, step,
                      first_new, entry_delay, counters[j], (psic_time[j], psic_momentum[j], psic_work[j]), accumulate_psic,
                      stats[j], accumulate_stats)
