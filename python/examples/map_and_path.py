"""Notebook-style example: map one design on a coarse grid (unreachable positions masked), and
run a trajectory given as an array of waypoints.

    pip install ./python
    python python/examples/map_and_path.py
"""

import numpy as np

import wsmap

m = wsmap.map(k=1300, ls=0.6, grid=24, masked=True, backend="cpu")
print(f"reachable {m['volumes']['reachable'] * 1e3:.2f} L, feasible {m['volumes']['feasible'] * 1e3:.2f} L")
print(f"accel_max over the reachable grid: {m['accel_max'].min():.2f} … {m['accel_max'].max():.2f} m/s²")

# Waypoints x, y, z (m) joined by quintic segments, 4 s in all.
way = np.array([[0.0, 0.0, 0.80], [0.08, 0.0, 0.82], [0.08, 0.08, 0.85], [0.0, 0.0, 0.80]])
t = wsmap.trajectory(path=way, duration=4.0)
print(f"{len(t['t'])} samples; group tensions {t['tensions'].min():.2f} … {t['tensions'].max():.2f} N;"
      f" within the workspace all along: {bool(t['in_workspace'].all())}")
