"""Turbulent dispersion models, as pure formulas (DESIGN §4): ``langevin`` (default) and ``eddy``.

**Langevin** (continuous random walk of the fluid velocity seen). The fluid velocity a parcel sees is
``u_s = U(x) + sigma(x) w`` with U the mean gas velocity, ``sigma^2 = 2k/3`` and w the normalised
fluctuation, one Ornstein–Uhlenbeck process per Cartesian component:

    dw_i = (-w_i / T_i + G_i) dt + sqrt(2 / T_i) dW_i ,   G_i = d (sigma a_i) / d x_i ,  a_i = T_i / (T_i + tau_p).

* **Tracers** (tau_p -> 0, a = 1): G = grad sigma, Thomson's (1987, J. Fluid Mech. 180, eq. 19 with
  tau_ij = sigma^2 delta_ij) unique well-mixed solution written for u/sigma (Legg & Raupach 1982's drift
  d sigma^2/dx for the velocity; Iliopoulos & Hanratty 1999 and Dehbi 2008 in this normalised form): the
  Fokker–Planck equation is solved by c(x) N(w; 0, I) for any divergence-free U and any T(x).
* **Inertial parcels.** Along a parcel's path d(sigma w) = sigma dw + w (v . grad sigma) dt, with the parcel
  velocity v, not the fluid's; Thomson's drift then leaves a mean fluid velocity seen <u'_s> != 0 where
  sigma or T vary, i.e. a spurious drift of order tau_p sigma^2 grad ln(sigma T) (a wall ring 1.26 x the
  mean for 10 um parcels in the seed riser). G = grad(sigma a) is the drift for which the stationary
  moments of (x, v, w) at uniform concentration give <u'_s> = 0 to first order in the gradients, with
  the locally homogeneous <u'_s v'> = sigma^2 a of a first-order particle driven by an OU fluid seen:
  from d<u'_s v'>/dx = -<u'_s>/T + sigma G + <w v'> d sigma/dx. The parcels' mean flux is then the
  turbophoresis of their own momentum balance, -tau_p grad <v'^2> with <v'^2> = sigma^2 a (Reeks 1983;
  Young & Leeming 1997), and nothing else; a -> 0 for heavy parcels, which sample the fluid without bias.
  With T_i = T_L f_i (Csanady's factor below), grad ln T_i = grad ln T_L + (1 - f_i^2) grad ln sigma.
* Lagrangian time ``T_L = (3/2)(C_mu / Sc_t) k / epsilon``: the tracer diffusivity sigma^2 T_L then
  equals nu_t / Sc_t with the gas's own nu_t = C_mu k^2/epsilon (Sc_t = 0.9, the usual turbulent
  Schmidt number, scene key ``dispersion.Sc_t``), so particles and a transported scalar agree:
  T_L = 0.15 k/epsilon, D = 0.1 k^2/epsilon. sigma and T_L are bilinear between cell centres.
* Crossing trajectories (Csanady 1963, as used by Minier & Peirano 2001 and Bocksell & Loth 2006): with
  the **mean** slip s = |<v_p> - U| of the parcels in the cell (from the last statistics window; before
  one, the parcel's own settling slip a tau_p, a the body-force acceleration), ``T_par = T_L / sqrt(1 + (beta s/sigma)^2)`` along the slip and
  ``T_perp = T_L/sqrt(1 + 4 (beta s/sigma)^2)`` across it, beta = T_L/T_E (scene key
  ``dispersion.crossing_beta``, 1 after Csanady). The mean, not the instantaneous slip v - u_s: the latter
  holds the parcel's random lag behind the fluid it sees (variance 3 sigma^2 tau_p/(T + tau_p)), which is
  no drift across eddies and shortened T_L by 25 % for 10 um parcels in the wall cell. The long-time
  diffusivity of a parcel is that of the fluid it sees: ``D_perp = sigma^2 T_perp`` across a drift s.
* **Joint exact integration** (Minier, Peirano & Chibbaro 2003, Monte Carlo Methods Appl. 9; Peirano,
  Chibbaro, Pozorski & Minier 2006, Prog. Energy Combust. Sci. 32, §5). Over a piece h with frozen
  coefficients each component of (w, v, x) is a linear system driven by one Wiener process,
  ``dw = (-w/T + G) dt + sqrt(2/T) dW``, ``dv = (U + sigma w - v)/tau dt + A dt``, ``dx = v dt``, whose
  transition is Gaussian: :func:`seen_transition` gives its mean coefficients and covariance in closed form
  (the (w, v) block by the stationary identity P(h) = P_inf - M P_inf M^T, the position through
  ``integral v dt = integral sigma w dt - tau (v(h) - v(0))``, no series, no cancellation of an O(1)
  result). It is exact in distribution for any h/T and h/tau: in homogeneous turbulence no piece is cut in units
  of T (pieces of 5 T_L give Taylor's dispersion, tests/physics/test_langevin_diffusivity.py). sigma(x) along the
  path is taken at the piece's mid-point from the predicted displacement (same random numbers). T is frozen at the
  piece's start, which biases the drift's balance where T varies (tracers ~10-20 % too rich in the wall ring of the
  seed riser's k-epsilon field at pieces of ~T: the diffusive limit's drift sigma^2 grad T is missed), so where
  sigma or T_L vary the pieces stay <= 0.02 (T_L + tau_p), as before; the kernel's rule is in
  :mod:`foamcouple.backends.numba.move`.

**Eddy interaction** (Gosman–Ioannides). A parcel meets one eddy at a time. At the eddy's birth (Gosman & Ioannides 1983, AIAA J. 21;
Shuen, Chen & Faeth 1983, AIChE J. 29, eqs. 9–11):

* eddy velocity, each Cartesian component ``u'_i ~ N(0, sigma^2)``, ``sigma^2 = 2k/3`` (isotropic);
* eddy length ``l_e = C_mu^{3/4} k^{3/2} / epsilon``, with C_mu = 0.09 (Launder & Spalding 1974,
  the k-epsilon constant; scene key ``dispersion.C_mu``);
* eddy lifetime ``t_e = l_e / sigma``;
* crossing time ``t_r = -tau_p ln(1 - l_e / (tau_p |u_g + u' - v|))``, only when
  ``l_e < tau_p |u_g + u' - v|`` (otherwise the parcel does not cross the eddy: ``t_r = inf``);
  the slip is taken relative to the instantaneous gas velocity u_g + u' just drawn;
* interaction time ``t_int = min(t_lifetime, t_r)``.

Lifetime rule (scene key ``dispersion.lifetime``):

* ``fixed``: ``t_lifetime = t_e`` (Gosman & Ioannides' rule);
* ``exponential``: ``t_lifetime ~ Exp(mean t_e)`` (a Markov chain of eddies).

Predicted long-time tracer diffusivity (tau_p -> 0, uniform k and epsilon, zero mean flow) for a
velocity that is piecewise constant over independent intervals T with ``<x^2> = 2 D t``:
``D = sigma^2 <T^2> / (2 <T>)`` (renewal theory), so

* fixed:       ``D = sigma^2 t_e / 2 = (2k/3) t_e / 2``,
* exponential: ``D = sigma^2 t_e   = (2k/3) t_e``,

with ``t_e = C_mu^{3/4} k / (epsilon sqrt(2/3))``: D = 0.0673 k^2/epsilon (fixed) or 0.135 k^2/epsilon
(exponential), against nu_t/Sc_t = 0.1 k^2/epsilon for Sc_t = 0.9.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from foamcouple.registry import Registry

C_MU = 0.09  # Launder & Spalding (1974)
SC_T = 0.9  # turbulent Schmidt number
#: dispersion models by name (the valid ``dispersion.model``); ``code`` is the move kernel's, None for ``eddy``,
#: whose code is its lifetime rule's
DISPERSION_MODELS = Registry("dispersion model", "dispersion.model")
DISPERSION_MODELS.register("langevin", code=3, doc="well-mixed continuous random walk of the fluid velocity seen")
DISPERSION_MODELS.register("eddy", doc="eddy interaction (discrete random walk), lifetime by dispersion.lifetime")
DISPERSION_MODELS.register("off", code=0, doc="no dispersion")
#: eddy lifetime rules by name (the valid ``dispersion.lifetime``), each with the move kernel's code for ``eddy``
LIFETIME_RULES = Registry("eddy lifetime rule", "dispersion.lifetime")
LIFETIME_RULES.register("fixed", code=1, doc="every eddy lives t_e")
LIFETIME_RULES.register("exponential", code=2, doc="lifetimes exponential with mean t_e")
LANGEVIN_CODE = DISPERSION_MODELS.pick("langevin").code


def dispersion_code(model: str, lifetime: str) -> int:
    """The integer the move kernel switches on: 0 off, 1 eddy with fixed, 2 with exponential lifetimes,
    3 langevin (the registries' codes)."""
    code = DISPERSION_MODELS.pick(model).code
    return LIFETIME_RULES.pick(lifetime).code if code is None else code


def eddy_velocity_variance(k: float) -> float:
    """sigma^2 = 2k/3, the variance of each eddy velocity component [m^2/s^2]."""
    return 2.0 * k / 3.0


def eddy_length(k: float, epsilon: float, c_mu: float = C_MU) -> float:
    """l_e = C_mu^{3/4} k^{3/2} / epsilon [m]."""
    return c_mu**0.75 * k**1.5 / epsilon


def eddy_lifetime(k: float, epsilon: float, c_mu: float = C_MU) -> float:
    """t_e = l_e / sqrt(2k/3) [s]."""
    return eddy_length(k, epsilon, c_mu) / math.sqrt(eddy_velocity_variance(k))


def crossing_time(eddy_size: float, tau: float, slip: float) -> float:
    """t_r = -tau ln(1 - l_e/(tau |slip|)); inf when the parcel cannot cross the eddy."""
    reach = tau * abs(slip)
    if eddy_size >= reach:
        return math.inf
    return -tau * math.log1p(-eddy_size / reach)


def tracer_diffusivity(k: float, epsilon: float, lifetime: str = "fixed", c_mu: float = C_MU) -> float:
    """Predicted long-time diffusivity of tracers [m^2/s] per direction for the lifetime rule."""
    variance, t_e = eddy_velocity_variance(k), eddy_lifetime(k, epsilon, c_mu)
    if lifetime == "fixed":
        return 0.5 * variance * t_e
    if lifetime == "exponential":
        return variance * t_e
    LIFETIME_RULES.pick(lifetime)  # an unknown rule: the registry's error
    raise AssertionError(f"tracer_diffusivity: no formula for the lifetime rule {lifetime!r}")


def lagrangian_time(k: float, epsilon: float, c_mu: float = C_MU, sc_t: float = SC_T) -> float:
    """T_L = (3/2)(C_mu/Sc_t) k/epsilon [s], so that sigma^2 T_L = nu_t/Sc_t."""
    return 1.5 * c_mu / sc_t * k / epsilon


def crossing_time_scales(t_l: float, sigma: float, slip: float, beta: float = 1.0) -> tuple[float, float]:
    """(T_par, T_perp) of the fluid seen by a parcel with slip ``slip`` (Csanady 1963)."""
    ratio = beta * abs(slip) / sigma
    return t_l / math.sqrt(1.0 + ratio * ratio), t_l / math.sqrt(1.0 + 4.0 * ratio * ratio)


def langevin_diffusivity(k: float, epsilon: float, c_mu: float = C_MU, sc_t: float = SC_T) -> float:
    """Long-time tracer diffusivity sigma^2 T_L = nu_t/Sc_t [m^2/s] per direction."""
    return eddy_velocity_variance(k) * lagrangian_time(k, epsilon, c_mu, sc_t)


def ou_mean_square_displacement(variance: float, t: float, duration: float) -> float:
    """<x^2> per direction after ``duration`` of a particle moving with a stationary OU velocity (variance, time
    scale T): 2 sigma^2 T^2 (t/T - 1 + e^{-t/T}) (Taylor 1921), -> 2 sigma^2 T t."""
    return 2.0 * variance * t * t * (duration / t + math.expm1(-duration / t))


class SeenTransition(NamedTuple):
    """The exact transition over h of one component of (w, v, x) (:func:`seen_transition`), with sigma = 1:
    w(h) = G T + (w0 - G T) a + n_w;  v(h) = V + (v0 - V) b + G T (1 - b) + (w0 - G T) c_v + n_v;
    x(h) = x0 + V h + (v0 - V) tau (1 - b) + G T (h - tau (1 - b)) + (w0 - G T) c_x + n_x,  V = U + A tau;
    (n_w, n_v, n_x) ~ N(0, covariance). With sigma != 1, sigma multiplies every G, c and n term of v and x."""

    a: float
    b: float
    c_v: float
    c_x: float
    covariance: np.ndarray


def seen_transition(h: float, t: float, tau: float) -> SeenTransition:
    """Mean coefficients and covariance of the joint (w, v, x) transition over h for the fluid seen's time scale
    T = t and the particle's response time tau (module docstring).

    With alpha = 1/T, beta = 1/tau, a = e^{-alpha h}, b = e^{-beta h}: c_v = beta (a - b)/(beta - alpha) (the
    particle's response to w0), c_x = T (1 - a) - tau c_v; the stationary covariance of (w, v - V - G T) is
    [[1, s], [s, s]], s = T/(T + tau), so the (w, v) block is P_inf - M P_inf M^T with M = [[a, 0], [c_v, b]];
    the noise of integral (w - G T) dt has variance 2 T^2 (alpha h + m - m^2/2) (m = a - 1), covariance T m^2 with n_w and 2 c_x - T P_wv with n_v; x's noise is that minus tau n_v."""
    m_a, m_b = math.expm1(-h / t), math.expm1(-h / tau)
    a, b = 1.0 + m_a, 1.0 + m_b
    beta, delta = 1.0 / tau, 1.0 / tau - 1.0 / t
    x = delta * h
    c_v = beta * (a - b) / delta if abs(x) > 1e-3 else beta * h * a * (1.0 - x * (0.5 - x / 6.0))
    c_x = -t * m_a - tau * c_v
    s = t / (t + tau)
    p_ww = -m_a * (2.0 + m_a)
    p_wv = s * (1.0 - a * b) - a * c_v
    p_vv = s * (1.0 - b * b) - c_v * (c_v + 2.0 * b * s)
    integral_var = 2.0 * t * t * (h / t + m_a - 0.5 * m_a * m_a)
    integral_w = t * m_a * m_a
    integral_v = 2.0 * c_x - t * p_wv
    p_wx = integral_w - tau * p_wv
    p_vx = integral_v - tau * p_vv
    p_xx = integral_var - 2.0 * tau * integral_v + tau * tau * p_vv
    covariance = np.array([[p_ww, p_wv, p_wx], [p_wv, p_vv, p_vx], [p_wx, p_vx, p_xx]])
    return SeenTransition(a, b, c_v, c_x, covariance)
