"""Benchmark: stamp 200 disk animals on a 2048² grid (target: <= 10 ms).

    .venv/bin/python tools/bench_inflation.py [--size 2048] [--animals 200] [--runs 30]

Prints the median (and min/max) wall time of companion.core.inflation.stamp for
several animal radii, and of inflate() on a random 20 % obstacle field.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from companion.core.inflation import inflate, stamp


def timed(fn, runs: int) -> list[float]:
    fn()  # warm the footprint cache
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--animals", type=int, default=200)
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    shape = (args.size, args.size)
    print(f"stamp(): {args.animals} disk animals on {args.size}x{args.size}, median of {args.runs} runs")
    print(f"{'radius (cells)':>14} {'median ms':>10} {'min ms':>8} {'max ms':>8}")
    for radius in (5, 10, 25, 50, 100, 150):
        centres = rng.integers(0, args.size, (args.animals, 2))
        radii = rng.integers(max(1, radius // 2), radius + 1, args.animals) if radius > 5 else np.full(args.animals, radius)
        times = timed(lambda centres=centres, radii=radii: stamp(shape, centres, radii, "disk"), args.runs)
        print(f"{'<=' + str(radius):>14} {statistics.median(times) * 1e3:10.2f} "
              f"{min(times) * 1e3:8.2f} {max(times) * 1e3:8.2f}")
    blocked = rng.random(shape) < 0.2
    for n in (1, 3):
        times = timed(lambda n=n: inflate(blocked, n, "disk"), max(3, args.runs // 10))
        print(f"inflate(): random 20 % field, disk n={n}: median {statistics.median(times) * 1e3:.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
