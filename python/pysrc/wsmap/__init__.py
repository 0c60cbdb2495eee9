"""wsmap from Python: workspace maps and spring design for the 3-DOF translational
cable-driven parallel robot of ZHU et al. 2021, over the same Rust core and backends as the
``wsmap`` command line (f64 CPU reference, WGSL/wgpu GPU kernels).

Numbers in, numpy arrays out, SI units (m, s, kg, N, N/m, m/s²), z axis pointing down.
Defaults and validation are the CLI's; a bad input raises ``ValueError`` with the CLI's one-line
message. Keyword arguments override the values of ``config`` (a TOML path or a dict with the
config file's keys); pass ``accel=None`` or ``fmin=None`` to keep the config's.

>>> import numpy as np, wsmap
>>> r = wsmap.sweep(k=np.linspace(200, 6000, 30), ls=np.linspace(0.3, 1.5, 25),
...                 task="cylinder:r=0.15,top=0.75,bottom=0.85", grid=12)
>>> r["optimum"]["k"], r["optimum"]["ls"]
"""

import json as _json
import os as _os
import tempfile as _tempfile

import numpy as _np

# Mesa's Vulkan drivers complain when XDG_RUNTIME_DIR is unset (as the CLI, set it first).
_os.environ.setdefault("XDG_RUNTIME_DIR", _tempfile.gettempdir())

from . import _native

__version__ = _native.__version__

__all__ = ["evaluate", "sweep", "map", "trajectory", "devices", "__version__"]


def _accel(accel):
    if accel is None or isinstance(accel, str):
        return accel
    if isinstance(accel, bool) or not isinstance(accel, (int, float, _np.floating, _np.integer)):
        raise ValueError(f"invalid value '{accel!r}' for 'accel': write e.g. '5g' or 49.05 (m/s²)")
    return repr(float(accel))


def _dirs(directions):
    """(count, array) for the native call: None → exact bounds."""
    if directions is None:
        return None, None
    if isinstance(directions, bool):
        raise ValueError("directions: None (exact), an int, or an (M, 3) array")
    if isinstance(directions, (int, _np.integer)):
        if directions < 1:
            raise ValueError(f"invalid --dirs `{directions}` (write `exact` or a number of directions ≥ 1)")
        return int(directions), None
    a = _np.ascontiguousarray(directions, dtype=_np.float64)
    if a.ndim != 2:
        raise ValueError(f"directions: expected an (M, 3) array, got {a.ndim} dimension(s)")
    return None, a


def _config(config):
    if config is None:
        return None, None
    if isinstance(config, dict):
        return None, config
    return str(config), None


def _values(v, name):
    a = _np.ascontiguousarray(_np.atleast_1d(_np.asarray(v, dtype=_np.float64)))
    if a.ndim != 1:
        raise ValueError(f"--{name}: expected a 1-D array of values")
    return a


def _float(v, name):
    if v is None:
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ValueError(f"invalid {name}: {v!r} (must be a number)") from None


