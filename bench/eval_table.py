#!/usr/bin/env python3
# Turns eval_bench's JSON output (run with --benchmark_repetitions) into the Markdown tables
# of bench/RESULTS.md (evaluation section): per preset, the minimum and median over repetitions.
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

    def cell(m, p, idx):
        xs = [r[idx] for r in runs.get((m, p), [])]
        return f"{min(xs):.3g} / {statistics.median(xs):.3g}" if xs else ""

    print(f"Each cell: minimum / median over {reps} repetitions.\n")
    groups = (("Points, F and F + Jacobian", [m for m in modes if not m.startswith("interval")]),
              ("Intervals (boxes of side 4/2^7), F and F + interval Jacobian",
               [m for m in modes if m.startswith("interval")]))
    for title, ms in groups:
        if not ms:
            continue
        for what, idx in (("ns per point (box)", 0), ("ns per clause", 1)):
            print(f"#### {title}: {what}\n")
            print("| preset | clauses | " + " | ".join(ms) + " |")
            print("|---|---:|" + "---:|" * len(ms))
            for p in presets:
                print(f"| {p} | {clauses[p]} | " + " | ".join(cell(m, p, idx) for m in ms) + " |")
            print()
    # The targets of the batched evaluators (bench/RESULTS.md): the worst preset's minimum.
    print("#### Worst preset, ns per clause (minimum over repetitions)\n")
    for m in modes:
        worst = max(((min(r[1] for r in runs[(m, p)]), p) for p in presets if (m, p) in runs))
        print(f"- {m}: {worst[0]:.3g} ({worst[1]})")

if __name__ == "__main__":
    main(sys.argv[1])
