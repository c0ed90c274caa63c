"""The move kernel: drag, gravity with buoyancy, eddy-interaction dispersion, walls, inlet and outlet.

One call advances every live parcel (``cell >= 0``) by ``dt`` on the axisymmetric (r, z) mesh, parcels
moving in 3-D Cartesian (x, y, z), z the axis (DESIGN §3–4).

* **Gas at the parcel**: the value of its cell, piecewise constant; velocity (u_r x/r, u_r y/r, u_z).
* **Exponential integrator** (DESIGN §4), coefficients frozen over a (sub-)step h:
  ``v_inf = u_g + u' + a tau``, ``v <- v_inf + (v - v_inf) e^{-h/tau}``,
  ``x <- x + v_inf h + (v - v_inf) tau (1 - e^{-h/tau})`` with ``a = g (1 - rho_g/rho_p)`` and
  tau from the drag law (:mod:`foamcouple.physics.drag`, transcribed in :func:`drag_factor`) at the
  slip of the sub-step's start. Exact for Stokes drag, stable for any h/tau; ``expm1`` keeps it exact
  to round-off for h/tau -> 0.
* **Eddy interaction** (Gosman & Ioannides 1983, :mod:`foamcouple.physics.dispersion`): per parcel the
  eddy velocity u', its age and its interaction time (``eddy_lifetime``); a new eddy (3 normal draws,
  plus one exponential draw for the exponential lifetime rule) only when ``age >= lifetime``. A step
  is cut into sub-steps at every eddy expiry, so dispersion is never dropped however small the
  interaction time; between expiries the parcel keeps its eddy even when it changes cell. In a cell
  with k <= 0 or epsilon <= 0 the parcel has u' = 0 until the end of the step.
* **Walls**: the wall surface for a parcel centre is r = R - d/2. A sub-step whose straight chord
  crosses it is cut at the crossing (contact time taken as the chord fraction of h, the parcel put on
  the surface), :func:`wall_rebound` is applied to the velocity at contact, and the rest of the
  sub-step is integrated from there with the same frozen coefficients (up to ``MAX_BOUNCES`` times).
  When the chord crosses the surface although the velocity at contact points inward (the path curves
  outward within the piece: a parcel pressed onto the wall), or after ``MAX_BOUNCES``, the end state is
  mirrored in the wall surface and rebounded there instead; these are counted in ``RESCUED``.
* **Inlet and outlet**: a parcel whose chord reaches z = L (outlet) or z < 0 (back through the inlet)
  before the wall leaves: ``cell = -1``, its real mass and count go to the counters.
* **Cell lookup**: :func:`locate_cell`, O(1) arithmetic on the graded radial faces; the same arithmetic
  as :meth:`foamcouple.mesh.AxisymmetricMesh.locate`. After a sub-step :func:`relocate` first tests the
  parcel's radial ring (two comparisons) and takes the logarithm only when it has left it.
* **Per cell, once per gas field**: the eddy scales sigma, l_e, t_e (:func:`eddy_scales`).

**PSIC hook** (DESIGN §6): with ``accumulate=True`` the kernel adds, per cell of the gas the parcel saw,
``beta_time[c] += W m_p / tau_p * h`` [kg] and ``beta_displacement[c] += W m_p / tau_p * (dx_r, dx_z)``
[kg m] for each (piece of a) sub-step, with (dx_r, dx_z) the displacement projected on the radial
direction at the piece's midpoint and on z. Because the exponential integrator's displacement is
the exact time integral of v over h, ``beta_displacement`` is exactly the time integral of
``W m_p/tau_p v_p``. Divided by ``T_avg V_ring`` they are β and β v̄_p of DESIGN §6. With
``accumulate=False`` the arrays are not touched (pass ``dummy_accumulators()``).

Random numbers: each parcel draws from its own stream keyed by (seed, step, parcel id)
(:mod:`foamcouple.backends.numba.streams`; normal deviates by the ziggurat), so the result is
reproducible and the same for any number of threads and any order of the parcels.
"""

