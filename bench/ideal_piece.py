"""What a Langevin piece would cost vectorised across parcels, on this machine (a benchmark, not a test; issue 13).

The move kernel runs one piece of one parcel at a time: a chain of square roots, divisions, glibc's scalar
``pow`` and ``expm1`` and three ziggurat normals. Issue 13 asks for the piece at SPARTA's cost. This measures, in
ns per element, loops of each kind of operation a piece performs, written so LLVM vectorises them (AVX2 here):
exp and log of our own (polynomials, |error| <= 1e-14, checked), square roots, divisions, SplitMix64 uniforms,
Box-Muller normals with a polynomial sine and cosine, independent multiply-adds, and the scalar gathers and
scatter-adds of the gas and the deposits; glibc's scalar expm1 and pow (what the kernel calls) and numpy's
own SIMD exp and log beside them, for scale. Weighted by the piece's operation counts (``PIECE_OPERATIONS``, counted
in ``foamcouple/backends/numba/move.py`` on the default path: ``langevin``, ``conservative`` gas, Schiller-Naumann,
PSIC and statistics), their sum is an optimistic estimate of a vectorised piece: it leaves out the masks, the
carried state between the loops and the piece's ends. The same run times the kernel's own piece and the riser
step's sort and collide (``bench/measure.py``, 1 thread, CPU time), and prints the piece budget that the target
of 1e7 parcel-steps/s leaves; then the same for the drag-only step that bench/run.py compares with DPMFoam
(``DRAG_PIECE_OPERATIONS``: what its step would cost with a vectorised piece, and its ratio to ``--dpmfoam``).

``python bench/ideal_piece.py [--parcels 1000000] [--drag-parcels 20000] [--elements 4096] [--dpmfoam 3.76e5]``
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import measure
from foamcouple.backends.numba.conf import kernel
from foamcouple.backends.numba.streams import next_uniform

TARGET_STEP = 1e7  # parcel-steps/s, 1 thread (issue 13)
MAGIC_ROUND = 6755399441055744.0  # 2^52 + 2^51: x + MAGIC_ROUND - MAGIC_ROUND rounds x to an integer
EXPONENT_BIAS = 1023.0 + 4503599627370496.0  # k + this: the low bits of its float64 hold k + 1023
#: operations per Langevin piece on the default path (move.py's advance_range and the helpers it inlines): square
#: roots (r, slip, the crossing times' slip and two factors, the laminar test, the OU's b_par and b_perp, the
#: piece's mid-point radius, a face test), divisions (the gas's eight, 1/r, tau, the crossing times' four, the face
#: test's two, the mid-point's two, the OU's five), Schiller-Naumann's Re^0.687 (a log and an exp), the expm1 of
#: the decay (again for the ~40 % of pieces a face cuts) and of the OU's two time scales, three normals, gathers
#: (the gas's 19, the mean slip, the two radial faces), the deposits' scatter-adds, and the remaining
#: multiplications and additions (~250, an estimate)
PIECE_OPERATIONS = {"sqrt": 10, "div": 23, "log": 1, "exp": 4.4, "normal": 3, "gather": 22, "scatter_add": 12,
                    "multiply_add": 250}
#: the same for a drag-only piece (``dispersion = "off"``, PSIC without statistics: the step bench/run.py compares with
#: DPMFoam): square roots (r, slip, a face test, the mid-point radius), divisions (the gas's six without T_L, 1/r,
#: tau, the face test's two, the mid-point's two), Re^0.687, the decay's expm1 (again for the ~35 % of pieces a face
#: cuts), gathers (the gas's 19, the two radial faces), PSIC's five scatter-adds, ~150 multiply-adds (an estimate)
DRAG_PIECE_OPERATIONS = {"sqrt": 4, "div": 12, "log": 1, "exp": 2.35, "normal": 0, "gather": 21, "scatter_add": 5,
                         "multiply_add": 150}
DRAG_PARCELS = 20_000  # bench/run.py's DPMFoam drag problem's parcels


@kernel
def exp_polynomial(x, out, scale):
    """out = exp(x): 2^k e^r, |r| <= ln2/2, Horner to r^12; ``scale`` float64 scratch for 2^k's bits."""
    for i in range(x.shape[0]):
        xi = min(max(x[i], -700.0), 700.0)
        k = (xi * 1.4426950408889634 + MAGIC_ROUND) - MAGIC_ROUND
        r = xi - k * 0.6931471803691238 - k * 1.9082149292705877e-10
        p = 1.0 / 39916800.0
        for c in (1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0, 1.0 / 5040.0, 1.0 / 720.0, 1.0 / 120.0,
                  1.0 / 24.0, 1.0 / 6.0, 0.5, 1.0, 1.0):
            p = p * r + c
        out[i] = p
        scale[i] = k + EXPONENT_BIAS
    bits = scale.view(np.int64)
    for i in range(x.shape[0]):
        bits[i] = bits[i] << 52
    for i in range(x.shape[0]):
        out[i] *= scale[i]


