"""Map.eval on 10^6 points against the batched gradient evaluator's C++ bench (bench/eval_bench.cpp,
gradient_batch_double): ns per point, one thread and all cores, median of --repeat runs.

    PYTHONPATH=build/release/python python3 python/bench/eval_bench.py [--presets a,f,cos] [--repeat 7]
"""

import argparse
import statistics
import time

import numpy as np

import surf4


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--presets", default="a,f,cos")
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    P = np.random.default_rng(42).uniform(-2, 2, (args.points, 4))
    print("preset,threads,median_ns_per_point,min_ns_per_point")
    for name in args.presets.split(","):
        F = surf4.Map.preset(name)
        for threads in (1, 0):
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                F.eval(P, threads=threads)
                times.append(time.perf_counter() - t0)
            per = [t / args.points * 1e9 for t in times]
            print(f"{name},{threads or 'all'},{statistics.median(per):.1f},{min(per):.1f}", flush=True)


if __name__ == "__main__":
    main()
