#!/usr/bin/env python3
"""The structure docs/architecture.md promises, checked on the crates' src/:
no import circle among a crate's modules, and no function over 100 lines.

An import circle is a set of modules each reaching the others through
`use crate::`, `super::` or `self::` paths (a module naming what an
ancestor re-exports does not count: the ancestor declares it). Function
length runs from the `fn` line to its closing brace. Both read the source as
text (strings and comments stripped), which is enough for this code base:
the check exits 1 naming every circle and long function it finds.

Usage: scripts/check-structure.py [CRATE_SRC ...] (default: the crates of the
workspace, the Python package's included)
"""

from __future__ import annotations

import pathlib
import re
import sys

LIMIT = 100
CRATES = ["lie-groups/src", "lie-stats/src", "lie-shapes/src", "lie-shapes/python/src"]
FN = re.compile(r'^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(unsafe\s+)?(extern\s+"C"\s+)?fn\s+(\w+)')
PATH = re.compile(r"\b(crate|super|self)((?:::\w+)+)")
GROUP = re.compile(r"\b(crate|super|self)((?:::\w+)*)::\{([^;]*?)\}")


def code(line: str) -> str:
    """The line without string and character literals and its comment."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//")[0]


def long_functions(src: pathlib.Path):
    """(lines, file, line, name) of every function over LIMIT lines."""
    for path in sorted(src.rglob("*.rs")):
        lines = path.read_text().splitlines()
        for start, line in enumerate(lines):
            match = FN.match(line)
            if not match:
                continue
            depth, opened = 0, False
            for end in range(start, len(lines)):
                text = code(lines[end])
                if not opened and ";" in text and "{" not in text:
                    break  # a declaration without a body
                for ch in text:
                    depth += {"{": 1, "}": -1}.get(ch, 0)
                    opened = opened or ch == "{"
                if opened and depth == 0:
                    if end - start + 1 > LIMIT:
                        yield end - start + 1, path, start + 1, match.group(6)
                    break


def modules(src: pathlib.Path) -> dict[tuple[str, ...], pathlib.Path]:
    """Each file module's path in the crate (`()` for the crate root)."""
    found = {}
    for path in src.rglob("*.rs"):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[0] == "bin":
            continue
        if parts[-1] in ("mod", "lib", "main"):
            parts = parts[:-1]
        found[tuple(parts)] = path
    return found


def named_paths(text: str):
    """(root keyword, path segments) of every path the text names."""
    text = re.sub(r"//[^\n]*", "", text)
    for match in PATH.finditer(text):
        yield match.group(1), match.group(2).strip(":").split("::")
    for match in GROUP.finditer(text):
        base = match.group(2).strip(":").split("::") if match.group(2) else []
        for item in match.group(3).split(","):
            item = item.strip().split(" as ")[0].strip("{} ")
            if re.fullmatch(r"[\w:]+", item):
                yield match.group(1), base + item.split("::")


def import_graph(src: pathlib.Path):
    """Each module and the modules it imports, ancestors left out."""
    mods = modules(src)
    graph = {module: set() for module in mods}
    for module, path in mods.items():
        for root, segments in named_paths(path.read_text()):
            if root == "crate":
                full = segments
            elif root == "self":
                full = list(module) + segments
            else:
                base = list(module)[:-1]
                while segments and segments[0] == "super":
                    base, segments = base[:-1], segments[1:]
                full = base + segments
            target = next(
                (tuple(full[:n]) for n in range(len(full), -1, -1) if tuple(full[:n]) in mods),
                None,
            )
            if target is not None and module[: len(target)] != target:
                graph[module].add(target)
    return graph


def circles(graph):
    """The strongly connected sets of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for v in graph:
        if v not in index:
            visit(v)
    return found


def main(sources: list[str]) -> int:
    problems = 0
    for src in map(pathlib.Path, sources):
        for component in circles(import_graph(src)):
            problems += 1
            names = " <-> ".join("::".join(m) or "crate" for m in component)
            print(f"{src}: import circle {names}")
        for lines, path, line, name in long_functions(src):
            problems += 1
            print(f"{path}:{line}: fn {name} is {lines} lines (at most {LIMIT})")
    print(f"structure: {problems} problems in {', '.join(sources)}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or CRATES))
