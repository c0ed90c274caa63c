"""Hard-sphere impulse invariants (DESIGN §5), property-based over e, mu, masses, diameters, spins.

All checks are exact identities of the impulse model, so the only tolerance is round-off: 1e-12
relative to the magnitudes that enter each sum (a few ulps times the terms' size)."""

import math

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from foamcouple.backends.numba import collide as kernel
from foamcouple.backends.numba.conf import JIT_FLAGS
from foamcouple.physics import collision as ref

RTOL = 1e-12

unit = st.floats(0.0, 1.0, exclude_max=True)
component = st.floats(-10.0, 10.0)
spin_component = st.floats(-2000.0, 2000.0)
vector = st.tuples(component, component, component).map(np.array)
spin = st.tuples(spin_component, spin_component, spin_component).map(np.array)
# mu from 1e-6 up (a smaller mu makes mu |J_n| subnormal, where relative checks lose their digits), 0 exactly,
# huge and infinite (the rough, beta = 0 limit)
friction = st.one_of(st.floats(1e-6, 2.0), st.floats(1e3, 1e300), st.just(0.0), st.just(math.inf))
diameter = st.floats(1e-4, 1e-2)
density = st.floats(100.0, 2e4)


def _pair(data):
    v_i, v_j = data.draw(vector), data.draw(vector)
    if np.linalg.norm(v_i - v_j) < 1e-6:
        v_j = v_j + np.array([1.0, 0.0, 0.0])
    d_i, d_j = data.draw(diameter), data.draw(diameter)
    rho_i, rho_j = data.draw(density), data.draw(density)
    return dict(
        v_i=v_i,
        v_j=v_j,
        omega_i=data.draw(spin),
        omega_j=data.draw(spin),
        d_i=d_i,
        d_j=d_j,
        m_i=ref.sphere_mass(d_i, rho_i),
        m_j=ref.sphere_mass(d_j, rho_j),
        rho_i=rho_i,
        rho_j=rho_j,
    )


def _collide(p, e, mu, u_theta, u_phi):
    k = ref.collision_normal(p["v_i"] - p["v_j"], u_theta, u_phi)
    state = (p["v_i"], p["v_j"], p["omega_i"], p["omega_j"], p["d_i"], p["d_j"], p["m_i"], p["m_j"])
    imp = ref.hard_sphere_impulse(*state, k, e, mu)
    after = ref.apply_impulse(*state, k, imp.normal, imp.tangential)
    return k, imp, after


def _mag(v):
    """|v| without underflow of the squares (friction may be ~1e-250)."""
    s = float(np.max(np.abs(v)))
    return 0.0 if s == 0.0 else s * float(np.linalg.norm(v / s))


def _norm_sum(*vectors):
    return sum(float(np.linalg.norm(v)) for v in vectors)


@settings(max_examples=400, deadline=None)
@given(data=st.data(), e=st.floats(0.0, 1.0), mu=friction, u_theta=unit, u_phi=unit)
def test_impulse_invariants(data, e, mu, u_theta, u_phi):
    # Arrange
    p = _pair(data)
    m_i, m_j, d_i, d_j = p["m_i"], p["m_j"], p["d_i"], p["d_j"]
    m_eff = m_i * m_j / (m_i + m_j)
    # Act
    k, imp, (v_i, v_j, w_i, w_j) = _collide(p, e, mu, u_theta, u_phi)
    # Assert: the normal points along g (hemisphere) and is a unit vector
    g = p["v_i"] - p["v_j"]
    assert abs(np.linalg.norm(k) - 1.0) < 1e-14
    g_n = float(g @ k)
    assert g_n >= -1e-15 * np.linalg.norm(g)
    # momentum
    before = m_i * p["v_i"] + m_j * p["v_j"]
    after = m_i * v_i + m_j * v_j
    scale = _norm_sum(m_i * p["v_i"], m_j * p["v_j"], m_i * v_i, m_j * v_j)
    assert np.linalg.norm(after - before) <= RTOL * scale
    # angular momentum about the contact point
    L0 = ref.contact_angular_momentum(p["v_i"], p["v_j"], p["omega_i"], p["omega_j"], d_i, d_j, m_i, m_j, k)
    L1 = ref.contact_angular_momentum(v_i, v_j, w_i, w_j, d_i, d_j, m_i, m_j, k)
    I_i, I_j = ref.moment_of_inertia(m_i, d_i), ref.moment_of_inertia(m_j, d_j)
    scale_L = _norm_sum(
        0.5 * d_i * m_i * p["v_i"], 0.5 * d_j * m_j * p["v_j"], I_i * p["omega_i"], I_j * p["omega_j"],
        0.5 * d_i * m_i * v_i, 0.5 * d_j * m_j * v_j, I_i * w_i, I_j * w_j,
    )  # fmt: skip
    assert np.linalg.norm(L1 - L0) <= RTOL * scale_L
    # normal restitution
    v_scale = _norm_sum(p["v_i"], p["v_j"], v_i, v_j)
    assert abs(float((v_i - v_j) @ k) + e * g_n) <= RTOL * v_scale
    # energy: never increases; the normal loss is (1/2)(1 - e^2) m_eff g_n^2 and the rest is the
    # tangential work J_t . (g_t + g_t')/2 <= 0 (the decomposition dE = J . (g_c + g_c')/2)
    E0 = ref.kinetic_energy(p["v_i"], p["v_j"], p["omega_i"], p["omega_j"], d_i, d_j, m_i, m_j)
    E1 = ref.kinetic_energy(v_i, v_j, w_i, w_j, d_i, d_j, m_i, m_j)
    assert E1 <= E0 * (1.0 + RTOL)
    g_c1 = ref.contact_velocity(v_i, v_j, w_i, w_j, d_i, d_j, k)
    g_t1 = g_c1 - (g_c1 @ k) * k
    tangential_work = 0.5 * float(imp.tangential @ (imp.g_t + g_t1))
    assert tangential_work <= RTOL * E0
    normal_loss = 0.5 * (1.0 - e * e) * m_eff * g_n**2
    assert abs((E0 - E1) - (normal_loss - tangential_work)) <= RTOL * E0
    # sticking ends with zero tangential contact velocity; sliding keeps its direction, |J_t| = mu |J_n|
    slip_scale = _norm_sum(g, 0.5 * d_i * p["omega_i"], 0.5 * d_j * p["omega_j"], v_i - v_j)
    if imp.sticking:
        assert np.linalg.norm(g_t1) <= RTOL * slip_scale
        assert np.linalg.norm(imp.tangential) <= mu * np.linalg.norm(imp.normal) * (1 + RTOL) + 1e-300
    else:
        assert math.isclose(_mag(imp.tangential), mu * _mag(imp.normal), rel_tol=1e-12)
        assert float(g_t1 @ imp.g_t) >= -RTOL * slip_scale**2
    # mu = 0 leaves the spins exactly unchanged
    if mu == 0.0:
        assert np.array_equal(w_i, p["omega_i"]) and np.array_equal(w_j, p["omega_j"])
        assert abs((E0 - E1) - normal_loss) <= RTOL * E0


