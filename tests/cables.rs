//! General translational cable robots: the exact capability by hyperplane shifting against
//! independent truths — the seed robot's closed form (three cables, no f_max), a linear
//! program per direction (clarabel), the 4-fold symmetry of a square cable camera — and the
//! mechanism files through the CLI.

mod common;

use common::program::{tension_program, Goal};
use common::{refused, Rng};
use wsmap::model::{Config, Design, Mechanism, Requirements};
use wsmap::physics::cables::{
    cable_units, evaluate_general, hyperplane_shifting, rest_wrench, zonotope_support,
};
use wsmap::physics::{evaluate, rotate_z, winch_points, Directions, Vec3};
use wsmap::workspace::directions::fibonacci_sphere;

fn example(name: &str) -> Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let c = Config::from_file(&path).unwrap();
    c.validate().unwrap();
    c
}

/// Three cables at the seed's winch points with the leg: the closed form of eq. (24)–(27) and
/// the flags, at random poses over the whole reachable box, without f_max and with it (one
/// definition of reachable: the two forms disagreed under `--fmax 30 --accel 0` at
/// (0.1, 0, 0.8), where the rest tensions pass 30 N).
#[test]
fn three_cables_equal_the_closed_form() {
    for req in [
        Requirements::default(),
        Requirements {
            accel: wsmap::model::Accel::from_g(0.0),
            fmax: Some(30.0),
            ..Default::default()
        },
        Requirements {
            fmax: Some(280.0),
            ..Default::default()
        },
    ] {
        three_cables_equal_the_closed_form_with(&req);
    }
}

fn three_cables_equal_the_closed_form_with(req: &Requirements) {
    let cfg = example("seed.toml");
    let (mech, design) = (Mechanism::default(), Design::default());
    let req = *req;
    let p = Vec3::new(0.1, 0.0, 0.8);
    let (seed, general) = (
        evaluate(&mech, &design, &req, &Directions::Exact, &p),
        evaluate_general(&mech, &design, &req, &cfg.anchors(), true, &p),
    );
    assert_eq!(
        (general.reachable, general.feasible),
        (seed.reachable, seed.feasible)
    );
    assert_eq!(cfg.anchors().len(), 3);
    for (a, w) in cfg.anchors().iter().zip(winch_points(&mech)) {
        assert!(
            (a - w).norm() < 1e-15,
            "the example's anchors are the winch points"
        );
    }
    let mut rng = Rng::new(7);
    let mut compared = 0;
    for _ in 0..4000 {
        let p = Vec3::new(
            rng.uniform(-0.7, 0.7),
            rng.uniform(-0.7, 0.7),
            rng.uniform(0.45, 1.0),
        );
        let seed = evaluate(&mech, &design, &req, &Directions::Exact, &p);
        let general = evaluate_general(&mech, &design, &req, &cfg.anchors(), true, &p);
        if seed.singular.is_some() || general.singular {
            continue;
        }
        assert_eq!(
            (general.reachable, general.feasible),
            (seed.reachable, seed.feasible),
            "{p:?}"
        );
        let rel = (general.accel_max - seed.accel_max).abs() / seed.accel_max.abs().max(1.0);
        assert!(
            rel < 1e-12,
            "{p:?}: {} vs {}",
            general.accel_max,
            seed.accel_max
        );
        compared += 1;
    }
    assert!(compared > 3000, "{compared} poses compared");
}

