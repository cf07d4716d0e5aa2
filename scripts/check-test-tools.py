#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Every external program a test, a script or a benchmark runs is installed by scripts/deps.sh's test group.

A green CI once hid that deps.sh did not install `file` (cpack's DEB generator runs it) or `man-db` (the man-page
test runs `man`): the CI machine had them by hand. This check finds the programs the tree runs, resolves each to
the Debian package that holds it on this machine, and requires that package to be in the dependency closure of
`scripts/deps.sh --list test` or part of every Debian system (priority `required`, what a minbase root holds).

Where a program is found (the call forms this tree uses):
  - C++ (tests/, bench/, fuzz/): the first string of an argv literal `{"prog", ...}` or `"/usr/bin/prog"`, and
    `std::system("prog ...")`, `command -v prog`;
  - Python: `subprocess.*(["prog", ...` and `shutil.which("prog")`;
  - shell scripts: the first word of every simple command (after `|`, `&&`, `||`, `;`, `$(`, `then`, `do`, ...),
    builtins, keywords, the script's own functions and variables left out;
  - CMake: `find_program(VAR NAMES a b)` / `find_program(VAR a)` and the first word after `COMMAND`;
  - INDIRECT below: programs run by a program we run (cpack runs `file`), which no grep can see.
A program found but not installed here fails the check too: a test that skips when its tool is missing would
otherwise pass unseen.
  scripts/check-test-tools.py [--verbose]          exit 0 when every program is provided, 1 otherwise