import math

import numba
import numpy as np

from foamcouple.backends.numba.conf import JIT_FLAGS, PARALLEL_JIT_FLAGS
from foamcouple.backends.numba.streams import next_exponential, next_normal, stream

# Layout of the counters array (float64; masses in kg are of real particles).
OUTLET_MASS, OUTLET_COUNT, INLET_MASS, INLET_COUNT, WALL_HITS, RESCUED, SUBSTEPS, EDDIES = range(8)
N_COUNTERS = 8
COUNTER_NAMES = ("outlet_mass", "outlet_parcels", "inlet_mass", "inlet_parcels", "wall_hits", "rescued",
                 "substeps", "eddies")
MAX_BOUNCES = 16

DRAG_STOKES, DRAG_SCHILLER_NAUMANN = 0, 1
DISPERSION_OFF, DISPERSION_FIXED, DISPERSION_EXPONENTIAL = 0, 1, 2


def dummy_accumulators(chunks: int = 0):
    """Arrays to pass as the PSIC accumulators when ``accumulate`` is False: for :func:`move` (``chunks = 0``)
    or with one row per chunk for :func:`move_threaded`."""
    if chunks:
        return np.zeros((chunks, 1)), np.zeros((chunks, 1, 2))
    return np.zeros(1), np.zeros((1, 2))


@numba.njit(**JIT_FLAGS)
def drag_factor(code, re):
    """f(Re_p) = C_d Re_p / 24: Stokes (code 0) or Schiller–Naumann (code 1)."""
    if code == DRAG_STOKES:
        return 1.0
    if re < 1000.0:
        return 1.0 + 0.15 * re**0.687
    return 0.44 * re / 24.0


@numba.njit(**JIT_FLAGS, inline="always")
def locate_cell(r, z, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces):
    """Cell id ``iz * nr + ir`` of the point (r, z), -1 outside; O(1) (see ``AxisymmetricMesh.locate``)."""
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


@numba.njit(**JIT_FLAGS)
def locate_cells(position, n, cell, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces):
    """cell[i] for the first n parcels from their positions."""
    for i in range(n):
        r = math.sqrt(position[i, 0] ** 2 + position[i, 1] ** 2)
        cell[i] = locate_cell(r, position[i, 2], radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces)


@numba.njit(**JIT_FLAGS)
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


@numba.njit(**JIT_FLAGS)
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


@numba.njit(**JIT_FLAGS, inline="always")
def relocate(r, z, ir, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces):
    """(cell, radial index) of (r, z) for a parcel last in radial ring ``ir``: while r stays inside that
    ring's faces only the axial index is computed (no log); the result is :func:`locate_cell`'s."""
    if r_faces[ir] <= r < r_faces[ir + 1] and 0.0 <= z < length:
        return min(int(z / dz), nz - 1) * nr + ir, ir
    c = locate_cell(r, z, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces)
    return c, c % nr


@numba.njit(**JIT_FLAGS, inline="always")
def _count_leaving(counters, through_outlet, real_mass):
    """A parcel left the domain: through the outlet (top) or back through the inlet (bottom)."""
    if through_outlet:
        counters[OUTLET_MASS] += real_mass
        counters[OUTLET_COUNT] += 1.0
    else:
        counters[INLET_MASS] += real_mass
        counters[INLET_COUNT] += 1.0


@numba.njit(**JIT_FLAGS, inline="always")
def _deposit(beta_time, beta_displacement, c, coefficient, h, x, y, dx, dy, dz):
    """PSIC accumulation of one piece of a sub-step (coefficient = W m_p / tau_p)."""
    mx, my = x + 0.5 * dx, y + 0.5 * dy
    mr = math.sqrt(mx * mx + my * my)
    dr = (mx * dx + my * dy) / mr if mr > 0.0 else 0.0
    beta_time[c] += coefficient * h
    beta_displacement[c, 0] += coefficient * dr
    beta_displacement[c, 1] += coefficient * dz