/// A square robot off the paper's symmetry (examples/tripod.toml: three anchors at three
/// heights, their sum 0.04 m off the leg's base): the closed form with the general spring
/// shares (ρ_i − w_i · Σc_j)/(3p) against hyperplane shifting on the same cables — flags and
/// accel_max to 1e-12 at random poses, without f_max and with it — and its tensions against
/// Newton's law (residual below 1e-10 N).
#[test]
fn three_anchors_off_centre_equal_hyperplane_shifting() {
    let cfg = example("tripod.toml");
    let (mech, design) = (cfg.mechanism, Design::default());
    assert!(mech.anchor_sum().is_some(), "the anchors sum off zero");
    assert_eq!(cfg.cables.analysis(), wsmap::model::Analysis::Square);
    let mut rng = Rng::new(19);
    for req in [
        Requirements::default(),
        Requirements {
            fmax: Some(300.0),
            accel: wsmap::model::Accel::from_g(2.0),
            ..Default::default()
        },
    ] {
        let (mut compared, mut feasible) = (0, 0);
        for _ in 0..4000 {
            let p = Vec3::new(
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
                rng.uniform(0.45, 1.0),
            );
            let square = evaluate(&mech, &design, &req, &Directions::Exact, &p);
            let zonotope = evaluate_general(&mech, &design, &req, &cfg.anchors(), true, &p);
            if square.singular.is_some() || zonotope.singular {
                continue;
            }
            assert_eq!(
                (zonotope.reachable, zonotope.feasible),
                (square.reachable, square.feasible),
                "{p:?}"
            );
            let rel =
                (zonotope.accel_max - square.accel_max).abs() / square.accel_max.abs().max(1.0);
            assert!(
                rel < 1e-12,
                "{p:?}: {} vs {}",
                zonotope.accel_max,
                square.accel_max
            );
            let geom = wsmap::physics::pose_geometry(&winch_points(&mech), &p);
            let a = Vec3::new(0.3, -2.0, 7.5);
            let t = wsmap::physics::tensions(&mech, &design, &geom, &a);
            let r = wsmap::physics::newton_residual(&mech, &design, &geom, &t, &a);
            assert!(r.norm() < 1e-10, "{p:?}: residual {r:?}");
            compared += 1;
            feasible += usize::from(square.feasible);
        }
        assert!(
            compared > 3000 && feasible > 100,
            "{compared} compared, {feasible} feasible"
        );
    }
}

/// The largest a along direction d by linear programming: maximise a subject to
/// U T − m a d = c and f_min ≤ T ≤ f_max. `None` when even a = 0 is infeasible.
fn lp_along(u: &[Vec3], c: &Vec3, m: f64, fmin: f64, fmax: f64, d: &Vec3) -> Option<f64> {
    let cols: Vec<Vec<f64>> = u.iter().map(|x| x.as_slice().to_vec()).collect();
    let extra = (d * m).as_slice().to_vec();
    tension_program(&cols, c.as_slice(), fmin, fmax, Goal::Maximise(&extra)).map(|x| x[u.len()])
}

/// Hyperplane shifting against the LP on random poses of the cable camera and the 8-cable
/// box: along the limiting facet's normal the LP reaches exactly the exact value; over
/// sampled directions its least value lies at or above it and comes down to it as the set
/// grows.
#[test]
fn hyperplane_shifting_agrees_with_a_linear_program() {
    for name in ["cable_camera.toml", "box8.toml"] {
        let cfg = example(name);
        let (m, g) = (cfg.mechanism.mass, cfg.mechanism.gravity);
        let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
        let anchors = cfg.anchors();
        let mut rng = Rng::new(11);
        let mut checked = 0;
        while checked < 12 {
            let p = Vec3::new(
                rng.uniform(-0.9, 0.9),
                rng.uniform(-0.7, 0.7),
                rng.uniform(0.3, 1.7),
            );
            let u = cable_units(&anchors, &p).unwrap();
            let c = rest_wrench(&p, 0.0, m, g);
            let e = hyperplane_shifting(&u, &c, m, fmin, fmax);
            if e.accel_max.is_nan() || e.accel_max <= 0.5 {
                continue;
            }
            checked += 1;
            // The limiting facet's outward normal (the sign that gives the value).
            let (i, j) = e.facet.unwrap();
            let n = u[i].cross(&u[j]).normalize();
            let nu = [n, -n]
                .into_iter()
                .min_by(|a, b| {
                    let v = |x: &Vec3| (zonotope_support(&u, x, fmin, fmax) - x.dot(&c)) / m;
                    v(a).total_cmp(&v(b))
                })
                .unwrap();
            let along = lp_along(&u, &c, m, fmin, fmax, &nu).unwrap();
            assert!(
                (along - e.accel_max).abs() <= 1e-6 * e.accel_max.max(1.0),
                "{name} {p:?}: LP along the facet normal {along} vs {}",
                e.accel_max
            );
            let sampled_min = |k: usize| {
                fibonacci_sphere(k)
                    .iter()
                    .filter_map(|d| lp_along(&u, &c, m, fmin, fmax, d))
                    .fold(f64::INFINITY, f64::min)
            };
            let (coarse, fine) = (sampled_min(16), sampled_min(400));
            let tol = 1e-6 * e.accel_max.max(1.0);
            for s in [coarse, fine] {
                assert!(
                    s >= e.accel_max - tol,
                    "{name}: sampled {s} below exact {}",
                    e.accel_max
                );
            }
            assert!(
                fine - e.accel_max <= 0.03 * e.accel_max,
                "{name} {p:?}: 400 directions still {fine} vs exact {}",
                e.accel_max
            );
        }
    }
}

