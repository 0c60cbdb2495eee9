"""wsmap from Python: workspace maps and spring design for the 3-DOF translational
cable-driven parallel robot of ZHU et al. 2021, over the same Rust core and backends as the
``wsmap`` command line (f64 CPU reference, WGSL/wgpu GPU kernels).

Numbers in, numpy arrays out, SI units (m, s, kg, N, N/m, m/s²), z axis pointing down.
Mechanism parameters are keyword arguments with the config file's names (``mass=0.8``,
``base_radius=``, ``platform_radius=``, ``rod_length=``, ``gravity=``, ``swing_limit_deg=``,
``compression_limit=``), as the CLI's ``--mass`` … flags.

Defaults and validation are the CLI's: an argument left ``None`` takes the value of ``config``
(a TOML path or a dict with the config file's keys), else the CLI's default, exactly as an
absent flag; a bad input raises ``ValueError`` with the CLI's one-line message, naming the
Python argument (``grid=1: need at least 2 points per axis``).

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

import re as _re

# The CLI's flags as the Python arguments that carry them, for the messages.
_ARGS = {"k": "k", "ls": "ls", "grid": "grid", "task": "task", "path": "path", "dirs": "directions",
         "box": "box", "fmin": "fmin", "fmax": "fmax", "accel": "accel", "min-height": "min_height",
         "duration": "duration", "vmax": "vmax", "amax": "amax", "dt": "dt", "fd-dt": "fd_dt",
         "leg-mass": "leg_mass", "config": "config", "backend": "backend",
         "orientation": "orientation", "orientations": "orientations", "tilt": "tilt"}
_FLAG = _re.compile(r"--([a-z][a-z-]*)(?: (`[^`]*`|[^\s:,;]+))?")


def _named(message):
    """A CLI message with its flags written as the Python arguments (`--grid 1` → `grid=1`)."""
    def one(m):
        name = _ARGS.get(m.group(1))
        if name is None:
            return m.group(0)
        return f"{name}={m.group(2)}" if m.group(2) else name
    return _FLAG.sub(one, message)


def _call(f, *args):
    """A native call whose ValueError speaks of the Python arguments."""
    try:
        return f(*args)
    except ValueError as e:
        raise ValueError(_named(str(e))) from None


def _count(v, name, why):
    """A whole number ≥ 0 for the native call (None stays None); ValueError naming the argument
    for what no conversion may take (a negative count would raise OverflowError there). `why`:
    the CLI's words for a count that is too small; the native call checks the rest."""
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, _np.integer)):
        raise ValueError(f"{name}={v!r}: must be a whole number")
    if v < 0:
        raise ValueError(f"{name}={v}: {why}")
    return int(v)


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


def _designs(v, name, n):
    """k or ls for `evaluate`: None, a number, or an array broadcastable to the N points."""
    if v is None:
        return None
    a = _np.asarray(v, dtype=_np.float64)
    try:
        return _np.broadcast_to(a, (n,))
    except ValueError:
        raise ValueError(f"{name}: expected a number or an array of one value per point "
                         f"({n}), got shape {a.shape}") from None


def _float(v, name):
    if v is None:
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ValueError(f"invalid {name}: {v!r} (must be a number)") from None


def _orientations(orientation, n):
    """`orientation` for the native call: None, or an (n, 3) float64 array of roll, pitch, yaw
    (degrees) from one triple (every point) or one row per point."""
    if orientation is None:
        return None
    o = _np.asarray(orientation, dtype=_np.float64)
    if o.shape == (3,):
        o = _np.tile(o, (n, 1))
    if o.ndim != 2 or o.shape != (n, 3):
        raise ValueError(f"orientation: expected roll, pitch, yaw (degrees) or an ({n}, 3) array, "
                         f"one row per point; got shape {o.shape}")
    return _np.ascontiguousarray(o)