@settings(max_examples=300, deadline=None)
@given(data=st.data(), e=st.floats(0.0, 1.0), mu=friction, u_theta=unit, u_phi=unit)
def test_numba_kernel_matches_reference(data, e, mu, u_theta, u_phi):
    # Arrange
    p = _pair(data)
    velocity = np.array([p["v_i"], p["v_j"]])
    omega = np.array([p["omega_i"], p["omega_j"]])
    diameters = np.array([p["d_i"], p["d_j"]])
    densities = np.array([p["rho_i"], p["rho_j"]])
    # Act
    k, _, (v_i, v_j, w_i, w_j) = _collide(p, e, mu, u_theta, u_phi)
    kx, ky, kz = kernel.collision_normal(*(p["v_i"] - p["v_j"]), u_theta, u_phi)
    kernel.collide_parcels(velocity, omega, diameters, densities, 0, 1, e, mu, u_theta, u_phi, True, True)
    # Assert
    np.testing.assert_allclose([kx, ky, kz], k, rtol=0, atol=1e-15)
    v_scale = _norm_sum(p["v_i"], p["v_j"], v_i, v_j)
    w_scale = _norm_sum(p["omega_i"], p["omega_j"], w_i, w_j) + v_scale / min(p["d_i"], p["d_j"])
    np.testing.assert_allclose(velocity, [v_i, v_j], rtol=0, atol=RTOL * v_scale)
    np.testing.assert_allclose(omega, [w_i, w_j], rtol=0, atol=RTOL * w_scale)


def test_one_sided_update_changes_only_i():
    velocity = np.array([[1.0, 0.2, 0.0], [-1.0, 0.0, 0.3]])
    omega = np.array([[0.0, 0.0, 50.0], [10.0, 0.0, 0.0]])
    before = velocity.copy(), omega.copy()
    kernel.collide_parcels(velocity, omega, np.full(2, 1e-3), np.full(2, 1000.0), 0, 1, 0.9, 0.3, 0.4, 0.7, True, False)
    assert not np.array_equal(velocity[0], before[0][0])
    assert np.array_equal(velocity[1], before[0][1]) and np.array_equal(omega[1], before[1][1])


def test_normal_distribution_is_cosine_weighted():
    # cos(theta) = g_hat . k has density 2c on [0, 1]: mean 2/3, mean square 1/2.
    # 20000 samples: standard errors 0.0017 and 0.0018; 5 sigma bounds.
    rng = np.random.default_rng(4)
    g = np.array([0.3, -1.2, 0.5])
    c = np.array([ref.collision_normal(g, *rng.random(2)) @ g for _ in range(20000)]) / np.linalg.norm(g)
    assert c.min() >= 0.0
    assert abs(c.mean() - 2 / 3) < 5 * math.sqrt(1 / 18 / 20000)
    assert abs((c**2).mean() - 0.5) < 5 * math.sqrt(1 / 12 / 20000)


