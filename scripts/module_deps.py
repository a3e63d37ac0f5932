#!/usr/bin/env python3
"""Architecture figures of the crate: lines per top-level module of src/, the functions
longer than a limit, the `crate::X` edges between top-level modules and their cycles.

    python3 scripts/module_deps.py [SRC_DIR] [--limit 80] [--edges]

An edge A -> B is any `crate::B` path in code (not comments) of a file of module A, so
inline paths such as `crate::campaign::store::f()` count as well as `use` lines; test
modules count too (they are compiled into the same crate). A function's length is from its
`fn` line to its closing brace, inclusive.
"""

import argparse
import os
import re
import sys
from collections import defaultdict


def strip_code(text):
    """Text with comments, string and char literals blanked (newlines kept), so braces and
    paths are only seen in code."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c == "/" and nxt == "*":
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and not re.match(r"\w", text[i - 1] if i else " "):
            m = re.match(r'r(#*)"', text[i:])
            close = '"' + m.group(1)
            j = text.find(close, i + len(m.group(0)))
            j = n if j < 0 else j + len(close)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            # a char literal ('x', '\n', '\u{..}') or a lifetime ('a): only blank literals
            m = re.match(r"'(\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def module_of(rel):
    """Top-level module of a path relative to src/ (lib.rs/main.rs are the crate root)."""
    first = rel.split(os.sep)[0]
    return first[:-3] if first.endswith(".rs") else first


FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?(?:extern\s+\"[^\"]*\"\s+)?fn\s+(\w+)")


def long_functions(code, limit):
    """(name, first line, length) of every fn whose body spans more than `limit` lines."""
    lines = code.split("\n")
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line) + 1)
    found = []
    for k, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        pos = offsets[k] + m.end()
        # the body's opening brace, unless the signature ends in `;` (a trait method)
        depth_paren = 0
        while pos < len(code):
            ch = code[pos]
            if ch in "([<":
                depth_paren += 1
            elif ch in ")]>":
                depth_paren -= 1
            elif ch == ";" and depth_paren <= 0:
                pos = -1
                break
            elif ch == "{" and depth_paren <= 0:
                break
            pos += 1
        if pos < 0 or pos >= len(code):
            continue
        depth, j = 0, pos
        while j < len(code):
            if code[j] == "{":
                depth += 1
            elif code[j] == "}":
                depth -= 1
                if depth == 0:
                    break
            j += 1
        end_line = code.count("\n", 0, j)
        length = end_line - k + 1
        if length > limit:
            found.append((m.group(1), k + 1, length))
    return found


def cycles(edges):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]
    nodes = sorted(set(edges) | {b for bs in edges.values() for b in bs})

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            visit(v)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src", nargs="?", default="src")
    ap.add_argument("--limit", type=int, default=80, help="report functions longer than this")
    ap.add_argument("--edges", action="store_true", help="also list every edge")
    args = ap.parse_args()

    lines_per = defaultdict(int)
    edges = defaultdict(set)
    where = defaultdict(set)
    longs = []
    for root, _, files in os.walk(args.src):
        for f in sorted(files):
            if not f.endswith(".rs"):
                continue
            path = os.path.join(root, f)
            rel = os.path.relpath(path, args.src)
            mod = module_of(rel)
            text = open(path, encoding="utf-8").read()
            lines_per[mod] += text.count("\n")
            code = strip_code(text)
            for m in re.finditer(r"\bcrate::(\w+)", code):
                target = m.group(1)
                if target != mod:
                    edges[mod].add(target)
                    where[(mod, target)].add(rel)
            # `use crate::{a, b::c}` groups
            for m in re.finditer(r"\bcrate::\{([^}]*)\}", code):
                for part in m.group(1).split(","):
                    target = part.strip().split("::")[0]
                    if target and target != mod and re.match(r"^\w+$", target):
                        edges[mod].add(target)
                        where[(mod, target)].add(rel)
            for name, line, length in long_functions(code, args.limit):
                longs.append((length, rel, line, name))

    print("## lines per top-level module of src/")
    total = 0
    for mod in sorted(lines_per, key=lambda m: -lines_per[m]):
        print(f"{lines_per[mod]:7d}  {mod}")
        total += lines_per[mod]
    print(f"{total:7d}  total")

    print(f"\n## functions over {args.limit} lines: {len(longs)}")
    for length, rel, line, name in sorted(longs, reverse=True):
        print(f"{length:5d}  {rel}:{line}  {name}")

    if args.edges:
        print("\n## edges (module -> module: files)")
        for a in sorted(edges):
            for b in sorted(edges[a]):
                print(f"{a} -> {b}: {', '.join(sorted(where[(a, b)]))}")

    print("\n## import cycles")
    mutual = sorted((a, b) for a in edges for b in edges[a] if a < b and a in edges.get(b, ()))
    for a, b in mutual:
        print(f"{a} <-> {b}   ({', '.join(sorted(where[(a, b)]))} | {', '.join(sorted(where[(b, a)]))})")
    comps = cycles(edges)
    for c in comps:
        print("cycle among: " + ", ".join(c))
    if not comps:
        print("none")


if __name__ == "__main__":
    main()
