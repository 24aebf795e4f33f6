#!/usr/bin/env python3
# Turns eval_bench's JSON output (run with --benchmark_repetitions) into the Markdown tables
# of bench/RESULTS-eval.md: per preset, the minimum and median over repetitions.
import json
import statistics
import sys
from collections import defaultdict


def main(path):
    with open(path) as f:
        data = json.load(f)
    # (mode, preset) -> list of (ns per point, ns per clause), one per repetition
    runs = defaultdict(list)
    clauses = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        mode, preset = b["run_name"].split("/")
        runs[(mode, preset)].append((b["ns_per_point"] * 1e9, b["ns_per_clause"] * 1e9))
        clauses[preset] = int(b["clauses"])
    modes = list(dict.fromkeys(m for m, _ in runs))
    presets = list(dict.fromkeys(p for _, p in runs))
    reps = max(len(v) for v in runs.values())
    print(f"Minimum / median over {reps} repetitions; ns per point (or box) and ns per clause.\n")
    for what, idx in (("ns per point or box", 0), ("ns per clause", 1)):
        print(f"#### {what} (min / median)\n")
        print("| preset | clauses | " + " | ".join(modes) + " |")
        print("|---|---:|" + "---:|" * len(modes))
        for p in presets:
            cells = []
            for m in modes:
                xs = [r[idx] for r in runs.get((m, p), [])]
                cells.append(f"{min(xs):.3g} / {statistics.median(xs):.3g}" if xs else "")
            print(f"| {p} | {clauses[p]} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main(sys.argv[1])