"""
import os
import re
import shutil
import subprocess
import sys

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCANNED = ["tests", "scripts", "bench", "fuzz", "packaging", "cmake", ".ci"]
# Run by programs we run, so not visible in our sources: program -> who runs it.
INDIRECT = {
    "file": "cpack -G DEB (CPackDeb runs `file` on every installed file; tests/package/deb_test.sh)",
    "dpkg-shlibdeps": "cpack -G DEB (the Depends field; tests/package/deb_test.sh)",
    "fakeroot": None,  # not used: CPackDeb builds the archive itself
}
# Tried only when the first is not installed: program -> the one it stands in for.
ALTERNATIVES = {"chromium-browser": "chromium"}
# Words that look like commands in shell scripts but are not programs run from PATH.
NOT_PROGRAMS = {
    "then", "do", "done", "fi", "else", "elif", "esac", "in", "function", "select", "time", "coproc",
    "sudo_cmd", "true", "false",
}
SHELL_BUILTINS = set(
    subprocess.run(["bash", "-c", "compgen -b; compgen -k"], capture_output=True, text=True).stdout.split())


def sources():
    for top in SCANNED:
        root = os.path.join(SRC, top)
        if os.path.isfile(root):
            yield root
            continue
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if not d.startswith("build") and d not in ("corpus", "__pycache__")]
            for f in filenames:
                yield os.path.join(dirpath, f)


def is_shell(path, text):
    return path.endswith(".sh") or text.startswith("#!/usr/bin/env bash") or text.startswith("#!/bin/sh") \
        or text.startswith("#!/bin/bash")


WORD = r"[A-Za-z][A-Za-z0-9_.+-]*"
CXX_FORMS = [
    re.compile(r'(?:run_process|BackgroundProcess|run)\(\s*\{\s*"(?:/usr)?(?:/s?bin/)?(' + WORD + ')"'),
    re.compile(r'"/usr/s?bin/(' + WORD + ')"'),
    re.compile(r'"/s?bin/(' + WORD + ')"'),
    re.compile(r'std::system\("(?:command -v )?(' + WORD + ')'),
]
PY_FORMS = [
    re.compile(r'subprocess\.\w+\(\s*\[\s*["\'](?:/usr)?(?:/s?bin/)?(' + WORD + ')["\']'),
    re.compile(r'shutil\.which\(\s*["\'](' + WORD + ')["\']'),
    re.compile(r'["\']/usr/s?bin/(' + WORD + ')["\']'),
]
CMAKE_FORMS = [
    re.compile(r'find_program\(\s*\w+\s+(?:NAMES\s+)?((?:' + WORD + r'\s*)+)'),
    re.compile(r'\bCOMMAND\s+(' + WORD + r')\b'),
]


def shell_text(text):
    """The script with what is never a command blanked: comments, single-quoted strings (awk programs across
    lines among them), double-quoted strings without a command substitution, here-documents and array
    assignments `name=( ... )`. Line breaks are kept, so line numbers stay true."""
    out, i, n = [], 0, len(text)
    heredoc = None
    while i < n:
        if heredoc:
            end = text.find("\n" + heredoc + "\n", i - 1)
            end = n if end < 0 else end + 1
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i, heredoc = end, None
            continue
        c = text[i]
        if c == "'":
            j = text.find("'", i + 1)
            j = n if j < 0 else j
            out.append("''" + re.sub(r"[^\n]", "", text[i + 1:j]))
            i = j + 1
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            body = text[i + 1:j]
            out.append('"' + (body if "$(" in body else re.sub(r"[^\n]", "", body)) + '"')
            i = j + 1
        elif c == "#" and (i == 0 or text[i - 1] in " \t\n;"):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("<<", i) and not text.startswith("<<<", i):
            m = re.match(r"<<-?\s*['\"]?(\w+)['\"]?", text[i:])
            if m:
                heredoc = m.group(1)
                j = text.find("\n", i)
                out.append(text[i:j + 1] if j >= 0 else text[i:])
                i = n if j < 0 else j + 1
            else:
                out.append(c)
                i += 1
        elif text.startswith("$((", i):
            j = text.find("))", i)
            j = n if j < 0 else j
            out.append(re.sub(r"[^\n]", " ", text[i:j + 2]))
            i = j + 2
        elif re.match(r"\w+\+?=\(", text[i:i + 64]) and (i == 0 or not re.match(r"\w", text[i - 1])):
            # An array: up to the first ")" that is not in a comment.
            j = i
            while j < n:
                k = text.find("\n", j)
                k = n if k < 0 else k
                code = re.sub(r"(^|\s)#.*$", "", text[j:k])
                if ")" in code:
                    j += code.index(")")
                    break
                j = k + 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


PREFIX_WORDS = {"exec", "xargs", "nice", "env", "command", "sudo", "then", "do", "else", "if", "while", "until",
                "!", "time"}


def shell_commands(line):
    """The first word of each simple command of one (blanked, see shell_text) shell line."""
    out = []
    line = re.sub(r"^\s*[\w|*.\- ]+\)\s", " ", line)  # a case pattern
    for part in re.split(r"\|\||&&|[|;&]|\$\(|`|\(|\)|\{|\}", line):
        words = part.split()
        while words and (words[0] in PREFIX_WORDS or re.match(r"^\w+=", words[0]) or words[0].startswith("-")):
            if words[0] == "command" and len(words) > 1 and words[1] == "-v":
                words = words[2:]
                break
            words = words[1:]
        if words:
            out.append(words[0].strip('"'))
    return out


def found_programs():
    """{program: [file:line, ...]}"""
    found = {}

    def add(name, path, lineno):
        found.setdefault(name, []).append(f"{os.path.relpath(path, SRC)}:{lineno}")

    for path in sources():
        if os.path.abspath(path) == os.path.abspath(__file__):
            continue
        try:
            text = open(path, encoding="utf-8").read()
        except (UnicodeDecodeError, OSError):
            continue
        base = os.path.basename(path)
        shell = is_shell(path, text)
        functions = set(re.findall(r"^\s*(" + WORD + r")\s*\(\)\s*\{", text, re.M)) if shell else set()
        lines = shell_text(text).splitlines() if shell else text.splitlines()
        for lineno, line in enumerate(lines, 1):
            if path.endswith((".cpp", ".hpp")):
                for form in CXX_FORMS:
                    for m in form.finditer(line):
                        add(m.group(1), path, lineno)
            elif path.endswith(".py"):
                for form in PY_FORMS:
                    for m in form.finditer(line):
                        add(m.group(1), path, lineno)
            elif base == "CMakeLists.txt" or path.endswith(".cmake"):
                for form in CMAKE_FORMS:
                    for m in form.finditer(line):
                        for name in m.group(1).split():
                            if name not in ("NAMES", "PATHS", "HINTS", "REQUIRED"):
                                add(name, path, lineno)
            elif shell:
                for word in shell_commands(line):
                    if not re.fullmatch(WORD, word) and not re.fullmatch(r"/usr/s?bin/" + WORD, word):
                        continue  # a path of ours, a variable, a glob
                    word = os.path.basename(word)
                    if word in SHELL_BUILTINS or word in NOT_PROGRAMS or word in functions:
                        continue
                    # The lexer is rough (a word of a message may come out as a command): of the shell's words
                    # only those naming a program installed here are taken; the fresh root
                    # (scripts/fresh-root-check.sh) finds a missing one.
                    if not shutil.which(word):
                        continue
                    add(word, path, lineno)
    for name, why in INDIRECT.items():
        if why:
            found.setdefault(name, []).append(why)
    return found


def owners(programs):
    """{program: Debian package holding it on PATH here, None when not installed, '' when not from a package}"""
    paths = {}
    for program in programs:
        where = shutil.which(program)
        if where:
            paths[program] = [where, os.path.realpath(where)] + [os.path.join(d, program) for d in
                                                                 ("/usr/bin", "/bin", "/usr/sbin", "/sbin")]
    every = sorted({p for ps in paths.values() for p in ps})
    r = subprocess.run(["dpkg-query", "-S", *every], capture_output=True, text=True)  # exit 1: some not found
    by_path = {}
    for line in r.stdout.splitlines():
        if line.startswith("diversion ") or ": " not in line:
            continue
        pkgs, path = line.split(": ", 1)
        by_path.setdefault(path.strip(), pkgs.split(",")[0].split(":")[0].strip())
    out = {}
    for program in programs:
        if program not in paths:
            out[program] = None
            continue
        out[program] = next((by_path[p] for p in paths[program] if p in by_path), "")
    return out


def closure(packages):
    """The packages `packages` depend on, recursively (Depends and PreDepends), with virtual ones resolved."""
    r = subprocess.run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests", "--no-conflicts",
                        "--no-breaks", "--no-replaces", "--no-enhances", *packages],
                       capture_output=True, text=True, check=True)
    out = set()
    for line in r.stdout.splitlines():
        line = line.strip()
        if not line:
            continue
        m = re.match(r"^(?:\|?(?:Pre)?Depends:\s*)?<?([a-z0-9][a-z0-9+.-]*)(?::\w+)?>?$", line)
        if m:
            out.add(m.group(1))
    return out


def required(packages):
    """The packages of `packages` that every Debian system has (priority required, or Essential)."""
    r = subprocess.run(["dpkg-query", "-W", "-f", "${Package} ${Priority} ${Essential}\\n", *packages],
                       capture_output=True, text=True)
    return {w[0] for w in (line.split() for line in r.stdout.splitlines())
            if len(w) >= 2 and (w[1] == "required" or w[-1] == "yes")}


def group_of(where):
    """The deps.sh group a program must be in: sanitize when only the sanitizer and fuzzing stages run it."""
    sanitize_only = ("scripts/sanitize.sh", "fuzz/", "bench/safety/i2c_dev_asan.sh")
    return "sanitize" if all(w.startswith(sanitize_only) for w in where) else "test"


def main():
    verbose = "--verbose" in sys.argv
    ours = {"harness", "wmm_convert"}  # built here
    found = {p: w for p, w in found_programs().items() if p not in ours and not p.startswith(("test_", "bench_"))}
    groups = {}
    for g in ("test", "sanitize"):
        listed = subprocess.run([os.path.join(SRC, "scripts", "deps.sh"), "--list", g], capture_output=True,
                                text=True, check=True).stdout.split()
        groups[g] = (listed, closure(listed))
    pkg_of = owners(found)
    base = required({p for p in pkg_of.values() if p})
    failures = []
    for program, where in sorted(found.items()):
        pkg = pkg_of[program]
        alternative = ALTERNATIVES.get(program)
        if pkg is None and alternative and pkg_of.get(alternative):
            continue  # tried only when `alternative` is missing
        group = group_of(where)
        called = ", ".join(where[:3])
        if pkg is None:
            failures.append(f"{program}: not installed here (run by {called})")
            continue
        if pkg == "":
            failures.append(f"{program}: {shutil.which(program)} belongs to no Debian package (run by {called})")
            continue
        ok = pkg in groups[group][1] or pkg in base
        if verbose or not ok:
            print(f"{'ok     ' if ok else 'MISSING'} {program:<16} {pkg:<20} {group:<8} {'; '.join(where[:2])}")
        if not ok:
            failures.append(f"{program}: package {pkg} is not in scripts/deps.sh's {group} group (run by {called})")
    for f in failures:
        print(f"check-test-tools: {f}", file=sys.stderr)
    if not failures:
        print(f"check-test-tools: the {len(found)} programs the tests and scripts run are provided by scripts/deps.sh "
              f"(test: {len(groups['test'][0])} packages, {len(groups['test'][1])} with their dependencies) or by "
              f"every Debian system")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
