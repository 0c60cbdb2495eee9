"""The 6-DOF exact test (docs/MODEL.md §11) as a researcher would write it in numpy, for
`wsmap bench --config FILE`'s ratio: hyperplane shifting in the 6-D wrench space at every point
of a grid³ over the anchors' box (z: the file's, or up to the longest side when flat), the
platform at its reference orientation, every 5-subset's normal by SVD, vectorised over poses.

    python3 benches/numpy_spatial.py examples/ipanema1.toml 24
"""
import itertools
import sys
import time
import tomllib

import numpy as np


def main(path, n):
    cfg = tomllib.load(open(path, "rb"))
    mech, req = cfg["mechanism"], cfg.get("requirements", {})
    a = np.array([c["anchor"] for c in mech["cable"]], float)
    b = np.array([c.get("attach", [0, 0, 0]) for c in mech["cable"]], float)
    m, g = mech.get("mass", 0.6), mech.get("gravity", 9.81)
    com = np.array(mech.get("com", [0, 0, 0]), float)
    fmin, fmax = req.get("fmin", 10.0), req.get("fmax", np.inf)
    lo, hi = a.min(0), a.max(0)
    span = max((hi - lo).max(), 1.0)
    for k in range(3):
        if hi[k] - lo[k] <= 1e-9:
            if k == 2:
                hi[k] = lo[k] + span
            else:
                lo[k], hi[k] = lo[k] - span / 2, hi[k] + span / 2
    axes = [np.linspace(lo[k], hi[k], n) for k in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    p = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    t0 = time.perf_counter()
    L = max(np.linalg.norm(b, axis=1).max(), 1e-9)
    d = a[None] - p[:, None] - b[None]
    u = d / np.linalg.norm(d, axis=2, keepdims=True)
    w = np.concatenate([u, np.cross(b[None], u) / L], 2)  # (P, n, 6)
    f = np.array([0, 0, -m * g])
    c = np.concatenate([f, np.cross(com, f) / L])
    best = np.full(len(p), np.inf)
    for s in itertools.combinations(range(len(a)), 5):
        _, sv, vt = np.linalg.svd(w[:, list(s), :])
        nu = vt[:, -1, :]  # (P, 6)
        ok = sv[:, -1] > 1e-9
        dots = np.einsum("pk,pnk->pn", nu, w)
        others = np.ones(len(a), bool)
        others[list(s)] = False
        for sign in (1.0, -1.0):
            dd = sign * dots[:, others]
            dd = np.where(np.abs(dd) <= 1e-12, 0.0, dd)
            h = np.where(dd > 0, fmax * dd, fmin * dd).sum(1)
            nf = sign * nu[:, :3]
            nm = sign * nu[:, 3:] / L
            lin = np.linalg.norm(nf + np.cross(nm, com), axis=1)
            margin = h - (sign * nu) @ c
            acc = np.where(lin > 1e-9, margin / (m * np.maximum(lin, 1e-300)), np.inf)
            best = np.where(ok, np.minimum(best, acc), best)
    dt = time.perf_counter() - t0
    print(f"numpy: {len(p)} poses, {len(a)} cables: {dt:.3f} s = {len(p) / dt:.3e} poses/s")
    return best


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 24)
