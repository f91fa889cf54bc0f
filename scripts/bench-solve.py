#!/usr/bin/env python3
"""Interleaved whole-solve timings of several `morph` binaries (issue 10's benchmarks).

Each round runs every problem with every binary in turn, so that all see the same load;
prints per problem and binary the fastest and median `total_ms` of the report, the Newton
iterations, factorisations and CG iterations over the ladder, the last level's
(iterations, factorisations, CG iterations), the peak memory (`/usr/bin/time -f %M`) and
the final U.

Usage: python3 scripts/bench-solve.py BIN[,BIN...] ROUNDS PROBLEM.json [PROBLEM.json ...]
A BIN may be a wrapper script that adds options (e.g. `--energy symmetric`).
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

bins = sys.argv[1].split(',')
rounds = int(sys.argv[2])
problems = sys.argv[3:]
results = {}
with tempfile.TemporaryDirectory() as tmp:
    for _ in range(rounds):
        for problem in problems:
            for b in bins:
                out = os.path.join(tmp, 'path.json')
                run = subprocess.run(['/usr/bin/time', '-f', '%M', b, 'solve', problem, '-o', out, '--quiet'],
                                     capture_output=True, text=True, check=True)
                peak_kb = int(run.stderr.strip().split('\n')[-1])
                levels = json.load(open(out))['report']['levels']
                report = json.load(open(out))['report']
                r = results.setdefault((problem, b), {
                    'ms': [], 'peak_kb': peak_kb,
                    'its': sum(l['iterations'] for l in levels),
                    'fac': sum(l['factorizations'] for l in levels),
                    'cg': sum(l.get('cg_iterations', 0) for l in levels),
                    'last': (levels[-1]['iterations'], levels[-1]['factorizations'], levels[-1].get('cg_iterations', 0)),
                    'U': levels[-1]['energy'],
                })
                r['ms'].append(report['total_ms'])
                r['peak_kb'] = max(r['peak_kb'], peak_kb)
for problem in problems:
    for b in bins:
        r = results[(problem, b)]
        print(f"{os.path.basename(problem):18s} {os.path.basename(b):14s} min {min(r['ms']):9.1f} "
              f"median {statistics.median(r['ms']):9.1f} ms  its {r['its']:3d} fac {r['fac']:3d} cg {r['cg']:4d} "
              f"last {r['last']} {r['peak_kb'] / 1024:.0f} MB U {r['U']:.15e}")
