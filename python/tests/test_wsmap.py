"""The Python package against the CLI: the same numbers to the last digit, the same errors.

Run after `pip install ./python` (see README): `pytest python/tests`. The CLI binary is
$WSMAP_BIN, else target/release/wsmap of this repository (`cargo build --release`).
"""

import csv
import json
import os
import pathlib
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import wsmap

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("WSMAP_BIN", str(ROOT / "target" / "release" / "wsmap"))
DOOR = ROOT / "examples" / "door.csv"
os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")


def cli(*args, cwd=None, check=True):
    p = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    if check and p.returncode != 0:
        raise AssertionError(p.stderr)
    return p


def read_csv(text):
    rows = list(csv.reader(text.splitlines()))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def read_csv_blank(text):
    """As read_csv, empty fields as NaN (design_curve.csv leaves k_max etc. empty)."""
    rows = list(csv.reader(text.splitlines()))
    return rows[0], [[float(x) if x else float("nan") for x in r] for r in rows[1:]]


def door_points():
    _, rows = read_csv(DOOR.read_text())
    return np.array(rows)[:, :3]


def same(a, b):
    """Equal to the last digit (NaN equals NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def test_version_and_devices():
    assert wsmap.__version__ == "0.1.0"
    for d in wsmap.devices():
        assert {"name", "backend", "device_type", "driver"} <= set(d)


@pytest.mark.parametrize("dirs", [None, 64])
def test_evaluate_equals_the_eval_csv(dirs, tmp_path):
    pts = door_points()
    # Points off the door path too: on the limits, singular, outside.
    extra = np.array([[0, 0, 0.7], [0, 0, 1.0], [0.1, 0.05, 0.0], [0.3, 0.0, 0.0], [0, 0, 1.2]])
    pts = np.vstack([pts, extra])
    f = tmp_path / "p.csv"
    f.write_text("x,y,z\n" + "\n".join(",".join(repr(float(v)) for v in p) for p in pts) + "\n")
    args = ["eval", "--points", f, "--k", "1450.5", "--ls", "0.5333333333333333", "--accel", "4.5g",
            "--fmin", "8", "--backend", "cpu"]
    if dirs:
        args += ["--dirs", dirs]
    header, rows = read_csv(cli(*args).stdout)
    rows = np.array(rows)
    r = wsmap.evaluate(pts, 1450.5, 0.5333333333333333, accel="4.5g", fmin=8, directions=dirs)
    assert set(header[3:]) == set(r), "the dict's keys are the CSV's columns"
    for i, name in enumerate(header[3:], start=3):
        assert same(r[name], rows[:, i]), name
    assert r["reachable"].dtype == bool and r["feasible"].dtype == bool
    assert r["t_min"].dtype == np.float64


def test_sweep_equals_sweep_csv(tmp_path):
    ks = np.linspace(600, 3000, 7)
    lss = np.linspace(0.4, 1.2, 7)  # 0.5333333333333333, 0.6666666666666667, …
    task = "cylinder:r=0.12,top=0.75,bottom=0.85"
    cli("sweep", "--k", "600..=3000", "--k-num", 7, "--ls", "0.4..=1.2", "--ls-num", 7, "--task", task,
        "--grid", 10, "--min-height", 0.05, "--backend", "cpu", "--quiet", "-o", tmp_path / "s")
    header, rows = read_csv((tmp_path / "s" / "sweep.csv").read_text())
    rows = np.array(rows)
    r = wsmap.sweep(ks, lss, task=task, grid=10, min_height=0.05, backend="cpu")
    for i, name in enumerate(header):
        assert same(r[name], rows[:, i]), name
    # The exact design curve equals design_curve.csv.
    header, crows = read_csv_blank((tmp_path / "s" / "design_curve.csv").read_text())
    crows = np.array(crows)
    for i, name in enumerate(header):
        want = crows[:, i]
        if name == "k_max":
            want = np.where(np.isnan(want) & (crows[:, 6] == 1), np.inf, want)
        assert same(r["design_curve"][name], want), name
    import json
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    opt = summary["optimum"]
    if opt is None:
        assert r["optimum"] is None
    else:
        assert r["optimum"]["k"] == opt["candidate"]["k"] and r["optimum"]["ls"] == opt["candidate"]["ls"]
        assert r["optimum"]["t_max"] == opt["candidate"]["t_max"]


def test_map_fields_equal_the_npy_files(tmp_path):
    cli("--k", 1300, "--ls", 0.6, "--grid", 14, "--slice-res", 16, "--backend", "cpu", "--quiet",
        "-o", tmp_path / "m")
    m = wsmap.map(1300, 0.6, grid=14, backend="cpu")
    for name in ["t_min", "t_max", "accel_max", "reachable", "static_feasible", "feasible", "x", "y", "z"]:
        f = np.load(tmp_path / "m" / f"{name}.npy")
        assert m[name].shape == f.shape, name
        assert same(m[name], f), name
    assert m["feasible"].dtype == bool and m["t_min"].shape == (14, 14, 14)
    import json
    vols = json.loads((tmp_path / "m" / "summary.json").read_text())["results"]["volumes_m3"]
    for k, v in m["volumes"].items():
        assert v == vols[k], k


def test_trajectory_equals_traj_csv(tmp_path):
    cli("traj", "--path", "door", "--duration", 2, "--quiet", "--backend", "cpu", "-o", tmp_path / "t")
    header, rows = read_csv((tmp_path / "t" / "traj.csv").read_text())
    rows = np.array(rows)
    t = wsmap.trajectory(path="door", duration=2)
    for i, name in enumerate(header):
        assert same(t[name], rows[:, i]), name
    assert isinstance(t["jumps"], list)
    assert t["in_workspace"].dtype == bool


@pytest.mark.parametrize("call, flags", [
    (lambda: wsmap.evaluate(np.zeros((1, 3)), -5, 0.6), ["--k", "-5", "--ls", "0.6"]),
    (lambda: wsmap.evaluate(np.zeros((1, 3)), 1300, 0.6, fmin=-10), ["--fmin", "-10"]),
    (lambda: wsmap.evaluate(np.zeros((1, 3)), 1300, 0.6, accel="-5g"), ["--accel=-5g"]),
    (lambda: wsmap.evaluate(np.zeros((1, 3)), 1300, 0.6, directions=10**11), ["--dirs", "100000000000"]),
    (lambda: wsmap.sweep([1000, 1000], [0.6]), ["sweep", "--k", "1000,1000", "--ls", "0.6"]),
    (lambda: wsmap.sweep([1000], [0.6], task="cylinder:r=0.1,r=0.2,top=0.8,bottom=0.9"),
     ["sweep", "--k", "1000", "--ls", "0.6", "--task", "cylinder:r=0.1,r=0.2,top=0.8,bottom=0.9"]),
    (lambda: wsmap.map(1300, 0.6, grid=1), ["--grid", "1"]),
    (lambda: wsmap.trajectory(fd_dt=1e-9), ["traj", "--fd-dt", "1e-9"]),
])
def test_errors_raise_value_error_with_the_cli_message(call, flags, tmp_path):
    with pytest.raises(ValueError) as e:
        call()
    args = flags if flags[0] in ("sweep", "traj") else (["eval", "--points", str(DOOR)] + flags if "--grid" not in flags else flags)
    p = cli(*args, "-o", tmp_path / "out", check=False, cwd=tmp_path)
    assert p.returncode == 2
    line = p.stderr.strip().splitlines()[-1]
    if line.startswith("wsmap: error: "):
        # The CLI's message, its flags written as the Python arguments (--grid 1 → grid=1).
        assert str(e.value) == wsmap._named(line[len("wsmap: error: "):])
        for flag in ("--k ", "--ls ", "--grid", "--dirs", "--fmin", "--task", "--fd-dt"):
            assert flag not in str(e.value), str(e.value)
    else:  # a flag clap itself refused: the same reason
        assert str(e.value).split(": ")[-1] in line, (line, str(e.value))


def test_config_as_dict_and_as_file(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("[mechanism]\nmass = 0.8\n[requirements]\nfmin = 12.0\n")
    pts = door_points()
    a = wsmap.evaluate(pts, 1300, 0.6, config=str(f), fmin=None)
    b = wsmap.evaluate(pts, 1300, 0.6, config={"mechanism": {"mass": 0.8}, "requirements": {"fmin": 12.0}}, fmin=None)
    _, rows = read_csv(cli("eval", "--points", DOOR, "--config", f, "--backend", "cpu").stdout)
    for r in (a, b):
        assert same(r["t_min"], np.array(rows)[:, 14])
    with pytest.raises(ValueError, match="unknown field `mas`"):
        wsmap.evaluate(pts, 1300, 0.6, config={"mechanism": {"mas": 1}})


def test_the_gil_is_released_during_computation():
    done = threading.Event()

    def work():
        wsmap.map(1300, 0.6, grid=160, backend="cpu")
        done.set()

    th = threading.Thread(target=work)
    t0 = time.perf_counter()
    th.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    th.join()
    ms = 1e3 * (time.perf_counter() - t0)
    # Held, the GIL would let the loop run once or twice; released, about once a millisecond.
    assert ms > 20, f"the map took only {ms:.0f} ms: too short to tell"
    assert ticks > ms / 5, f"the main thread ran {ticks} times in {ms:.0f} ms: the GIL was held"


def test_gpu_on_lavapipe_agrees_with_the_cpu():
    if not wsmap.devices():
        if os.environ.get("WSMAP_REQUIRE_GPU"):
            pytest.fail("WSMAP_REQUIRE_GPU is set but wgpu sees no adapter")
        pytest.skip("no GPU adapter (set WSMAP_REQUIRE_GPU=1 to make this a failure)")
    pts = door_points()
    g = wsmap.evaluate(pts, 1300, 0.6, directions=64, backend="gpu")
    c = wsmap.evaluate(pts, 1300, 0.6, directions=64, backend="cpu")
    for name in ["t_min", "t_max", "t1_min", "t2_max", "spring_force"]:
        assert np.all(np.abs(g[name] - c[name]) <= np.maximum(1e-4 * np.abs(c[name]), 1e-3)), name
    assert np.array_equal(g["reachable"], c["reachable"])


def test_trajectory_of_a_general_cable_robot_equals_traj_csv(tmp_path):
    cfg = str(ROOT / "examples" / "cable_camera.toml")
    path = "waypoints:" + str(ROOT / "examples" / "cable_camera_path.csv")
    cli("traj", "--config", cfg, "--path", path, "--duration", 12, "--quiet", "--backend", "cpu",
        "-o", tmp_path / "t")
    header, rows = read_csv((tmp_path / "t" / "traj.csv").read_text())
    assert header[10:14] == ["length1", "length2", "length3", "length4"]
    rows = np.array(rows)
    t = wsmap.trajectory(path=path, duration=12, config=cfg)
    assert set(t) == set(header) | {"jumps", "tensions"}
    for i, name in enumerate(header):
        assert same(t[name], rows[:, i]), name
    assert t["within_bounds"].dtype == bool and t["within_bounds"].all()
    # The tensions as one (N, 4) array, and the same path given as an array of waypoints.
    assert t["tensions"].shape == (len(rows), 4)
    assert same(t["tensions"][:, 2], t["tension3"])
    way = np.loadtxt(ROOT / "examples" / "cable_camera_path.csv", delimiter=",", skiprows=1)
    a = wsmap.trajectory(path=way[:, -3:], duration=12, config=cfg)
    assert same(a["tensions"], t["tensions"])


def test_map_of_a_general_cable_robot_equals_the_npy_files(tmp_path):
    cfg = str(ROOT / "examples" / "cable_camera.toml")
    box = (-1.5, 1.5, -1.0, 1.0, 0.3, 2.0)
    cli("--config", cfg, "--box=" + ",".join(map(str, box)), "--grid", 10, "--slice-res", 16,
        "--backend", "cpu", "--quiet", "-o", tmp_path / "m")
    m = wsmap.map(1300, 0.6, grid=10, config=cfg, fmin=None, accel=None, backend="cpu", box=box)
    assert set(m) == {"accel_max", "reachable", "feasible", "x", "y", "z", "volumes"}
    for name in ["accel_max", "reachable", "feasible", "x", "y", "z"]:
        f = np.load(tmp_path / "m" / f"{name}.npy")
        assert same(m[name], f), name
    import json
    vols = json.loads((tmp_path / "m" / "summary.json").read_text())["results"]["volumes_m3"]
    assert m["volumes"] == vols
    with pytest.raises(ValueError, match="box="):
        wsmap.map(1300, 0.6, grid=10, config=cfg, fmin=None, backend="cpu")


def test_sweep_over_a_design_space_equals_sweep_csv(tmp_path):
    """Arrays of mechanism and requirement parameters are the CLI's axes: the same columns
    (the axes first), the same design curve, the optimum with its geometry, and "axes"."""
    task = "cylinder:r=0.15,top=0.75,bottom=0.85"
    cli("sweep", "--k", "200..=6000", "--k-num", 9, "--ls", "0.4..=1.2", "--ls-num", 5, "--task", task,
        "--grid", 8, "--min-height", 0.05, "--base-radius", "0.26,0.36", "--mass", "0.4,0.8",
        "--accel", "3g,5g", "--backend", "cpu", "--quiet", "-o", tmp_path / "s")
    r = wsmap.sweep(np.linspace(200, 6000, 9), np.linspace(0.4, 1.2, 5), task=task, grid=8,
                    min_height=0.05, base_radius=np.array([0.26, 0.36]), mass=[0.4, 0.8],
                    accel=["3g", "5g"], backend="cpu")
    header, rows = read_csv((tmp_path / "s" / "sweep.csv").read_text())
    assert header[:5] == ["base_radius", "mass", "accel", "k", "ls"]
    rows = np.array(rows)
    for i, name in enumerate(header):
        assert same(r[name], rows[:, i]), name
    assert list(r["axes"]) == ["base_radius", "mass", "accel"]
    assert same(r["axes"]["accel"], np.array([3 * 9.81, 5 * 9.81]))
    cheader, crows = read_csv_blank((tmp_path / "s" / "design_curve.csv").read_text())
    crows = np.array(crows)
    for i, name in enumerate(cheader[:4]):
        assert same(r["design_curve"][name], crows[:, i]), name
    import json
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    opt = summary["optimum"]["candidate"]
    assert r["optimum"]["k"] == opt["k"] and r["optimum"]["mass"] == opt["geometry"]["mass"]
    assert r["optimum_exact"]["geometry"] == summary["optimum_exact"]["geometry"]
    # A single value is no axis: the plain sweep's columns.
    one = wsmap.sweep(np.linspace(200, 6000, 9), np.linspace(0.4, 1.2, 5), task=task, grid=8,
                      min_height=0.05, mass=[0.6], backend="cpu")
    assert "mass" not in one and dict(one["axes"]) == {}
    # An argument overrides the config's [sweep] axis, as a flag does: a scalar mass is no axis.
    cfg = {"sweep": {"mass": "0.4,0.8", "base_radius": "0.26,0.36"}}
    over = wsmap.sweep([1000.0], [0.6], task=task, grid=6, min_height=0.05, mass=0.5,
                       config=cfg, backend="cpu")
    assert list(over["axes"]) == ["base_radius"] and "mass" not in over
    with pytest.raises(ValueError, match="mass"):
        wsmap.sweep([1000.0], [0.6], mass=[0.4, 0.4], backend="cpu")


def test_sweep_of_a_cable_robot_over_a_design_space_equals_sweep_csv(tmp_path):
    cfg = str(ROOT / "examples" / "leg4.toml")
    task = "cylinder:r=0.1,top=0.75,bottom=0.85"
    cli("sweep", "--config", cfg, "--task", task, "--accel", "1g", "--fmax", 200, "--min-height", 0.05,
        "--k", "200..=6000", "--k-num", 9, "--ls", "0.4..=1.2", "--ls-num", 4, "--grid", 8,
        "--mass", "0.4,0.6", "--anchor-scale", "0.9,1.2", "--backend", "cpu", "--quiet", "-o", tmp_path / "s")
    r = wsmap.sweep(np.linspace(200, 6000, 9), np.linspace(0.4, 1.2, 4), task=task, grid=8,
                    accel="1g", fmax=200, config=cfg, backend="cpu", min_height=0.05,
                    mass=[0.4, 0.6], anchor_scale=[0.9, 1.2])
    header, rows = read_csv((tmp_path / "s" / "sweep.csv").read_text())
    assert header[:3] == ["mass", "anchor_scale", "k"]
    rows = np.array(rows)
    for i, name in enumerate(header):
        assert same(r[name], rows[:, i]), name
    assert list(r["axes"]) == ["mass", "anchor_scale"]
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    opt = summary["optimum"]["candidate"]
    assert r["optimum"]["k"] == opt["k"]
    assert r["optimum"]["mass"] == opt["geometry"]["mass"]
    assert r["optimum_exact"] == summary["optimum_exact"]


def test_sweep_of_a_general_cable_robot_equals_sweep_csv(tmp_path):
    cfg = str(ROOT / "examples" / "leg4.toml")
    task = "cylinder:r=0.1,top=0.75,bottom=0.85"
    cli("sweep", "--config", cfg, "--task", task, "--accel", "1g", "--fmax", 200, "--min-height", 0.05,
        "--k", "200..=6000", "--k-num", 9, "--ls", "0.4..=1.2", "--ls-num", 7, "--grid", 8,
        "--backend", "cpu", "--quiet", "-o", tmp_path / "s")
    r = wsmap.sweep(np.linspace(200, 6000, 9), np.linspace(0.4, 1.2, 7), task=task, grid=8,
                    accel="1g", fmin=None, fmax=200, config=cfg, backend="cpu", min_height=0.05)
    header, rows = read_csv((tmp_path / "s" / "sweep.csv").read_text())
    rows = np.array(rows)
    for i, name in enumerate(header):
        assert same(r[name], rows[:, i]), name
    cheader, crows = read_csv_blank((tmp_path / "s" / "design_curve.csv").read_text())
    crows = np.array(crows)
    for i, name in enumerate(cheader):
        want = crows[:, i]
        if name == "k_max":
            want = np.where(np.isnan(want) & (crows[:, 7] == 1), np.inf, want)
        assert same(r["design_curve"][name], want), name
    import json
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert summary["schema"] == "wsmap.sweep/2"
    opt = summary["optimum"]["candidate"]
    assert r["optimum"]["k"] == opt["k"] and r["optimum"]["ls"] == opt["ls"]
    assert r["optimum"]["spring_force_max"] == opt["spring_force_max"]
    assert r["optimum_exact"] == summary["optimum_exact"]
    assert r["no_feasible_design"] == summary["no_feasible_design"]


def test_evaluate_a_general_cable_robot_equals_the_eval_csv():
    cfg = str(ROOT / "examples" / "cable_camera.toml")
    pts = np.array([[0, 0, 1.0], [0.5, 0.3, 1.2], [1.5, 1.0, 0.5], [0, 0, 0.05], [2.0, 1.5, 0.0]])
    f = ROOT / "examples" / "cable_camera_points.csv"
    header, rows = read_csv(cli("eval", "--config", cfg, "--points", f, "--backend", "cpu").stdout)
    assert header == ["x", "y", "z", "accel_max", "reachable", "feasible", "facet_i", "facet_j"]
    r = wsmap.evaluate(pts[:4], 1300, 0.6, config=cfg, fmin=None, accel="0.5g")
    assert set(r) == set(header[3:])
    rows = np.array(rows)
    assert same(r["accel_max"], rows[:, 3])
    assert list(r["feasible"]) == [bool(v) for v in rows[:, 5]]
    assert list(r["facet_i"]) == [int(v) for v in rows[:, 6]]
    # On an anchor: singular, accel_max NaN.
    s = wsmap.evaluate(pts[4:], 1300, 0.6, config=cfg, fmin=None, accel="0.5g")
    assert np.isnan(s["accel_max"][0]) and not s["reachable"][0]


def test_a_config_dict_that_contains_itself_is_a_value_error():
    cfg = {"mechanism": {}}
    cfg["mechanism"]["again"] = cfg
    with pytest.raises(ValueError, match="nests more than 16 levels"):
        wsmap.evaluate(np.array([[0.0, 0.0, 0.8]]), 1300, 0.6, config=cfg)


def test_ctrl_c_during_map_is_keyboard_interrupt(tmp_path):
    import signal, subprocess, sys, time
    code = (
        "import wsmap, sys\n"
        "print('started', flush=True)\n"
        "try:\n"
        "    wsmap.map(1300, 0.6, grid=256, backend='cpu')\n"
        "except KeyboardInterrupt:\n"
        "    print('KeyboardInterrupt', flush=True)\n"
        "    sys.exit(0)\n"
        "print('finished without the interrupt', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    assert "PanicException" not in err and "panicked" not in err, err
    assert "KeyboardInterrupt" in out, (out, err)


def test_defaults_are_the_config_s_then_the_cli_s(tmp_path):
    # The camera's file says 0.5 g and f_min = 5 N: left None, Python takes them (as the CLI).
    cfg = str(ROOT / "examples" / "cable_camera.toml")
    pts = np.array([[0.0, 0.0, 1.0], [0.5, 0.5, 1.5], [1.4, 0.9, 0.3], [0.2, -0.4, 2.0]])
    f = tmp_path / "p.csv"
    np.savetxt(f, pts, delimiter=",", header="x,y,z", comments="")
    p = cli("eval", "--config", cfg, "--points", f, "-o", tmp_path / "e.csv", "--backend", "cpu")
    header, rows = read_csv((tmp_path / "e.csv").read_text())
    rows = np.array(rows)
    r = wsmap.evaluate(pts, config=cfg)  # no k, ls: the robot has no leg
    assert same(r["accel_max"], rows[:, header.index("accel_max")])
    assert np.array_equal(r["feasible"], rows[:, header.index("feasible")] == 1)
    # A sweep with nothing given is the CLI's default sweep (k, L_s ranges, task, grid).
    s = wsmap.sweep(grid=6)
    assert len(s["k"]) == 96 * 64 and s["k"][0] == 200 and s["ls"][-1] == 1.5


def test_bad_values_raise_value_error_naming_the_python_argument():
    for call, words in [
        (lambda: wsmap.map(1300, 0.6, grid=-3), "grid=-3: need at least 2 points per axis"),
        (lambda: wsmap.sweep([1000], [0.6], grid=-1), "grid=-1: must be between 2 and 512"),
        (lambda: wsmap.sweep([1000], [0.6], grid=1), "grid=1: must be between 2 and 512"),
        (lambda: wsmap.evaluate(np.array([[0.1, 0.0, np.nan]]), 1300, 0.6), "points[0] = (0.1, 0, NaN)"),
        (lambda: wsmap.evaluate(np.array([[0, 0, 0.8], [0.1, 0, np.inf]]), 1300, 0.6), "points[1]"),
        (lambda: wsmap.evaluate(np.array([[1e12, 0, 0.8]]), 1300, 0.6), "beyond 1e9 m"),
        (lambda: wsmap.sweep([1000], [0.6], task="cylinder:r=0.1"), "task: missing `top=`"),
        (lambda: wsmap.trajectory(path=np.zeros((5, 2))), "path: expected"),
        (lambda: wsmap.trajectory(path=np.array([[0, 0, 0.8], [np.nan, 0, 0.8]])), "path[1]"),
    ]:
        with pytest.raises(ValueError) as e:
            call()
        assert words in str(e.value), str(e.value)
        assert "--" not in str(e.value), str(e.value)


def test_sweep_returns_what_summary_json_says(tmp_path):
    args = ["--k", "200..=6000", "--k-num", "12", "--ls", "0.5..=1.3", "--ls-num", "5",
            "--task", "cylinder:r=0.1,top=0.75,bottom=0.85", "--grid", "8", "--backend", "cpu"]
    cli("sweep", *args, "--quiet", "-o", tmp_path / "s")
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    r = wsmap.sweep(np.linspace(200, 6000, 12), np.linspace(0.5, 1.3, 5),
                    task="cylinder:r=0.1,top=0.75,bottom=0.85", grid=8, backend="cpu")
    assert r["optimum_exact"] == summary["optimum_exact"]
    assert [(c["k"], c["ls"]) for c in r["pareto_front"]] == \
        [(c["k"], c["ls"]) for c in summary["pareto_front"]]
    assert r["no_feasible_design"] == summary.get("no_feasible_design")
    # Nothing feasible: the reason, as summary.json gives it.
    cli("sweep", "--k", "200,300", "--ls", "0.3", "--backend", "cpu", "--quiet", "-o", tmp_path / "n")
    none = json.loads((tmp_path / "n" / "summary.json").read_text())
    r = wsmap.sweep([200, 300], [0.3], backend="cpu")
    assert r["optimum"] is None and r["no_feasible_design"] == none["no_feasible_design"]


def test_evaluate_broadcasts_designs_and_map_masks_the_unreachable():
    pts = np.array([[0.0, 0.0, 0.8], [0.1, 0.0, 0.85], [0.0, 0.1, 0.9], [0.05, 0.05, 0.75]])
    ks = np.array([800.0, 1300.0, 800.0, 2000.0])
    r = wsmap.evaluate(pts, ks, 0.6)
    for i in range(len(pts)):
        one = wsmap.evaluate(pts[i:i + 1], ks[i], 0.6)
        for c in ("t_min", "t_max", "accel_max", "spring_force"):
            assert r[c][i] == one[c][0], c
        assert r["reachable"][i] == one["reachable"][0]
    with pytest.raises(ValueError, match="one value per point"):
        wsmap.evaluate(pts, [800.0, 1300.0], 0.6)
    m = wsmap.map(1300, 0.6, grid=6, backend="cpu", masked=True)
    plain = wsmap.map(1300, 0.6, grid=6, backend="cpu")
    assert isinstance(m["t_min"], np.ma.MaskedArray)
    assert np.array_equal(m["t_min"].mask, ~plain["reachable"])
    assert np.array_equal(m["t_min"].filled(np.nan)[plain["reachable"]], plain["t_min"][plain["reachable"]])


def test_mechanism_parameters_are_keyword_arguments(tmp_path):
    pts = np.array([[0.0, 0.0, 0.8], [0.1, 0.05, 0.85]])
    f = tmp_path / "p.csv"
    np.savetxt(f, pts, delimiter=",", header="x,y,z", comments="")
    cli("eval", "--points", f, "--mass", 0.8, "--base-radius", 0.35, "-o", tmp_path / "e.csv", "--backend", "cpu")
    header, rows = read_csv((tmp_path / "e.csv").read_text())
    rows = np.array(rows)
    r = wsmap.evaluate(pts, 1300, 0.6, mass=0.8, base_radius=0.35)
    for c in ("t_min", "t_max", "accel_max"):
        assert same(r[c], rows[:, header.index(c)]), c
    with pytest.raises(ValueError, match="masss=: not a mechanism parameter"):
        wsmap.evaluate(pts, 1300, 0.6, masss=0.8)
    with pytest.raises(ValueError, match="mass"):
        wsmap.evaluate(pts, 1300, 0.6, mass=-1)


@pytest.mark.parametrize("name", ["design.py", "evaluate.py", "map_and_path.py", "rigid_platform.py"])
def test_the_examples_run(name, tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "python" / "examples" / name)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip(), "the example prints its results"


def test_a_rigid_platform_s_evaluate_map_and_trajectory_equal_the_cli(tmp_path):
    """6-DOF robots (docs/MODEL.md §11) from Python: orientations per point or for all, the
    constant- and total-orientation maps, a turning trajectory — the CLI's numbers."""
    cfg = str(ROOT / "examples" / "hexa6.toml")
    pts = np.array([[0.0, 0.0, 1.0], [0.2, -0.1, 0.8], [0.1, 0.3, 1.2], [0.0, 0.0, 0.0]])
    rpy = np.array([[0.0, 0.0, 0.0], [5.0, -3.0, 20.0], [-10.0, 4.0, 0.5], [0.0, 0.0, 0.0]])
    f = tmp_path / "poses.csv"
    f.write_text("x,y,z,roll,pitch,yaw\n" + "\n".join(
        ",".join(repr(float(v)) for v in np.concatenate([p, o])) for p, o in zip(pts, rpy)) + "\n")
    header, rows = read_csv_blank(cli("eval", "--config", cfg, "--points", f, "--backend", "cpu").stdout)
    rows = np.array(rows)
    r = wsmap.evaluate(pts, config=cfg, orientation=rpy)
    assert set(r) == set(header[6:])
    for i, name in enumerate(header[6:], start=6):
        # The CSV leaves a facet cable empty where there is none (a singular pose); Python 0.
        want = np.nan_to_num(rows[:, i]) if name.startswith("facet") else rows[:, i]
        assert same(r[name], want), name
    assert r["facet_1"][3] == 0 and np.isnan(r["accel_max"][3])
    # One orientation for every point is --orientation.
    plain = tmp_path / "p.csv"
    plain.write_text("x,y,z\n" + "\n".join(",".join(repr(float(v)) for v in p) for p in pts) + "\n")
    header, rows = read_csv_blank(cli("eval", "--config", cfg, "--points", plain, "--orientation",
                                      "5,-3,20", "--backend", "cpu").stdout)
    one = wsmap.evaluate(pts, config=cfg, orientation=(5, -3, 20))
    assert same(one["accel_max"], np.array(rows)[:, 6])
    # Maps: --orientation and --tilt.
    box = (-0.4, 0.4, -0.4, 0.4, 0.5, 1.4)
    for flags, kw in [(["--orientation", "0,5,10"], {"orientation": (0, 5, 10)}),
                      (["--tilt", "8"], {"tilt": 8})]:
        out = tmp_path / ("m" + flags[0])
        cli("--config", cfg, "--box=" + ",".join(map(str, box)), "--grid", 6, "--slice-res", 16,
            "--backend", "cpu", "--quiet", *flags, "-o", out)
        m = wsmap.map(grid=6, config=cfg, backend="cpu", box=box, **kw)
        for name in ["accel_max", "reachable", "feasible"]:
            assert same(m[name], np.load(out / f"{name}.npy")), (flags, name)
    # An orientation set as an array: the least over its maps.
    s = np.array([[0, 0, 0], [0, 5, 10]], dtype=float)
    both = wsmap.map(grid=6, config=cfg, backend="cpu", box=box, orientations=s)
    a = wsmap.map(grid=6, config=cfg, backend="cpu", box=box)["accel_max"]
    b = wsmap.map(grid=6, config=cfg, backend="cpu", box=box, orientation=(0, 5, 10))["accel_max"]
    assert same(both["accel_max"], np.fmin(a, b))
    # A turning trajectory from an (N, 7) array equals traj.csv of the same samples.
    t = np.linspace(0, 2, 201)
    path = np.column_stack([t, 0.1 * np.sin(t), 0.05 * np.cos(2 * t), 1.0 + 0.02 * t,
                            5 * np.sin(3 * t), 3 * np.cos(t), 10 * t])
    pf = tmp_path / "turn.csv"
    np.savetxt(pf, path, delimiter=",", header="t,x,y,z,roll,pitch,yaw", comments="", fmt="%.17g")
    cli("traj", "--config", cfg, "--path", pf, "--quiet", "--backend", "cpu", "-o", tmp_path / "t")
    header, rows = read_csv((tmp_path / "t" / "traj.csv").read_text())
    assert header[4:7] == ["roll", "pitch", "yaw"] and "fd_angle_error" in header
    rows = np.array(rows)
    tr = wsmap.trajectory(path=path, config=cfg)
    for i, name in enumerate(header):
        assert same(tr[name], rows[:, i]), name
    # Orientations for a platform that only translates are refused.
    with pytest.raises(ValueError, match="orientation="):
        wsmap.evaluate(pts, config=str(ROOT / "examples" / "cable_camera.toml"), orientation=(0, 0, 5))
    with pytest.raises(ValueError, match="orientation"):
        wsmap.evaluate(pts, config=cfg, orientation=rpy[:2])
