#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Every cell of curio's results beside the paper's, with its difference, and the median
absolute difference over the paper's cells that a run covers.

    scripts/analysis/paper_diff.py [--reference experiments/paper_table1.yaml]
                                   [--rename "Ours w/o V=Ours w/o V" ...] RESULTS_DIR ...

Each RESULTS_DIR is a curio results directory (its summary.json); the reference is a file
in the layout of experiments/paper_table1.yaml ({rows: {LABEL: {SPLIT: {METRIC: VALUE}}}},
recalls in percent, AUC in [0, 1]). A cell is compared when a results directory has the
same label, split and metric. AUC differences are counted in points (x100), like recall.
--realistic compares the paper's realistic R@50 (Random 56.7, Entropy 66.1, Entropy+Context
55.5, Ours 86.2) with the one split of each RESULTS_DIR instead.
"""
import argparse
import json
import os
import statistics
import sys

import yaml

REALISTIC = {"Random": 56.7, "Entropy": 66.1, "Entropy+Context": 55.5, "Ours": 86.2}


def load_summary(path):
    with open(os.path.join(path, "summary.json")) as f:
        return json.load(f)["results"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--reference", default=os.path.join(here, "../../experiments/paper_table1.yaml"))
    ap.add_argument("--realistic", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    ours = {}
    for d in args.results:
        for r in load_summary(d):
            ours[(r["policy"], r["split"], r["metric"])] = r["mean"]
    cells = []
    if args.realistic:
        splits = sorted({s for (_, s, _) in ours})
        for label, value in REALISTIC.items():
            for s in splits:
                if (label, s, "R@50") in ours:
                    cells.append((label, s, "R@50", value, 100 * ours[(label, s, "R@50")]))
    else:
        with open(args.reference) as f:
            ref = yaml.safe_load(f)["rows"]
        for label, splits in ref.items():
            for split, metrics in splits.items():
                for metric, value in metrics.items():
                    got = ours.get((label, split, metric))
                    if got is None:
                        continue
                    scale = 100.0  # recall as a fraction, AUC in [0, 1]: both in points
                    paper = value if metric != "AUC" else 100 * value
                    cells.append((label, split, metric, paper, scale * got))
    if not cells:
        sys.exit("no cell of the paper's table is in these results")
    diffs = [c[4] - c[3] for c in cells]
    med = statistics.median(abs(d) for d in diffs)
    if args.json:
        print(json.dumps({"cells": len(cells), "median_abs_difference": med}))
        return
    print("| row | split | metric | paper | curio | difference |")
    print("| --- | --- | --- | ---: | ---: | ---: |")
    for (label, split, metric, paper, got), d in zip(cells, diffs):
        fmt = (lambda v: f"{v / 100:.2f}") if metric == "AUC" else (lambda v: f"{v:.1f}")
        print(f"| {label} | {split} | {metric} | {fmt(paper)} | {fmt(got)} | {d:+.1f} |")
    print(f"\n{len(cells)} cells; median absolute difference {med:.1f} points "
          f"(AUC in hundredths)")


if __name__ == "__main__":
    main()
