#!/usr/bin/env python3
"""The exact feasibility test of a general cable robot (hyperplane shifting, docs/MODEL.md §10)
vectorised in numpy f64 over the poses, for the ratio against `wsmap bench` (its "general
robot" lines) measured in one session: the same two robots (the 4-cable camera and the 8-cable
cube, 1 kg, f in [10, 150] N) at the same number of poses (64³ = 262 144). Not a test; needs
numpy.

    python3 benches/numpy_cables.py [--grid 64]
"""
import argparse
import itertools
import time

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("--grid", type=int, default=64)
a = ap.parse_args()
n = a.grid
m, g, fmin, fmax = 1.0, 9.81, 10.0, 150.0
s = np.linspace(-0.7, 0.7, n)
z = np.linspace(0.6, 1.3, n)
Z, Y, X = np.meshgrid(z, s, s, indexing="ij")
p = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
c = np.zeros_like(p)
c[:, 2] = -m * g  # the rest wrench without a leg: -m g (z down)

robots = {
    4: [(2, 1.5, 0), (-2, 1.5, 0), (-2, -1.5, 0), (2, -1.5, 0)],
    8: [(x, y, zz) for zz in (0, 2) for (x, y) in ((1, 1), (-1, 1), (-1, -1), (1, -1))],
}
for k, anchors in robots.items():
    t = time.perf_counter()
    A = np.array(anchors, float)
    d = A[None, :, :] - p[:, None, :]
    u = d / np.linalg.norm(d, axis=2, keepdims=True)  # (N, k, 3)
    best = np.full(len(p), np.inf)
    for i, j in itertools.combinations(range(k), 2):
        x = np.cross(u[:, i], u[:, j])
        ln = np.linalg.norm(x, axis=1)
        ok = ln >= 1e-9
        nu0 = x / np.where(ok, ln, 1.0)[:, None]
        for nu in (nu0, -nu0):
            dots = np.einsum("nc,nkc->nk", nu, u)
            dots[:, [i, j]] = 0.0
            dots[np.abs(dots) <= 1e-12] = 0.0
            h = np.where(dots > 0, fmax * dots, fmin * dots).sum(axis=1)
            acc = (h - np.einsum("nc,nc->n", nu, c)) / m
            best = np.where(ok & (acc < best), acc, best)
    dt = time.perf_counter() - t
    print(f"numpy f64, {k} cables: {len(p)} poses in {dt:.3f} s = {len(p) / dt:.3e} poses/s")