# --- the kernel's branch-free forms are the two-branch forms, bit for bit (issue 30 item 4) ---------------------------
# The forms of the kernel before it was written for speed, compiled with the kernels' flags (not cached on disk: a
# test module's import name depends on how it is run): the kernel must give the same floats (signs of zeros included)
# for any input, so the speed-ups change no result.
compiled = numba.njit(**JIT_FLAGS)
@compiled
def _two_branch_normal(gx, gy, gz, u_theta, u_phi):
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    hx, hy, hz = gx / g, gy / g, gz / g
    if abs(hx) < 0.5:
        norm = math.sqrt(hy * hy + hz * hz)
        e1x, e1y, e1z = 0.0, -hz / norm, hy / norm
    else:
        norm = math.sqrt(hx * hx + hz * hz)
        e1x, e1y, e1z = hz / norm, 0.0, -hx / norm
    e2x = hy * e1z - hz * e1y
    e2y = hz * e1x - hx * e1z
    e2z = hx * e1y - hy * e1x
    cos_t = math.sqrt(1.0 - u_theta)
    sin_t = math.sqrt(u_theta)
    phi = 2.0 * math.pi * u_phi
    cp, sp = math.cos(phi), math.sin(phi)
    return (cos_t * hx + sin_t * (cp * e1x + sp * e2x), cos_t * hy + sin_t * (cp * e1y + sp * e2y),
            cos_t * hz + sin_t * (cp * e1z + sp * e2z))


@compiled
def _three_branch_impulse(gx, gy, gz, sx, sy, sz, kx, ky, kz, m_eff, restitution, friction):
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
    if friction == 0.0:
        f = 0.0
    elif g_t <= 3.5 * friction * (1.0 + restitution) * g_n:
        f = -m_eff / 3.5
    else:
        f = -friction * (1.0 + restitution) * m_eff * g_n / g_t
    return j_n * kx, j_n * ky, j_n * kz, f * tx, f * ty, f * tz


@compiled
def _general_pair_changes(gx, gy, gz, wi0, wi1, wi2, wj0, wj1, wj2, d_i, d_j, rho_i, rho_j, e, mu, u_theta, u_phi):
    """(dv_i, dw_i, dv_j, dw_j) with both masses and both parcels' changes computed in full (no equal-sphere reuse)."""
    kx, ky, kz = _two_branch_normal(gx, gy, gz, u_theta, u_phi)
    m_i = rho_i * math.pi * d_i**3 / 6.0
    m_j = rho_j * math.pi * d_j**3 / 6.0
    a_i, a_j = 0.5 * d_i, 0.5 * d_j
    m_eff = m_i * m_j / (m_i + m_j)
    sx, sy, sz = a_i * wi0 + a_j * wj0, a_i * wi1 + a_j * wj1, a_i * wi2 + a_j * wj2
    nx, ny, nz, tx, ty, tz = _three_branch_impulse(gx, gy, gz, sx, sy, sz, kx, ky, kz, m_eff, e, mu)
    qx, qy, qz = ky * tz - kz * ty, kz * tx - kx * tz, kx * ty - ky * tx
    Jx, Jy, Jz = nx + tx, ny + ty, nz + tz
    spin_i, spin_j = a_i / (0.4 * m_i * a_i * a_i), a_j / (0.4 * m_j * a_j * a_j)
    return (1.0 * Jx / m_i, 1.0 * Jy / m_i, 1.0 * Jz / m_i, spin_i * qx, spin_i * qy, spin_i * qz,
            -1.0 * Jx / m_j, -1.0 * Jy / m_j, -1.0 * Jz / m_j, spin_j * qx, spin_j * qy, spin_j * qz)


def _bitwise(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


# g with components exactly zero and of either sign, |h_x| at 1/2, and generic
g_component = st.one_of(component, st.sampled_from([0.0, -0.0, 0.5, -0.5, 1.0]))


@settings(max_examples=400, deadline=None)
@given(g=st.tuples(g_component, g_component, g_component), u_theta=unit, u_phi=unit)
def test_branch_free_normal_is_the_two_branch_normal_bit_for_bit(g, u_theta, u_phi):
    if g[0] * g[0] + g[1] * g[1] + g[2] * g[2] == 0.0:
        g = (g[0], g[1], 1.0)
    assert _bitwise(kernel.collision_normal(*g, u_theta, u_phi), _two_branch_normal(*g, u_theta, u_phi))


@settings(max_examples=400, deadline=None)
@given(data=st.data(), e=st.floats(0.0, 1.0), mu=friction, u_theta=unit, u_phi=unit, same=st.booleans())
def test_pair_collision_is_the_general_formula_bit_for_bit(data, e, mu, u_theta, u_phi, same):
    # equal spheres (same = True) take the kernel's shortcuts: m_j = m_i, dv_j = -dv_i, one spin factor
    p = _pair(data)
    if same:
        p["d_j"], p["rho_j"] = p["d_i"], p["rho_i"]
    g = p["v_i"] - p["v_j"]
    g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    args = (*p["omega_i"], *p["omega_j"], p["d_i"], p["d_j"], p["rho_i"], p["rho_j"], e, mu, u_theta, u_phi)
    assert _bitwise(kernel.pair_collision(*g, g2, *args), _general_pair_changes(*g, *args))
