"""Counter-based streams: the ziggurat's normal deviates have the normal distribution, the wedges and
the tail included (tolerances: 5 standard errors of each estimate for 2e6 samples)."""

import math

import numpy as np

from foamcouple.backends.numba.streams import ZIGGURAT_R, fill_exponential, fill_normal

SAMPLES = 2_000_000


def _draw_normals(seed, count):
    out = np.empty(count)
    fill_normal(out, seed, 0, 0)
    return out


def _draw_exponentials(seed, count, mean):
    out = np.empty(count)
    fill_exponential(out, mean, seed, 0, 0)
    return out


def _normal_cdf(x):
    return 0.5 * (1.0 + np.vectorize(math.erf)(x / math.sqrt(2.0)))


def test_ziggurat_moments_and_histogram_match_the_normal_distribution():
    # Arrange / Act
    x = _draw_normals(7, SAMPLES)
    # Assert: moments (standard errors 1/sqrt(n), sqrt(2/n), sqrt(96/n) for mean, variance, 4th moment)
    n = len(x)
    assert abs(x.mean()) < 5.0 / math.sqrt(n)
    assert abs(x.var() - 1.0) < 5.0 * math.sqrt(2.0 / n)
    assert abs(np.mean(x**4) - 3.0) < 5.0 * math.sqrt(96.0 / n)
    # bin probabilities across layers, wedges and into the tail (binomial standard errors)
    edges = np.concatenate(([-np.inf], np.linspace(-4.0, 4.0, 33), [np.inf]))
    counts = np.histogram(x, edges)[0]
    expected = n * np.diff(_normal_cdf(edges))
    assert np.all(np.abs(counts - expected) < 5.0 * np.sqrt(expected) + 1.0)


def test_ziggurat_tail_beyond_r_has_the_normal_probability():
    x = _draw_normals(11, SAMPLES)
    p = math.erfc(ZIGGURAT_R / math.sqrt(2.0))  # P(|x| > R)
    tail = np.count_nonzero(np.abs(x) > ZIGGURAT_R)
    assert abs(tail - SAMPLES * p) < 5.0 * math.sqrt(SAMPLES * p)
    beyond = np.abs(x[np.abs(x) > ZIGGURAT_R])
    # conditional mean of |x| beyond R: phi(R)/Q(R) with Q the one-sided tail
    q = 0.5 * p
    conditional_mean = math.exp(-0.5 * ZIGGURAT_R**2) / math.sqrt(2.0 * math.pi) / q
    assert abs(beyond.mean() - conditional_mean) < 5.0 * beyond.std() / math.sqrt(len(beyond))


def test_exponential_has_its_mean_and_variance():
    mean = 0.004
    x = _draw_exponentials(3, SAMPLES, mean)
    assert np.all(x >= 0.0)
    assert abs(x.mean() - mean) < 5.0 * mean / math.sqrt(SAMPLES)
    assert abs(x.var() - mean**2) < 5.0 * mean**2 * math.sqrt(8.0 / SAMPLES)
