"""Hard-sphere impulse invariants (DESIGN §5), property-based over e, mu, masses, diameters, spins.

All checks are exact identities of the impulse model, so the only tolerance is round-off: 1e-12
relative to the magnitudes that enter each sum (a few ulps times the terms' size)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from foamcouple.backends.numba import collide as kernel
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
