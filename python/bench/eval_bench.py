"""Map.eval on 10^6 points against the batched gradient evaluator's C++ bench (bench/eval_bench.cpp,
gradient_batch_double): ns per point, fresh result arrays and out= arrays reused, of CPU time on one thread (the machine may be shared), the two alternated round by round, median of
--repeat rounds; and Map.eval on all cores.

    PYTHONPATH=build/release/python python3 python/bench/eval_bench.py \
        --cxx build/release/bench/eval_bench [--presets a,f,cos] [--repeat 7]
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import surf4


def cxx_ns_per_point(exe, preset):
    out = subprocess.run([exe, f"--benchmark_filter=^gradient_batch_double/{preset}$", "--benchmark_format=json",
                          "--benchmark_min_time=0.3"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)["benchmarks"][0]["ns_per_point"] * 1e9  # the counter is in seconds (CPU time)


def python_ns_per_point(F, P, threads, out=None):
    """(wall, CPU) ns per point of one call (CPU: this process's, as Google Benchmark counts)."""
    t0, c0 = time.perf_counter(), time.process_time()
    F.eval(P, threads=threads, out=out)
    return (time.perf_counter() - t0) / len(P) * 1e9, (time.process_time() - c0) / len(P) * 1e9


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cxx", help="the eval_bench program (bench/eval_bench.cpp)")
    ap.add_argument("--presets", default="a,f,cos")
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    P = np.random.default_rng(42).uniform(-2, 2, (args.points, 4))
    print(f"# {args.points} points, median of {args.repeat}; load {os.getloadavg()[0]:.2f}")
    print("preset, python_1_thread_wall_ns, python_1_thread_cpu_ns, python_1_thread_out_cpu_ns, cxx_cpu_ns, "
          "ratio_cpu, ratio_out_cpu, python_all_cores_wall_ns")
    for name in args.presets.split(","):
        F = surf4.Map.preset(name)
        py1, cxx, pyall, pyout = [], [], [], []
        out = (np.empty((len(P), F.m)), np.empty((len(P), F.m, F.n)))
        F.eval(P[:1], threads=1)
        for _ in range(args.repeat):
            py1.append(python_ns_per_point(F, P, 1))
            pyout.append(python_ns_per_point(F, P, 1, out))
            if args.cxx:
                cxx.append(cxx_ns_per_point(args.cxx, name))
            pyall.append(python_ns_per_point(F, P, 0))
        wall = statistics.median(w for w, _ in py1)
        cpu = statistics.median(c for _, c in py1)
        cpu_out = statistics.median(c for _, c in pyout)
        b = statistics.median(cxx) if cxx else float("nan")
        print(f"{name}, {wall:.1f}, {cpu:.1f}, {cpu_out:.1f}, {b:.2f}, {cpu / b:.2f}, {cpu_out / b:.2f}, "
              f"{statistics.median(w for w, _ in pyall):.1f}", flush=True)
    print(f"# load after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