def evaluate(points, k=None, ls=None, accel=None, fmin=None, fmax=None, directions=None, config=None,
             backend="cpu", orientation=None, **mechanism):
    """Tensions, acceleration capability and flags at positions, as ``wsmap eval``.

    points: (N, 3) array of platform positions, m (finite). k: spring stiffness, N/m; ls: free
    length, m (the config's design, else 1300 N/m and 0.6 m; a robot without a leg needs
    neither); either may be an array of N values, one design per point. accel: required acceleration magnitude, m/s² or a string such as "5g". fmin, fmax:
    group tension limits, N. directions: None (exact bounds), an int (that many Fibonacci
    directions) or an (M, 3) array. backend: "auto", "gpu" or "cpu".

    Returns a dict of 1-D arrays keyed by the eval CSV's columns: leg_length, spring_force,
    rho1..rho3, t1_min..t3_min, t1_max..t3_max, t_min, t_max, accel_max (float64), reachable,
    feasible (bool). For a general cable robot (a config with ``[[mechanism.cable]]`` anchors,
    docs/MODEL.md §10): accel_max (exact, hyperplane shifting), reachable, feasible and
    facet_i, facet_j (the 1-based cables of the limiting facet, 0 where none).

    For a rigid platform (cables with ``attach`` points, 6-DOF, docs/MODEL.md §11):
    orientation is roll, pitch, yaw in degrees (R = Rz(yaw)·Ry(pitch)·Rx(roll)) for every
    point, or an (N, 3) array of one per point (default level); the result has accel_max,
    reachable, feasible, facet_1 … facet_5 (the limiting facet's 1-based cables, 0 where
    none), clearance (the least distance between two cable segments, m; NaN where there is
    none) and, for six cables, their unique tensions at rest t1 … t6.
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    pts = _np.ascontiguousarray(points, dtype=_np.float64)
    if pts.ndim != 2:
        raise ValueError(f"points: expected an (N, 3) array, got {pts.ndim} dimension(s)")
    orient = _orientations(orientation, len(pts))
    rest = (_accel(accel), _float(fmin, "fmin"), _float(fmax, "fmax"), n, d, cp, cd, mechanism, backend)
    if _np.ndim(k) == 0 and _np.ndim(ls) == 0:
        return _call(_native.evaluate, pts, _float(k, "k"), _float(ls, "ls"), *rest, orient)
    # One design per point: k and ls broadcast against the points, each design evaluated once.
    ks, lss = _designs(k, "k", len(pts)), _designs(ls, "ls", len(pts))
    pairs = _np.column_stack([ks if ks is not None else _np.zeros(len(pts)),
                              lss if lss is not None else _np.zeros(len(pts))])
    designs, which = _np.unique(pairs, axis=0, return_inverse=True)
    out = None
    for j, (kj, lj) in enumerate(designs):
        at = _np.flatnonzero(which.ravel() == j)
        r = _call(_native.evaluate, pts[at], None if ks is None else float(kj),
                  None if lss is None else float(lj), *rest,
                  None if orient is None else _np.ascontiguousarray(orient[at]))
        if out is None:
            out = {c: _np.empty(len(pts), dtype=v.dtype) for c, v in r.items()}
        for c, v in r.items():
            out[c][at] = v
    return out


def sweep(k=None, ls=None, task=None, grid=None, accel=None, fmin=None, fmax=None, directions=None,
          config=None, backend="auto", min_height=None, **mechanism):
    """Every (k, L_s) candidate over a task workspace, as ``wsmap sweep``.

    k, ls: 1-D arrays of values; the candidates are their product (L_s outer, k inner, the
    order of sweep.csv); None: the config's ``[sweep]`` values, else 200..=6000 N/m (96) and
    0.3..=1.5 m (64). task: "inscribed", "inscribed:h=H", "cylinder:r=R,top=T,bottom=B",
    "path:paper" or "points:FILE" (default inscribed). grid: task grid points per axis
    (default 24). min_height: least task height of the design rule, m (default 0.25).

    Returns a dict with the sweep.csv columns as arrays (k, ls, task_height, t_min, t_max,
    accel_min, task_reachable, feasible, n_points, n_reachable, n_feasible and the positions
    t_min_x … accel_min_z), plus "optimum": the design rule's optimum as a dict of those
    columns, or None when no candidate is feasible; "optimum_exact": the rule's optimum with k
    continuous (summary.json's, a dict: k, ls, t_min, t_max, task_height, k_max, k_attained,
    inside_requested_k_range, binding) or None; "pareto_front": the feasible candidates not
    dominated in (least T_max, largest task height), a list of dicts like "optimum";
    "no_feasible_design": why no candidate meets the rule (counts per failed requirement and
    the reason at the candidate with the largest T_min), None when one does; and
    "design_curve": the exact design curve
    (design_curve.csv's columns as arrays — ls, k_min, k_max, t_min, t_max, task_height,
    feasible, k_min_attained, n_points, k_min_points and where k_min, k_max and t_max are
    attained, k_min_x … t_max_z — and "reason"; k_max is inf without fmax). The curve's values
    are those of the continuous task cylinder, not only of its sample points.

    Design space: accel, fmin, fmax and any mechanism parameter (base_radius, mass,
    rod_length, gravity, swing_limit_deg, compression_limit, platform_radius; anchor_scale,
    anchor_scale_xy, anchor_scale_z for a config with cable entries) may be an array of values,
    as the CLI's ``--base-radius 0.26,0.31,0.36``: the rows then run over every combination
    (the axes outermost in that fixed order, then L_s, then k), the result has one column per
    varied parameter (its name, values in SI units, accel in m/s²) and "axes" (each varied
    parameter's values), the design curve the same columns, and the optimum, the exact optimum
    ("geometry") and the front are over the whole space.

    For a general cable robot with the leg (a config with ``[[mechanism.cable]]`` anchors and
    ``leg = true``) the columns are those of its sweep.csv (k, ls, task_height, accel_min,
    spring_force_max, n_points, n_reachable, n_feasible, feasible, accel_min_x … _z), the
    optimum is its rule's (least peak spring force), "optimum_exact" its exact one
    (summary.json's: k, ls, spring_force_max, best_capability {k, accel}, task_height, k_max,
    inside_requested_k_range), "no_feasible_design" summary.json's counts (task_not_reachable,
    accel_below_a, height_below_min, …) or None, "pareto_front" None (one objective), and
    "design_curve" has ls, k_min, k_max, spring_force_max, k_best, accel_best, task_height,
    feasible, n_points and "reason".
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    # Arrays of accel, fmin, fmax or a mechanism parameter are axes of the design space,
    # handed over as the CLI's comma lists (floats written to round-trip exactly).
    axes = {}
    def axis(name, v):
        if name.startswith("anchor_scale") and v is not None and _np.ndim(v) == 0:
            v = [v]  # a sweep-only parameter: one value is an axis of one value
        if v is None or isinstance(v, (str, bytes)) or _np.ndim(v) == 0:
            return v
        items = _np.atleast_1d(_np.asarray(v, dtype=object if name == "accel" else _np.float64))
        if items.ndim != 1:
            raise ValueError(f"{name}=: expected a number or a 1-D array of values")
        axes[name] = ",".join(str(x) if isinstance(x, str) else repr(float(x)) for x in items)
        return None
    accel, fmin, fmax = axis("accel", accel), axis("fmin", fmin), axis("fmax", fmax)
    mechanism = {key: axis(key, v) for key, v in mechanism.items()}
    cols, results = _call(_native.sweep, None if k is None else _values(k, "k"),
                          None if ls is None else _values(ls, "ls"),
                          None if task is None else str(task), _count(grid, "grid", "must be between 2 and 512"),
                          _float(min_height, "min_height"), _accel(accel), _float(fmin, "fmin"),
                          _float(fmax, "fmax"), n, d, cp, cd,
                          {key: v for key, v in mechanism.items() if v is not None}, backend, axes)
    cols.update(_json.loads(results))
    return cols


