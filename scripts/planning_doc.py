#!/usr/bin/env python3
"""Writes the tables of docs/planning.md's results from docs/planning/<scene>[_rrt|_multi|_certified].md.

Every block between a line `<!-- table: NAME -->` and the next `<!-- end -->` is replaced by the
contents of docs/planning/NAME.md, so the prose around the tables stays as written and the
numbers are always the recorded ones. Run after scripts/planning_results.sh and
scripts/planning_parts.sh.
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
doc = root / "docs" / "planning.md"
text = doc.read_text()


def table(match):
    name = match.group(1)
    body = (root / "docs" / "planning" / f"{name}.md").read_text().strip()
    return f"<!-- table: {name} -->\n{body}\n<!-- end -->"


new, count = re.subn(r"<!-- table: ([\w]+) -->\n.*?<!-- end -->", table, text, flags=re.S)
doc.write_text(new)
print(f"{count} tables written", file=sys.stderr)
