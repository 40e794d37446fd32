#!/usr/bin/env python3
"""Lists the longest functions of obspace's libraries and app (issue 27: every function on a
screen, at most 60 lines). A function's length is its lines from the first line of its signature
to its closing brace, comments included; lambdas count towards the function they are in.

Usage: long_functions.py [--top N] [--max LINES] [--json FILE]
  --top N      list the N longest (default 25)
  --max LINES  exit 1 when a function is longer (default: list only)
"""

import argparse
import json
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
SOURCES = ["obstacle_space", "scenarios", "planning", "apps", "python/src"]


def blank(text):
    """The text with comments, string and character literals replaced by spaces (lines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, length) of every function defined in the file."""
    text = blank(path.read_text())
    stack, found = [], []
    head_start = 0  # where the text before the next brace starts
    line = 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        if c not in "{};":
            continue
        if c == ";":
            if not any(kind == "func" for kind, *_ in stack):
                head_start = i + 1
            continue
        if c == "{":
            head = text[head_start:i]
            if any(kind == "func" for kind, *_ in stack):
                stack.append(("other",))
            elif re.search(r"\bnamespace\b|\bextern\s*$", head) and "(" not in head:
                stack.append(("ns",))
            elif re.search(r"\b(class|struct|union|enum)\b", head) and ")" not in head.split(
                    "=")[0][-200:]:
                stack.append(("class",))
            elif ")" in head and not re.search(r"=\s*$", head.strip()):
                stripped = head.lstrip()
                first = line - stripped.count("\n")
                name = re.findall(r"([~\w:]+)\s*\(", stripped)
                stack.append(("func", name[0] if name else "?", first))
            else:
                stack.append(("other",))
            head_start = i + 1
        else:  # "}"
            if stack:
                top = stack.pop()
                if top[0] == "func":
                    found.append((top[1], top[2], line - top[2] + 1))
            if not any(kind == "func" for kind, *_ in stack):
                head_start = i + 1
    return found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--max", type=int, default=0)
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    rows = []
    for base in SOURCES:
        for path in sorted((ROOT / base).rglob("*")):
            if path.suffix in {".cpp", ".hpp"} and "bench" not in path.parts:
                rel = path.relative_to(ROOT).as_posix()
                rows += [(length, rel, first, name) for name, first, length in functions(path)]
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    over = [r for r in rows if r[0] > 60]
    print(f"long_functions: {len(rows)} functions, {len(over)} longer than 60 lines; the longest:")
    for length, rel, first, name in rows[:a.top]:
        print(f"  {length:4d}  {rel}:{first}  {name}")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(
            [{"lines": l, "file": f, "line": n, "function": fn} for l, f, n, fn in rows], indent=1))
    if a.max and rows and rows[0][0] > a.max:
        print(f"long_functions: {sum(r[0] > a.max for r in rows)} functions over {a.max} lines")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
