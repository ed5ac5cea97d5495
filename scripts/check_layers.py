#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks curio's include graph against its layers (docs/architecture.md, "Layers").

    scripts/check_layers.py [--root DIR] [--graph]

Every C++ file of the repository belongs to one component, by where it lives:

  public (installed, framework/include/curio/): sdk (top level), io, nn, vision, clevr
  internal (framework/internal/curio/):         util, core, render, learned, pybind, engine
  a library's private headers and sources:      framework/src/<library>/
  plug-ins:                                     plugins/<kind>/<name>/, examples/
  hosts:                                        framework/apps (tools), tests, fuzz, bench, python

and may include only the components listed for it in ALLOWED. Inside the engine, each job
folder (framework/{internal/curio,src}/engine/<folder>/) may include only the folders
before it in ENGINE_ORDER, so the engine's folders form a chain of layers with no arrow
running back up (docs/architecture.md, "The engine's folders"). So a public header never
includes an internal one, nothing internal sits in the public tree, a plug-in sees only
what is installed (the learned policy also its own network library), and no tool, test,
benchmark or fuzz target reaches into plugins/. Exit 0 when the graph holds, 1 with one
line per offending include otherwise. --graph prints the component graph that was found.
"""
import argparse
import pathlib
import re
import sys

PUBLIC = {"sdk", "io", "nn", "vision", "clevr"}
INTERNAL = {"util", "core", "render", "learned", "pybind", "engine"}
HOSTS = {"tools", "tests", "fuzz", "bench", "python"}
ANY_LIBRARY = PUBLIC | INTERNAL | {"mpi"}

# component -> the components its files may include (its own always allowed).
ALLOWED = {
    "sdk": set(),
    "util": set(),
    "io": {"sdk"},
    "nn": {"sdk", "io"},
    "clevr": {"sdk"},
    "vision": {"sdk", "nn", "io", "util"},
    "render": {"sdk", "util"},
    "learned": {"sdk", "nn", "io"},
    "pybind": {"sdk"},
    "core": {"sdk", "io", "vision", "clevr", "util"},
    "engine": PUBLIC | {"util", "core", "render"},
    "mpi": {"sdk", "engine"},
    "plugin": PUBLIC,
    "plugin:learned": PUBLIC | {"learned"},
    "plugin:python": PUBLIC | {"pybind"},
    "tools": ANY_LIBRARY,
    "tests": ANY_LIBRARY | {"tests"},
    "fuzz": ANY_LIBRARY | {"fuzz"},
    "bench": ANY_LIBRARY | {"bench"},
    "python": ANY_LIBRARY,
}

# The engine's job folders, lowest first; a folder may include those before it (and itself).
ENGINE_ORDER = ["config", "host", "files", "data", "rollout", "results", "run", "training",
                "sweep", "ask"]

SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".cc"}
SOURCE_FOLDERS = ("framework", "plugins", "examples", "tests", "fuzz", "bench", "python")
# Headers made at build time (curio-ask's embedded page, framework/apps/ask/ask.cmake).
GENERATED = {"ask_page.hpp"}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def component_of(rel: pathlib.PurePosixPath):
    """The component a repository file belongs to, or None for files outside the layers."""
    parts = rel.parts
    if parts[:3] == ("framework", "include", "curio"):
        return parts[3] if len(parts) > 4 else "sdk"
    if parts[:3] == ("framework", "internal", "curio") and len(parts) > 4:
        return parts[3]
    if parts[:2] == ("framework", "src") and len(parts) > 3:
        return parts[2]
    if parts[:2] == ("framework", "apps"):
        return "tools"
    if parts[0] == "plugins":
        if parts[1:2] == ("policies",) and parts[2:3] in (("learned",), ("python",)):
            return "plugin:" + parts[2]
        return "plugin"
    if parts[0] == "examples":
        return "plugin"
    if parts[0] in HOSTS:
        return parts[0]
    return None


def engine_folder_of(rel: pathlib.PurePosixPath):
    """The engine job folder of a file of the engine library, or None."""
    parts = rel.parts
    if parts[:4] == ("framework", "internal", "curio", "engine") and len(parts) > 5:
        return parts[4]
    if parts[:3] == ("framework", "src", "engine") and len(parts) > 4:
        return parts[3]
    return None


def engine_problem(rel, found_rel):
    """Why an include inside the engine runs back up its layers, or None."""
    here, there = engine_folder_of(rel), engine_folder_of(found_rel)
    if here is None or there is None or here == there:
        return None
    for folder in (here, there):
        if folder not in ENGINE_ORDER:
            return f"the engine folder '{folder}' has no place in ENGINE_ORDER"
    if ENGINE_ORDER.index(there) > ENGINE_ORDER.index(here):
        return (f"the engine's '{here}' may not include '{there}' (it comes later in "
                f"{' -> '.join(ENGINE_ORDER)})")
    return None


def resolve(root, including, quote, target):
    """The repository file an include names, or None for a system or third-party header."""
    candidates = []
    if quote == '"':
        candidates.append(including.parent / target)
    candidates += [root / "tests" / target] if including.is_relative_to(root / "tests") else []
    candidates += [root / "framework" / "include" / target,
                   root / "framework" / "internal" / target,
                   root / "framework" / "src" / target]
    for c in candidates:
        if c.is_file():
            return c.resolve()
    return None


def check(root):
    problems, graph, engine_graph = [], set(), set()
    files = [p for folder in SOURCE_FOLDERS for p in (root / folder).rglob("*")
             if p.suffix in SOURCE_SUFFIXES and p.is_file()
             and not any(part.startswith("build") for part in p.relative_to(root).parts)]
    for path in sorted(files):
        rel = pathlib.PurePosixPath(path.relative_to(root).as_posix())
        where = component_of(rel)
        if where is None:
            continue
        if rel.parts[:2] == ("framework", "include") and where not in PUBLIC:
            problems.append(f"{rel}: the public include tree holds a '{where}' header; "
                            "internal headers belong in framework/internal/")
        if rel.parts[:2] == ("framework", "internal") and where not in INTERNAL:
            problems.append(f"{rel}: '{where}' is not an internal library")
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            quote, target = m.groups()
            if "plugins/" in target and not where.startswith("plugin"):
                problems.append(f"{rel}:{number}: includes '{target}' inside plugins/ "
                                "(a host must not depend on a plug-in)")
                continue
            found = resolve(root, path, quote, target)
            if found is None and target in GENERATED:
                continue
            if found is None:
                # A quoted include that is neither beside the file nor in curio's include
                # trees comes through some target's -I: an arrow this check cannot see.
                if target.startswith("curio/") or quote == '"':
                    problems.append(f"{rel}:{number}: '{target}' is not beside the file "
                                    "nor under framework/include, internal or src")
                continue
            found_rel = pathlib.PurePosixPath(found.relative_to(root.resolve()).as_posix())
            if (why := engine_problem(rel, found_rel)) is not None:
                problems.append(f"{rel}:{number}: {why}: '{target}'")
            if engine_folder_of(rel) and engine_folder_of(found_rel):
                engine_graph.add((engine_folder_of(rel), engine_folder_of(found_rel)))
            dep = component_of(found_rel)
            if dep is None or dep == where:
                continue
            graph.add((where, dep))
            if dep not in ALLOWED.get(where, set()):
                problems.append(f"{rel}:{number}: '{where}' may not include '{target}' "
                                f"(component '{dep}')")
    graph |= {("engine/" + a, "engine/" + b) for a, b in engine_graph if a != b}
    return problems, graph


def cmake_problems(root):
    """Build files that put plugins/ on a non-plug-in target's include path."""
    problems = []
    for path in sorted(p for folder in SOURCE_FOLDERS for p in (root / folder).rglob("CMakeLists.txt")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith(("build", "plugins/")):
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if "include_directories" in line and "plugins/" in line:
                problems.append(f"{rel}:{number}: an include directory inside plugins/")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=pathlib.Path(__file__).resolve().parent.parent,
                        type=pathlib.Path, help="repository root (default: this script's)")
    parser.add_argument("--graph", action="store_true", help="print the component graph")
    args = parser.parse_args()
    root = args.root.resolve()
    if not (root / "framework" / "include" / "curio").is_dir():
        parser.error(f"{root} is not a curio repository (no framework/include/curio)")
    problems, graph = check(root)
    problems += cmake_problems(root)
    if args.graph:
        for where, dep in sorted(graph):
            print(f"{where} -> {dep}")
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"{len(problems)} include(s) break the layers", file=sys.stderr)
        return 1
    if not args.graph:
        print(f"the include graph holds its layers ({len(graph)} component arrows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
