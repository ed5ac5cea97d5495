#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The longest functions of curio's C++ (Universal Ctags' start and end lines).

    scripts/analysis/function_lengths.py [--top N] [--max LINES] [PATH ...]

Prints the N longest function bodies (default 15) under PATH (default framework/ and
plugins/), lines counted from the signature to the closing brace, lambdas folded into
the function that holds them. With --max, exits 1 when any function is longer, so that
a test can hold the line (issue 20: at most 80 in framework/).
"""
import argparse
import pathlib
import subprocess
import sys

def functions(paths):
    out = subprocess.run(
        ["ctags", "-R", "--languages=C++", "--c++-kinds=f", "--fields=+ne", "-o", "-"] + paths,
        check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        parts = line.split("\t")
        name, path = parts[0], parts[1]
        if name.startswith("__anon"):
            continue  # a lambda: its lines count in the function around it
        fields = dict(p.split(":", 1) for p in parts[3:] if ":" in p)
        if "line" in fields and "end" in fields:
            scope = fields.get("class") or fields.get("struct") or fields.get("namespace") or ""
            scope = "::".join(s for s in scope.split("::") if not s.startswith("__anon"))
            qualified = f"{scope}::{name}" if scope else name
            yield int(fields["end"]) - int(fields["line"]) + 1, path, int(fields["line"]), qualified

def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", default=["framework", "plugins"])
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--max", type=int, help="exit 1 when a function is longer than this")
    args = parser.parse_args()
    for p in args.paths:
        if not pathlib.Path(p).exists():
            parser.error(f"no such path: {p}")
    found = sorted(functions(args.paths), reverse=True)
    for length, path, line, name in found[:args.top]:
        print(f"{length:5d}  {path}:{line}  {name}")
    if args.max is not None:
        over = [f for f in found if f[0] > args.max]
        if over:
            print(f"{len(over)} function(s) longer than {args.max} lines", file=sys.stderr)
            return 1
    return 0

if __name__ == "__main__":
    sys.exit(main())
