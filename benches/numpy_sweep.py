#!/usr/bin/env python3
"""The sweep a designer would write in numpy: the three-group robot's (k, L_s) candidates over
the paper's inscribed task (eq. 11, its grid plus rim and axis points, as wsmap's task), exact
tension bounds, per candidate T_min, T_max, the least accel_max and the counts of reachable and
feasible task points; vectorised over the task points and the k values of one L_s at a time
(numpy f64). For a ratio against `wsmap sweep` measured in the same run (benches/sweep.sh),
and, with --csv, the rows to compare against wsmap's sweep.csv. Not part of the test suite.

    python3 benches/numpy_sweep.py [--grid 41] [--k-num 64] [--ls-num 64] [--csv rows.csv]
        [--base-radius 0.26,0.31 --mass 0.4,0.8 --accel-g 3,5]

With --base-radius, --mass or --accel-g lists it is the designer's loop over geometries
(base radius outermost, then mass, then the acceleration, as wsmap's axes), the rows prefixed
by the varied values (benches/space.sh).
"""
import argparse
import time

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("--grid", type=int, default=41)
ap.add_argument("--k-num", type=int, default=64)
ap.add_argument("--ls-num", type=int, default=64)
ap.add_argument("--csv")
ap.add_argument("--base-radius", default="0.3")
ap.add_argument("--mass", default="0.6")
ap.add_argument("--accel-g", default="5")
a = ap.parse_args()
floats = lambda t: [float(v) for v in t.split(",")]
axes = [("base_radius", floats(a.base_radius)), ("mass", floats(a.mass)),
        ("accel", [n * 9.81 for n in floats(a.accel_g)])]
varied = [name for name, v in axes if len(v) > 1]

# The seed robot (docs/MODEL.md): winch circle R, S, m, g, a = 5g, f_min, swing limit 45°, L_s/2 stroke.
S, g, fmin = 0.4, 9.81, 10.0
swing_cos = np.cos(np.radians(45.0))
ks = np.linspace(200.0, 6000.0, a.k_num)
lss = np.linspace(0.3, 1.5, a.ls_num)


def task_points(ls, n):
    """The inscribed cylinder's grid points inside it, the rim and (even n) the axis."""
    pmin, pmax = 0.5 * ls + S, ls + S
    h = (-pmin + np.sqrt(5 * pmax**2 - 4 * pmin**2)) / 5
    rad, top = 2 * h, pmin
    u = np.linspace(-rad, rad, n)
    # wsmap's y values are their own mirror image: the lower half's, negated, 0 in the middle.
    uy = np.where(np.arange(n) < (n - 1) / 2, u, -u[::-1])
    uy[np.arange(n) == (n - 1) / 2] = 0.0
    zs = np.linspace(top, top + h, n)
    x, y = np.meshgrid(u, uy, indexing="xy")
    inside = x**2 + y**2 <= rad**2 * (1 + 1e-6)          # wsmap's CYLINDER_TOL
    n_rim = 4 * (n - 1)
    th = 2 * np.pi * np.arange(n_rim) / n_rim
    rim = np.stack([rad * np.cos(th), rad * np.sin(th)], axis=1)
    rim[[0, n_rim // 2], 1] = 0.0                         # and so is the rim (θ ≤ π mirrored)
    rim[n_rim // 2 + 1:] = rim[n_rim // 2 - 1:0:-1] * [1.0, -1.0]
    near = lambda v: np.abs(np.round((v + rad) / (u[1] - u[0])) * (u[1] - u[0]) - rad - v)
    off = np.hypot(near(rim[:, 0]), near(rim[:, 1])) > 1e-12 * rad
    ring = [rim[off]] + ([np.zeros((1, 2))] if n % 2 == 0 else [])
    level = np.concatenate([np.stack([x[inside], y[inside]], axis=1)] + ring)
    pts = np.concatenate([np.column_stack([level, np.full(len(level), z)]) for z in zs])
    return pts, h, pmin, pmax


def sweep(R, m, acc, prefix):
    winch = np.array([[R * np.cos(t), R * np.sin(t), 0.0] for t in (0.0, -2 * np.pi / 3, 2 * np.pi / 3)])
    for ls in lss:
        p, h, pmin, pmax = task_points(ls, a.grid)
        rho = winch[None, :, :] - p[:, None, :]                  # group vectors, (N, 3, 3)
        ln = np.linalg.norm(rho, axis=2)
        leg = np.linalg.norm(p, axis=1)
        cr = np.stack([np.cross(rho[:, 1], rho[:, 2]), np.cross(rho[:, 2], rho[:, 0]),
                       np.cross(rho[:, 0], rho[:, 1])], axis=1)
        det = np.einsum("ij,ij->i", rho[:, 0], cr[:, 0])
        w = cr * (ln / det[:, None])[:, :, None]                 # rows of U^-1
        share = ln / (3 * leg[:, None])
        weight = m * g * w[:, :, 2]
        wn = np.linalg.norm(w, axis=2)
        tol = 1e-6                                               # wsmap's LIMIT_TOL
        geom = (leg >= pmin * (1 - tol)) & (leg <= pmax * (1 + tol)) & (p[:, 2] / leg >= swing_cos - tol)
        ext = np.where(leg >= (ls + S) * (1 - 1e-12), 0.0, ls + S - leg)
        fk = ks[:, None] * ext[None, :]                          # (K, N)
        # One group at a time, in place: (K, N) arrays, never (K, N, 3).
        tmin = np.full(fk.shape, np.inf)
        tmax = np.full(fk.shape, -np.inf)
        amax = np.full(fk.shape, np.inf)
        rest_min = np.full(fk.shape, np.inf)
        for i in range(3):
            rest = fk * share[:, i] - weight[:, i]
            np.minimum(rest_min, rest, out=rest_min)
            np.minimum(tmin, rest - m * acc * wn[:, i], out=tmin)
            np.maximum(tmax, rest + m * acc * wn[:, i], out=tmax)
            np.minimum(amax, (rest - fmin) / (m * wn[:, i]), out=amax)
        reach = geom[None] & (rest_min > 0)
        feas = reach & (tmin >= fmin)
        t_min, t_max, a_min = tmin.min(axis=1), tmax.max(axis=1), amax.min(axis=1)
        n_reach, n_feas = reach.sum(axis=1), feas.sum(axis=1)
        for j, k in enumerate(ks):
            rows.append(prefix + (k, ls, h, t_min[j], t_max[j], a_min[j], int(n_reach[j]), int(n_feas[j]), len(p)))


t0 = time.perf_counter()
rows = []
for R in axes[0][1]:
    for m in axes[1][1]:
        for acc in axes[2][1]:
            values = dict(base_radius=R, mass=m, accel=acc)
            sweep(R, m, acc, tuple(values[name] for name in varied))
seconds = time.perf_counter() - t0
print(f"numpy f64 sweep: {a.k_num} k x {a.ls_num} L_s, inscribed task at grid {a.grid} "
      f"({rows[-1][-1]} points at the last L_s): {seconds:.3f} s")
if a.csv:
    with open(a.csv, "w") as f:
        f.write("".join(n + "," for n in varied) + "k,ls,task_height,t_min,t_max,accel_min,n_reachable,n_feasible,n_points\n")
        for row in rows:
            f.write(",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in row) + "\n")
