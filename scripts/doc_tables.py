#!/usr/bin/env python3
"""Tables and numbers of README.md and docs/*.md that come from recorded JSON, checked or written.

Three kinds of generated text, each regenerated from what it names:
  - a block between `<!-- generated: COMMAND -->` and `<!-- end generated -->`, where COMMAND is
    `python3 scripts/NAME.py ARGS` (its standard output) or `file PATH` (a recorded Markdown table,
    e.g. docs/planning/sensor_field.md, less its trailing newline);
  - an inline value `<!--v FILE:EXPR:FORMAT-->TEXT<!--/v-->`: EXPR is a path into the JSON FILE
    (keys separated by dots; `[key=value,...]` picks the first list element whose fields match,
    `[N]` an index), optionally divided by further terms, `A / B / ...` (a term is a path, a
    number, or `@OTHER.json:PATH` into another file), and
    FORMAT one of pct0 pct1 pct2 (a share as a percentage), f0..f4 (fixed decimals), c0 (an
    integer with thousands separators), g3 (3 significant digits); a JSON null anywhere in EXPR
    gives `n/a`;
  - whole files: docs/results.md (scripts/results_tables.py --stdout).

Usage: doc_tables.py --check [DOC ...]   exit 1, listing every difference (CTest: recorded_results)
       doc_tables.py --write [DOC ...]   rewrite the generated text in place
       (DOC: a path as listed, e.g. docs/performance.md; default: every document)
"""
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = ["README.md", os.path.join("scenarios", "models", "README.md")] + sorted(
    os.path.join("docs", n) for n in os.listdir(os.path.join(ROOT, "docs")) if n.endswith(".md"))
WHOLE = {os.path.join("docs", "results.md"): ["python3", "scripts/results_tables.py", "--stdout"]}
BLOCK = re.compile(r"(<!-- generated: (.+?) -->\n)(.*?)(<!-- end generated -->)", re.S)
# Not inside a code span: a doc may quote the syntax as `<!--v ...-->`.
VALUE = re.compile(r"(?<!`)(<!--v (.+?)-->)(.*?)(<!--/v-->)", re.S)
_json = {}


def load(path):
    if path not in _json:
        _json[path] = json.load(open(os.path.join(ROOT, path)))
    return _json[path]


def scalar(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def walk(node, path, where):
    for part in re.findall(r"[^.\[\]]+|\[[^\]]*\]", path):
        if part.startswith("["):
            inner = part[1:-1]
            if re.fullmatch(r"-?\d+", inner):
                node = node[int(inner)]
                continue
            want = dict(kv.split("=", 1) for kv in inner.split(","))
            found = [e for e in node if all(
                str(e.get(k)) == v or (isinstance(e.get(k), (int, float)) and
                                       isinstance(scalar(v), (int, float)) and
                                       abs(e.get(k) - scalar(v)) < 1e-9)
                for k, v in want.items())]
            if not found:
                raise KeyError(f"{where}: no element matches [{inner}]")
            node = found[0]
        else:
            node = node[part]
    return node


def evaluate(spec, where):
    if spec.count(":") < 2:
        raise ValueError(f"{where}: a value is FILE:EXPR:FORMAT, not '{spec}'")
    file, rest = spec.split(":", 1)
    expr, fmt = rest.rsplit(":", 1)
    terms = [t.strip() for t in expr.split(" / ")]
    values = []
    for t in terms:
        if re.fullmatch(r"[0-9.eE+-]+", t):
            values.append(float(t))
        elif t.startswith("@"):
            other, path = t[1:].split(":", 1)
            values.append(walk(load(other), path, where))
        else:
            values.append(walk(load(file), t, where))
    if any(x is None for x in values):
        return "n/a"  # JSON null: nothing to measure (e.g. the path length of an unsolved row)
    v = values[0]
    for d in values[1:]:
        v /= d
    return render(v, fmt, where)


def render(v, fmt, where):
    if fmt.startswith("pct"):
        return f"{100 * v:.{int(fmt[3:])}f}%"
    if fmt.startswith("f"):
        return f"{v:.{int(fmt[1:])}f}"
    if fmt == "c0":
        return f"{round(v):,}"
    if fmt == "g3":
        return f"{v:.3g}"
    raise ValueError(f"{where}: unknown format '{fmt}'")


def block(command, where):
    if command.startswith("file "):
        return open(os.path.join(ROOT, command[5:].strip())).read().rstrip("\n") + "\n"
    args = command.split()
    if args[:1] != ["python3"] or not args[1].startswith("scripts/"):
        raise ValueError(f"{where}: a generated block runs `python3 scripts/...` or `file PATH`")
    return subprocess.run(args, cwd=ROOT, check=True, capture_output=True,
                          text=True).stdout.rstrip("\n") + "\n"


def regenerate(name, text):
    text = BLOCK.sub(lambda m: m.group(1) + block(m.group(2), name) + m.group(4), text)
    return VALUE.sub(lambda m: m.group(1) + evaluate(m.group(2), name) + m.group(4), text)


def differences(old, new):
    a, b = old.splitlines(), new.splitlines()
    for k, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return f"line {k + 1}:\n  recorded:    {x}\n  regenerated: {y}"
    return f"{len(a)} lines recorded, {len(b)} regenerated"


def main():
    mode = sys.argv[1] if len(sys.argv) > 1 else "--check"
    if mode not in ("--check", "--write"):
        sys.exit(__doc__)
    only = sys.argv[2:]
    unknown = [d for d in only if d not in DOCS]
    if unknown:
        sys.exit(f"doc_tables: not a generated document: {', '.join(unknown)}")
    failed = 0
    counts = [0, 0]
    for name in (only or DOCS):
        path = os.path.join(ROOT, name)
        old = open(path).read()
        counts[0] += len(BLOCK.findall(old))
        counts[1] += len(VALUE.findall(old))
        if name in WHOLE:
            new = subprocess.run(WHOLE[name], cwd=ROOT, check=True, capture_output=True,
                                 text=True).stdout
        else:
            new = regenerate(name, old)
        if new != old:
            if mode == "--write":
                open(path, "w").write(new)
                print(f"doc_tables: wrote {name}", file=sys.stderr)
            else:
                failed += 1
                print(f"doc_tables: {name} differs from its JSON at {differences(old, new)}",
                      file=sys.stderr)
    print(f"doc_tables: {counts[0]} blocks, {counts[1]} values and {len(WHOLE)} whole file(s) "
          f"{'written' if mode == '--write' else 'checked'}; {failed} differ", file=sys.stderr)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