@kernel
def log_polynomial(x, out, mantissa):
    """out = log(x), x > 0 normal: e ln2 + 2 atanh((m - 1)/(m + 1)), m in [sqrt(1/2), sqrt 2), series to s^17."""
    bits = x.view(np.int64)
    mantissa_bits = mantissa.view(np.int64)
    for i in range(x.shape[0]):
        out[i] = ((bits[i] >> 52) & 0x7FF) - 1023
        mantissa_bits[i] = (bits[i] & 0xFFFFFFFFFFFFF) | 0x3FF0000000000000
    for i in range(x.shape[0]):
        m = mantissa[i]
        big = m > 1.4142135623730951
        m = m * 0.5 if big else m
        s = (m - 1.0) / (m + 1.0)
        s2 = s * s
        p = 2.0 / 17.0
        for c in (2.0 / 15.0, 2.0 / 13.0, 2.0 / 11.0, 2.0 / 9.0, 2.0 / 7.0, 2.0 / 5.0, 2.0 / 3.0, 2.0):
            p = p * s2 + c
        out[i] = (out[i] + (1.0 if big else 0.0)) * 0.6931471805599453 + s * p


@kernel
def sincos_polynomial(u, cosine, sine):
    """(cos, sin)(2 pi u) for u in [0, 1): the quadrant by selects, Taylor to x^13 / x^12 on [-pi/4, pi/4]."""
    for i in range(u.shape[0]):
        t = u[i] * 4.0
        q = math.floor(t + 0.5)
        x = (t - q) * (0.5 * math.pi)
        x2 = x * x
        s = 1.0 / 6227020800.0
        for c in (-1.0 / 39916800.0, 1.0 / 362880.0, -1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0, 1.0):
            s = s * x2 + c
        s *= x
        co = 1.0 / 479001600.0
        for c in (-1.0 / 3628800.0, 1.0 / 40320.0, -1.0 / 720.0, 1.0 / 24.0, -0.5, 1.0):
            co = co * x2 + c
        quadrant = q - 4.0 * math.floor(q * 0.25)
        sine[i] = s if quadrant == 0.0 else (co if quadrant == 1.0 else (-s if quadrant == 2.0 else -co))
        cosine[i] = co if quadrant == 0.0 else (-s if quadrant == 1.0 else (-co if quadrant == 2.0 else s))


@kernel
def splitmix_uniforms(state, out):
    """out = one uniform on [0, 1) per lane's SplitMix64 stream (the kernels' generator, streams.next_uniform)."""
    for i in range(state.shape[0]):
        state[i], out[i] = next_uniform(state[i])


@kernel
def square_roots(x, out):
    for i in range(x.shape[0]):
        out[i] = math.sqrt(x[i])


@kernel
def divisions(x, y, out):
    for i in range(x.shape[0]):
        out[i] = x[i] / y[i]


