#!/usr/bin/env python3
"""What the commands a user types cost, as whole processes: wall time, peak RSS and the
--stats figures of each, the commands alternated round by round (so that a change in the
machine's load falls on all of them alike), min and median of each.

    bench/oneshot.py [--surf4 build/release/app/surf4] [--runs 5] [--only NAME,...]

Wall time is measured around the process (fork to exit, as hyperfine does), peak RSS from
wait4(). `hyperfine --runs 5 'surf4 render --preset a -o a.png'` gives the same wall figures.

A one-shot command's first touch of each page of fresh memory is part of its cost, and on a
virtual machine that price is the host's: where the guest hands freed memory back (a balloon's
free page reporting) it moves from a tenth of a millisecond to over a millisecond per MB from
one minute to the next. So the script also measures it, before and after the runs (first
touch of 64 MB of fresh anonymous memory, on huge pages and on 4 KiB pages, less the same
loop over the pages once mapped), and prints it beside the figures it explains.
"""
import argparse
import json
import mmap
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run(cmd):
    """(wall seconds, peak RSS in MB, stdout) of one run of cmd."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit(f"bench/oneshot.py: {' '.join(cmd)} failed with status {p.returncode}")
    return wall, usage.ru_maxrss / 1024.0, out.decode()


def fresh_memory_ms_per_mb(mb=64, huge=True):
    """ms per MB of the first write to each 4 KiB page of `mb` MB of fresh anonymous memory
    (madvise'd for transparent huge pages when `huge`), less the same loop's cost once the
    pages are mapped."""
    size = mb << 20
    m = mmap.mmap(-1, size, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    try:
        if huge and hasattr(mmap, "MADV_HUGEPAGE"):
            m.madvise(mmap.MADV_HUGEPAGE)
        elif not huge and hasattr(mmap, "MADV_NOHUGEPAGE"):
            m.madvise(mmap.MADV_NOHUGEPAGE)
        offsets = range(0, size, 4096)
        t0 = time.perf_counter()
        for off in offsets:
            m[off] = 1
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        for off in offsets:
            m[off] = 2
        again = time.perf_counter() - t0
    finally:
        m.close()
    return max(0.0, first - again) * 1e3 / mb


def fresh_memory_line():
    return (f"huge pages {fresh_memory_ms_per_mb(huge=True):.2f} ms/MB, "
            f"4 KiB pages {fresh_memory_ms_per_mb(huge=False):.2f} ms/MB")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--surf4", default="build/release/app/surf4")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--only", default="", help="comma-separated command names")
    a = ap.parse_args()
    s = a.surf4
    work = tempfile.mkdtemp(prefix="surf4_oneshot_")
    ply = os.path.join(work, "a.ply")
    subprocess.run([s, "sample", "--preset", "a", "-o", ply], check=True, stderr=subprocess.DEVNULL)
    commands = {
        "render a (defaults: surfel + mean)": [s, "render", "--preset", "a", "-o", f"{work}/a.png", "--stats"],
        "render a --splat point --composite over": [s, "render", "--preset", "a", "--splat", "point", "--composite",
                                                    "over", "-o", f"{work}/p.png", "--stats"],
        "sample a": [s, "sample", "--preset", "a", "-o", f"{work}/s.ply", "--stats"],
        "render --points a.ply --splat point": [s, "render", "--points", ply, "--size", "1024x1024", "--splat", "point",
                                                "--composite", "over", "-o", f"{work}/q.png", "--stats"],
        "render --points a.ply (defaults)": [s, "render", "--points", ply, "--size", "1024x1024", "-o", f"{work}/r.png",
                                             "--stats"],
    }
    if a.only:
        keep = a.only.split(",")
        commands = {k: v for k, v in commands.items() if any(x in k for x in keep)}
    with open("/proc/loadavg") as f:
        load_before = " ".join(f.read().split()[:3])
    memory_before = fresh_memory_line()
    results = {k: [] for k in commands}
    for _ in range(a.runs):
        for name, cmd in commands.items():
            results[name].append(run(cmd))
    memory_after = fresh_memory_line()
    with open("/proc/loadavg") as f:
        load_after = " ".join(f.read().split()[:3])
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, nproc {os.cpu_count()}, {cpu_model()}, "
          f"load average {load_before} before, {load_after} after; {a.runs} alternated runs; {s}")
    print(f"fresh memory, first touch: {memory_before} before; {memory_after} after")
    keys = ["ms_setup", "ms_sample", "ms_transfer", "ms_boundary", "ms_view", "ms_lod", "ms_surfel", "ms_render", "ms_other",
            "ms_load", "ms_write", "ms_total"]
    print()
    print("| command | wall s min | wall s median | peak RSS MB median | " + " | ".join(keys) + " |")
    print("|---|---:|---:|---:|" + "---:|" * len(keys))
    for name, rs in results.items():
        walls = [r[0] for r in rs]
        rss = [r[1] for r in rs]
        stats = [json.loads(r[2]) for r in rs]
        cells = []
        for k in keys:
            v = [st[k] for st in stats if k in st]
            cells.append(f"{statistics.median(v):.1f}" if v else "")
        print(f"| `{name}` | {min(walls):.3f} | {statistics.median(walls):.3f} | {statistics.median(rss):.0f} | "
              + " | ".join(cells) + " |")
    print()
    print("(--stats figures: medians, ms; ms_sample of `render --points` is reading the point file)")


if __name__ == "__main__":
    main()
