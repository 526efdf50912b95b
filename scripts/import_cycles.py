#!/usr/bin/env python3
"""Import circles between the modules of a Rust crate: exits 1 and names them if any.

A module (a file, `mod.rs` standing for its directory) depends on another when it names it in a
`crate::`, `super::` or `self::` path outside comments and its test module; a child naming its
parent is nesting, not a dependency. A circle is a strongly connected set of two or more
modules (Tarjan). Issue 28's rule: a shared type lives in a leaf, not in a file with behaviour.

Usage: python3 scripts/import_cycles.py analysis/src sweeps/src src
"""
import os
import re
import sys


def modules(root):
    files = {}
    for d, _, names in os.walk(root):
        for f in names:
            if f.endswith(".rs"):
                parts = os.path.relpath(os.path.join(d, f), root)[:-3].split(os.sep)
                if parts[-1] in ("mod", "lib", "main"):
                    parts = parts[:-1]
                files["::".join(parts)] = os.path.join(d, f)
    return files


def resolve(files, current, path):
    segs = path.split("::")
    if segs[0] == "crate":
        base, segs = [], segs[1:]
    elif segs[0] == "super":
        base, segs = current.split("::")[:-1] if current else [], segs[1:]
        while segs and segs[0] == "super":
            base, segs = base[:-1], segs[1:]
    elif segs[0] == "self":
        base, segs = current.split("::") if current else [], segs[1:]
    else:
        return None
    for i in range(len(segs), -1, -1):
        m = "::".join(base + segs[:i])
        if m in files:
            return m
    return None


def circles(root):
    files = modules(root)
    edges = {m: set() for m in files}
    for m, p in files.items():
        src = open(p, encoding="utf-8").read()
        src = re.sub(r"#\[cfg\(test\)\]\s*mod tests\s*\{.*", "", src, flags=re.S)
        src = re.sub(r"//[^\n]*", "", src)
        for use in re.findall(r"\b((?:crate|super|self)(?:::\w+)+)", src):
            t = resolve(files, m, use)
            if t and t != m and not m.startswith(t + "::"):
                edges[m].add(t)
    index, low, stack, on, found = {}, {}, [], set(), []
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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
                found.append(sorted(comp))

    for v in sorted(files):
        if v not in index:
            visit(v)
    return found


bad = False
for root in sys.argv[1:]:
    for c in circles(root):
        print(f"{root}: import circle {' <-> '.join(c)}")
        bad = True
sys.exit(1 if bad else 0)
