#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks that a report.html is well-formed: every element closed in order (HTML void elements aside), every
section of the report present, nothing fetched from the network. Usage: check_report_html.py FILE SENSOR..."""
import sys
from html.parser import HTMLParser

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
# SVG children written self-closed (<circle .../>) are reported by HTMLParser as start+end via handle_startendtag.


class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.ids, self.errors, self.external = [], set(), [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for key in ("src", "href"):
            if key in a and a[key] and "://" in a[key]:
                self.external.append(a[key])
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        pass

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append(f"line {self.getpos()[0]}: </{tag}> closes {self.stack[-1] if self.stack else 'nothing'}")
            return
        self.stack.pop()


def main():
    text = open(sys.argv[1], encoding="utf-8").read()
    c = Checker()
    c.feed(text)
    c.close()
    problems = list(c.errors)
    if c.stack:
        problems.append(f"unclosed: {c.stack[:5]}")
    if c.external:
        problems.append(f"external resources: {c.external[:5]}")
    for section in ["provenance", "summary", "events"] + [f"sensor-{s}" for s in sys.argv[2:]]:
        if section not in c.ids:
            problems.append(f"missing section id={section}")
    if not text.lstrip().lower().startswith("<!doctype html>"):
        problems.append("no <!DOCTYPE html>")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
