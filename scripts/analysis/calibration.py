#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Chooses the calibration sweep's value: the run whose Random R@10 and R@50 lie closest to
the paper's (28.3 and 59.4; the smallest of the two differences' maximum).

    scripts/analysis/calibration.py results/cnn_width_val [--policy Random] [--split standard_val]
                                    [--metrics R@10 R@50 --paper 28.3 59.4]

Reads every <dir>/<run>/summary.json of a curio-run sweep and prints a Markdown table, the
chosen run last. Exit 1 when no run has the two numbers.
"""
import argparse
import json
import os
import sys

PAPER = {"R@10": 28.3, "R@50": 59.4}  # the paper's Table 1, Random on Standard


def cell(summary, policy, split, metric):
    for r in summary["results"]:
        if r["policy"] == policy and r["split"] == split and r["metric"] == metric:
            return r
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("--policy", default="Random")
    ap.add_argument("--split", default="standard_val")
    ap.add_argument("--metrics", nargs="+", default=list(PAPER), help="metrics to match")
    ap.add_argument("--paper", nargs="+", type=float, default=list(PAPER.values()),
                    help="their targets, in percent")
    args = ap.parse_args()
    if len(args.metrics) != len(args.paper):
        sys.exit("--metrics and --paper must have as many values")
    target = dict(zip(args.metrics, args.paper))
    rows = []
    for run in sorted(os.listdir(args.sweep_dir)):
        path = os.path.join(args.sweep_dir, run, "summary.json")
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            summary = json.load(f)
        got = {m: cell(summary, args.policy, args.split, m) for m in target}
        if any(v is None for v in got.values()):
            continue
        diffs = {m: 100 * got[m]["mean"] - target[m] for m in target}
        rows.append((max(abs(d) for d in diffs.values()), run, got, diffs))
    if not rows:
        sys.exit(f"{args.sweep_dir}: no run with {args.policy} {' and '.join(target)} on {args.split}")
    print(f"| run | " + " | ".join(f"{args.policy} {m} (target {v})" for m, v in target.items()) +
          " | max abs difference |")
    print("| --- |" + " ---: |" * (len(target) + 1))
    for worst, run, got, diffs in sorted(rows, key=lambda r: r[1]):
        print(f"| {run} | " + " | ".join(f"{100 * got[m]['mean']:.1f} ({diffs[m]:+.1f})" for m in target) +
              f" | {worst:.1f} |")
    best = min(rows)
    print(f"\nchosen: {best[1]} (max abs difference {best[0]:.1f} points)")


if __name__ == "__main__":
    main()
