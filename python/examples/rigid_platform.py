"""Notebook-style example: a 6-DOF cable robot (IPAnema 1 from the CASPR toolbox, eight cables
holding a rigid platform): its capability at a few poses, the constant- and total-orientation
workspaces on a small grid, and a turning trajectory's tensions by Newton–Euler.

    pip install ./python
    python python/examples/rigid_platform.py
"""

import pathlib

import numpy as np

import wsmap

root = pathlib.Path(__file__).resolve().parents[2]
ipanema = root / "examples" / "ipanema1.toml"

# Capability at three poses: level, pitched by 10°, and yawed by 20° (roll, pitch, yaw, degrees).
points = np.array([[0.0, 0.0, -1.5], [0.3, 0.0, -1.5], [0.0, 0.4, -1.2]])   # m, z down
rpy = np.array([[0.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 20.0]])
r = wsmap.evaluate(points, config=ipanema, orientation=rpy)
facets = np.column_stack([r[f"facet_{i}"] for i in range(1, 6)])
for p, o, a, facet in zip(points, rpy, r["accel_max"], facets):
    print(f"at {p}, rpy {o}: accel_max {a:6.2f} m/s², limiting facet cables {facet.tolist()}")

# The constant-orientation workspace at the reference orientation and the total-orientation
# workspace over every tilt up to 5° (17 orientations): feasible where all of them are.
box = (-1.5, 1.5, -1.0, 1.0, -2.5, -0.5)
level = wsmap.map(config=ipanema, grid=16, box=box, backend="cpu")
tilted = wsmap.map(config=ipanema, grid=16, box=box, backend="cpu", tilt=5)
print("feasible volume: level %.3f m³, every tilt up to 5°: %.3f m³"
      % (level["volumes"]["feasible"], tilted["volumes"]["feasible"]))

# A turning path: samples t, x, y, z, roll, pitch, yaw (s, m, degrees); the least-norm tensions
# in [f_min, f_max] that make the platform's Newton–Euler wrench, and the forward check.
t = np.linspace(0.0, 2.0, 201)
path = np.column_stack([t, 0.2 * np.sin(np.pi * t), 0 * t, -1.5 + 0 * t,
                        0 * t, 0 * t, 10 * np.sin(np.pi * t / 2)])
tr = wsmap.trajectory(path=path, config=ipanema, dt=0.01, fd_dt=1e-3)
# (Sampled paths are differentiated numerically, so the forward check drifts by a little.)
print("tensions along the path: %.1f .. %.1f N; largest forward-check angle error %.2e°"
      % (tr["tensions"].min(), tr["tensions"].max(), np.nanmax(tr["fd_angle_error"])))
