#!/usr/bin/env python3
"""Fail when morph-core's top-level modules depend on each other in a cycle.

A module depends on another when its code (not its comments) names `crate::other`
(also inside `use crate::{…}`). The graph must be acyclic, so every module can be read
and tested after the ones it builds on (the README's architecture picture).
Usage: check_module_graph.py [crates/morph-core/src]
"""
import os
import re
import sys


def top_level_deps(root):
    deps = {}
    for dirpath, _, files in os.walk(root):
        for name in files:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            if not name.endswith(".rs") or rel == "lib.rs" or rel.startswith("bin" + os.sep):
                continue
            module = rel.split(os.sep)[0].removesuffix(".rs")
            with open(path, encoding="utf-8") as f:
                code = "\n".join(re.sub(r"//.*", "", line) for line in f)
            named = set(re.findall(r"\bcrate::(\w+)", code))
            for group in re.findall(r"\bcrate::\{([^}]*)\}", code):
                named |= {item.split("::")[0].strip() for item in group.split(",") if item.strip()}
            deps.setdefault(module, set()).update(named - {module})
    return {m: {d for d in ds if d in deps} for m, ds in deps.items()}


def find_cycle(deps):
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for d in sorted(deps[m]):
            if state.get(d) == "open":
                return stack[stack.index(d):] + [d]
            if d not in state:
                cycle = visit(d)
                if cycle:
                    return cycle
        stack.pop()
        state[m] = "done"
        return None

    for m in sorted(deps):
        if m not in state:
            cycle = visit(m)
            if cycle:
                return cycle
    return None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "crates", "morph-core", "src")
    deps = top_level_deps(root)
    if not deps:
        print(f"no modules found under {root}")
        return 1
    cycle = find_cycle(deps)
    if cycle:
        print("module cycle in morph-core: " + " -> ".join(cycle))
        return 1
    print(f"morph-core: {len(deps)} top-level modules, no dependency cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
