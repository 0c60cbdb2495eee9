#!/usr/bin/env python3
"""A vectorised numpy f64 version of the main job's fields — what `wsmap --k 1300 --ls 0.6
--grid N` evaluates on its grid (reachable, statically feasible, feasible, T_min, T_max,
accel_max over the reachable box, exact bounds, 5 g, f_min = 10 N) — saved as .npy, for a
ratio against wsmap measured in one session. Not part of the test suite; needs numpy.

    python3 benches/numpy_map.py [--grid 256] [-o /tmp/numpy_map]
"""
import argparse
import os
import time

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("--grid", type=int, default=256)
ap.add_argument("-o", "--output", default="/tmp/numpy_map")
a = ap.parse_args()
t_start = time.perf_counter()

R, m, S, g, acc, fmin = 0.3, 0.6, 0.4, 9.81, 5 * 9.81, 10.0
k, ls = 1300.0, 0.6
pmin, pmax = 0.5 * ls + S, ls + S
s = pmax * np.sin(np.pi / 4)
n = a.grid
xs, ys, zs = np.linspace(-s, s, n), np.linspace(-s, s, n), np.linspace(pmin * np.cos(np.pi / 4), pmax, n)
Z, Y, X = np.meshgrid(zs, ys, xs, indexing="ij")            # [iz][iy][ix], as wsmap's .npy
p = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
del X, Y, Z

c = np.array([[R * np.cos(t), R * np.sin(t), 0.0] for t in (0.0, -2 * np.pi / 3, 2 * np.pi / 3)])
rho = c[None, :, :] - p[:, None, :]                          # (N, 3, 3)
ln = np.linalg.norm(rho, axis=2)                              # ρ_i
leg = np.linalg.norm(p, axis=1)
cr = np.stack([np.cross(rho[:, 1], rho[:, 2]), np.cross(rho[:, 2], rho[:, 0]), np.cross(rho[:, 0], rho[:, 1])], axis=1)
det = np.einsum("ij,ij->i", rho[:, 0], cr[:, 0])
w = cr * (ln / det[:, None])[:, :, None]                      # rows of U⁻¹
del cr, rho
fk = k * (ls + S - leg)
t0 = fk[:, None] * ln / (3 * leg[:, None]) - m * g * w[:, :, 2]
wn = np.linalg.norm(w, axis=2)
tlo, thi = t0 - m * acc * wn, t0 + m * acc * wn
t_min, t_max = tlo.min(axis=1), thi.max(axis=1)
accel_max = ((t0 - fmin) / (m * wn)).min(axis=1)
ok = (leg >= pmin) & (leg <= pmax) & (p[:, 2] / leg >= np.cos(np.pi / 4)) & (np.abs(det / ln.prod(axis=1)) >= 1e-9)
reachable = ok & (t0.min(axis=1) > 0)
static_feasible = reachable & (t0.min(axis=1) >= fmin)
feasible = reachable & (t_min >= fmin)
t_eval = time.perf_counter() - t_start

os.makedirs(a.output, exist_ok=True)
shape = (n, n, n)
for name, v in [("reachable", reachable), ("static_feasible", static_feasible), ("feasible", feasible)]:
    np.save(os.path.join(a.output, f"{name}.npy"), v.reshape(shape).astype(np.uint8))
for name, v in [("t_min", t_min), ("t_max", t_max), ("accel_max", accel_max)]:
    np.save(os.path.join(a.output, f"{name}.npy"), v.reshape(shape))
for name, v in [("x", xs), ("y", ys), ("z", zs)]:
    np.save(os.path.join(a.output, f"{name}.npy"), v)
total = time.perf_counter() - t_start
print(f"numpy map {n}^3: evaluate {t_eval:.2f} s, total with .npy files {total:.2f} s")
