"""Drag laws of a sphere in a gas, as pure formulas (no I/O), picked by name.

The particle momentum equation (DESIGN §4) is written with a response time,

    dv/dt = (u - v) / tau_p + g (1 - rho_g / rho_p),    tau_p = rho_p d^2 / (18 mu f(Re_p)),

    Re_p = rho_g d |u - v| / mu,

where f = C_d Re_p / 24 is the drag correction to Stokes' law.

* ``Stokes``: f = 1 (Stokes 1851; Clift, Grace & Weber 1978, eq. 3-5), exact for Re_p -> 0.
* ``SchillerNaumann``: f = 1 + 0.15 Re_p^0.687 for Re_p < 1000, and C_d = 0.44 (Newton regime)
  above, i.e. f = 0.44 Re_p / 24 (Schiller & Naumann 1933; Clift, Grace & Weber 1978, Table 5.2;
  the same law as OpenFOAM's ``SphereDragForce``).

The laws are registered in :data:`DRAG_LAWS` (the valid ``particles.drag``); each has an integer ``code``
that the Numba move kernel switches on (:func:`foamcouple.backends.numba.move.drag_factor` transcribes these
formulas, one branch per registered code; the tests check they agree). Adding a law: a class here with its
``factor`` and a new ``code``, one ``DRAG_LAWS.register`` call, its kernel function and branch in
``drag_factor``, and its test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from foamcouple.registry import Registry

STANDARD_GRAVITY = 9.81  # [m/s^2], the value the verification table of DESIGN §8 uses


def reynolds(slip: float, diameter: float, gas_density: float, viscosity: float) -> float:
    """Particle Reynolds number Re_p = rho_g d |u - v| / mu."""
    return gas_density * diameter * abs(slip) / viscosity


def stokes_response_time(particle_density: float, diameter: float, viscosity: float) -> float:
    """tau_St = rho_p d^2 / (18 mu)  [s]."""
    return particle_density * diameter**2 / (18.0 * viscosity)


@dataclass(frozen=True)
class Stokes:
    """Stokes drag, f = 1 (C_d = 24/Re_p)."""

    name: str = "Stokes"
    code: int = 0

    @staticmethod
    def factor(re: float) -> float:
        return 1.0


@dataclass(frozen=True)
class SchillerNaumann:
    """Schiller–Naumann (1933): f = 1 + 0.15 Re^0.687 for Re < 1000, C_d = 0.44 above."""

    name: str = "SchillerNaumann"
    code: int = 1

    @staticmethod
    def factor(re: float) -> float:
        if re < 1000.0:
            return 1.0 + 0.15 * re**0.687
        return 0.44 * re / 24.0


#: the drag laws by name (the valid ``particles.drag``, in the README's order)
DRAG_LAWS = Registry("drag law", "particles.drag")
DRAG_LAWS.register("SchillerNaumann", SchillerNaumann())
DRAG_LAWS.register("Stokes", Stokes())


def drag_model(name: str):
    """The drag law of that name; an unknown name is an error that lists the valid ones."""
    return DRAG_LAWS.pick(name)


def response_time(model, slip: float, diameter: float, particle_density: float, gas_density: float,
                  viscosity: float) -> float:
    """tau_p = rho_p d^2 / (18 mu f(Re_p)) for the given slip speed |u - v|  [s]."""
    f = model.factor(reynolds(slip, diameter, gas_density, viscosity))
    return stokes_response_time(particle_density, diameter, viscosity) / f


def terminal_velocity(model, diameter: float, particle_density: float, gas_density: float, viscosity: float,
                      gravity: float = STANDARD_GRAVITY) -> float:
    """Settling speed in still gas, v_t = g (1 - rho_g/rho_p) tau_p(v_t), by bisection on the slip."""
    g = gravity * (1.0 - gas_density / particle_density)
    low, high = 0.0, g * stokes_response_time(particle_density, diameter, viscosity)  # f >= 1: v_t <= Stokes
    for _ in range(200):
        mid = 0.5 * (low + high)
        if g * response_time(model, mid, diameter, particle_density, gas_density, viscosity) > mid:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def exponential_update(velocity: float, position: float, terminal: float, tau: float, dt: float) -> tuple[float, float]:
    """The exact update of dv/dt = (v_inf - v)/tau over dt with tau frozen (DESIGN §4):
    v <- v_inf + (v - v_inf) e^{-dt/tau},  x <- x + v_inf dt + (v - v_inf) tau (1 - e^{-dt/tau}).
    Scalar reference of the kernel's update, used as the analytic solution in tests."""
    decay = math.exp(-dt / tau)
    one_minus = -math.expm1(-dt / tau)
    return (terminal + (velocity - terminal) * decay,
            position + terminal * dt + (velocity - terminal) * tau * one_minus)
