"""Map.eval against the batched gradient evaluator in C++, in ns per point of CPU time on one
thread (the machine may be shared), the C++ runs and each Python case alternated round by round,
median of --repeat rounds:

    cxx     bench/eval_bench.cpp's gradient_batch_double (--cxx): blocks of 256 points from 1024
            inputs cycled, results rewritten in L1
    ref     the same loop on --points distinct inputs (python/bench/eval_reference.cpp,
            --reference): what Map.eval on --points points compares with like for like, since
            libm's cost depends on how often the same arguments come back
    first   the first Map.eval(P) of a fresh process on --points points: its results' pages
            come from the kernel (huge pages)
    fresh   Map.eval(P) on --points points, new result arrays every call (they reuse the
            blocks that the previous call's results freed, bench/RESULTS.md)
    out     the same into out= arrays reused from call to call
    cached  out= on the same --cached points, called until --points are done: inputs and
            results stay in the cache, as the C++ bench's do
    floor   no evaluation: NumPy reading P once and writing F and J once (the memory traffic
            that any evaluation of --points points from and to memory pays)
    cores   Map.eval(P) with threads=0 (all cores), wall time

    PYTHONPATH=build/release/python python3 python/bench/eval_bench.py \
        --cxx build/release/bench/eval_bench --reference build/release/python/eval_reference \
        [--presets a,f,cos] [--repeat 7]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import surf4


def cxx_ns_per_point(exe, preset):
    out = subprocess.run([exe, f"--benchmark_filter=^gradient_batch_double/{preset}$", "--benchmark_format=json",
                          "--benchmark_min_time=0.3"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)["benchmarks"][0]["ns_per_point"] * 1e9  # the counter is in seconds (CPU time)


def cpu_ns(points, fn, calls=1):
    """CPU ns per point of `calls` calls of fn (this process's CPU time, as Google Benchmark counts)."""
    c0 = time.process_time()
    for _ in range(calls):
        fn()
    return (time.process_time() - c0) / (points * calls) * 1e9


def first_call_ns(preset, points):
    """CPU ns per point of the first Map.eval of a new Python process (P made before the clock starts)."""
    code = ("import sys, time, numpy as np, surf4\n"
            f"F = surf4.Map.preset({preset!r}); P = np.random.default_rng(42).uniform(-2, 2, ({points}, 4))\n"
            "c = time.process_time(); F.eval(P, threads=1); print((time.process_time() - c) / len(P) * 1e9)")
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)


def wall_ns(points, fn):
    t0 = time.perf_counter()
    fn()
    return (time.perf_counter() - t0) / points * 1e9


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cxx", help="the eval_bench program (bench/eval_bench.cpp)")
    ap.add_argument("--reference", help="the eval_reference program (python/bench/eval_reference.cpp)")
    ap.add_argument("--presets", default="a,f,cos")
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--cached", type=int, default=4096)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    N = args.points
    P = np.random.default_rng(42).uniform(-2, 2, (N, 4))
    bits = P.view(np.uint64)
    print(f"# {N} points, median of {args.repeat}; load {os.getloadavg()[0]:.2f}")
    cols = ["first", "fresh", "out", "cached", "floor", "cxx", "ref"]
    print("preset, " + ", ".join(f"{c}_cpu_ns" for c in cols) + ", fresh/cxx, cached/cxx, fresh/ref, cores_wall_ns")
    for name in args.presets.split(","):
        F = surf4.Map.preset(name)
        out = (np.zeros((N, F.m)), np.zeros((N, F.m, F.n)))
        small = P[:args.cached]
        small_out = (np.zeros((len(small), F.m)), np.zeros((len(small), F.m, F.n)))
        for a in out + small_out:
            a.fill(0)  # NumPy's zeros are the kernel's zero pages until written: touch them first
        F.eval(P, threads=1)
        r = {c: [] for c in cols + ["cores"]}
        for _ in range(args.repeat):
            r["first"].append(first_call_ns(name, N))
            r["fresh"].append(cpu_ns(N, lambda: F.eval(P, threads=1)))
            r["out"].append(cpu_ns(N, lambda: F.eval(P, threads=1, out=out)))
            r["cached"].append(cpu_ns(len(small), lambda: F.eval(small, threads=1, out=small_out),
                                      max(1, N // len(small))))
            r["floor"].append(cpu_ns(N, lambda: (np.bitwise_or.reduce(bits.ravel()), out[0].fill(0), out[1].fill(0))))
            if args.cxx:
                r["cxx"].append(cxx_ns_per_point(args.cxx, name))
            if args.reference:
                r["ref"].append(float(subprocess.run([args.reference, name, str(N), "3"], capture_output=True, text=True,
                                                     check=True).stdout))
            r["cores"].append(wall_ns(N, lambda: F.eval(P)))
        m = {c: statistics.median(v) if v else float("nan") for c, v in r.items()}
        b = m["cxx"]
        print(f"{name}, " + ", ".join(f"{m[c]:.1f}" for c in cols) +
              f", {m['fresh'] / b:.2f}, {m['cached'] / b:.2f}, {m['fresh'] / m['ref']:.2f}, {m['cores']:.1f}", flush=True)
    print(f"# load after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