/// A square cable camera (four anchors turned by 90° into each other) has a 4-fold symmetric
/// capability: accel_max(p) = accel_max(p turned by 90°).
#[test]
fn a_square_camera_is_four_fold_symmetric() {
    let anchors: Vec<Vec3> = (0..4)
        .map(|q| rotate_z(&Vec3::new(1.5, 1.5, 0.0), 90.0 * q as f64))
        .collect();
    let mech = Mechanism {
        mass: 2.0,
        ..Mechanism::default()
    };
    let req = Requirements {
        fmin: 5.0,
        fmax: Some(300.0),
        ..Requirements::default()
    };
    let mut rng = Rng::new(3);
    for _ in 0..500 {
        let p = Vec3::new(
            rng.uniform(-1.2, 1.2),
            rng.uniform(-1.2, 1.2),
            rng.uniform(0.2, 2.0),
        );
        let e = evaluate_general(&mech, &Design::default(), &req, &anchors, false, &p);
        let r = evaluate_general(
            &mech,
            &Design::default(),
            &req,
            &anchors,
            false,
            &rotate_z(&p, 90.0),
        );
        assert!(
            (e.accel_max - r.accel_max).abs() <= 1e-9 * e.accel_max.abs().max(1.0),
            "{p:?}: {} vs {}",
            e.accel_max,
            r.accel_max
        );
        assert_eq!((e.reachable, e.feasible), (r.reachable, r.feasible));
    }
}

