"""The C++ API page, from the headers themselves: each header's opening comment, then every
declaration that carries a `///` doc comment, with that comment. Run by conf.py at build time,
so the page cannot drift from the headers."""

from __future__ import annotations

import re
from pathlib import Path


def _opening_comment(lines: list[str]) -> str:
    text = []
    for line in lines:
        if line.startswith("//") and not line.startswith("///"):
            text.append(line[2:].removeprefix(" "))
        elif line.strip() == "" and not text:
            continue
        else:
            break
    return "\n".join(text).strip()


def _documented(lines: list[str]):
    """(doc, declaration) for each run of `///` lines followed by a declaration."""
    i = 0
    while i < len(lines):
        if lines[i].lstrip().startswith("///"):
            doc = []
            while i < len(lines) and lines[i].lstrip().startswith("///"):
                doc.append(lines[i].lstrip()[3:].removeprefix(" "))
                i += 1
            decl = []
            while i < len(lines) and lines[i].strip() and not lines[i].lstrip().startswith("//"):
                decl.append(lines[i].strip())
                if re.search(r"[;{]\s*$|\)\s*(const)?\s*(noexcept)?\s*$", lines[i]) and not lines[i].rstrip().endswith(","):
                    break
                i += 1
            declaration = " ".join(decl)
            declaration = re.sub(r"\s*\{.*$", "", declaration).rstrip(";")
            if declaration:
                yield "\n".join(doc).strip(), declaration
        i += 1


def render(include_dir: Path) -> str:
    out = ["# C++ API", "",
           "Generated from the headers under `cpp/include/kinstack/` (their opening comments and "
           "`///` doc comments). `#include <kinstack/kinstack.hpp>` includes them all but the "
           "simulator's (`#include <kinstack/sim.hpp>`, target `kinstack::sim`); "
           "firmware includes the ones it needs and links `kinstack::core`.", ""]
    headers = sorted(include_dir.glob("*.hpp")) + sorted(include_dir.glob("*.h")) + sorted((include_dir / "tasks").glob("*.hpp")) \
        + sorted((include_dir / "sim").glob("*.hpp")) + sorted((include_dir / "solver").glob("*.hpp"))
    for header in headers:
        rel = header.relative_to(include_dir.parent).as_posix()
        lines = header.read_text().splitlines()
        out += [f"## `{rel}`", ""]
        intro = _opening_comment(lines)
        if intro:
            out += ["```text", intro, "```", ""]
        for doc, declaration in _documented(lines):
            out += ["```cpp", declaration, "```", "", doc.replace("*", "\\*"), ""]
    return "\n".join(out) + "\n"
