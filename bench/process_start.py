#!/usr/bin/env python3
"""What a process start costs, for two or more surf4 programs side by side: `surf4 --version`
by hyperfine (-N --warmup 3 -r RUNS, the median of each round), then the one-shot render by
whole-process wall time and peak RSS (fork to exit, wait4), the programs alternated round by
round so that a change in the machine's load falls on all of them alike.

    bench/process_start.py [--rounds 3] [--runs 30] [--renders 12] SURF4 [SURF4 ...]

/bin/true is timed in each round as the floor of a process start on the machine.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def hyperfine_median(cmd, runs):
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        subprocess.run(["hyperfine", "-N", "--warmup", "3", "-r", str(runs), "--export-json", f.name, cmd],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return json.load(open(f.name))["results"][0]["median"] * 1e3


def run(cmd):
    """(wall seconds, peak RSS in MB) of one run of cmd."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {' '.join(cmd)}")
    return wall, usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("programs", nargs="+")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--renders", type=int, default=12)
    a = ap.parse_args()
    print(f"load before: {os.getloadavg()[0]:.2f}")
    version = {p: [] for p in a.programs + ["/bin/true"]}
    for _ in range(a.rounds):
        for p in version:
            version[p].append(hyperfine_median(p if p == "/bin/true" else f"{p} --version", a.runs))
    for p, v in version.items():
        print(f"--version  {p}: median of round medians {statistics.median(v):.2f} ms  (rounds: "
              + ", ".join(f"{x:.2f}" for x in v) + ")")
    out = tempfile.mkdtemp()
    walls = {p: [] for p in a.programs}
    rss = {p: [] for p in a.programs}
    for i in range(a.renders + 1):
        for p in a.programs:
            w, r = run([p, "render", "--preset", "a", "-o", os.path.join(out, "x.png")])
            if i:  # the first round warms the page cache
                walls[p].append(w)
                rss[p].append(r)
    for p in a.programs:
        print(f"render --preset a  {p}: median {statistics.median(walls[p]):.3f} s, min {min(walls[p]):.3f} s, "
              f"peak RSS median {statistics.median(rss[p]):.0f} MB  ({len(walls[p])} runs)")
    print(f"load after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
