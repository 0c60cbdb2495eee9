//! The tension distribution of general cable robots (least 2-norm in [f_min, f_max]) and
//! `wsmap traj` on mechanism files, against independent truths: every active set enumerated,
//! no feasible tensions of smaller norm nearby, Newton's law from the written CSV, the
//! hyperplane-shifting test for existence, and the seed model's unique tensions for three
//! cables.

mod common;

use common::{refused, Rng};
use wsmap::model::Config;
use wsmap::physics::cables::{cable_units, hyperplane_shifting};
use wsmap::physics::distribution::{all_kkt_points, least_norm};
use wsmap::physics::Vec3;

fn example(name: &str) -> Config {
    let c = Config::from_file(std::path::Path::new(&ex(name))).unwrap();
    c.validate().unwrap();
    c
}

fn ex(f: &str) -> String {
    format!("{}/examples/{f}", env!("CARGO_MANIFEST_DIR"))
}

/// Random poses and accelerations of the cable camera (4 cables) and the 8-cable box: where the
/// hyperplane-shifting margin says a distribution exists, `least_norm` finds it, it makes the
/// wrench to rounding, lies in the box, equals every KKT point of the 3ⁿ active sets, and no
/// feasible tensions nearby (along U's null space) have a smaller norm; where the margin is
/// negative, it finds none.
#[test]
fn least_norm_tensions_are_exact_and_optimal() {
    let mut rng = Rng::new(11);
    for (file, lo, hi, amax) in [
        (
            "cable_camera.toml",
            [-1.8, -1.3, 0.2],
            [1.8, 1.3, 2.0],
            15.0,
        ),
        ("box8.toml", [-0.9, -0.9, 0.1], [0.9, 0.9, 1.9], 250.0),
    ] {
        let cfg = example(file);
        let (m, g) = (cfg.mechanism.mass, cfg.mechanism.gravity);
        let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
        let anchors = cfg.anchors();
        let (mut found, mut none) = (0, 0);
        for _ in 0..300 {
            let p = Vec3::from(std::array::from_fn(|k| rng.uniform(lo[k], hi[k])));
            let a = rng.unit() * rng.uniform(0.0, amax);
            let u = cable_units(&anchors, &p).unwrap();
            let w = (a - Vec3::new(0.0, 0.0, g)) * m;
            let margin = hyperplane_shifting(&u, &w, m, fmin, fmax).accel_max;
            let d = least_norm(&u, &w, fmin, fmax, None);
            if margin.abs() < 1e-6 {
                continue;
            }
            let Some(d) = d else {
                assert!(
                    margin < 0.0,
                    "{file} {p:?}: margin {margin} but no distribution"
                );
                none += 1;
                continue;
            };
            assert!(margin > 0.0, "{file} {p:?}: margin {margin} but {d:?}");
            found += 1;
            let t = &d.tension;
            let made: Vec3 = u.iter().zip(t).map(|(uk, tk)| uk * *tk).sum();
            assert!(
                (made - w).norm() <= 1e-12 * fmax,
                "{file}: U T − w = {:?}",
                made - w
            );
            assert!(t.iter().all(|&x| (fmin..=fmax).contains(&x)), "{t:?}");
            let kkt = all_kkt_points(&u, &w, fmin, fmax);
            assert!(!kkt.is_empty());
            for k in &kkt {
                let diff = k
                    .iter()
                    .zip(t)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(diff < 1e-8, "{file} {p:?}: {k:?} vs {t:?}");
            }
            // Feasible neighbours along U's null space are no smaller.
            let um = nalgebra::DMatrix::from_fn(3, u.len(), |r, c| u[c][r]);
            let svd = um.svd(false, true);
            let vt = svd.v_t.unwrap();
            let norm = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
            for _ in 0..50 {
                let mut step = vec![0.0; u.len()];
                for row in 3..vt.nrows() {
                    let c = rng.uniform(-1.0, 1.0);
                    for (s, v) in step.iter_mut().zip(vt.row(row).iter()) {
                        *s += c * v;
                    }
                }
                let x: Vec<f64> = t.iter().zip(&step).map(|(a, b)| a + 0.5 * b).collect();
                if x.iter().all(|&v| (fmin..=fmax).contains(&v)) {
                    assert!(norm(&x) >= norm(t) - 1e-9, "{file}: a smaller feasible T");
                }
            }
        }
        assert!(
            found > 50 && none > 10,
            "{file}: {found} found, {none} none"
        );
    }
}