def map(k=None, ls=None, grid=128, accel=None, fmin=None, fmax=None, directions=None, config=None,
        backend="auto", box=None, masked=False, orientation=None, orientations=None, tilt=None,
        **mechanism):
    """One design over the dense 3-D grid of its reachable box, as ``wsmap --k … --ls …``.

    Returns a dict with the fields t_min, t_max, accel_max (float64, NaN at singular
    positions) and reachable, static_feasible, feasible (bool), each of shape (nz, ny, nx) as in
    the .npy files; the axes x, y, z (m); and "volumes" (m³) of the reachable, statically
    feasible and feasible workspaces. box: (x0, x1, y0, y1, z0, z1) m, as ``--box``. masked:
    the float fields as numpy masked arrays, masked where the position is not reachable.

    For a general cable robot (a config with ``[[mechanism.cable]]`` anchors) the fields are
    those of its map: accel_max (exact, hyperplane shifting), reachable and feasible, over the
    anchors' bounding box (the leg's range with a leg) or ``box``; "volumes" has reachable and
    feasible.

    For a rigid platform (6-DOF): orientation=(roll, pitch, yaw) degrees gives the
    constant-orientation workspace (default level), as ``--orientation``; orientations=(M, 3)
    array of roll, pitch, yaw rows, or tilt=DEG (17 orientations up to DEG, the CLI's rule,
    around ``orientation``), the total-orientation workspace: feasible where every orientation
    is, accel_max the least over them, as ``--orientations FILE`` and ``--tilt``.
    """
    n, d = _dirs(directions)
    cp, cd = _config(config)
    if box is not None:
        b = [float(v) for v in box]
        if len(b) != 6:
            raise ValueError(f"box: expected 6 numbers x0, x1, y0, y1, z0, z1 (m), got {len(b)}")
        box = ",".join(repr(v) for v in b)
    if orientation is not None:
        o = [float(v) for v in orientation]
        if len(o) != 3:
            raise ValueError(f"orientation: expected roll, pitch, yaw (degrees), got {len(o)} numbers")
        orientation = ",".join(repr(v) for v in o)
    with _tempfile.TemporaryDirectory() as tmp:
        if orientations is not None:
            a = _np.asarray(orientations, dtype=_np.float64)
            if a.ndim != 2 or a.shape[1] != 3 or len(a) == 0:
                raise ValueError(f"orientations: expected an (M, 3) array of roll, pitch, yaw rows "
                                 f"(degrees), got shape {a.shape}")
            f = _os.path.join(tmp, "orientations.csv")
            _np.savetxt(f, a, delimiter=",", header="roll,pitch,yaw", comments="", fmt="%.17g")
            orientations = f
        m = _call(_native.map, _float(k, "k"), _float(ls, "ls"),
                  _count(grid, "grid", "need at least 2 points per axis"), _accel(accel),
                  _float(fmin, "fmin"), _float(fmax, "fmax"), n, d, cp, cd, mechanism, backend, box,
                  orientation, orientations, _float(tilt, "tilt"))
    if masked:
        for name in ("t_min", "t_max", "accel_max"):
            if name in m:
                m[name] = _np.ma.masked_array(m[name], mask=~m["reachable"])
    return m