@numba.njit(**JIT_FLAGS)
def advance_range(start, stop, position, velocity, omega, eddy_velocity, eddy_age, eddy_lifetime, weight, diameter,
                  density, cell, ident, u_r, u_z, scales, radius, length, nr, nz, dr0, growth, log_growth, dz,
                  r_faces, dt, gx, gy, gz, gas_density, viscosity, drag_code, dispersion_code,
                  seed, step, restitution, friction, counters, accumulate, beta_time, beta_displacement):
    """Advance parcels [start, stop) by dt (see the module docstring); counters and accumulators are added to.
    ``scales`` are the cells' :func:`eddy_scales`. One call per range, not per parcel: a call passing
    arrays costs reference counting per array."""
    substeps = 0.0
    eddies = 0.0
    for i in range(start, stop):
        c = cell[i]
        if c < 0:
            continue
        ir = c % nr
        d = diameter[i]
        rho_p = density[i]
        x, y, z = position[i, 0], position[i, 1], position[i, 2]
        vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        ex, ey, ez = eddy_velocity[i, 0], eddy_velocity[i, 1], eddy_velocity[i, 2]
        age, life = eddy_age[i], eddy_lifetime[i]
        buoyancy = 1.0 - gas_density / rho_p
        ax, ay, az = gx * buoyancy, gy * buoyancy, gz * buoyancy
        tau_stokes = rho_p * d * d / (18.0 * viscosity)
        re_per_slip = gas_density * d / viscosity
        real_mass = weight[i] * rho_p * math.pi * d * d * d / 6.0
        r_wall = radius - 0.5 * d
        r_wall2 = r_wall * r_wall
        r = math.sqrt(x * x + y * y)
        state = stream(seed, step, ident[i])
        remaining = dt
        left = False
        while remaining > 0.0:
            ugz = u_z[c]
            if r > 0.0:
                ugx, ugy = u_r[c] * x / r, u_r[c] * y / r
            else:
                ugx, ugy = 0.0, 0.0
            new_eddy = False
            if dispersion_code != DISPERSION_OFF and age >= life:
                sigma = scales[c, 0]
                if sigma > 0.0:
                    state, ex = next_normal(state)
                    state, ey = next_normal(state)
                    state, ez = next_normal(state)
                    ex, ey, ez = sigma * ex, sigma * ey, sigma * ez
                    if dispersion_code == DISPERSION_EXPONENTIAL:
                        state, life = next_exponential(state, scales[c, 2])
                    else:
                        life = scales[c, 2]
                    new_eddy = True
                    eddies += 1.0
                else:
                    ex, ey, ez = 0.0, 0.0, 0.0
                    life = remaining
                age = 0.0
            substeps += 1.0
            # frozen coefficients over the sub-step, from the slip at its start (with the eddy just drawn)
            sx, sy, sz = ugx + ex - vx, ugy + ey - vy, ugz + ez - vz
            slip = math.sqrt(sx * sx + sy * sy + sz * sz)
            tau = tau_stokes / drag_factor(drag_code, re_per_slip * slip)
            if new_eddy:
                # crossing time t_r = -tau ln(1 - l_e/(tau |slip|)) when l_e < tau |slip|; since
                # t_r >= l_e/|slip|, it can shorten the lifetime only when l_e < |slip| life
                eddy_size = scales[c, 1]
                reach = tau * slip
                if eddy_size < reach and eddy_size < slip * life:
                    life = min(life, -tau * math.log1p(-eddy_size / reach))
            h = min(remaining, life - age) if dispersion_code != DISPERSION_OFF else remaining
            fx, fy, fz = ugx + ex + ax * tau, ugy + ey + ay * tau, ugz + ez + az * tau  # v_inf
            coefficient = real_mass / tau
            t_left = h
            bounces = 0
            while True:
                decay_m1 = math.expm1(-t_left / tau)  # e^{-t/tau} - 1
                decay = 1.0 + decay_m1
                reach = -decay_m1 * tau
                xe = x + fx * t_left + (vx - fx) * reach
                ye = y + fy * t_left + (vy - fy) * reach
                ze = z + fz * t_left + (vz - fz) * reach
                s_wall = 2.0
                if xe * xe + ye * ye >= r_wall2:
                    dxs, dys = xe - x, ye - y
                    qa = dxs * dxs + dys * dys
                    qb = 2.0 * (x * dxs + y * dys)
                    qc = x * x + y * y - r_wall2
                    disc = max(qb * qb - 4.0 * qa * qc, 0.0)
                    s_wall = (-qb + math.sqrt(disc)) / (2.0 * qa) if qa > 0.0 else 0.0
                    s_wall = min(max(s_wall, 0.0), 1.0)
                s_end = 2.0
                if ze >= length:
                    s_end = (length - z) / (ze - z)
                elif ze < 0.0:
                    s_end = z / (z - ze)
                if s_end <= 1.0 and s_end <= s_wall:  # leaves through the outlet or the inlet
                    if accumulate:
                        _deposit(beta_time, beta_displacement, c, coefficient, s_end * t_left, x, y,
                                 s_end * (xe - x), s_end * (ye - y), s_end * (ze - z))
                    _count_leaving(counters, ze >= length, real_mass)
                    x, y, z = x + s_end * (xe - x), y + s_end * (ye - y), z + s_end * (ze - z)
                    vx, vy, vz = fx + (vx - fx) * decay, fy + (vy - fy) * decay, fz + (vz - fz) * decay
                    left = True
                    break
                if s_wall > 1.0:  # no boundary reached
                    if accumulate:
                        _deposit(beta_time, beta_displacement, c, coefficient, t_left, x, y, xe - x, ye - y, ze - z)
                    x, y, z = xe, ye, ze
                    vx, vy, vz = fx + (vx - fx) * decay, fy + (vy - fy) * decay, fz + (vz - fz) * decay
                    break
                # wall contact: put the parcel on the wall surface, rebound, integrate the rest
                t_contact = s_wall * t_left
                xc, yc, zc = x + s_wall * (xe - x), y + s_wall * (ye - y), z + s_wall * (ze - z)
                rc = math.sqrt(xc * xc + yc * yc)
                if rc > r_wall:
                    xc, yc = xc * (r_wall / rc), yc * (r_wall / rc)
                    rc = r_wall
                decay_c = math.exp(-t_contact / tau)
                vcx, vcy, vcz = fx + (vx - fx) * decay_c, fy + (vy - fy) * decay_c, fz + (vz - fz) * decay_c
                counters[WALL_HITS] += 1.0
                if vcx * xc + vcy * yc <= 0.0 or bounces >= MAX_BOUNCES:
                    # The chord leaves the surface although the velocity at contact points inward (the path
                    # curves outward within the piece), or it keeps bouncing: mirror the end state in the
                    # wall surface instead, and count it.
                    counters[RESCUED] += 1.0
                    continue_to_leave = s_end <= 1.0
                    re = math.sqrt(xe * xe + ye * ye)
                    rm = min(max(2.0 * r_wall - re, 0.0), r_wall)
                    xm, ym = xe * (rm / re), ye * (rm / re)
                    if accumulate:
                        _deposit(beta_time, beta_displacement, c, coefficient, t_left, x, y, xm - x, ym - y, ze - z)
                    vx, vy, vz = fx + (vx - fx) * decay, fy + (vy - fy) * decay, fz + (vz - fz) * decay
                    vx, vy, vz, wx, wy, wz = wall_rebound(vx, vy, vz, wx, wy, wz, xe / re, ye / re, 0.0, d,
                                                          restitution, friction)
                    x, y, z = xm, ym, ze
                    if continue_to_leave:
                        _count_leaving(counters, ze >= length, real_mass)
                        left = True
                    break
                if accumulate:
                    _deposit(beta_time, beta_displacement, c, coefficient, t_contact, x, y, xc - x, yc - y, zc - z)
                vx, vy, vz, wx, wy, wz = wall_rebound(vcx, vcy, vcz, wx, wy, wz, xc / rc, yc / rc, 0.0, d,
                                                      restitution, friction)
                x, y, z = xc, yc, zc
                t_left -= t_contact
                bounces += 1
            age += h
            remaining -= h
            if left:
                break
            r = math.sqrt(x * x + y * y)
            c, ir = relocate(r, z, ir, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces)
            if c < 0:  # round-off put it outside: bring it back and count it, never delete it
                counters[RESCUED] += 1.0
                z = min(max(z, 0.0), length * (1.0 - 1e-15))
                if r >= r_wall:
                    x, y = x * (r_wall / r) * (1.0 - 1e-15), y * (r_wall / r) * (1.0 - 1e-15)
                r = math.sqrt(x * x + y * y)
                c = locate_cell(r, z, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces)
                ir = c % nr
        position[i, 0], position[i, 1], position[i, 2] = x, y, z
        velocity[i, 0], velocity[i, 1], velocity[i, 2] = vx, vy, vz
        omega[i, 0], omega[i, 1], omega[i, 2] = wx, wy, wz
        eddy_velocity[i, 0], eddy_velocity[i, 1], eddy_velocity[i, 2] = ex, ey, ez
        eddy_age[i], eddy_lifetime[i] = age, life
        cell[i] = -1 if left else c
    counters[SUBSTEPS] += substeps
    counters[EDDIES] += eddies


