#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""What a policy's dialogs did and what stopped them, from a results directory's files.

    scripts/analysis/dialogs.py RESULTS_DIR [--policy LABEL ...] [--split NAME ...] [--json]

Per policy and split, over every fold (fold_NN.csv with its fold_NN_bound.csv):
  refused      questions the Oracle refused (ambiguous + invalid), and how many of them
               repeat a question already refused on the same image
  unknown, wrong
               entries still uncertain / one-hot on a wrong state after the last round, in
               percent of all entries
  images_short images that end with some entry not right, and of those how many ended at
               their question bound (nothing any question sequence could add) and how many
               below it
  bound_gap    mean over images of (bound at T - recall at T), in points
  --sources    a second table: the wrong entries split by where the belief came from (f_v's
               one-hot belief, or an answer that landed on another object), and the rounds
               per image left unplayed when the dialog ended
Only the files are read (docs/results-format.md); nothing is recomputed. Exit 1 when a
named policy or split has no fold.
"""
import argparse
import csv
import json
import os
import re
import sys


def label_directory(label):
    """curio's label -> folder rule (engine/config/path_names: label_directory)."""
    out = ""
    for c in label:
        if c.isascii() and c.isalnum():
            out += c.lower()
        elif out and out[-1] != "_":
            out += "_"
    return out.rstrip("_") or "policy"


def fold_stats(csv_path, bound_path):
    rows = list(csv.DictReader(open(csv_path, newline="")))
    bounds = {}
    if os.path.exists(bound_path):
        for b in csv.DictReader(open(bound_path, newline="")):
            bounds[int(b["image"])] = b
    images = {}
    for r in rows:
        images.setdefault(int(r["image"]), []).append(r)
    s = {"questions": 0, "refused": 0, "repeats": 0, "entries": 0, "unknown": 0, "wrong": 0,
         "wrong_vision": 0, "wrong_answer": 0, "unused_rounds": 0,
         "images": 0, "images_short": 0, "short_at_bound": 0, "short_below_bound": 0,
         "bound_gap": 0.0, "bounded_images": 0}
    for image, rs in images.items():
        refused_texts = set()
        for r in rs:
            if r["played"] != "1":
                s["unused_rounds"] += 1 if int(r["round"]) > 0 else 0
                continue
            s["questions"] += 1
            if r["answer_kind"] in ("ambiguous_question", "invalid_question"):
                s["refused"] += 1
                if r["question"] in refused_texts:
                    s["repeats"] += 1
                refused_texts.add(r["question"])
        last = rs[-1]
        T = int(last["round"])
        b = bounds.get(image)
        entries = int(b["entries"]) if b else None
        s["images"] += 1
        recall = float(last["recall"])
        if entries:
            known = int(last["known_bottom_up"]) + int(last["known_top_down"])
            right = int(last["correct_bottom_up"]) + int(last["correct_top_down"])
            s["entries"] += entries
            s["unknown"] += entries - known
            s["wrong"] += known - right
            s["wrong_vision"] += int(last["known_bottom_up"]) - int(last["correct_bottom_up"])
            s["wrong_answer"] += int(last["known_top_down"]) - int(last["correct_top_down"])
            bound = (int(b["right_at_start"]) + min(T, int(b["reachable"]))) / entries
            s["bound_gap"] += bound - recall
            s["bounded_images"] += 1
            if right < entries:
                s["images_short"] += 1
                if right >= round(bound * entries):
                    s["short_at_bound"] += 1
                else:
                    s["short_below_bound"] += 1
        elif recall < 1.0:
            s["images_short"] += 1
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results_dir")
    ap.add_argument("--policy", action="append", help="policy label (default: every one)")
    ap.add_argument("--split", action="append", help="dataset name (default: every one)")
    ap.add_argument("--json", action="store_true", help="one JSON object per line")
    ap.add_argument("--sources", action="store_true",
                    help="also: wrong entries by source and unused rounds per image")
    args = ap.parse_args()
    manifest = json.load(open(os.path.join(args.results_dir, "manifest.json")))
    policies = args.policy or [p["label"] for p in manifest["plugins"]["policies"]]
    splits = args.split or [d["name"] for d in manifest["datasets"]]
    out = []
    for p in policies:
        for d in splits:
            base = os.path.join(args.results_dir, label_directory(p), d)
            seeds = manifest.get("seeds") or []
            # With several seeds each has its folder (seed_<s>), as curio-run writes them.
            folders = [os.path.join(base, f"seed_{s}") for s in seeds] if len(seeds) > 1 else [base]
            folds = [os.path.join(dir_, f) for dir_ in folders if os.path.isdir(dir_)
                     for f in sorted(os.listdir(dir_)) if re.fullmatch(r"fold_\d\d\.csv", f)]
            if not folds:
                sys.exit(f"{base}: no fold of policy '{p}' on '{d}'")
            total = None
            for f in folds:
                st = fold_stats(f, f[:-4] + "_bound.csv")
                total = st if total is None else {k: total[k] + st[k] for k in total}
            total.update(policy=p, split=d, folds=len(folds))
            out.append(total)
    if args.json:
        for t in out:
            print(json.dumps(t))
        return
    print("| policy | split | refused (repeats) | unknown % | wrong % | images not all right "
          "(at bound / below) | bound - recall at T |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for t in out:
        e = max(t["entries"], 1)
        gap = 100 * t["bound_gap"] / max(t["bounded_images"], 1)
        print(f"| {t['policy']} | {t['split']} | {t['refused']} ({t['repeats']}) | "
              f"{100 * t['unknown'] / e:.1f} | {100 * t['wrong'] / e:.1f} | "
              f"{t['images_short']} of {t['images']} ({t['short_at_bound']} / "
              f"{t['short_below_bound']}) | {gap:.1f} |")
    if args.sources:
        print()
        print("| policy | split | wrong from f_v % | wrong from answers % | unused rounds per image |")
        print("| --- | --- | ---: | ---: | ---: |")
        for t in out:
            e = max(t["entries"], 1)
            print(f"| {t['policy']} | {t['split']} | {100 * t['wrong_vision'] / e:.2f} | "
                  f"{100 * t['wrong_answer'] / e:.2f} | "
                  f"{t['unused_rounds'] / max(t['images'], 1):.1f} |")


if __name__ == "__main__":
    main()
