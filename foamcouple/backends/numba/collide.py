"""DSMC collision kernels on parcels grouped by cell, O(N) per cell, laid out as SPARTA's collide stage.

The parcels of cell c are the slots ``members[cell_start[c] : cell_start[c + 1]]`` (:class:`foamcouple.cloud.Cloud`:
the identity after a sort, the cell lists after an index); every kernel visits them in that order.

:func:`_collide_cells` splits the cells into one range per thread. A generic per-cell loop (:func:`_collide_range`:
its cells, each with its bounds, sub-cycle count and counters) calls per sub-cycle the selection function of the
cell's scheme — one ``njit`` function per scheme, ``_select_<scheme>``, inlined there, which draws the candidates
and tests and performs them (the pair-level stages ``_test``, ``_perform`` and ``collide_parcels`` are shared).
``babovsky_pairs``, the default, has a loop of its own instead, :func:`_pairs_range`: the same stages written out
for few instructions per parcel (unsigned indices, flat views, no array passed to any function) and the collision
itself, :func:`pair_collision`, inlined on scalars (issue 30 item 4; bench/bench_collide.py budget). The schemes'
kernel codes come from the registry ``foamcouple.physics.collision.COLLISION_SCHEMES``; ``off`` has no code and
never reaches a kernel. The Python side (input checks, g0, the scratch arrays, the counters, errors naming scene
keys) is :mod:`foamcouple.collider`.

Schemes (DESIGN §5); in a cell of N parcels, weights W, volume V (the full ring volume on the riser),
Enskog factor g0, the pair probability per unit time is W_k sigma_ik g_ik g0 / V:

- ``nanbu_babovsky`` (Nanbu 1980, J. Phys. Soc. Jpn 49, 2042; Babovsky 1986, Eur. J. Mech. B 5, 567):
  for each parcel i draw R ~ U[0,1), candidate k = floor(R N) (k = i: no collision),
  P_ik = W_k sigma g_ik dt g0 / V, collide if R >= (k+1)/N - P_ik; only i is updated (one-sided), so
  each update counts as half a binary collision. Exact expected count while N P_ik <= 1. As in Nanbu's
  scheme, P_ik and the update use the partners' start-of-(sub-)cycle velocities and spins (a snapshot):
  reading partners updated earlier in the same sub-cycle (in place) made them on average half a step
  cooler than i and sped inelastic cooling by (1/6)(1 + e) nu dt (Haff tau -1.8 % at nu0 dt = 0.1).
  Inherent (not a bug): one-sided updates do not conserve cell momentum, so the spread inside a cell
  shrinks, d(T_w/T)/dt = -(4/3) a^2 nu (T_w/T)^(3/2)/(N - 1), a = (1 + e)/2, for as long as parcels stay in
  the cell, whatever the step; only parcels moving between cells restore it. The rate deficit therefore
  grows with the cell size in collision lengths over N - 1 (0.98 / 0.90 / 0.63 of theory at alpha = 0.1 /
  0.3 / 0.55, 20 per cell, 2.5 mm cells); model, fit and warning: foamcouple/collider.py. Not the default.
- ``babovsky_pairs`` (Babovsky 1989, symmetric form): shuffle, floor(N/2) disjoint pairs, accept with
  p = [N(N-1)/2 / floor(N/2)] W sigma g dt g0 / V (the count of *other* parcels, N - 1, enters through
  the number of pairs; odd N: the left-out parcel is compensated by the factor N(N-1)/2/floor(N/2),
  so every parcel's expected rate is the same), both updated: momentum exact per collision.
- ``ntc`` (Bird 1994, *Molecular Gas Dynamics and the Direct Simulation of Gas Flows*, §11.1):
  (1/2) N (N-1) W_max (sigma g)_max dt g0 / V candidate pairs (stochastic rounding), each accepted
  with sigma g W_pair / ((sigma g)_max W_max); (sigma g)_max = sqrt(2) sigma_max g_max, refreshed per sub-cycle.
- ``off``: nothing.

Unequal weights (pairs, ntc): a pair is tested with W_max of the pair; the lighter-weight parcel is
always updated, the heavier with probability W_min/W_max (Boyd 1996) — momentum exact only for equal
weights. Each accepted pair stands for W_min real collisions.

Stability: per cell, the number of sub-cycles s is chosen so that the bound
N W_max sigma_max g_max (dt/s) g0 / V <= max_probability, with g_max = 2 max|v - <v>| >= every
pair's relative speed. Counters per cell (columns ``COUNTERS``) are reduced by :func:`collide_cells`.

Random numbers: SplitMix64 streams keyed by (seed, step, cell) (:mod:`foamcouple.backends.numba.streams`),
so results do not depend on the number of threads. Callers pass a distinct ``step`` per call.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from foamcouple.backends.numba.borrow import borrowed
from foamcouple.backends.numba.conf import kernel
from foamcouple.backends.numba.streams import next_bits, next_uniform, stream
from foamcouple.physics.collision import COLLISION_SCHEMES

# the kernel codes of the schemes that run (foamcouple/physics/collision.py; ``off`` has none)
NANBU_BABOVSKY = COLLISION_SCHEMES.pick("nanbu_babovsky").code
BABOVSKY_PAIRS = COLLISION_SCHEMES.pick("babovsky_pairs").code
NTC = COLLISION_SCHEMES.pick("ntc").code
KERNEL_CODES = (NANBU_BABOVSKY, BABOVSKY_PAIRS, NTC)  # the codes _collide_cells runs (pairs: _pairs_range)

COUNTERS = (
    "candidates",
    "accepted",
    "collisions",
    "real_collisions",
    "sub_cycles",
    "max_probability",
    "probabilities_above_one",
    "invalid_probabilities",
    "needed_sub_cycles",
)
_CAND, _ACC, _COLL, _REAL, _SUB, _PMAX, _ABOVE, _INVALID, _NEEDED = range(len(COUNTERS))

# unsigned index arithmetic (_pairs_range): an int literal would make uint64 + int64 a float
_U0, _U1, _U2, _U3 = np.uint64(0), np.uint64(1), np.uint64(2), np.uint64(3)
_S11 = np.uint64(11)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53, as streams.next_uniform

_TANGENTIAL_INERTIA = 3.5  # B = 1 + 1/(2/5) for any pair of solid spheres (physics/collision.py)


# --- one binary collision -------------------------------------------------------------------------
@kernel
def collision_normal(gx, gy, gz, u_theta, u_phi):
    """Contact normal k ~ (g_hat . k) on the hemisphere (physics.collision.collision_normal)."""
    return _normal(gx, gy, gz, gx * gx + gy * gy + gz * gz, u_theta, u_phi)


@kernel(inline="always")
def _normal(gx, gy, gz, g2, u_theta, u_phi):
    """:func:`collision_normal` with g2 = gx gx + gy gy + gz gz (which the caller has: the pair's test took it).

    Without a branch on the data: the basis vector e1 perpendicular to g_hat is built from (h_y, h_z) where
    |h_x| < 1/2 and from (h_x, h_z) elsewhere, and which is chosen is a select on the operands of one square root
    and two divisions, not a branch (a coin toss for random g, mispredicted half the time, after a square root and a
    division: it threw away the work fetched past it). The same operations as the two-branch form, so the same bits:
    (-h_z)/norm is -(h_z/norm) exactly."""
    phi = 2.0 * math.pi * u_phi
    cp, sp = math.cos(phi), math.sin(phi)
    cos_t = math.sqrt(1.0 - u_theta)
    sin_t = math.sqrt(u_theta)
    g = math.sqrt(g2)
    hx, hy, hz = gx / g, gy / g, gz / g
    small_x = abs(hx) < 0.5
    other = hy if small_x else hx  # e1 = (0, -h_z, h_y)/|.| where |h_x| < 1/2, else (h_z, 0, -h_x)/|.|
    norm = math.sqrt(other * other + hz * hz)
    p = hz / norm
    r = other / norm
    e1x = 0.0 if small_x else p
    e1y = -p if small_x else 0.0
    e1z = r if small_x else -r
    e2x = hy * e1z - hz * e1y
    e2y = hz * e1x - hx * e1z
    e2z = hx * e1y - hy * e1x
    return (
        cos_t * hx + sin_t * (cp * e1x + sp * e2x),
        cos_t * hy + sin_t * (cp * e1y + sp * e2y),
        cos_t * hz + sin_t * (cp * e1z + sp * e2z),
    )


@kernel
def hard_sphere_impulse(gx, gy, gz, sx, sy, sz, kx, ky, kz, m_eff, restitution, friction):
    """Impulse on i (physics.collision.hard_sphere_impulse) as (J_n, J_t), 3 + 3 components;
    s = a_i omega_i + a_j omega_j. Only J_t turns the spins (k x J_n = 0), so mu = 0 leaves them exact."""
    g_n = gx * kx + gy * ky + gz * kz
    if g_n <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    cx = gx + (sy * kz - sz * ky)
    cy = gy + (sz * kx - sx * kz)
    cz = gz + (sx * ky - sy * kx)
    c_n = cx * kx + cy * ky + cz * kz
    tx, ty, tz = cx - c_n * kx, cy - c_n * ky, cz - c_n * kz
    g_t = math.sqrt(tx * tx + ty * ty + tz * tz)
    j_n = -(1.0 + restitution) * m_eff * g_n
    # sticking or sliding: a select of the division's operands, not a branch (it comes at the end of the collision's
    # longest chain, so a mispredicted branch there threw away all the work fetched past it)
    sticking = g_t <= _TANGENTIAL_INERTIA * friction * (1.0 + restitution) * g_n
    # sticking: -m_eff/B, tangential contact velocity -> 0; sliding: -mu (1 + e) m_eff g_n/g_t, |J_t| = mu |J_n|
    numerator = -m_eff if sticking else -friction * (1.0 + restitution) * m_eff * g_n
    denominator = _TANGENTIAL_INERTIA if sticking else g_t
    f = 0.0 if friction == 0.0 else numerator / denominator
    return j_n * kx, j_n * ky, j_n * kz, f * tx, f * ty, f * tz


@kernel(inline="always")
def _pair_impulse(gx, gy, gz, g2, wi0, wi1, wi2, wj0, wj1, wj2, d_i, d_j, rho_i, rho_j, restitution, friction, u_theta,
                  u_phi):
    """Impulse J on i (-J on j) for relative velocity g (g2 = g . g) and spins w_i, w_j, with a sampled normal k;
    returns (J, k x J, m_i, m_j). Both spins change by a (k x J)/I (same sign for both spheres)."""
    kx, ky, kz = _normal(gx, gy, gz, g2, u_theta, u_phi)
    m_i = rho_i * math.pi * d_i**3 / 6.0
    if d_j == d_i and rho_j == rho_i:  # the same operations on the same operands: a division fewer
        m_j = m_i
    else:
        m_j = rho_j * math.pi * d_j**3 / 6.0
    a_i, a_j = 0.5 * d_i, 0.5 * d_j
    m_eff = m_i * m_j / (m_i + m_j)
    sx = a_i * wi0 + a_j * wj0
    sy = a_i * wi1 + a_j * wj1
    sz = a_i * wi2 + a_j * wj2
    nx, ny, nz, tx, ty, tz = hard_sphere_impulse(gx, gy, gz, sx, sy, sz, kx, ky, kz, m_eff, restitution, friction)
    qx = ky * tz - kz * ty  # k x J = k x J_t
    qy = kz * tx - kx * tz
    qz = kx * ty - ky * tx
    return nx + tx, ny + ty, nz + tz, qx, qy, qz, m_i, m_j


@kernel(inline="always")
def _impulse_change(sign, Jx, Jy, Jz, qx, qy, qz, mass, diameter):
    """(dv, dw) of a parcel taking the impulse sign J: dv = sign J/m, dw = a (k x J)/I with I = m d^2/10. Scalars
    only: an array passed into an inlined function costs reference-count calls (backends/numba/borrow.py)."""
    a = 0.5 * diameter
    spin = a / (0.4 * mass * a * a)
    return sign * Jx / mass, sign * Jy / mass, sign * Jz / mass, spin * qx, spin * qy, spin * qz


@kernel(inline="always")
def pair_collision(gx, gy, gz, g2, wi0, wi1, wi2, wj0, wj1, wj2, d_i, d_j, rho_i, rho_j, restitution, friction,
                   u_theta, u_phi):
    """The changes (dv_i, dw_i, dv_j, dw_j), 12 floats, of a pair with relative velocity g != 0 (g2 = gx gx + gy gy
    + gz gz, as the caller's test computed it) and spins w_i, w_j.
    Scalars in and out: a call passing arrays costs two reference-count calls per array (backends/numba/borrow.py),
    ~40 % of an accepted collision when the perform stage passed five arrays and called collide_parcels with four.
    Inlined: as a call (17 arguments, 12 results through memory, the caller's live registers spilled around it) it
    cost ~40 ns more per accepted collision (bench/bench_collide.py budget)."""
    Jx, Jy, Jz, qx, qy, qz, m_i, m_j = _pair_impulse(gx, gy, gz, g2, wi0, wi1, wi2, wj0, wj1, wj2, d_i, d_j, rho_i,
                                                     rho_j, restitution, friction, u_theta, u_phi)
    change_i = _impulse_change(1.0, Jx, Jy, Jz, qx, qy, qz, m_i, d_i)
    if m_j == m_i and d_j == d_i:  # equal spheres: (-J)/m_j is -(J/m_i) exactly, the spins' factor the same
        dvx, dvy, dvz, dwx, dwy, dwz = change_i
        return change_i + (-dvx, -dvy, -dvz, dwx, dwy, dwz)
    return change_i + _impulse_change(-1.0, Jx, Jy, Jz, qx, qy, qz, m_j, d_j)


@kernel
def collide_parcels(velocity, omega, diameter, density, i, j, restitution, friction, u_theta, u_phi, update_i, update_j):
    """Collide parcels i and j with a sampled normal; update i and/or j. Returns False if g = 0."""
    gx = velocity[i, 0] - velocity[j, 0]
    gy = velocity[i, 1] - velocity[j, 1]
    gz = velocity[i, 2] - velocity[j, 2]
    g2 = gx * gx + gy * gy + gz * gz
    if g2 == 0.0:
        return False
    change = pair_collision(gx, gy, gz, g2, omega[i, 0], omega[i, 1], omega[i, 2], omega[j, 0], omega[j, 1],
                            omega[j, 2], diameter[i], diameter[j], density[i], density[j], restitution, friction,
                            u_theta, u_phi)
    if update_i:
        for d in range(3):
            velocity[i, d] += change[d]
            omega[i, d] += change[3 + d]
    if update_j:
        for d in range(3):
            velocity[j, d] += change[6 + d]
            omega[j, d] += change[9 + d]
    return True


@kernel
def collide_one_sided(velocity, omega, old, diameter, density, i, k, restitution, friction, u_theta, u_phi):
    """Nanbu's one-sided update of i by partner k, both taken at their start-of-(sub-)step state ``old``
    (rows: vx, vy, vz, wx, wy, wz): v_i(t + dt) depends on the velocities at t only (Nanbu 1980), not on
    updates made earlier in the same (sub-)step. Only velocity[i] and omega[i] change (each parcel is
    tested once per sub-cycle, so before its update they equal old[i]). False if g = 0."""
    gx = old[i, 0] - old[k, 0]
    gy = old[i, 1] - old[k, 1]
    gz = old[i, 2] - old[k, 2]
    g2 = gx * gx + gy * gy + gz * gz
    if g2 == 0.0:
        return False
    Jx, Jy, Jz, qx, qy, qz, m_i, _ = _pair_impulse(
        gx, gy, gz, g2, old[i, 3], old[i, 4], old[i, 5], old[k, 3], old[k, 4], old[k, 5], diameter[i], diameter[k],
        density[i], density[k], restitution, friction, u_theta, u_phi)
    change = _impulse_change(1.0, Jx, Jy, Jz, qx, qy, qz, m_i, diameter[i])
    for d in range(3):
        velocity[i, d] = old[i, d] + change[d]
        omega[i, d] = old[i, 3 + d] + change[3 + d]
    return True


# --- per cell -------------------------------------------------------------------------------------
@kernel
def _cell_bounds(velocity, diameter, weight, members, start, end):
    """(g_max = 2 max|v - <v>|, largest diameter, largest weight) of the cell's parcels."""
    count = end - start
    ux = uy = uz = 0.0
    d_max = 0.0
    w_max = 0.0
    for m in range(start, end):
        p = members[m]
        ux += velocity[p, 0]
        uy += velocity[p, 1]
        uz += velocity[p, 2]
        if diameter[p] > d_max:
            d_max = diameter[p]
        if weight[p] > w_max:
            w_max = weight[p]
    ux /= count
    uy /= count
    uz /= count
    c2_max = 0.0
    for m in range(start, end):
        p = members[m]
        cx, cy, cz = velocity[p, 0] - ux, velocity[p, 1] - uy, velocity[p, 2] - uz
        c2 = cx * cx + cy * cy + cz * cz
        if c2 > c2_max:
            c2_max = c2
    return 2.0 * math.sqrt(c2_max), d_max, w_max


@kernel
def _relative_speed(velocity, i, j):
    gx = velocity[i, 0] - velocity[j, 0]
    gy = velocity[i, 1] - velocity[j, 1]
    gz = velocity[i, 2] - velocity[j, 2]
    return math.sqrt(gx * gx + gy * gy + gz * gz)


# A cell's counters live in registers while its sub-cycles run (one write per cell, :func:`_collide_range`): the
# tally (candidates, accepted, collisions, real collisions, largest probability, probabilities above 1, invalid).
# Slots of a counters row updated per candidate cost nanbu_babovsky ~15 % and babovsky_pairs ~10 % of the collide
# stage (the interleaved A/B in bench/RESULTS.md).
_NO_TALLY = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@kernel(inline="always")
def _tally_candidate(tally, q):
    """Count a candidate and its acceptance probability q (largest, above 1); (False, tally) with q counted
    invalid when q is negative or not finite."""
    cand, acc, coll, real, p_max, above, invalid = tally
    cand += 1.0
    if not (q >= 0.0 and q < 1e300):
        return False, (cand, acc, coll, real, p_max, above, invalid + 1.0)
    if q > p_max:
        p_max = q
    if q > 1.0 + 1e-12:  # beyond round-off
        above += 1.0
    return True, (cand, acc, coll, real, p_max, above, invalid)


@kernel(inline="always")
def _tally_collision(tally, collisions, real_collisions):
    cand, acc, coll, real, p_max, above, invalid = tally
    return cand, acc + 1.0, coll + collisions, real + real_collisions, p_max, above, invalid


@kernel(inline="always")
def _test(P, state, tally):
    """SPARTA's test stage for a symmetric candidate pair: accept with probability P. Returns (state, tally,
    accepted). Scalars only: an array passed into an inlined function and live across its branches costs an
    incref and a decref call per array per candidate (five arrays: ~10 % of the babovsky_pairs collide stage,
    the interleaved A/B in bench/RESULTS.md)."""
    valid, tally = _tally_candidate(tally, P)
    if not valid:
        return state, tally, False
    state, R = next_uniform(state)
    return state, tally, R < P


@kernel
def _perform(velocity, omega, diameter, density, weight, i, j, restitution, friction, state, tally):
    """SPARTA's perform stage for an accepted pair (a call: it runs for the accepted pairs only), with the weight
    rule: the lighter-weight parcel is updated always, the heavier with probability W_min/W_max; the pair stands for
    W_min real collisions. Returns (state, tally)."""
    state, u_theta = next_uniform(state)
    state, u_phi = next_uniform(state)
    w_i, w_j = weight[i], weight[j]
    update_i = True
    update_j = True
    if w_i != w_j:
        state, u = next_uniform(state)
        if w_i > w_j:
            update_i = u < w_j / w_i
        else:
            update_j = u < w_i / w_j
    collide_parcels(velocity, omega, diameter, density, i, j, restitution, friction, u_theta, u_phi, update_i, update_j)
    return state, _tally_collision(tally, 1.0, min(w_i, w_j))


# --- one cell's sub-cycles: the selection (and test and perform) stage of each scheme ----------------------
@kernel(inline="always")
def _select_nanbu_babovsky(sub_cycles, start, end, members, velocity, omega, diameter, density, weight, coefficient,
                           restitution, friction, state, old):
    """nanbu_babovsky, ``sub_cycles`` times: each parcel i tests one candidate k = floor(R N) against its
    start-of-sub-cycle state (Nanbu 1980); one-sided updates of i. Returns (stream state, tally)."""
    count = end - start
    tally = _NO_TALLY
    for _cycle in range(sub_cycles):
        for m in range(start, end):
            p = members[m]
            for a in range(3):
                old[p, a] = velocity[p, a]
                old[p, 3 + a] = omega[p, a]
        for li in range(count):
            state, R = next_uniform(state)
            lk = int(R * count)
            if lk >= count:
                lk = count - 1
            if lk == li:  # no partner: a candidate of probability 0
                _, tally = _tally_candidate(tally, 0.0)
                continue
            i = members[start + li]
            k = members[start + lk]
            sigma = math.pi * 0.25 * (diameter[i] + diameter[k]) ** 2
            P = weight[k] * sigma * _relative_speed(old, i, k) * coefficient
            valid, tally = _tally_candidate(tally, count * P)  # the bound of Babovsky's selection is N P <= 1
            if not valid:
                continue
            if R >= (lk + 1) / count - P:
                state, u_theta = next_uniform(state)
                state, u_phi = next_uniform(state)
                collide_one_sided(velocity, omega, old, diameter, density, i, k, restitution, friction, u_theta,
                                  u_phi)
                tally = _tally_collision(tally, 0.5, 0.5 * weight[i])  # a one-sided update is half a collision
    return state, tally


@kernel(inline="always")
def _select_ntc(sub_cycles, start, end, members, velocity, omega, diameter, density, weight, coefficient,
                restitution, friction, sigma_max, g_max, w_max, state):
    """ntc, ``sub_cycles`` times: (1/2) N (N-1) W_max (sigma g)_max dt g0/V candidate pairs (stochastic
    rounding), each accepted with sigma g W_pair/((sigma g)_max W_max); g_max and W_max (those of the cell at the
    start of the step) are refreshed from the parcels after the first sub-cycle, as speeds spread. Returns
    (stream state, tally)."""
    count = end - start
    tally = _NO_TALLY
    for cycle in range(sub_cycles):
        if cycle > 0:
            g_max, _d_max, w_max = _cell_bounds(velocity, diameter, weight, members, start, end)
        # sqrt 2 margin: after a collision |c'|^2 <= |c_i|^2 + |c_j|^2, so speeds can grow by sqrt 2
        sg_max = sigma_max * g_max * math.sqrt(2.0)
        expected = 0.5 * count * (count - 1) * w_max * sg_max * coefficient
        n_pairs = int(expected)
        state, u = next_uniform(state)
        if u < expected - n_pairs:
            n_pairs += 1
        for _pair in range(n_pairs):
            state, u = next_uniform(state)
            li = min(int(u * count), count - 1)
            state, u = next_uniform(state)
            lj = min(int(u * (count - 1)), count - 2)
            if lj >= li:
                lj += 1
            i = members[start + li]
            j = members[start + lj]
            sigma = math.pi * 0.25 * (diameter[i] + diameter[j]) ** 2
            ratio = max(weight[i], weight[j]) * sigma * _relative_speed(velocity, i, j) / (w_max * sg_max)
            state, tally, accepted = _test(ratio, state, tally)
            if accepted:
                state, tally = _perform(velocity, omega, diameter, density, weight, i, j, restitution, friction, state,
                                        tally)
    return state, tally


# --- the generic per-cell loop -------------------------------------------------------------------------
@kernel(inline="always")
def _needed_sub_cycles(count, w_max, sigma_max, g_max, dt, g0, volume, max_probability):
    """The sub-cycles (a float, >= 1) that keep a cell's bound N W_max sigma_max g_max dt g0/V per sub-cycle below
    max_probability; 0 when the bound is negative or not finite (invalid)."""
    bound = count * w_max * sigma_max * g_max * dt * g0 / volume
    if not (bound >= 0.0 and bound < 1e300):
        return 0.0
    return 1.0 if bound <= max_probability else bound / max_probability


@kernel
def _collide_range(
    c_start, c_stop, scheme, velocity, omega, diameter, density, weight, cell_start, members, cell_volume, g0_cell, dt,
    restitution, friction, max_probability, max_sub_cycles, seed, step, perm, old, counters,
):  # fmt: skip
    """Cells [c_start, c_stop), each with >= 2 parcels, in turn: its bounds, the sub-cycle count that keeps them
    below max_probability, the scheme's selection function for those sub-cycles (one explicit branch per
    registered scheme code; ``off`` never comes here), its counters (one write per cell).

    One call per range, not per cell: a call passing ten arrays costs ~5 ns per parcel-step in argument passing
    alone in cells of 10. The cell's work is written here, not in an inlined function: each array passed into an
    inlined function and live across its branches costs an incref and a decref call per cell (nine arrays: ~6 % of
    the babovsky_pairs collide stage; the interleaved A/B in bench/RESULTS.md)."""
    for c in range(c_start, c_stop):
        start = cell_start[c]
        end = cell_start[c + 1]
        count = end - start
        if count < 2:
            continue
        state = stream(seed, step, c)
        g_max, d_max, w_max = _cell_bounds(velocity, diameter, weight, members, start, end)
        sigma_max = math.pi * d_max * d_max
        needed = _needed_sub_cycles(count, w_max, sigma_max, g_max, dt, g0_cell[c], cell_volume[c], max_probability)
        if needed == 0.0:
            counters[c, _INVALID] += 1.0
            continue
        if needed > max_sub_cycles:  # compared as a float: int(ceil(6e25)) overflows int64 (and ran no sub-cycle)
            counters[c, _NEEDED] = needed
            continue
        sub_cycles = int(math.ceil(needed))
        counters[c, _NEEDED] = sub_cycles
        coefficient = (dt / sub_cycles) * g0_cell[c] / cell_volume[c]  # P per unit W sigma g
        tally = _NO_TALLY
        if scheme == NANBU_BABOVSKY:
            state, tally = _select_nanbu_babovsky(sub_cycles, start, end, members, velocity, omega, diameter, density,
                                                  weight, coefficient, restitution, friction, state, old)
        elif scheme == NTC:
            state, tally = _select_ntc(sub_cycles, start, end, members, velocity, omega, diameter, density, weight,
                                       coefficient, restitution, friction, sigma_max, g_max, w_max, state)
        cand, acc, coll, real, p_max, above, invalid = tally
        counters[c, _CAND] = cand
        counters[c, _ACC] = acc
        counters[c, _COLL] = coll
        counters[c, _REAL] = real
        counters[c, _PMAX] = p_max
        counters[c, _ABOVE] = above
        counters[c, _INVALID] = invalid
        counters[c, _SUB] = sub_cycles


@kernel
def _pairs_range(
    c_start, c_stop, velocity, omega, diameter, density, weight, cell_start, members, cell_volume, g0_cell, dt,
    restitution, friction, max_probability, max_sub_cycles, seed, step, perm, counters,
):  # fmt: skip
    """babovsky_pairs on cells [c_start, c_stop), each with >= 2 parcels: the cell's bounds (the operations of
    :func:`_cell_bounds`), its sub-cycle count, and ``sub_cycles`` times: shuffle, floor(N/2) disjoint pairs, each
    tested with the pair-count factor and, if accepted, performed with the weight rule (as :func:`_perform`).

    Written for few instructions per parcel, since with nothing accepted the loop is bound by their number: every
    index is unsigned (a signed one costs a negative-index fix-up per access), velocity and omega are read as flat
    views (a row index costs a multiply by the row length), and no array is passed to any function (a non-inlined
    call, or an inlined one with arrays live across its branches, costs two reference-count calls per array:
    backends/numba/borrow.py). The shuffled order lives in ``perm[base : base + N]``, base the range's first slot:
    the same few cache lines for every cell of the range (thread-private: the range's own slots)."""
    v = velocity.reshape(velocity.size)
    w = omega.reshape(omega.size)
    base = np.uint64(cell_start[c_start])
    for cs in range(c_start, c_stop):
        c = np.uint64(cs)
        start = np.uint64(cell_start[c])
        end = np.uint64(cell_start[c + _U1])
        n = cell_start[c + _U1] - cell_start[c]  # the count, signed: its conversions to float are single instructions
        if n < 2:
            continue
        count = end - start
        state = stream(seed, step, cs)
        # the bounds, as _cell_bounds, with the identity order laid out in the same pass
        ux = uy = uz = 0.0
        d_max = 0.0
        w_max = 0.0
        for a in range(count):
            q = np.uint64(members[start + a])
            ux += v[_U3 * q]
            uy += v[_U3 * q + _U1]
            uz += v[_U3 * q + _U2]
            if diameter[q] > d_max:
                d_max = diameter[q]
            if weight[q] > w_max:
                w_max = weight[q]
            perm[base + a] = np.int64(a)
        ux /= n
        uy /= n
        uz /= n
        c2_max = 0.0
        for a in range(count):
            q = np.uint64(members[start + a])
            cx, cy, cz = v[_U3 * q] - ux, v[_U3 * q + _U1] - uy, v[_U3 * q + _U2] - uz
            c2 = cx * cx + cy * cy + cz * cz
            if c2 > c2_max:
                c2_max = c2
        g_max = 2.0 * math.sqrt(c2_max)
        sigma_max = math.pi * d_max * d_max
        needed = _needed_sub_cycles(n, w_max, sigma_max, g_max, dt, g0_cell[c], cell_volume[c], max_probability)
        if needed == 0.0:
            counters[c, _INVALID] += 1.0
            continue
        if needed > max_sub_cycles:  # compared as a float: int(ceil(6e25)) overflows int64 (and ran no sub-cycle)
            counters[c, _NEEDED] = needed
            continue
        sub_cycles = int(math.ceil(needed))
        counters[c, _NEEDED] = sub_cycles
        coefficient = (dt / sub_cycles) * g0_cell[c] / cell_volume[c]  # P per unit W sigma g
        pairs = count // _U2
        factor = 0.5 * n * (n - 1) / (n // 2)
        tally = _NO_TALLY
        for cycle in range(sub_cycles):
            if cycle > 0:
                for a in range(count):
                    perm[base + a] = np.int64(a)
            a = count - _U1
            scale = n * _TO_UNIT  # (a + 1) 2^-53, exact: bits (a + 1) 2^-53 is next_uniform's u times a + 1
            while a > _U0:
                state, bits = next_bits(state)
                b = np.uint64(int((bits >> _S11) * scale))
                if b > a:
                    b = a
                tmp = perm[base + a]
                perm[base + a] = perm[base + b]
                perm[base + b] = tmp
                a -= _U1
                scale -= _TO_UNIT
            for pair in range(pairs):
                i = np.uint64(members[start + np.uint64(perm[base + _U2 * pair])])
                j = np.uint64(members[start + np.uint64(perm[base + _U2 * pair + _U1])])
                sigma = math.pi * 0.25 * (diameter[i] + diameter[j]) ** 2
                w_i, w_j = weight[i], weight[j]
                w_pair = max(w_i, w_j)
                i3, j3 = _U3 * i, _U3 * j
                gx = v[i3] - v[j3]
                gy = v[i3 + _U1] - v[j3 + _U1]
                gz = v[i3 + _U2] - v[j3 + _U2]
                g2 = gx * gx + gy * gy + gz * gz
                P = factor * w_pair * sigma * math.sqrt(g2) * coefficient
                state, tally, accepted = _test(P, state, tally)
                if not accepted:
                    continue
                # the perform stage (_perform): the normal's two uniforms, the weight rule's, the update
                state, u_theta = next_uniform(state)
                state, u_phi = next_uniform(state)
                update_i = True
                update_j = True
                if w_i != w_j:
                    state, u = next_uniform(state)
                    if w_i > w_j:
                        update_i = u < w_j / w_i
                    else:
                        update_j = u < w_i / w_j
                if g2 != 0.0:
                    (dv0, dv1, dv2, dw0, dw1, dw2, ev0, ev1, ev2, ew0, ew1, ew2) = pair_collision(
                        gx, gy, gz, g2, w[i3], w[i3 + _U1], w[i3 + _U2], w[j3], w[j3 + _U1], w[j3 + _U2], diameter[i],
                        diameter[j], density[i], density[j], restitution, friction, u_theta, u_phi)
                    if update_i:
                        v[i3] += dv0
                        v[i3 + _U1] += dv1
                        v[i3 + _U2] += dv2
                        w[i3] += dw0
                        w[i3 + _U1] += dw1
                        w[i3 + _U2] += dw2
                    if update_j:
                        v[j3] += ev0
                        v[j3 + _U1] += ev1
                        v[j3 + _U2] += ev2
                        w[j3] += ew0
                        w[j3 + _U1] += ew1
                        w[j3 + _U2] += ew2
                tally = _tally_collision(tally, 1.0, min(w_i, w_j))
        cand, acc, coll, real, p_max, above, invalid = tally
        counters[c, _CAND] = cand
        counters[c, _ACC] = acc
        counters[c, _COLL] = coll
        counters[c, _REAL] = real
        counters[c, _PMAX] = p_max
        counters[c, _ABOVE] = above
        counters[c, _INVALID] = invalid
        counters[c, _SUB] = sub_cycles

@kernel(parallel=True)
def _collide_cells(
    scheme, velocity, omega, diameter, density, weight, cell_start, members, cell_volume, g0_cell, dt, restitution,
    friction, max_probability, max_sub_cycles, seed, step, perm, old, counters, chunks,
):  # fmt: skip
    """The cells split into ``chunks`` contiguous ranges (one per thread, as a prange over the cells is; passed in:
    ``numba.get_num_threads`` in a kernel keeps it from being cached); the streams are keyed by cell, so the result
    does not depend on the split."""
    n_cells = cell_volume.shape[0]
    # borrowed views: the per-range calls then pass them without atomic reference counts (backends/numba/borrow.py)
    velocity, omega, diameter, density, weight = (borrowed(velocity), borrowed(omega), borrowed(diameter),
                                                  borrowed(density), borrowed(weight))
    perm, old, counters, members = borrowed(perm), borrowed(old), borrowed(counters), borrowed(members)
    for j in numba.prange(chunks):
        c_start, c_stop = j * n_cells // chunks, (j + 1) * n_cells // chunks
        if scheme == BABOVSKY_PAIRS:
            _pairs_range(
                c_start, c_stop, velocity, omega, diameter, density, weight, cell_start, members, cell_volume,
                g0_cell, dt, restitution, friction, max_probability, max_sub_cycles, seed, step, perm, counters,
            )  # fmt: skip
        else:
            _collide_range(
                c_start, c_stop, scheme, velocity, omega, diameter, density, weight, cell_start, members, cell_volume,
                g0_cell, dt, restitution, friction, max_probability, max_sub_cycles, seed, step, perm, old, counters,
            )  # fmt: skip


@kernel
def _column_sums_and_maxima(per_cell):
    """Sums and maxima of the per-cell counters' columns in one pass (counters are >= 0)."""
    totals = np.zeros(per_cell.shape[1])
    maxima = np.zeros(per_cell.shape[1])
    for c in range(per_cell.shape[0]):
        for j in range(per_cell.shape[1]):
            value = per_cell[c, j]
            totals[j] += value
            maxima[j] = max(maxima[j], value)
    return totals, maxima


def collide_cells(scheme, velocity, omega, diameter, density, weight, cell_start, members, cell_volume, g0_cell, dt,
                  restitution, friction, max_probability, max_sub_cycles, seed, step, perm, old, per_cell):
    """Run the scheme of kernel code ``scheme`` (COLLISION_SCHEMES' code, not None) on every cell with >= 2
    parcels, filling ``per_cell`` (n_cells, len(COUNTERS)), and return the counters' column (sums, maxima).
    The Python side (checks, g0, workspace, counters, errors) is :func:`foamcouple.collider.collide`."""
    _collide_cells(scheme, velocity, omega, diameter, density, weight, cell_start, members, cell_volume, g0_cell, dt,
                   restitution, friction, max_probability, max_sub_cycles, seed, step, perm, old, per_cell,
                   numba.get_num_threads())
    return _column_sums_and_maxima(per_cell)