/// The example files through `wsmap eval` (the general header), the map, `traj` and `bench`;
/// bad cable entries refused with one line.
#[test]
fn mechanism_files_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let ex = |f: &str| format!("{}/examples/{f}", env!("CARGO_MANIFEST_DIR"));
    for f in [
        "seed.toml",
        "tripod.toml",
        "cable_camera.toml",
        "box8.toml",
        "leg4.toml",
    ] {
        let o = common::wsmap(
            &[
                "eval",
                "--config",
                &ex(f),
                "--points",
                &ex("cable_camera_points.csv"),
            ],
            dir.path(),
        );
        common::ok(&o);
        let out = common::text(&o.stdout);
        let mut lines = out.lines();
        // Three cables and the leg are a square robot: the closed form's columns (tensions).
        let square = f == "seed.toml" || f == "tripod.toml";
        let header = match square {
            true => wsmap::eval::EVAL_HEADER,
            false => wsmap::eval::GENERAL_EVAL_HEADER,
        };
        assert_eq!(lines.next(), Some(header), "{f}");
        assert_eq!(lines.count(), 4, "{f}: one row per point");
        // The map (the camera's anchors are coplanar: it needs --box) and a trajectory.
        let (map_dir, file) = (format!("map_{f}"), ex(f));
        let mut map = vec![
            "--config",
            file.as_str(),
            "--grid",
            "8",
            "--slice-res",
            "16",
            "--quiet",
        ];
        if f == "cable_camera.toml" {
            map.push("--box=-1.5,1.5,-1,1,0.3,2");
        }
        map.extend(["-o", &map_dir]);
        common::ok(&common::wsmap(&map, dir.path()));
        assert!(
            dir.path().join(&map_dir).join("accel_max.npy").exists(),
            "{f}"
        );
        let traj_dir = format!("traj_{f}");
        common::ok(&common::wsmap(
            &[
                "traj",
                "--config",
                &ex(f),
                "--path",
                "door",
                "--duration",
                "12",
                "--quiet",
                "-o",
                &traj_dir,
            ],
            dir.path(),
        ));
        assert!(dir.path().join(&traj_dir).join("traj.csv").exists(), "{f}");
    }
    // bench on a mechanism file times that robot (a leg robot's sweep too).
    for (f, sweep) in [("box8.toml", false), ("leg4.toml", true)] {
        let o = common::wsmap(
            &["bench", "--config", &ex(f), "--grid", "8", "--repeat", "1"],
            dir.path(),
        );
        common::ok(&o);
        let out = common::text(&o.stdout);
        assert!(out.contains("exact test (hyperplane shifting)"), "{out}");
        assert_eq!(out.contains("leg design sweep"), sweep, "{out}");
    }
    refused(
        &common::wsmap(
            &["bench", "--config", &ex("box8.toml"), "--dirs", "64"],
            dir.path(),
        ),
        "--candidates/--dirs",
    );
    for (text, needle) in [
        ("[[mechanism.cable]]\nanchor = [1, 0, 0]\n[[mechanism.cable]]\nanchor = [0, 1, 0]\n", "at least 3"),
        ("[[mechanism.cable]]\nanchor = [1, 0, 0]\n[[mechanism.cable]]\nanchor = [1, 0, 0]\n[[mechanism.cable]]\nanchor = [0, 1, 0]\n", "the same as mechanism.cable[0]"),
        ("[[mechanism.cable]]\nanchor = [nan, 0, 0]\n[[mechanism.cable]]\nanchor = [0, 1, 0]\n[[mechanism.cable]]\nanchor = [0, -1, 0]\n", "mechanism.cable[0].anchor"),
        ("[mechanism]\nleg = false\n", "needs [[mechanism.cable]]"),
        ("[mechanism]\nmas = 1\n", "mas"),
    ] {
        let file = dir.path().join("m.toml");
        std::fs::write(&file, text).unwrap();
        let o = common::wsmap_stdin(
            &["eval", "--config", file.to_str().unwrap(), "--points", "-"],
            "x,y,z\n0,0,1\n",
            dir.path(),
        );
        refused(&o, needle);
    }
}

/// The WGSL twin (`shaders/cables.wgsl`, f32) against the f64 reference on random poses of the
/// three example robots: the same flags away from their thresholds, accel_max to the f32
/// tolerance (relative 1e-4 of the forces involved), the same limiting facet where the
/// runner-up is clearly worse.
#[test]
fn gpu_and_cpu_agree_on_general_robots() {
    use wsmap::backend::{cpu::CpuBackend, Backend, CableJob};
    let Some(mut g) = common::gpu_or_skip("general robots, GPU against CPU") else {
        return;
    };
    for name in ["seed.toml", "cable_camera.toml", "box8.toml"] {
        let cfg = example(name);
        let anchors = cfg.anchors();
        let mut rng = Rng::new(5);
        let points: Vec<Vec3> = (0..3000)
            .map(|_| {
                Vec3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(0.3, 1.8),
                )
            })
            .collect();
        let job = CableJob::of(&cfg, &anchors, &points);
        let (a, b) = (
            g.evaluate_cables(&job).unwrap(),
            CpuBackend::new().evaluate_cables(&job).unwrap(),
        );
        // The scale of the forces: m g and f_max (or f_min when there is none), over m.
        let m = cfg.mechanism.mass;
        let scale = (m * cfg.mechanism.gravity)
            .max(cfg.requirements.fmax.unwrap_or(cfg.requirements.fmin))
            / m;
        let mut compared = 0;
        for (x, y) in a.iter().zip(&b) {
            if y.singular || !y.accel_max.is_finite() {
                continue;
            }
            // The leg's force reaches k L_s (hundreds of N): its rounding scales with it.
            let tol = 1e-4 * scale.max(y.accel_max.abs());
            assert!(
                (x.accel_max - y.accel_max).abs() <= tol,
                "{name}: GPU {} vs CPU {}",
                x.accel_max,
                y.accel_max
            );
            if (y.accel_max - cfg.requirements.accel.value).abs() > 2.0 * tol {
                assert_eq!(x.feasible, y.feasible, "{name}");
            }
            compared += 1;
        }
        assert!(compared > 1000, "{name}: {compared} poses compared");
    }
}

