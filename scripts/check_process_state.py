#!/usr/bin/env python3
"""Checks that obspace's libraries read no environment variable and set no process-wide state
(docs/architecture.md, "What the app owns"): the calls getenv, setenv, putenv, mallopt,
set_num_threads and manual_seed appear in the libraries' sources (obstacle_space, scenarios,
planning) only in obstacle_space/learned/src/torch_process.cpp, and GeneratorRegistry::instance()
(the old process-wide registry) nowhere. Comments are ignored. Exit 1 naming every hit."""

import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
LIBRARIES = ["obstacle_space", "scenarios", "planning"]
ALLOWED = {"obstacle_space/learned/src/torch_process.cpp"}
CALLS = re.compile(r"\b(getenv|secure_getenv|setenv|putenv|mallopt|set_num_threads|manual_seed)\s*\(|"
                   r"GeneratorRegistry::instance\b")


def code_lines(text):
    """The lines of C++ text with // and /* */ comments and string literals blanked."""
    text = re.sub(r"/\*.*?\*/", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    for line in text.split("\n"):
        line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
        yield line.split("//", 1)[0]


def main():
    hits = []
    files = 0
    for lib in LIBRARIES:
        for path in sorted((ROOT / lib).rglob("*")):
            if path.suffix not in {".cpp", ".hpp", ".h", ".cc"}:
                continue
            rel = path.relative_to(ROOT).as_posix()
            files += 1
            if rel in ALLOWED:
                continue
            for number, line in enumerate(code_lines(path.read_text()), 1):
                for m in CALLS.finditer(line):
                    hits.append(f"{rel}:{number}: {m.group(0).rstrip('(').strip()}")
    if files < 50:
        print(f"check_process_state: only {files} source files found under {LIBRARIES}")
        return 1
    if hits:
        print("process-wide state or environment in the libraries (only "
              + ", ".join(sorted(ALLOWED)) + " may):")
        print("\n".join(hits))
        return 1
    print(f"check_process_state: {files} library sources, none reads the environment or sets "
          "process state outside " + ", ".join(sorted(ALLOWED)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