@kernel
def multiply_adds(x, y, out):
    """240 multiplications and additions per element in ten independent chains."""
    for i in range(x.shape[0]):
        a, b = x[i], y[i]
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = s9 = 0.0
        for _ in range(12):
            s0, s1, s2, s3, s4 = s0 * a + b, s1 * b + a, s2 * a - b, s3 * b - a, s4 * 0.5 + a
            s5, s6, s7, s8, s9 = s5 * 0.25 + b, s6 * a + 0.5, s7 * b + 0.25, s8 * 1.5 - a, s9 * 0.75 - b
        out[i] = s0 + s1 + s2 + s3 + s4 + s5 + s6 + s7 + s8 + s9


@kernel
def gathers(cell, table, out):
    """12 loads per element from a per-cell table at the element's cell (the gas's stencil)."""
    for i in range(cell.shape[0]):
        c = cell[i]
        total = 0.0
        for j in range(12):
            total += table[c + 7 * j]
        out[i] = total


@kernel
def scatter_adds(cell, value, sums):
    """12 additions per element into per-cell sums (the deposits)."""
    for i in range(cell.shape[0]):
        c = cell[i]
        for j in range(12):
            sums[j, c] += value[i]


@kernel
def glibc_expm1(x, out):
    for i in range(x.shape[0]):
        out[i] = math.expm1(x[i])


@kernel
def glibc_power(x, out):
    for i in range(x.shape[0]):
        out[i] = x[i] ** 0.687


def _ns_per_element(function, elements: int, calls: int = 200, repeats: int = 5) -> float:
    """Best of ``repeats`` CPU-timed batches of ``calls`` calls, per element (compiled by a first call)."""
    function()
    best = math.inf
    for _ in range(repeats):
        began = time.process_time()
        for _ in range(calls):
            function()
        best = min(best, (time.process_time() - began) / calls)
    return 1e9 * best / elements


def measure_parts(elements: int = 4096, cells: int = 50_000, seed: int = 1) -> dict:
    """ns per element of each part; also the largest errors of the own exp and log against numpy's."""
    rng = np.random.default_rng(seed)
    negative, positive = rng.uniform(-5.0, 0.0, elements), rng.uniform(0.1, 1000.0, elements)
    out, scratch, other = np.empty(elements), np.empty(elements), np.empty(elements)
    state = rng.integers(0, 2**62, elements).astype(np.uint64)
    uniform = rng.random(elements)
    cell = np.sort(rng.integers(0, cells, elements))
    table, sums = rng.random(cells + 100), np.zeros((12, cells))
    parts = {
        "exp": _ns_per_element(lambda: exp_polynomial(negative, out, scratch), elements),
        "log": _ns_per_element(lambda: log_polynomial(positive, out, scratch), elements),
        "sqrt": _ns_per_element(lambda: square_roots(positive, out), elements),
        "div": _ns_per_element(lambda: divisions(negative, positive, out), elements),
        "uniform": _ns_per_element(lambda: splitmix_uniforms(state, out), elements),
        "sincos": _ns_per_element(lambda: sincos_polynomial(uniform, out, other), elements),
        "multiply_add": _ns_per_element(lambda: multiply_adds(negative, positive, out), elements) / 240.0,
        "gather": _ns_per_element(lambda: gathers(cell, table, out), elements) / 12.0,
        "scatter_add": _ns_per_element(lambda: scatter_adds(cell, positive, sums), elements) / 12.0,
        "glibc_expm1": _ns_per_element(lambda: glibc_expm1(negative, out), elements),
        "glibc_pow": _ns_per_element(lambda: glibc_power(positive, out), elements),
        "numpy_exp": _ns_per_element(lambda: np.exp(negative, out=out), elements),
        "numpy_log": _ns_per_element(lambda: np.log(positive, out=out), elements),
    }
    # a Box-Muller pair: two uniforms, sqrt(-2 log u1), cos and sin of 2 pi u2, two products
    parts["normal"] = 0.5 * (2 * parts["uniform"] + parts["log"] + parts["sqrt"] + parts["sincos"]
                             + 2 * parts["multiply_add"])
    exp_polynomial(negative, out, scratch)
    parts["exp_max_relative_error"] = float(np.max(np.abs(out / np.exp(negative) - 1.0)))
    log_polynomial(positive, out, scratch)
    parts["log_max_error"] = float(np.max(np.abs(out - np.log(positive))))
    return parts