/// Three cables at the seed's winch points: the tensions are unique, so `traj` on
/// examples/seed.toml is the built-in robot's trajectory — the same closed form (a square
/// robot), the same header and every column equal to 1e-9 — and the least-norm distribution
/// of the redundant pipeline (`traj::general`, the QP with its active sets) run on the same
/// three cables gives the seed model's group tensions on the paper's path (its out-of-workspace
/// stretch included, where a cable would push), the same workspace flags and the same
/// forward-dynamics track.
#[test]
fn three_cable_trajectory_equals_the_seed_model() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut args = vec![
            "traj",
            "--path",
            "paper",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            out,
        ];
        args.extend(extra);
        common::ok(&common::wsmap(&args, dir.path()));
        let text = std::fs::read_to_string(dir.path().join(out).join("traj.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        (header, rows)
    };
    let (sh, seed) = run(&[], "seed");
    let (fh, file) = run(&["--config", &ex("seed.toml")], "file");
    assert_eq!(fh, sh, "one robot, one header");
    assert_eq!(file.len(), seed.len());
    for (s, f) in seed.iter().zip(&file) {
        for (c, (a, b)) in s.iter().zip(f).enumerate() {
            let same = (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-9 * a.abs().max(1.0);
            assert!(same, "t = {}, {}: {a} vs {b}", s[0], sh[c]);
        }
    }
    let plan = wsmap::request::TrajRequest {
        model: wsmap::request::ModelRequest {
            config: Some(wsmap::request::ConfigSource::File(ex("seed.toml").into())),
            ..Default::default()
        },
        k: None,
        ls: None,
        path: "paper".into(),
        timing: Default::default(),
        dt: 1e-3,
        fd_dt: 1e-4,
        leg_mass: 0.0,
        output: None,
        run: Default::default(),
    }
    .plan()
    .unwrap();
    let gh: Vec<String> = wsmap::traj::general::header(&plan.cfg)
        .split(',')
        .map(String::from)
        .collect();
    let general: Vec<Vec<f64>> = wsmap::traj::general::simulate(&plan)
        .samples
        .iter()
        .map(|x| wsmap::traj::general::row_values(x, &plan.cfg))
        .collect();
    assert_eq!(seed.len(), general.len());
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    let mut pushing = 0;
    for (s, g) in seed.iter().zip(&general) {
        for name in ["tension1", "tension2", "tension3"] {
            let (a, b) = (s[col(&sh, name)], g[col(&gh, name)]);
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(10.0),
                "t = {}: {a} vs {b}",
                s[0]
            );
        }
        assert_eq!(
            s[col(&sh, "in_workspace")],
            g[col(&gh, "in_workspace")],
            "t = {}",
            s[0]
        );
        for name in ["fd_x", "fd_y", "fd_z", "leg_length", "spring_force"] {
            assert!(
                (s[col(&sh, name)] - g[col(&gh, name)]).abs() < 1e-11,
                "{name}"
            );
        }
        pushing += usize::from(g[col(&gh, "in_workspace")] == 0.0);
    }
    assert!(
        pushing > 0,
        "the paper's path leaves the workspace at t ≈ 0.38 s"
    );
}

/// The example robots along paths through `traj`: the general header, Newton's law
/// recomputed from the written columns (Σ T_i u_i + m g = m a, u_i from the anchors), the
/// tensions in [f_min, f_max], the forward-dynamics check within tolerance, the summary's
/// counts; a leg mass for a robot without a leg refused.
#[test]
fn general_trajectories_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    for (file, path, n) in [
        (
            "cable_camera.toml",
            "waypoints:".to_string() + &ex("cable_camera_path.csv"),
            4,
        ),
        ("box8.toml", "door".to_string(), 8),
    ] {
        let cfg = example(file);
        let out = format!("t_{n}");
        let o = common::wsmap(
            &[
                "traj",
                "--config",
                &ex(file),
                "--path",
                &path,
                "--duration",
                "12",
                "--backend",
                "cpu",
                "--quiet",
                "-o",
                &out,
            ],
            dir.path(),
        );
        common::ok(&o);
        let d = dir.path().join(&out);
        for f in [
            "traj.csv",
            "tensions.png",
            "lengths.png",
            "path_xz.png",
            "path_xy.png",
            "summary.json",
        ] {
            assert!(d.join(f).exists(), "{file}: {f}");
        }
        let text = std::fs::read_to_string(d.join("traj.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.join(","), wsmap::traj::general::header(&cfg));
        let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
        let (m, g) = (cfg.mechanism.mass, cfg.mechanism.gravity);
        let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
        let anchors = cfg.anchors();
        let mut rows = 0;
        for l in lines {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            let p = Vec3::new(v[1], v[2], v[3]);
            let a = Vec3::new(v[7], v[8], v[9]);
            let mut force = Vec3::new(0.0, 0.0, m * g);
            for (i, anchor) in anchors.iter().enumerate() {
                let t = v[col(&format!("tension{}", i + 1))];
                assert!(
                    (fmin - 1e-9..=fmax + 1e-9).contains(&t),
                    "{file}: T{} = {t}",
                    i + 1
                );
                force += (anchor - p).normalize() * t;
                let len = v[col(&format!("length{}", i + 1))];
                assert!((len - (anchor - p).norm()).abs() < 1e-12);
            }
            assert!(
                (force - a * m).norm() < 1e-10,
                "{file} t = {}: residual {:?}",
                v[0],
                force - a * m
            );
            assert_eq!(v[col("within_bounds")], 1.0);
            assert!(v[col("accel_margin")] >= 0.0);
            assert!(v[col("fd_error")] < 1e-6, "{file} t = {}", v[0]);
            rows += 1;
        }
        assert!(rows > 1000);
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(
            s["forward_dynamics"]["smooth_stretches_within_tolerance"],
            true
        );
        assert_eq!(s["limits"]["samples_outside_workspace"], 0);
        assert_eq!(s["tensions_found"]["qp_unpolished"], 0);
        assert!(s["limits"]["first_violation"].is_null());
    }
    refused(
        &common::wsmap(
            &[
                "traj",
                "--config",
                &ex("cable_camera.toml"),
                "--leg-mass",
                "0.2",
            ],
            dir.path(),
        ),
        "no leg",
    );
    assert!(
        !dir.path().join("outputs").exists(),
        "a refusal writes nothing"
    );
}
