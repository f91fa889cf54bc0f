#!/usr/bin/env python3
"""A 1000-quad problem for the solver benchmarks (issue 10): the 7 x 1 bar of
cases/bar-arch.json meshed 50 x 20 and bent into the same 180-degree arch of equal
centre-line length (radius 7/pi). Usage: python3 scripts/gen-bar1000.py > bar1000.json"""
import json
import math

NX, NY, L, H = 50, 20, 7.0, 1.0
R = L / math.pi
a, b, quads = [], [], []
for i in range(NX + 1):
    for j in range(NY + 1):
        x, y = L * i / NX, -H / 2 + H * j / NY
        t = math.pi * x / L
        a.append([x, y])
        b.append([R * math.sin(t) - y * math.sin(t), R - R * math.cos(t) + y * math.cos(t)])
for i in range(NX):
    for j in range(NY):
        n = i * (NY + 1) + j
        quads.append([n, n + NY + 1, n + NY + 2, n + 1])
print(json.dumps({"format": "actual-morph/problem", "version": 1, "quads": quads, "keys": [a, b],
                  "material": {"young": 1.0, "poisson": 0.3}, "steps": 64}))
