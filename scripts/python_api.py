#!/usr/bin/env python3
"""Writes docs/python_api.md, the Python API reference, from the package's docstrings (what
help() shows), or with --check says whether the file is up to date.

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/python_api.py [--check]
"""

import inspect
import pathlib
import sys

import obspace

OUT = pathlib.Path(__file__).resolve().parent.parent / "docs" / "python_api.md"


def doc(obj):
    return inspect.cleandoc(obj.__doc__ or "(no docstring)")


def section(name, obj):
    lines = ["### `%s`" % name, "", "```text", doc(obj), "```", ""]
    return lines


def members(cls):
    out = []
    for name, member in sorted(vars(cls).items()):
        if name.startswith("_") and name != "__init__":
            continue
        if isinstance(member, (staticmethod, classmethod)):
            member = getattr(cls, name)
        text = getattr(member, "__doc__", "") or ""
        if name == "__init__" and ("Initialize self" in text or "__init__(self: object" in text):
            continue
        if text.strip():
            out += ["- `%s.%s`: " % (cls.__name__, name) +
                    " ".join(inspect.cleandoc(text).split("\n")), ""]
    return out


def render():
    lines = ["# Python API reference", "",
             "Generated from the docstrings by `scripts/python_api.py` (what `help(obspace...)` "
             "shows); docs/python.md has the guide and the example.", "",
             "## Module `obspace`", "", "```text", doc(obspace), "```", ""]
    for name in ("generate", "generate_batch", "certify", "methods", "method_options", "models",
                 "configure_torch", "configure_ompl_output"):
        lines += section("obspace." + name, getattr(obspace, name))
    lines += ["## Module `obspace.families`", ""]
    for name in ("sample", "describe", "names"):
        lines += section("obspace.families." + name, getattr(obspace.families, name))
    lines += ["## Classes", ""]
    for cls in (obspace.Space, obspace.Certificate, obspace.Field, obspace.Scene):
        lines += ["### `obspace.%s`" % cls.__name__, "", doc(cls).replace("\n", " "), ""]
        lines += members(cls)
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    text = render()
    if "--check" in sys.argv:
        if OUT.read_text() != text:
            sys.exit("docs/python_api.md is out of date: run scripts/python_api.py")
        print("docs/python_api.md is up to date")
    else:
        OUT.write_text(text)
        print("wrote", OUT)
