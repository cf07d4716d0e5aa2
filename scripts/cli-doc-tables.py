#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The option tables of docs/commands.md, generated from `harness ... --help` (the one source of every option's
text), and the option lists written elsewhere checked against it (ctest `docs_cli_options`).

    scripts/cli-doc-tables.py --harness build/bin/harness --check   # fails, with a diff, when a doc differs
    scripts/cli-doc-tables.py --harness build/bin/harness --write   # rewrites the generated tables

--write replaces, in each `## harness COMMAND` section of docs/commands.md, the lines between
`<!-- options of harness COMMAND: ... -->` and `<!-- end of options -->` (inserted after the section's first
```text block when missing) with a table made from the command's --help: every option and positional, its
value as --help writes it, and its description. --check also checks, for every leaf command:
  - docs/commands.md has its section, and its synopsis (the first ```text block) names exactly its options;
  - docs/calibrate.md's table "Every option of `harness calibrate`" has exactly one row per option of
    `harness calibrate --help` (the table gives examples; what each option does is --help's, in commands.md).
"""
import argparse
import difflib
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "packaging"))
import cli_docs  # noqa: E402  (the --help parser of the man pages and the completion)

SKIP = {"-h", "--help", "--version"}  # every command has them; commands.md says so once
END = "<!-- end of options -->"


def begin(c):
    return (f"<!-- options of harness {' '.join(c.path)}: generated from its --help by scripts/cli-doc-tables.py "
            "--write; ctest docs_cli_options checks them -->")


def entries(c):
    """(names, value, description) for every positional and option of a command's --help, in --help's order."""
    parts = cli_docs.sections(c.help)
    out = []
    for section in ("Positionals", "Options"):
        current = None
        for line in parts.get(section, []):
            if re.match(r"^  \S", line):
                head = cli_docs.first_column(line)
                description = line.strip()[len(head):].strip()
                names = head.split(" ")[0]
                value = head[len(names):].strip()
                current = [names, value, description]
                out.append(current)
            elif current is not None:  # the description on the next line, under a long first column
                current[2] = (current[2] + " " + line.strip()).strip()
    return [e for e in out if not set(e[0].split(",")) <= SKIP]


# --help names where this build looks for files; the doc must not depend on where it was built.
MACHINE_PATH = re.compile(r" \((/[^()]*)\)")


def cell(text):
    text = MACHINE_PATH.sub("", text)
    return text.replace("|", "\\|").replace("<", "&lt;")


def table(c):
    rows = ["| Option | Value | What it does |", "|---|---|---|"]
    for names, value, description in entries(c):
        name = ", ".join(f"`{n}`" for n in names.split(","))
        rows.append(f"| {name} | {'`' + cell(value) + '`' if value else ''} | {cell(description)} |")
    return [begin(c)] + rows + [END]


def option_names(c):
    names = set()
    for names_cell, _, _ in entries(c):
        names.update(n for n in names_cell.split(",") if n.startswith("-"))
    return names


def sections_of(doc):
    """'harness run' -> (start, end) line indices of its `## harness run` section."""
    lines = doc.split("\n")
    heads = [(i, m.group(1)) for i, l in enumerate(lines) if (m := re.match(r"^## (harness [a-z ]+)$", l))]
    bounds = {}
    for k, (i, name) in enumerate(heads):
        end = heads[k + 1][0] if k + 1 < len(heads) else len(lines)
        end = next((j for j in range(i + 1, end) if lines[j].startswith("## ")), end)
        bounds[name] = (i, end)
    return lines, bounds


def regenerate(doc, leaves, problems):
    """docs/commands.md with every leaf's table generated; problems gets what --write cannot mend."""
    lines, bounds = sections_of(doc)
    # Bottom up, so that a section's new length does not move the ones still to do.
    for c in sorted(leaves, key=lambda c: -bounds.get("harness " + " ".join(c.path), (-1, 0))[0]):
        key = "harness " + " ".join(c.path)
        if key not in bounds:
            problems.append(f"docs/commands.md: no section '## {key}'")
            continue
        start, end = bounds[key]
        body = lines[start:end]
        b = next((i for i, l in enumerate(body) if l.startswith("<!-- options of harness ")), None)
        if b is not None:
            e = next((i for i in range(b, len(body)) if body[i] == END), None)
            if e is None:
                problems.append(f"docs/commands.md, {key}: '{END}' missing")
                continue
            body[b:e + 1] = table(c)
        else:  # after the synopsis block
            fence = [i for i, l in enumerate(body) if l.startswith("```")]
            at = fence[1] + 1 if len(fence) >= 2 else 1
            body[at:at] = [""] + table(c)
        lines[start:end] = body
    return "\n".join(lines)


def synopsis_problems(doc, leaves):
    lines, bounds = sections_of(doc)
    problems = []
    for c in leaves:
        key = "harness " + " ".join(c.path)
        if key not in bounds:
            continue
        body = lines[bounds[key][0]:bounds[key][1]]
        fence = [i for i, l in enumerate(body) if l.startswith("```")]
        if len(fence) < 2 or body[fence[0]] != "```text":
            problems.append(f"docs/commands.md, {key}: no ```text synopsis first")
            continue
        named = set(re.findall(r"(?<![\w-])(--?[A-Za-z][\w-]*)", "\n".join(body[fence[0] + 1:fence[1]])))
        named -= SKIP
        helped = option_names(c)
        for o in sorted(helped - named):
            problems.append(f"docs/commands.md, {key}: the synopsis leaves out {o} (in --help)")
        for o in sorted(named - helped):
            problems.append(f"docs/commands.md, {key}: the synopsis names {o}, which --help does not list")
    known = {"harness " + " ".join(c.path) for c in leaves}
    for key in sorted(set(bounds) - known):
        problems.append(f"docs/commands.md: section '## {key}' is not a command of --help")
    return problems


def calibrate_table_problems(calibrate_md, leaves):
    c = next((c for c in leaves if c.path == ["calibrate"]), None)
    if c is None:
        return ["harness --help lists no calibrate"]
    m = re.search(r"^## Every option of `harness calibrate`\n(.*?)(?=^## )", calibrate_md, re.M | re.S)
    if not m:
        return ["docs/calibrate.md: no section 'Every option of `harness calibrate`'"]
    rows = re.findall(r"^\| `(--?[\w-]+|[A-Z]+)", m.group(1), re.M)
    problems = [f"docs/calibrate.md, Every option: {o} has two rows" for o in sorted({r for r in rows
                                                                                      if rows.count(r) > 1})]
    wanted = {n.split(",")[-1] for n, _, _ in entries(c)}
    for o in sorted(wanted - set(rows)):
        problems.append(f"docs/calibrate.md, Every option: no row for {o} (in harness calibrate --help)")
    for o in sorted(set(rows) - wanted):
        problems.append(f"docs/calibrate.md, Every option: a row for {o}, which harness calibrate --help does not list")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harness", required=True)
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--write", action="store_true")
    a = ap.parse_args()
    root = cli_docs.Command(os.path.abspath(a.harness), [], "")
    leaves = [c for c in root.walk() if c.path and not c.subcommands]
    commands_md = os.path.join(a.root, "docs", "commands.md")
    with open(commands_md, encoding="utf-8") as f:
        doc = f.read()
    problems = []
    new = regenerate(doc, leaves, problems)
    if a.write:
        if new != doc:
            with open(commands_md, "w", encoding="utf-8") as f:
                f.write(new)
            print("cli-doc-tables: docs/commands.md written", file=sys.stderr)
    elif new != doc:
        diff = difflib.unified_diff(doc.split("\n"), new.split("\n"), "docs/commands.md", "from --help", lineterm="")
        print("\n".join(list(diff)[:80]), file=sys.stderr)
        problems.append("docs/commands.md's option tables differ from --help: scripts/cli-doc-tables.py --harness "
                        "build/bin/harness --write, then review the diff")
    problems += synopsis_problems(new, leaves)
    with open(os.path.join(a.root, "docs", "calibrate.md"), encoding="utf-8") as f:
        problems += calibrate_table_problems(f.read(), leaves)
    for p in problems:
        print("cli-doc-tables: " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
