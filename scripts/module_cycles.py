#!/usr/bin/env python3
"""Finds import cycles between the modules of a Rust crate: no module may use one that uses
it. A module's uses are the `crate::a::b` paths in its file (in `use` items and in code);
a use of an ancestor (`super::`) or of a descendant is a module's own family and allowed.
Every other use A -> B is lifted to the two children of their nearest common ancestor that
contain A and B, and a cycle among such siblings is reported with the uses that make it.

    python3 scripts/module_cycles.py [SRC ...]     (default: src, cli/src)

Exit status 1 when a cycle is found. `#[cfg(test)]` modules count too: a test module that
closes a cycle is still a cycle of the build that runs the tests.
"""
import re
import sys
from pathlib import Path

USE_RE = re.compile(r"\bcrate((?:::[A-Za-z_][A-Za-z0-9_]*)+)")
SUPER_RE = re.compile(r"\b((?:super::)+)([a-z_][a-z0-9_]*(?:::[a-z_][a-z0-9_]*)*)")
USE_GROUP_RE = re.compile(r"\buse\s+crate::\{([^;]*)\};", re.S)
MOD_RE = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([a-z_][a-z0-9_]*)\s*;", re.M)


def modules(src: Path):
    """Maps every module path (tuple) to its file, following `mod x;` declarations."""
    roots = [f for f in ("lib.rs", "main.rs") if (src / f).exists()]
    found = {}

    def visit(path, file, folder):
        found[path] = file
        text = strip_comments(file.read_text())
        for name in MOD_RE.findall(text):
            for cand in (folder / f"{name}.rs", folder / name / "mod.rs"):
                if cand.exists():
                    sub = cand.parent if cand.name == "mod.rs" else folder / name
                    visit(path + (name,), cand, sub)
                    break

    for r in roots:
        visit((), src / r, src)
    return found


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def uses(text, mod):
    """Every `crate::...` path the text names (and `super::` paths, made absolute), grouped
    imports expanded one level."""
    text = strip_comments(text)
    out = [tuple(m.group(1).split("::")[1:]) for m in USE_RE.finditer(text)]
    for m in SUPER_RE.finditer(text):
        up = m.group(1).count("super")
        if up <= len(mod):
            out.append(mod[: len(mod) - up] + tuple(m.group(2).split("::")))
    for group in USE_GROUP_RE.findall(text):
        for item in re.split(r",(?![^{]*})", group):
            item = item.strip()
            if item:
                head = re.split(r"::|\s", item)[0]
                out.append((head,) + tuple(x for x in re.findall(r"[a-z_][a-z0-9_]*", item.split("{")[0])[1:]))
    return out


def resolve(names, known):
    """The longest module path that `names` starts with."""
    best = ()
    for k in range(1, len(names) + 1):
        if tuple(names[:k]) in known:
            best = tuple(names[:k])
    return best


def check(src: Path):
    known = modules(src)
    edges = {}
    for mod, file in known.items():
        for names in uses(file.read_text(), mod):
            target = resolve(names, known)
            if not target or target == mod:
                continue
            # Family: ancestors and descendants.
            if mod[: len(target)] == target or target[: len(mod)] == mod:
                continue
            k = 0
            while k < min(len(mod), len(target)) and mod[k] == target[k]:
                k += 1
            a, b = mod[: k + 1], target[: k + 1]
            edges.setdefault(a, {}).setdefault(b, set()).add((mod, target))
    cycles = []
    for comp in scc(edges):
        if len(comp) > 1:
            cycles.append(comp)
    for comp in cycles:
        names = sorted("::".join(c) or "crate" for c in comp)
        print(f"{src}: cycle among {', '.join(names)}")
        for a in comp:
            for b, why in sorted(edges.get(a, {}).items()):
                if b in comp:
                    for m, t in sorted(why):
                        print(f"    {'::'.join(m)} uses {'::'.join(t)}")
    return len(cycles), len(known), sum(len(v) for v in edges.values())


def scc(edges):
    """Tarjan's strongly connected components of the graph {a: {b: ...}}."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]
    nodes = set(edges) | {b for v in edges.values() for b in v}

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            strong(v)
    return out


def main():
    roots = [Path(a) for a in sys.argv[1:]] or [p for p in (Path("src"), Path("cli/src")) if p.exists()]
    total = 0
    for src in roots:
        n, mods, deps = check(src)
        print(f"{src}: {mods} modules, {deps} module-to-module uses, {n} cycles")
        total += n
    sys.exit(1 if total else 0)


if __name__ == "__main__":
    main()