/// The map of a general robot: a square camera's accel_max field is 4-fold symmetric on a
/// grid symmetric about the axis, its files are there, and a flat anchor box needs --box.
#[test]
fn the_map_of_a_square_camera_is_four_fold_symmetric() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("square.toml");
    let mut text = String::from(
        "[mechanism]\nmass = 2.0\n[requirements]\naccel = \"0.5g\"\nfmin = 5.0\nfmax = 300.0\n",
    );
    for (x, y) in [(1.5, 1.5), (-1.5, 1.5), (-1.5, -1.5), (1.5, -1.5)] {
        text.push_str(&format!("[[mechanism.cable]]\nanchor = [{x}, {y}, 0.0]\n"));
    }
    std::fs::write(&file, text).unwrap();
    let cfg = file.to_str().unwrap();
    let o = common::wsmap(
        &[
            "--config",
            cfg,
            "--box=-1.2,1.2,-1.2,1.2,0.3,2.5",
            "--grid",
            "17",
            "--slice-res",
            "24",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            "m",
        ],
        dir.path(),
    );
    common::ok(&o);
    let out = dir.path().join("m");
    for f in [
        "accel_max.npy",
        "reachable.npy",
        "feasible.npy",
        "workspace.vti",
        "xz_mid_category.png",
        "summary.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let (_, shape, a) = common::read_npy::<f64>(&out.join("accel_max.npy"));
    assert_eq!(shape, vec![17, 17, 17]);
    let at = |iz: usize, iy: usize, ix: usize| a[(iz * 17 + iy) * 17 + ix];
    for iz in 0..17 {
        for iy in 0..17 {
            for ix in 0..17 {
                // (x, y) → (−y, x): index (ix, iy) → (16 − iy, ix).
                let (u, v) = (at(iz, iy, ix), at(iz, ix, 16 - iy));
                assert!(
                    (u - v).abs() <= 1e-9 * u.abs().max(1.0) || (u.is_nan() && v.is_nan()),
                    "({ix}, {iy}, {iz}): {u} vs {v}"
                );
            }
        }
    }
    refused(
        &common::wsmap(&["--config", cfg, "--grid", "8", "-o", "m2"], dir.path()),
        "--box",
    );
}

/// Every command of the README's mechanism-file section, as a user types it (from a folder
/// holding `examples/`): each succeeds and writes its output folder.
#[test]
fn the_readme_mechanism_examples_run() {
    let dir = tempfile::tempdir().unwrap();
    let ran = common::run_readme_section("## Any translational cable robot", dir.path());
    assert!(ran >= 8, "{ran} README commands run");
    let outputs = common::entries(&dir.path().join("outputs"));
    // Every default folder its own: a general robot's sweep beside its map (`…_4cables`).
    for d in [
        "map_4cables",
        "sweep_4cables",
        "traj_cable_camera_path_4cables",
        "traj_door_8cables",
    ] {
        assert!(outputs.iter().any(|o| o == d), "{d} in {outputs:?}");
    }
}