def trajectory(path="paper", k=None, ls=None, dt=1e-3, fd_dt=1e-4, leg_mass=0.0, duration=None,
               vmax=None, amax=None, accel=None, fmin=None, fmax=None, config=None, **mechanism):
    """A trajectory's inverse and forward dynamics, as ``wsmap traj``.

    path: "paper" (eq. 44), "door" (Table 2), a CSV file of t,x,y,z samples, "waypoints:FILE.csv",
    or an array: (N, 3) waypoints x, y, z (m, joined by quintic segments as ``waypoints:``),
    (N, 4) samples t, x, y, z (s, m) or, for a rigid platform, (N, 7) samples t, x, y, z,
    roll, pitch, yaw (degrees). Returns a dict of arrays with traj.csv's columns (t, x, y,
    z, vx … fd_error; in_workspace as bool), "tensions": the tensions as one (N, n) array (the
    columns tension1…n), and "jumps": the detected discontinuities, a list of dicts.
    For a general cable robot (a config with ``[[mechanism.cable]]`` anchors) the columns are
    those of its traj.csv: length1…n, length1_rate…n, the least 2-norm tensions tension1…n,
    margin_fmin, margin_fmax, accel_margin, within_bounds and in_workspace (bool), fd_x … fd_error.
    A rigid platform's (6-DOF, Newton–Euler with its inertia) add roll, pitch, yaw, omega_x …
    omega_z, alpha_x … alpha_z, fd_roll … fd_yaw and fd_angle_error.
    """
    cp, cd = _config(config)
    with _tempfile.TemporaryDirectory() as tmp:
        path = _path(path, tmp)
        cols, jumps = _call(_native.trajectory, path, _float(k, "k"), _float(ls, "ls"), _float(dt, "dt"),
                            _float(fd_dt, "fd_dt"), _float(leg_mass, "leg_mass"),
                            _float(duration, "duration"), _float(vmax, "vmax"), _float(amax, "amax"),
                            _accel(accel), _float(fmin, "fmin"), _float(fmax, "fmax"), cp, cd, mechanism)
    cols["jumps"] = _json.loads(jumps)
    names = sorted((c for c in cols if _re.fullmatch(r"tension\d+", c)), key=lambda c: int(c[7:]))
    cols["tensions"] = _np.column_stack([cols[c] for c in names]) if names else None
    return cols


def _path(path, tmp):
    """`path` as ``wsmap traj --path`` takes it: names and files as they are; an (N, 3) array
    of waypoints or an (N, 4) array of samples t, x, y, z written to a CSV file in `tmp`."""
    if isinstance(path, (str, _os.PathLike)):
        return str(path)
    a = _np.asarray(path, dtype=_np.float64)
    if a.ndim != 2 or a.shape[1] not in (3, 4, 7) or len(a) < 2:
        raise ValueError(f"path: expected a name, a file, or an (N, 3), (N, 4) or (N, 7) array "
                         f"with N ≥ 2, got an array of shape {a.shape}")
    if not _np.isfinite(a).all():
        i = int(_np.argwhere(~_np.isfinite(a))[0][0])
        raise ValueError(f"path[{i}]: not a finite number")
    f = _os.path.join(tmp, "path.csv")
    head = {3: "x,y,z", 4: "t,x,y,z", 7: "t,x,y,z,roll,pitch,yaw"}[a.shape[1]]
    _np.savetxt(f, a, delimiter=",", header=head, comments="", fmt="%.17g")
    return f"waypoints:{f}" if a.shape[1] == 3 else f


def devices():
    """The GPU adapters wgpu can see, as dicts (name, backend, device_type, driver, limits)."""
    return _json.loads(_native.devices_json())
