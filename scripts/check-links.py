#!/usr/bin/env python3
"""Checks that every relative link of the tracked Markdown files resolves inside the repository:
the file exists and, for `file.md#anchor`, the heading exists (GitHub's anchor rules: lower
case, punctuation other than '-' and '_' dropped, spaces as '-'). Prints each broken link and
exits 1 if there is one. Run from anywhere: `python3 scripts/check-links.py`.
"""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINK = re.compile(r"\]\(([^)\s]+)\)")


def anchors(path):
    """The anchors GitHub gives the headings of a Markdown file."""
    seen = {}
    out = set()
    in_code = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not line.startswith("#"):
            continue
        text = line.lstrip("#").strip().lower()
        slug = re.sub(r"[^\w\- ]", "", text).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def main():
    files = subprocess.run(["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split()
    broken = 0
    for f in files:
        text = open(os.path.join(ROOT, f), encoding="utf-8").read()
        text = re.sub(r"```.*?```", "", text, flags=re.S)
        for m in LINK.finditer(text):
            link = m.group(1)
            if re.match(r"^[a-z]+:", link):
                continue
            path, _, anchor = link.partition("#")
            target = os.path.normpath(os.path.join(ROOT, os.path.dirname(f), path)) if path \
                else os.path.join(ROOT, f)
            if not target.startswith(ROOT + os.sep) and target != ROOT:
                print(f"{f}: {link}: points outside the repository")
                broken += 1
            elif not os.path.exists(target):
                print(f"{f}: {link}: no such file")
                broken += 1
            elif anchor and target.endswith(".md") and anchor not in anchors(target):
                print(f"{f}: {link}: no heading with anchor #{anchor}")
                broken += 1
    print(f"{len(files)} Markdown files checked, {broken} broken links")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
