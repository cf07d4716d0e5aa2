#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""docs/architecture.md's include table checked against the code (ctest `docs_architecture`).

For each folder the table names, the harness folders its own .cpp/.hpp files include (`#include "FOLDER/...`;
a folder's sim/ is a folder of its own) must be exactly the row's list; every folder that builds a library must
have a row, the graph must have no cycle, and no library may link a harness library whose headers it does not
include (a superfluous link rebuilds and relinks it for nothing). The table is the data: adding or moving a
library means editing its row, nothing here.

    scripts/check-architecture.py [--root DIR] [--print]     (--print: the measured table, to paste)
"""
import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+(?:/sim)?)/', re.M)
NOTHING = re.compile(r"^nothing\b")


def table(doc):
    """The rows of the table under '## The include graph': folder -> set of folders it includes."""
    section = re.search(r"^## The include graph\n(.*?)(?=^## |\Z)", doc, re.M | re.S)
    if not section:
        sys.exit("check-architecture: docs/architecture.md has no '## The include graph' section")
    rows = {}
    for line in section.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|") or len(cells) != 2 or cells[0] in ("Folder", "") or set(cells[0]) <= set("-"):
            continue
        folders = re.findall(r"`([a-z_]+(?:/sim)?)/`", cells[0])
        if not folders:
            sys.exit(f"check-architecture: a row names no folder: {line}")
        includes = set() if NOTHING.match(cells[1]) else {f.strip() for f in cells[1].split(",")}
        for f in folders:
            if f in rows:
                sys.exit(f"check-architecture: {f}/ has two rows")
            rows[f] = includes
    if not rows:
        sys.exit("check-architecture: the include table has no rows")
    return rows


def measured(root, folder):
    """The harness folders that folder's own sources include (itself left out)."""
    found = set()
    path = os.path.join(root, folder)
    for name in sorted(os.listdir(path)):
        if name.endswith((".cpp", ".hpp")):
            with open(os.path.join(path, name), encoding="utf-8") as f:
                found.update(INCLUDE.findall(f.read()))
    found.discard(folder)
    return found


def library_folders(root):
    """Folders (top level, or their sim/) whose CMakeLists.txt builds a library of ours or the harness."""
    out = set()
    for top in sorted(os.listdir(root)):
        if top in ("tests", "bench", "fuzz", "build") or top.startswith((".", "build")):
            continue
        for folder in (top, top + "/sim"):
            cm = os.path.join(root, folder, "CMakeLists.txt")
            if os.path.isfile(cm):
                with open(cm, encoding="utf-8") as f:
                    text = f.read()
                if re.search(r"add_library\(hh_\w+|pybind11_add_module\(hh_\w+|add_executable\(harness\b", text):
                    out.add(folder)
    return out


def links(root, folder):
    """Target -> the hh_ libraries its target_link_libraries names, for the targets of folder's CMakeLists.txt."""
    cm = os.path.join(root, folder, "CMakeLists.txt")
    with open(cm, encoding="utf-8") as f:
        text = re.sub(r"#.*", "", f.read())
    out = {}
    for m in re.finditer(r"(?:target_link_libraries|add_library|pybind11_add_module)\(\s*(\w+)([^)]*)\)", text):
        if not m.group(0).startswith("target_link_libraries"):
            out.setdefault(m.group(1), set())
            continue
        out.setdefault(m.group(1), set()).update(re.findall(r"\b(hh_\w+)\b", m.group(2)))
    return out


def cycle(graph):
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--print", action="store_true", help="print the measured graph, one folder a line")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    with open(os.path.join(root, "docs", "architecture.md"), encoding="utf-8") as f:
        rows = table(f.read())

    errors = []
    graph = {}
    for folder in rows:
        if not os.path.isdir(os.path.join(root, folder)):
            errors.append(f"{folder}/: in the table, not in the tree")
            continue
        graph[folder] = measured(root, folder)
    if args.print:
        for folder, found in graph.items():
            print(f"{folder}/: {', '.join(sorted(found)) or 'nothing'}")
    for folder, found in graph.items():
        extra, missing = found - rows[folder], rows[folder] - found
        if extra:
            errors.append(f"{folder}/ includes {', '.join(sorted(extra))}, which its row does not list")
        if missing:
            errors.append(f"{folder}/'s row lists {', '.join(sorted(missing))}, which it does not include")
    for folder in sorted(library_folders(root) - set(rows)):
        errors.append(f"{folder}/ builds a library but has no row in the table")
    for folder in sorted(set().union(*graph.values()) - set(rows)):
        errors.append(f"{folder}/ is included but has no row in the table")
    # The top-level CMakeLists.txt adds the folders bottom up, as its comment says: each after what it includes.
    with open(os.path.join(root, "CMakeLists.txt"), encoding="utf-8") as f:
        order = re.search(r"foreach\(folder ([^)]*)\)\s*add_subdirectory", f.read())
    if order:
        added = [d for d in order.group(1).split() if d in graph]
        position = {d: i for i, d in enumerate(added)}
        for d in added:
            for dep in sorted(graph[d]):
                top = dep.split("/")[0]  # cage/sim is added by cage/
                if top in position and position[top] > position[d]:
                    errors.append(f"CMakeLists.txt adds {d}/ before {top}/, which it includes")
    else:
        errors.append("CMakeLists.txt: no `foreach(folder ...) add_subdirectory` list found")
    loop = cycle(graph)
    if loop:
        errors.append("the include graph has a cycle: " + " -> ".join(loop))

    # A library linking a harness library it does not include (its own folder's other targets aside).
    target_folder = {}
    for folder in graph:
        for target in links(root, folder):
            target_folder[target] = folder
    for folder in graph:
        for target, linked in links(root, folder).items():
            for lib in sorted(linked):
                where = target_folder.get(lib)
                if where and where != folder and where not in graph[folder]:
                    errors.append(f"{folder}/: {target} links {lib} but includes nothing of {where}/")

    if errors:
        print("docs/architecture.md, 'The include graph', does not match the code:", file=sys.stderr)
        for e in errors:
            print("  " + e, file=sys.stderr)
        print("Fix the code or the table (scripts/check-architecture.py --print measures it).", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
