#!/usr/bin/env python3
"""A vectorised numpy f64 version of the bench workload (exact bounds, per-candidate T_min,
T_max, least accel_max over a 64^3 grid), for a ratio against `wsmap bench` measured on the
same machine in one session. Not part of the test suite; needs numpy.

    python3 benches/numpy_reference.py [--grid 64] [--candidates 64]
"""
import argparse
import time

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("--grid", type=int, default=64)
ap.add_argument("--candidates", type=int, default=64)
a = ap.parse_args()

R, m, S, g, acc, fmin = 0.3, 0.6, 0.4, 9.81, 5 * 9.81, 10.0
k0, ls0 = 1300.0, 0.6
side = int(np.ceil(np.sqrt(a.candidates)))
cands = [(k0 * (0.5 + (i % side) / side), ls0 * (0.8 + 0.4 * (i // side) / side)) for i in range(a.candidates)]
pmin, pmax = 0.5 * ls0 + S, ls0 + S
s = pmax * np.sin(np.pi / 4)
n = a.grid
x, y, z = np.meshgrid(np.linspace(-s, s, n), np.linspace(-s, s, n), np.linspace(pmin * np.cos(np.pi / 4), pmax, n), indexing="ij")
p = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)

t0 = time.perf_counter()
c = np.array([[R * np.cos(t), R * np.sin(t), 0.0] for t in (0.0, -2 * np.pi / 3, 2 * np.pi / 3)])
rho = c[None, :, :] - p[:, None, :]                     # (N, 3, 3): group i vector
ln = np.linalg.norm(rho, axis=2)                         # (N, 3)
leg = np.linalg.norm(p, axis=1)
cr = np.stack([np.cross(rho[:, 1], rho[:, 2]), np.cross(rho[:, 2], rho[:, 0]), np.cross(rho[:, 0], rho[:, 1])], axis=1)
det = np.einsum("ij,ij->i", rho[:, 0], cr[:, 0])
w = cr * (ln / det[:, None])[:, :, None]                 # rows of U^-1
share = ln / (3 * leg[:, None])
weight = m * g * w[:, :, 2]
wn = np.linalg.norm(w, axis=2)
swing = p[:, 2] / leg >= np.cos(np.pi / 4)
t_terms = time.perf_counter() - t0

t1 = time.perf_counter()
out = []
for k, ls in cands:
    fk = k * (ls + S - leg)
    t0r = fk[:, None] * share - weight
    lo = t0r - m * acc * wn
    hi = t0r + m * acc * wn
    amax = ((t0r - fmin) / (m * wn)).min(axis=1)
    tmin, tmax = lo.min(axis=1), hi.max(axis=1)
    out.append((tmin.min(), tmin.argmin(), tmax.max(), tmax.argmax(), amax.min(), amax.argmin()))
t_pairs = time.perf_counter() - t1
pairs = len(cands) * len(p)
print(f"numpy f64: {len(cands)} candidates x {len(p)} positions: terms {t_terms:.3f} s, pairs {t_pairs:.3f} s, "
      f"{pairs / (t_terms + t_pairs):.3e} candidate*positions/s (total), {pairs / t_pairs:.3e} (pairs only)")
