#!/usr/bin/python3
"""Times two or more visgrad_bench binaries side by side on a shared, noisy machine.

Runs the binaries in turn, ROUNDS times, each run with two repetitions, and keeps each benchmark's fastest
real time per binary (noise only ever adds time, so the minimum of interleaved runs is the steadiest
estimate). Writes a Markdown table (ms, and the last binary's ratio to the first) to stdout.

Usage: bench/compare.py [--filter REGEX] [--rounds N] BENCH_A BENCH_B [...]
e.g.   bench/compare.py --rounds 3 /tmp/before/visgrad_bench build/visgrad_bench > results/bench/before_after.md
"""
import argparse
import collections
import json
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--filter", default=".", help="--benchmark_filter for every binary (default: all)")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
    ap.add_argument("binaries", nargs="+")
    a = ap.parse_args()
    if len(a.binaries) < 2:
        ap.error("give at least two binaries to compare")
    best = collections.defaultdict(dict)
    for r in range(a.rounds):
        for b in a.binaries:
            print(f"round {r + 1}/{a.rounds}: {b}", file=sys.stderr)
            run = subprocess.run([b, f"--benchmark_filter={a.filter}", "--benchmark_repetitions=2",
                                  "--benchmark_format=json"], capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"compare.py: {b} failed (exit {run.returncode}): {run.stderr.strip()[-300:]}")
            for bm in json.loads(run.stdout)["benchmarks"]:
                if bm.get("run_type") != "iteration":
                    continue
                ms = bm["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[bm["time_unit"]]
                best[bm["run_name"]][b] = min(best[bm["run_name"]].get(b, float("inf")), ms)
    first, last = a.binaries[0], a.binaries[-1]
    print("| benchmark | " + " | ".join(a.binaries) + " | last / first |")
    print("|---" * (len(a.binaries) + 2) + "|")
    for name, t in best.items():
        cells = [f"{t[b]:.3f}" if b in t else "—" for b in a.binaries]
        ratio = f"{t[last] / t[first]:.3f}" if first in t and last in t else "—"
        print(f"| {name} | " + " | ".join(cells) + f" | {ratio} |")


if __name__ == "__main__":
    main()