@numba.njit(**JIT_FLAGS)
def move(n, position, velocity, omega, eddy_velocity, eddy_age, eddy_lifetime, weight, diameter, density, cell,
         ident, u_r, u_z, scales, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces,
         dt, gx, gy, gz, gas_density, viscosity, drag_code, dispersion_code, seed, step, restitution, friction,
         counters, accumulate, beta_time, beta_displacement):
    """Advance parcels [0, n) by dt, serially; random streams keyed by (seed, step, ident). counters:
    (N_COUNTERS,); beta_time (n_cells,), beta_displacement (n_cells, 2) when accumulate, else
    ``dummy_accumulators()``."""
    advance_range(0, n, position, velocity, omega, eddy_velocity, eddy_age, eddy_lifetime, weight, diameter,
                  density, cell, ident, u_r, u_z, scales, radius, length, nr, nz, dr0, growth, log_growth, dz,
                  r_faces, dt, gx, gy, gz, gas_density, viscosity, drag_code, dispersion_code,
                  seed, step, restitution, friction, counters, accumulate, beta_time, beta_displacement)


@numba.njit(**PARALLEL_JIT_FLAGS)
def move_threaded(n, position, velocity, omega, eddy_velocity, eddy_age, eddy_lifetime, weight, diameter, density,
                  cell, ident, u_r, u_z, scales, radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces,
                  dt, gx, gy, gz, gas_density, viscosity, drag_code, dispersion_code, seed, step, restitution, friction,
                  counters, accumulate, beta_time, beta_displacement):
    """As :func:`move`, parcels split into ``counters.shape[0]`` chunks run in parallel; each chunk adds to
    its own row of counters (chunks, N_COUNTERS) and, when accumulating, of beta_time (chunks, n_cells)
    and beta_displacement (chunks, n_cells, 2) (else ``dummy_accumulators(chunks)``). The caller sums the rows.
    The parcels' states are the serial kernel's to the bit; the sums differ from its by round-off only."""
    chunks = counters.shape[0]
    for j in numba.prange(chunks):
        start = j * n // chunks
        stop = (j + 1) * n // chunks
        advance_range(start, stop, position, velocity, omega, eddy_velocity, eddy_age, eddy_lifetime, weight,
                      diameter, density, cell, ident, u_r, u_z, scales, radius, length, nr, nz, dr0, growth,
                      log_growth, dz, r_faces, dt, gx, gy, gz, gas_density, viscosity, drag_code,
                      dispersion_code, seed, step, restitution, friction, counters[j], accumulate,
                      beta_time[j], beta_displacement[j])
