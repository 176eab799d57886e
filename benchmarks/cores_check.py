"""Are the machine's CPUs separate cores, or SMT threads sharing one core's execution units?

    python benchmarks/cores_check.py

A virtual machine's topology (`lscpu`) need not say. Two loops, each run as two tasks on one
thread and then on two:

    throughput   8 independent 4-wide FMA chains per task, kept in registers: on two SMT
                 threads of one core they share the FMA units, and two threads are barely
                 faster than one; on two cores, twice as fast
    latency      one dependent scalar chain per task: twice as fast on two threads either way

So "throughput" near 2x and "latency" near 2x: two cores; "throughput" near 1x: one core's
SMT threads. Best of 3, wall time; run it on an otherwise idle machine.
"""

import time

import numba
import numpy as np
from numba import njit, prange


@njit(fastmath=True)
def throughput(n):
    a = np.full(32, 1.0000001)
    acc = np.zeros(32)
    for _ in range(n):
        for j in range(32):
            acc[j] = acc[j] * a[j] + 1e-9
    return acc.sum()


@njit
def latency(n):
    x = 1.0
    for _ in range(n):
        x = x * 1.0000001 + 1e-9
    return x


@njit(parallel=True)
def two_tasks(which, n):
    out = np.zeros(2)
    for t in prange(2):
        out[t] = throughput(n) if which == 0 else latency(n)
    return out.sum()


def main():
    for which, name, n in ((0, "throughput (vector FMAs)", 20_000_000), (1, "latency (one scalar chain)", 200_000_000)):
        two_tasks(which, 1000)  # compile
        best = {}
        for threads in (1, 2):
            numba.set_num_threads(threads)
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                two_tasks(which, n)
                times.append(time.perf_counter() - t0)
            best[threads] = min(times)
        print(f"{name:27s} two tasks: 1 thread {best[1]:.3f} s, 2 threads {best[2]:.3f} s, "
              f"{best[1] / best[2]:.2f}x faster")


if __name__ == "__main__":
    main()
