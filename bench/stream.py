"""STREAM-like memory bandwidth: copy and triad on arrays much larger than the caches (a benchmark, not a test).

Numba kernels (``foamcouple/backends/numba/stream.py``) with 1 and 2 threads, plus numpy's copy and triad
for reference (numpy is single-threaded; its triad ``np.add(b, s*c)`` goes through a temporary, so it
moves more bytes than it is credited with). Each figure is the best of ``repeats`` (STREAM's rule),
bytes counted as STREAM does: copy 16 B, triad 24 B per element, no write-allocate.

Run: ``python bench/stream.py [--mib 512] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from foamcouple.backends import numba as _backend
from foamcouple.backends.numba import stream as _stream

DEFAULT_MIB = 512  # per array: well beyond this VM's reported caches (L2 4 MiB per core)


def _best(function, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def measure_bandwidth(mib: int = DEFAULT_MIB, repeats: int = 5, threads: tuple[int, ...] = (1, 2),
                      with_numpy: bool = True) -> dict:
    """GB/s (1e9 bytes/s) for copy and triad: ``{'copy_1thread': ..., 'triad_2threads': ..., ...}``."""
    n = mib * 2**20 // 8
    a = np.full(n, 1.0)
    b = np.full(n, 2.0)
    c = np.full(n, 0.5)
    copy_bytes = _stream.COPY_BYTES_PER_ELEMENT * n
    triad_bytes = _stream.TRIAD_BYTES_PER_ELEMENT * n
    result: dict[str, float] = {"array_mib": float(mib)}
    previous = _backend.thread_count()
    try:
        for count in threads:
            used = _backend.set_threads(count)
            label = "1thread" if count == 1 else f"{count}threads"
            _stream.copy(a[:1024], b[:1024], used)  # compile outside the timing
            _stream.triad(a[:1024], b[:1024], c[:1024], 3.0, used)
            result[f"copy_{label}"] = copy_bytes / _best(lambda: _stream.copy(a, b, used), repeats) / 1e9
            result[f"triad_{label}"] = triad_bytes / _best(lambda: _stream.triad(a, b, c, 3.0, used), repeats) / 1e9
            result[f"threads_used_{label}"] = float(used)
    finally:
        _backend.set_threads(previous)
    if with_numpy:
        result["numpy_copy_1thread"] = copy_bytes / _best(lambda: np.copyto(b, a), repeats) / 1e9
        scaled = np.empty_like(c)

        def numpy_triad() -> None:
            np.multiply(c, 3.0, out=scaled)
            np.add(b, scaled, out=a)

        result["numpy_triad_1thread"] = triad_bytes / _best(numpy_triad, repeats) / 1e9
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mib", type=int, default=DEFAULT_MIB, help="size of each array in MiB")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    result = measure_bandwidth(args.mib, args.repeats)
    print(f"STREAM-like bandwidth, 3 arrays of {args.mib} MiB, best of {args.repeats} [GB/s]")
    for key, value in result.items():
        if not key.startswith(("array_", "threads_used")):
            print(f"  {key:<22}{value:8.2f}")


if __name__ == "__main__":
    main()
