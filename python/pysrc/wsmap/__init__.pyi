"""Type stub of wsmap: workspace maps and spring design for the 3-DOF translational
cable-driven parallel robot of ZHU et al. 2021 (SI units, z down). Every function raises
ValueError with the wsmap CLI's one-line message on bad input, naming the Python argument.
An argument left None takes the config's value, else the CLI's default. `**mechanism`: the
config file's mechanism names (mass, base_radius, platform_radius, rod_length, gravity,
swing_limit_deg, compression_limit), as the CLI's flags."""

from os import PathLike
from typing import Any, Literal, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

Backend = Literal["auto", "gpu", "cpu"]
Accel = Union[float, str, None]
"""m/s² or a string such as "5g" (None: the config's value, else 5 g)."""
Directions = Union[None, int, npt.ArrayLike]
"""None: exact bounds over every direction; int: that many Fibonacci directions; (M, 3) array."""
Config = Union[None, str, PathLike, Mapping[str, Any]]
"""A TOML file (see `wsmap config`) or a dict with its keys, e.g. {"mechanism": {"mass": 0.8}}."""

def evaluate(
    points: npt.ArrayLike,
    k: Union[None, float, npt.ArrayLike] = None,
    ls: Union[None, float, npt.ArrayLike] = None,
    accel: Accel = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    directions: Directions = None,
    config: Config = None,
    backend: Backend = "cpu",
    orientation: Optional[npt.ArrayLike] = None,
    **mechanism: Optional[float],
) -> dict[str, np.ndarray]:
    """Tensions, acceleration capability and flags at (N, 3) positions, as `wsmap eval`.

    Keys (1-D arrays, the eval CSV's columns): leg_length, spring_force, rho1..rho3,
    t1_min..t3_min, t1_max..t3_max, t_min, t_max, accel_max (float64), reachable, feasible (bool).
    A rigid platform (6-DOF): orientation = roll, pitch, yaw degrees for every point or an
    (N, 3) array; keys accel_max, reachable, feasible, facet_1..facet_5, clearance (t1..t6 for
    six cables).
    """

def sweep(
    k: Optional[npt.ArrayLike] = None,
    ls: Optional[npt.ArrayLike] = None,
    task: Optional[str] = None,
    grid: Optional[int] = None,
    accel: Accel = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    directions: Directions = None,
    config: Config = None,
    backend: Backend = "auto",
    min_height: Optional[float] = None,
    **mechanism: Optional[float],
) -> dict[str, Any]:
    """Every (k, L_s) candidate (their product, L_s outer) over a task workspace, as `wsmap sweep`.

    Keys: the sweep.csv columns as arrays (k, ls, task_height, t_min, t_max, accel_min,
    task_reachable, feasible, n_points, n_reachable, n_feasible, t_min_x … accel_min_z),
    "optimum": the design rule's optimum (a dict of those columns) or None, "optimum_exact"
    (k continuous, summary.json's), "pareto_front" (list of dicts), "no_feasible_design" (why
    none, or None), and "design_curve":
    the exact design curve, design_curve.csv's columns as arrays plus "reason" (k continuous:
    the optimal k of each L_s is its k_min; over the continuous task cylinder, with
    k_min_points the reduction over its sample points and k_min_x … t_max_z where each bound
    is attained).
    """

def map(
    k: Optional[float] = None,
    ls: Optional[float] = None,
    grid: int = 128,
    accel: Accel = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    directions: Directions = None,
    config: Config = None,
    backend: Backend = "auto",
    box: Optional[Sequence[float]] = None,
    masked: bool = False,
    orientation: Optional[Sequence[float]] = None,
    orientations: Optional[npt.ArrayLike] = None,
    tilt: Optional[float] = None,
    **mechanism: Optional[float],
) -> dict[str, Any]:
    """One design on the dense grid of its reachable box, as `wsmap --k … --ls …`.

    Keys: t_min, t_max, accel_max (float64), reachable, static_feasible, feasible (bool), each of
    shape (nz, ny, nx) as the .npy files; the axes x, y, z (m); "volumes" (m³): reachable,
    static_feasible, feasible. box: (x0, x1, y0, y1, z0, z1) m, as `--box`. For a general cable
    robot's config: accel_max, reachable, feasible, the axes and "volumes" (reachable, feasible).
    A rigid platform (6-DOF): orientation (roll, pitch, yaw degrees; the constant-orientation
    workspace), orientations ((M, 3) rows) or tilt (degrees; 17 orientations): the
    total-orientation workspace, as `--orientation`, `--orientations FILE`, `--tilt`.
    """

def trajectory(
    path: Union[str, PathLike, npt.ArrayLike] = "paper",
    k: Optional[float] = None,
    ls: Optional[float] = None,
    dt: float = 1e-3,
    fd_dt: float = 1e-4,
    leg_mass: float = 0.0,
    duration: Optional[float] = None,
    vmax: Optional[float] = None,
    amax: Optional[float] = None,
    accel: Accel = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    config: Config = None,
    **mechanism: Optional[float],
) -> dict[str, Any]:
    """Inverse and forward dynamics along a path ("paper", "door", FILE.csv, "waypoints:FILE.csv",
    an (N, 3) array of waypoints, an (N, 4) array t, x, y, z or, for a rigid platform, an (N, 7)
    array t, x, y, z, roll, pitch, yaw), as `wsmap traj`. Keys: traj.csv's
    columns as arrays (in_workspace bool), "tensions" ((N, n) array) and "jumps": the detected
    discontinuities (list of dicts)."""

def devices() -> list[dict[str, Any]]:
    """The GPU adapters wgpu can see: name, backend, device_type, driver, shader_f64, limits."""
