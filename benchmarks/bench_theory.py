"""Throughput of analysis.theory.flow_field: points per second on one core.

    python benchmarks/bench_theory.py [--points 1000000] [--repeats 7]

1e6 random points, uniform in the cube |x|, |y|, |z| ≤ 5 bz around a bz = 6, bx = 3
squirmer (B1 = 0.05, β = 3), those inside the body redrawn. Prints the median over the
repeats (the first call, which loads or compiles the numba kernel, is not timed).
"""

import argparse
import time

import numpy as np

from analysis.theory import flow_field, stream_function

BZ, BX, B1, B2 = 6.0, 3.0, 0.05, 0.15


def points_outside(n, seed=2016):
    rng = np.random.default_rng(seed)
    points = np.empty((0, 3))
    while len(points) < n:
        batch = rng.uniform(-5 * BZ, 5 * BZ, size=(n, 3))
        outside = (batch[:, 0] ** 2 + batch[:, 1] ** 2) / BX**2 + (batch[:, 2] / BZ) ** 2 > 1
        points = np.concatenate([points, batch[outside]])
    return np.ascontiguousarray(points[:n])


def median_rate(function, points, repeats):
    function(points[:10])  # load or compile the kernel
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        function(points)
        seconds.append(time.perf_counter() - start)
    return len(points) / float(np.median(seconds)), min(seconds), max(seconds)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    points = points_outside(args.points)
    for name, function in (
        ("flow_field (lab)", lambda p: flow_field(p, BZ, BX, B1, B2, frame="lab")),
        ("flow_field (body)", lambda p: flow_field(p, BZ, BX, B1, B2, frame="body")),
        ("stream_function", lambda p: stream_function(p, BZ, BX, B1, B2)),
    ):
        rate, fastest, slowest = median_rate(function, points, args.repeats)
        print(f"{name:18s} {rate:12.3e} points/s  (median of {args.repeats}; "
              f"{args.points} points in {fastest:.3f}–{slowest:.3f} s)")


if __name__ == "__main__":
    main()