def ideal_piece(parts: dict, operations: dict = PIECE_OPERATIONS) -> float:
    """ns of a vectorised piece: its operation counts weighted by the parts' ns per element."""
    return sum(count * parts[name] for name, count in operations.items())


def _per_parcel_step(step: dict, phase: str) -> float:
    """CPU ns per parcel-step of a phase (or ``step``: the whole step) of a bench/measure.py measurement."""
    seconds = step["cpu_seconds_per_step"] if phase == "step" else step[f"{phase}_cpu_seconds_per_step"]
    return 1e9 * seconds / step["parcels"]


def _counts(operations: dict) -> str:
    return ", ".join(f"{name} {count:g}" for name, count in operations.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parcels", type=int, default=1_000_000, help="the riser step's size (bench/problem.py)")
    parser.add_argument("--drag-parcels", type=int, default=DRAG_PARCELS, help="the drag-only step's size")
    parser.add_argument("--elements", type=int, default=4096, help="the length of each part's loop")
    parser.add_argument("--dpmfoam", type=float, help="DPMFoam's drag parcel-steps/s (bench/results.json's peer) "
                                                      "for the ratio of the drag-only estimate")
    args = parser.parse_args()
    parts = measure_parts(args.elements)
    print(f"vectorisable parts, ns per element ({args.elements} elements, 1 thread, CPU time)")
    for name in ("exp", "log", "sqrt", "div", "uniform", "sincos", "normal", "multiply_add", "gather",
                 "scatter_add", "glibc_expm1", "glibc_pow", "numpy_exp", "numpy_log"):
        print(f"  {name:<14}{parts[name]:8.2f}")
    print(f"  own exp: max relative error {parts['exp_max_relative_error']:.1e}; own log: max error "
          f"{parts['log_max_error']:.1e}")
    estimate = ideal_piece(parts)
    print(f"vectorised piece, optimistic estimate ({_counts(PIECE_OPERATIONS)}): {estimate:.0f} ns")
    step = measure.measure_full_step(args.parcels, 1)
    pieces = step["substeps_per_parcel_step"]
    move, sort, collide = (_per_parcel_step(step, phase) for phase in ("move", "sort", "collide"))
    budget = 1e9 / TARGET_STEP - sort - collide
    print(f"the kernel's piece: {move / pieces:.0f} ns (move {move:.0f} ns per parcel-step at {pieces:.2f} pieces; "
          f"{args.parcels} parcels, the full step's defaults)")
    print(f"sort {sort:.1f} + collide {collide:.1f} ns per parcel-step: {TARGET_STEP:.0e} parcel-steps/s leaves the "
          f"move {budget:.1f} ns, {budget / pieces:.1f} ns per piece")
    drag = measure.measure_move(args.drag_parcels, 1, dispersion="off", psic=True)
    drag_pieces = drag["substeps_per_parcel_step"]
    drag_move, drag_step = _per_parcel_step(drag, "move"), _per_parcel_step(drag, "step")
    drag_estimate = ideal_piece(parts, DRAG_PIECE_OPERATIONS)
    step_estimate = drag_estimate * drag_pieces + drag_step - drag_move
    print(f"drag-only piece, optimistic estimate ({_counts(DRAG_PIECE_OPERATIONS)}): {drag_estimate:.0f} ns; "
          f"the kernel's {drag_move / drag_pieces:.0f} ns ({drag_pieces:.2f} pieces, {args.drag_parcels} parcels)")
    ratio = f", {1e9 / step_estimate / args.dpmfoam:.1f}x DPMFoam's {args.dpmfoam:.3g}" if args.dpmfoam else ""
    print(f"drag + PSIC step with that piece: {step_estimate:.0f} ns per parcel-step (the kernel's step "
          f"{drag_step:.0f}, of which not the move {drag_step - drag_move:.0f}): {1e9 / step_estimate:.3g} "
          f"parcel-steps/s{ratio}")


if __name__ == "__main__":
    main()
