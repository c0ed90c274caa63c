"""Counter-based random streams for the kernels: one stream per (seed, step, key), so a result does not
depend on the order parcels or cells are visited in, nor on the number of threads.

* **SplitMix64** (Steele, Lea & Flood 2014): the state is a 64-bit counter, each draw adds the golden
  gamma and mixes; :func:`stream` mixes (seed, step, key) into a starting state (the collision kernel
  keys by cell, the move kernel by parcel id).
* **Normal deviates**: the ziggurat of Marsaglia & Tsang (2000, J. Stat. Softw. 5(8)) in Doornik's
  form (2005, "An improved ziggurat method to generate normal random samples"): 128 layers of equal
  area V; a draw is one 64-bit word (53 bits for u in (-1, 1), 7 for the layer), accepted at once with
  probability ~0.99; the rest sample the wedge (exact density test) or the tail beyond R (Marsaglia 1964).
  Exact in distribution; ~4x cheaper than the polar method of ``np.random.standard_normal``.
"""

import math

import numpy as np

from foamcouple.backends.numba.conf import kernel

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_LAYER_MASK = np.uint64(0x7F)

ZIGGURAT_LAYERS = 128
ZIGGURAT_R = 3.442619855899  # start of the tail
ZIGGURAT_V = 9.91256303526217e-3  # area of each layer (the base layer includes the tail)


def _ziggurat_tables(layers: int = ZIGGURAT_LAYERS, r: float = ZIGGURAT_R, v: float = ZIGGURAT_V):
    """Layer edges x_i (x_0 = V/f(R) the base's width, x_1 = R, ..., x_layers = 0) and the ratios
    x_{i+1}/x_i below which a point of layer i lies under the density (Doornik 2005, zigNorInit)."""
    x = np.zeros(layers + 1)
    f = math.exp(-0.5 * r * r)
    x[0], x[1] = v / f, r
    for i in range(2, layers):
        x[i] = math.sqrt(-2.0 * math.log(v / x[i - 1] + f))
        f = math.exp(-0.5 * x[i] * x[i])
    return x, x[1:] / x[:-1]


_ZIG_X, _ZIG_RATIO = _ziggurat_tables()


@kernel
def _mix(z):
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@kernel
def stream(seed, step, key):
    """Starting state of the stream keyed by (seed, step, key)."""
    s = _mix(np.uint64(seed) + _GOLDEN * np.uint64(step + 1))
    return _mix(s ^ (np.uint64(key) * _MIX2 + _GOLDEN))


@kernel
def next_bits(state):
    """SplitMix64: (new state, 64 random bits)."""
    state = state + _GOLDEN
    return state, _mix(state)


@kernel
def next_uniform(state):
    """(new state, uniform on [0, 1)) from the top 53 bits."""
    state, bits = next_bits(state)
    return state, (bits >> _S11) * _TO_UNIT


@kernel
def next_normal(state):
    """(new state, standard normal deviate) by the ziggurat (module docstring)."""
    while True:
        state, bits = next_bits(state)
        u = 2.0 * ((bits >> _S11) * _TO_UNIT) - 1.0
        i = int(bits & _LAYER_MASK)
        if abs(u) < _ZIG_RATIO[i]:  # inside the layer's rectangle under the density
            return state, u * _ZIG_X[i]
        if i == 0:  # base layer: the tail |x| > R (Marsaglia 1964)
            while True:
                state, a = next_uniform(state)
                state, b = next_uniform(state)
                t = math.log1p(-a) / ZIGGURAT_R  # log of a uniform on (0, 1]
                if -2.0 * math.log1p(-b) >= t * t:
                    return state, (t - ZIGGURAT_R) if u < 0.0 else (ZIGGURAT_R - t)
        x = u * _ZIG_X[i]  # the wedge between the rectangle and the density: exact test
        f0 = math.exp(-0.5 * (_ZIG_X[i] * _ZIG_X[i] - x * x))
        f1 = math.exp(-0.5 * (_ZIG_X[i + 1] * _ZIG_X[i + 1] - x * x))
        state, w = next_uniform(state)
        if f1 + w * (f0 - f1) < 1.0:
            return state, x


@kernel
def next_exponential(state, mean):
    """(new state, exponential deviate of the given mean) by inversion."""
    state, u = next_uniform(state)
    return state, -mean * math.log1p(-u)


@kernel
def fill_normal(out, seed, step, key):
    """out[:] = successive normal deviates of the stream (seed, step, key): the kernels' draws in bulk,
    for checks of their distribution."""
    state = stream(seed, step, key)
    for i in range(out.shape[0]):
        state, out[i] = next_normal(state)


@kernel
def fill_exponential(out, mean, seed, step, key):
    """out[:] = successive exponential deviates of the given mean of the stream (seed, step, key)."""
    state = stream(seed, step, key)
    for i in range(out.shape[0]):
        state, out[i] = next_exponential(state, mean)
