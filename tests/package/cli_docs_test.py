#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The generated man pages and bash completion against the program they describe: every command and
subcommand listed by `harness ... --help` has a man page that renders and carries its exit codes and examples,
and the completion offers every subcommand, the options of each, and the choices of an option.

    cli_docs_test.py HARNESS MAN_DIR COMPLETION_FILE
"""
import re
import subprocess
import sys

harness, man_dir, completion = sys.argv[1:4]
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def help_of(path):
    return subprocess.run([harness, *path, "--help"], capture_output=True, text=True, check=True).stdout


def subcommands(text):
    lines = text.split("Subcommands:\n", 1)
    if len(lines) < 2:
        return []
    names = []
    for line in lines[1].splitlines():
        if not line.strip():
            break
        m = re.match(r"^  (\S+)\s{2,}", line)
        if m:
            names.append(m.group(1))
    return names


def complete(words):
    """COMPREPLY of the completion function for a command line whose last word is being typed."""
    script = (f"source {completion!r}; COMP_WORDS=({' '.join(repr(w) for w in words)}); "
              f"COMP_CWORD={len(words) - 1}; _harness; printf '%s\\n' \"${{COMPREPLY[@]}}\"")
    out = subprocess.run(["bash", "-c", script], capture_output=True, text=True)
    check(out.returncode == 0, f"completion of {words} failed: {out.stderr}")
    return set(out.stdout.split())


commands, todo = [], [[]]
while todo:
    path = todo.pop(0)
    text = help_of(path)
    commands.append((path, text))
    todo += [path + [s] for s in subcommands(text)]
check(len(commands) > 12, f"only {len(commands)} commands found")

for path, text in commands:
    page = f"{man_dir}/{'-'.join(['harness'] + path)}.1"
    try:
        rendered = subprocess.run(["man", "-l", "-P", "cat", page], capture_output=True, text=True,
                                  env={"MANWIDTH": "200", "LANG": "C", "PATH": "/usr/bin:/bin"}).stdout
    except FileNotFoundError:
        rendered = open(page, encoding="utf-8").read()
    except OSError as e:
        check(False, f"{page}: {e}")
        continue
    check(bool(rendered.strip()), f"{page}: missing or empty")
    for option in re.findall(r"^\s+(--[a-z][\w-]*)", text, re.M):
        check(option in rendered.replace("\\-", "-"), f"{page}: option {option} missing")
    examples = text.split("Examples", 1)[1].split("\n", 1)[1] if "Examples" in text else ""
    if examples:
        check("EXAMPLES" in rendered, f"{page}: no examples section")
        # each example on a line of its own, as in the help
        for line in examples.splitlines():
            if line.strip().startswith("harness "):
                check(any(l.strip() == line.strip() for l in rendered.splitlines()), f"{page}: example '{line}'")
    if "Exit codes" in text:
        check("EXIT STATUS" in rendered and re.search(r"Exit\s+codes:", rendered), f"{page}: no exit status")
    # Completion: the subcommands of this command, and its options.
    subs = set(subcommands(text))
    if subs:
        got = complete(["harness", *path, ""])
        check(subs <= got, f"completion of 'harness {' '.join(path)}': {sorted(subs - got)} missing")
    options = set(re.findall(r"(?:^  |,)(--[a-z][\w-]*)", text, re.M))
    got = complete(["harness", *path, "--"])
    check(options <= got, f"completion of 'harness {' '.join(path)} --': {sorted(options - got)} missing")

check(complete(["harness", "calibrate", "--model", ""]) == {"diagonal", "full", "auto", "vector"},
      "completion of --model's choices")
check(complete(["harness", "ca"]) == {"calibrate", "calibration", "cage"}, "completion of a prefix")
print(f"{len(commands)} commands, {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