def evaluate(points, k, ls, accel="5g", fmin=10.0, fmax=None, directions=None, config=None, backend="cpu"):
    """Tensions, acceleration capability and flags at positions, as ``wsmap eval``.

    points: (N, 3) array of platform positions, m. k: spring stiffness, N/m. ls: free length,
    m. accel: required acceleration magnitude, m/s² or a string such as "5g". fmin, fmax:
    group tension limits, N. directions: None (exact bounds), an int (that many Fibonacci
    directions) or an (M, 3) array. backend: "auto", "gpu" or "cpu".

    Returns a dict of 1-D arrays keyed by the eval CSV's columns: leg_length, spring_force,
    rho1..rho3, t1_min..t3_min, t1_max..t3_max, t_min, t_max, accel_max (float64), reachable,
    feasible (bool). For a general cable robot (a config with ``[[mechanism.cable]]`` anchors,
    docs/MODEL.md §10): accel_max (exact, hyperplane shifting), reachable, feasible and
    facet_i, facet_j (the 1-based cables of the limiting facet, 0 where none).
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    pts = _np.ascontiguousarray(points, dtype=_np.float64)
    if pts.ndim != 2:
        raise ValueError(f"points: expected an (N, 3) array, got {pts.ndim} dimension(s)")
    return _native.evaluate(pts, _float(k, "k"), _float(ls, "ls"), _accel(accel), _float(fmin, "fmin"),
                            _float(fmax, "fmax"), n, d, cp, cd, backend)


def sweep(k, ls, task="inscribed", grid=24, accel="5g", fmin=10.0, fmax=None, directions=None,
          config=None, backend="auto", min_height=0.25):
    """Every (k, L_s) candidate over a task workspace, as ``wsmap sweep``.

    k, ls: 1-D arrays of values; the candidates are their product (L_s outer, k inner, the
    order of sweep.csv). task: "inscribed", "inscribed:h=H", "cylinder:r=R,top=T,bottom=B",
    "path:paper" or "points:FILE". grid: task grid points per axis. min_height: least task
    height of the design rule, m.

    Returns a dict with the sweep.csv columns as arrays (k, ls, task_height, t_min, t_max,
    accel_min, task_reachable, feasible, n_points, n_reachable, n_feasible and the positions
    t_min_x … accel_min_z), plus "optimum": the design rule's optimum as a dict of those
    columns, or None when no candidate is feasible, and "design_curve": the exact design curve
    (design_curve.csv's columns as arrays — ls, k_min, k_max, t_min, t_max, task_height,
    feasible, k_min_attained, n_points, k_min_points and where k_min, k_max and t_max are
    attained, k_min_x … t_max_z — and "reason"; k_max is inf without fmax). The curve's values
    are those of the continuous task cylinder, not only of its sample points.

    For a general cable robot with the leg (a config with ``[[mechanism.cable]]`` anchors and
    ``leg = true``) the columns are those of its sweep.csv (k, ls, task_height, accel_min,
    spring_force_max, n_points, n_reachable, n_feasible, feasible, accel_min_x … _z), the
    optimum is its rule's (least peak spring force), and "design_curve" has ls, k_min, k_max,
    spring_force_max, k_best, accel_best, task_height, feasible, n_points and "reason".
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    cols, optimum = _native.sweep(_values(k, "k"), _values(ls, "ls"), str(task), int(grid),
                                  float(min_height), _accel(accel), _float(fmin, "fmin"),
                                  _float(fmax, "fmax"), n, d, cp, cd, backend)
    cols["optimum"] = _json.loads(optimum)
    return cols


def map(k, ls, grid=128, accel="5g", fmin=10.0, fmax=None, directions=None, config=None, backend="auto",
        box=None):
    """One design over the dense 3-D grid of its reachable box, as ``wsmap --k … --ls …``.

    Returns a dict with the fields t_min, t_max, accel_max (float64, NaN at singular
    positions) and reachable, static_feasible, feasible (bool), each of shape (nz, ny, nx) as in
    the .npy files; the axes x, y, z (m); and "volumes" (m³) of the reachable, statically
    feasible and feasible workspaces. box: (x0, x1, y0, y1, z0, z1) m, as ``--box``.

    For a general cable robot (a config with ``[[mechanism.cable]]`` anchors) the fields are
    those of its map: accel_max (exact, hyperplane shifting), reachable and feasible, over the
    anchors' bounding box (the leg's range with a leg) or ``box``; "volumes" has reachable and
    feasible.
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    if box is not None:
        b = [float(v) for v in box]
        if len(b) != 6:
            raise ValueError(f"box: expected 6 numbers x0, x1, y0, y1, z0, z1 (m), got {len(b)}")
        box = ",".join(repr(v) for v in b)
    return _native.map(_float(k, "k"), _float(ls, "ls"), int(grid), _accel(accel), _float(fmin, "fmin"),
                       _float(fmax, "fmax"), n, d, cp, cd, backend, box)


def trajectory(path="paper", k=1300.0, ls=0.6, dt=1e-3, fd_dt=1e-4, leg_mass=0.0, duration=None,
               vmax=None, amax=None, accel="5g", fmin=10.0, fmax=None, config=None):
    """A trajectory's inverse and forward dynamics, as ``wsmap traj``.

    path: "paper" (eq. 44), "door" (Table 2), a CSV file of t,x,y,z samples, or
    "waypoints:FILE.csv". Returns a dict of arrays with traj.csv's columns (t, x, y, z, vx …
    fd_error; in_workspace as bool) and "jumps": the detected discontinuities, a list of dicts.
    For a general cable robot (a config with ``[[mechanism.cable]]`` anchors) the columns are
    those of its traj.csv: length1…n, length1_rate…n, the least 2-norm tensions tension1…n,
    margin_fmin, margin_fmax, accel_margin, within_bounds and in_workspace (bool), fd_x … fd_error.
    """
    cp, cd = _config(config)
    cols, jumps = _native.trajectory(str(path), _float(k, "k"), _float(ls, "ls"), float(dt), float(fd_dt),
                                     float(leg_mass), _float(duration, "duration"), _float(vmax, "vmax"),
                                     _float(amax, "amax"), _accel(accel), _float(fmin, "fmin"),
                                     _float(fmax, "fmax"), cp, cd)
    cols["jumps"] = _json.loads(jumps)
    return cols


def devices():
    """The GPU adapters wgpu can see, as dicts (name, backend, device_type, driver, limits)."""
    return _json.loads(_native.devices_json())
