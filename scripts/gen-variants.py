#!/usr/bin/env python3
"""Variants of the demos and scale cases that a user makes in a click or two, for checking
that the solver's speed holds beyond the given files (issue 10): the keys reversed (A ↔ B),
Poisson's ratio 0.45 instead of 0.3, Young's modulus 1e6 instead of 1 (U scales by it,
nothing else may change).

Usage: python3 scripts/gen-variants.py OUT_DIR   (then `morph solve OUT_DIR/NAME.json`)
"""
import copy
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
SOURCES = {
    'vase': 'web/demos/3d/vase.json',
    'heads': 'web/demos/3d/heads.json',
    'gymnast-ab': 'cases/gymnast-ab.json',
    'bar-arch': 'cases/bar-arch.json',
    'swirl64': 'cases/scale/swirl64.json',
}


def variants(problem):
    rev = copy.deepcopy(problem)
    rev['keys'] = list(reversed(rev['keys']))
    yield 'rev', rev
    nu = copy.deepcopy(problem)
    nu['material']['poisson'] = 0.45
    yield 'nu45', nu
    stiff = copy.deepcopy(problem)
    stiff['material']['young'] = 1e6
    yield 'E1e6', stiff


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for name, rel in SOURCES.items():
        with open(os.path.join(ROOT, rel)) as f:
            problem = json.load(f)
        for tag, v in variants(problem):
            path = os.path.join(out, f'{name}-{tag}.json')
            with open(path, 'w') as f:
                json.dump(v, f)
            print(path)


if __name__ == '__main__':
    main()
