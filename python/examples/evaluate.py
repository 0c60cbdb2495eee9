"""Notebook-style example: tensions and capability at a few platform positions, for the
built-in robot with a heavier platform and for a general cable robot from its file.

    pip install ./python
    python python/examples/evaluate.py
"""

import pathlib

import numpy as np

import wsmap

root = pathlib.Path(__file__).resolve().parents[2]

# The seed robot (three crossing groups and the spring leg), its platform 0.8 kg, 5 g asked.
points = np.array([[0.0, 0.0, 0.8], [0.1, 0.0, 0.85], [0.0, 0.15, 0.9]])   # m, z down
r = wsmap.evaluate(points, k=1300, ls=0.6, mass=0.8)
for p, t_min, t_max, a in zip(points, r["t_min"], r["t_max"], r["accel_max"]):
    print(f"at {p}: T in [{t_min:7.2f}, {t_max:7.2f}] N, capability {a:6.2f} m/s²")

# One design per point: k broadcast against the points.
r = wsmap.evaluate(points, k=[800, 1300, 2000], ls=0.6)
print("accel_max with k = 800, 1300, 2000 N/m:", np.round(r["accel_max"], 2))

# A cable camera (4 cables, no leg): the file's own requirements (0.5 g, f_min = 5 N).
cam = wsmap.evaluate(np.array([[0.0, 0.0, 1.0], [0.5, 0.5, 1.5]]),
                     config=root / "examples" / "cable_camera.toml")
print("camera: accel_max", np.round(cam["accel_max"], 3), "feasible", cam["feasible"])
