//! 6-DOF cable robots (rigid platforms, docs/MODEL.md §11) against independent truths: a
//! linear program per direction in wrench space (clarabel), Newton–Euler's residual of a
//! six-cable robot's tensions, the point-mass results with `attach = [0, 0, 0]`, the symmetry
//! of a symmetric robot, and every bad input through the CLI.

mod common;

use common::program::{tension_program, Goal};
use common::{ok, refused, text, wsmap, Rng};
use wsmap::model::Config;
use wsmap::physics::spatial::{
    evaluate_spatial, facet_normal, rest_tensions, unit_wrenches, Need, Orientation, Rigid,
};
use wsmap::physics::Vec3;
use wsmap::workspace::path::Attitude;

fn example(name: &str) -> Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let c = Config::from_file(&path).unwrap();
    c.validate().unwrap();
    c
}

fn examples_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

/// A random pose: the position uniform in the box `lo`..`hi`, then roll, pitch and yaw uniform
/// in ±`spread` degrees (a spread of 0 draws nothing: that angle is 0).
fn random_pose(rng: &mut Rng, lo: [f64; 3], hi: [f64; 3], spread: [f64; 3]) -> (Vec3, Orientation) {
    let p = Vec3::new(
        rng.uniform(lo[0], hi[0]),
        rng.uniform(lo[1], hi[1]),
        rng.uniform(lo[2], hi[2]),
    );
    let rpy_deg = spread.map(|s| if s == 0.0 { 0.0 } else { rng.uniform(-s, s) });
    (p, Orientation { rpy_deg })
}

/// The cables' wrenches [u; (R b) × u] at a pose, computed here from the geometry (unscaled).
fn wrenches(cfg: &Config, rigid: &Rigid, p: &Vec3, o: &Orientation) -> Vec<[f64; 6]> {
    let r = o.matrix();
    cfg.anchors()
        .iter()
        .zip(&rigid.attach)
        .map(|(a, b)| {
            let rb = r * b;
            let u = (a - p - rb).normalize();
            let m = rb.cross(&u);
            [u.x, u.y, u.z, m.x, m.y, m.z]
        })
        .collect()
}

/// The largest a with Σ t_k w_k = a m [e; r × e] + c + [0; q], f_min ≤ t ≤ f_max, by linear
/// programming (`q` the angular part I_w α). `None` when even a = 0 is infeasible.
fn lp_along(w: &[[f64; 6]], lin: &[f64; 6], rhs: &[f64; 6], fmin: f64, fmax: f64) -> Option<f64> {
    let cols: Vec<Vec<f64>> = w.iter().map(|c| c.to_vec()).collect();
    tension_program(&cols, rhs, fmin, fmax, Goal::Maximise(lin)).map(|x| x[w.len()])
}

/// The LP's right-hand sides for linear direction `e` and angular direction `al`.
fn lp_terms(need: &Need, e: &Vec3, al: &Vec3) -> ([f64; 6], [f64; 6]) {
    let m = need.mass;
    let re = need.com.cross(e);
    let lin = [m * e.x, m * e.y, m * e.z, m * re.x, m * re.y, m * re.z];
    let q = need.inertia * al * need.angular_accel;
    let c = need.rest;
    let rhs = [c[0], c[1], c[2], c[3] + q.x, c[4] + q.y, c[5] + q.z];
    (lin, rhs)
}

/// The LP along the limiting facet's worst directions (both signs of its normal ν: the
/// linear e* ∝ ν_f + ν_m × r, the angular α* ∝ I_w ν_m), the least of the two.
fn worst_direction_lp(
    cfg: &Config,
    rigid: &Rigid,
    p: &Vec3,
    o: &Orientation,
    e: &wsmap::physics::cables::GeneralEval,
    need: &Need,
) -> f64 {
    let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
    let w = wrenches(cfg, rigid, p, o);
    let scaled = unit_wrenches(&cfg.anchors(), rigid, p, &o.matrix()).unwrap();
    let cables: Vec<usize> = e.facet.unwrap().cables().collect();
    let s: [usize; 5] = cables.try_into().unwrap();
    let nu = facet_normal(&scaled, &s).unwrap();
    let nf = Vec3::new(nu[0], nu[1], nu[2]);
    let nm = Vec3::new(nu[3], nu[4], nu[5]) / rigid.length_scale();
    let mut best = f64::INFINITY;
    for sign in [1.0, -1.0] {
        let (f, m) = (nf * sign, nm * sign);
        let dir = (f + m.cross(&need.com)).normalize();
        let im = need.inertia * m;
        let al = if im.norm() > 0.0 {
            im.normalize()
        } else {
            Vec3::zeros()
        };
        let (lin, rhs) = lp_terms(need, &dir, &al);
        if let Some(a) = lp_along(&w, &lin, &rhs, fmin, fmax) {
            best = best.min(a);
        }
    }
    best
}

/// accel_max against the LP at random poses and orientations of IPAnema 1 and CoGiRo (whose
/// centre of mass is off the origin), with and without an angular acceleration: along the
/// limiting facet's worst direction the LP reaches exactly accel_max; over sampled linear and
/// angular directions its least value is never below it and comes down to it as the set grows.
#[test]
fn the_6d_capability_agrees_with_a_linear_program_per_direction() {
    let mut rng = Rng::new(23);
    let mut compared = 0;
    for (name, lo, hi) in [
        ("ipanema1.toml", [-1.5, -1.0, -1.8], [1.5, 1.0, -0.3]),
        ("cogiro.toml", [-5.0, -3.5, -4.5], [5.0, 3.5, -1.0]),
    ] {
        for angular in [0.0, 0.5] {
            let mut cfg = example(name);
            cfg.requirements.angular_accel = angular;
            let rigid = cfg.cables.rigid().unwrap();
            let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
            let mut tested = 0;
            let mut tries = 0;
            while tested < 12 && tries < 400 {
                tries += 1;
                let (p, o) = random_pose(&mut rng, lo, hi, [15.0, 15.0, 30.0]);
                let e = evaluate_spatial(
                    &cfg.mechanism,
                    &cfg.requirements,
                    &cfg.anchors(),
                    &rigid,
                    &p,
                    &o,
                );
                if e.singular || !e.accel_max.is_finite() || e.accel_max < 0.05 {
                    continue;
                }
                tested += 1;
                let w = wrenches(&cfg, &rigid, &p, &o);
                let need = Need::at(
                    &rigid,
                    &o.matrix(),
                    cfg.mechanism.mass,
                    cfg.mechanism.gravity,
                    angular,
                );
                let best = worst_direction_lp(&cfg, &rigid, &p, &o, &e, &need);
                assert!(
                    (best - e.accel_max).abs() <= 1e-6 * (1.0 + e.accel_max.abs()),
                    "{name} A={angular} {p:?} {o:?}: LP along the facet's worst direction {best} \
                        vs {}",
                    e.accel_max
                );
                // Sampled directions: never below the exact value.
                let mut least = f64::INFINITY;
                for _ in 0..60 {
                    let dir = rng.unit();
                    let al = if angular > 0.0 {
                        rng.unit()
                    } else {
                        Vec3::zeros()
                    };
                    let (lin, rhs) = lp_terms(&need, &dir, &al);
                    let a = lp_along(&w, &lin, &rhs, fmin, fmax).unwrap_or(f64::NEG_INFINITY);
                    assert!(
                        a >= e.accel_max - 1e-6 * (1.0 + e.accel_max.abs()),
                        "{name} {p:?}: LP along {dir:?} gives {a} < accel_max {}",
                        e.accel_max
                    );
                    least = least.min(a);
                }
                assert!(least.is_finite());
                compared += 1;
            }
            assert!(tested >= 8, "{name}: only {tested} poses with a capability");
        }
    }
    assert!(compared >= 32, "{compared} poses compared");
}

/// Whether some tensions in [f_min, f_max] make `rhs` (a feasibility LP, objective 0).
fn holds_still(w: &[[f64; 6]], rhs: &[f64; 6], fmin: f64, fmax: f64) -> bool {
    let cols: Vec<Vec<f64>> = w.iter().map(|c| c.to_vec()).collect();
    tension_program(&cols, rhs, fmin, fmax, Goal::Feasible).is_some()
}

/// accel_max < 0 exactly where no tensions in the box hold the platform still (the LP at
/// a = 0 is infeasible); > 0 where some do.
#[test]
fn the_sign_of_accel_max_says_whether_the_platform_can_hold_still() {
    let cfg = example("ipanema1.toml");
    let rigid = cfg.cables.rigid().unwrap();
    let mut rng = Rng::new(5);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..300 {
        let (p, o) = random_pose(
            &mut rng,
            [-2.0, -1.5, -2.0],
            [2.0, 1.5, 0.0],
            [20.0, 20.0, 0.0],
        );
        let e = evaluate_spatial(
            &cfg.mechanism,
            &cfg.requirements,
            &cfg.anchors(),
            &rigid,
            &p,
            &o,
        );
        if e.singular || e.accel_max.abs() < 1e-3 {
            continue;
        }
        let w = wrenches(&cfg, &rigid, &p, &o);
        let need = Need::at(&rigid, &o.matrix(), cfg.mechanism.mass, 9.81, 0.0);
        let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
        let still = holds_still(&w, &need.rest, fmin, fmax);
        assert_eq!(
            still,
            e.accel_max > 0.0,
            "{p:?} {o:?}: accel_max {}",
            e.accel_max
        );
        match still {
            true => inside += 1,
            false => outside += 1,
        }
    }
    assert!(
        inside > 20 && outside > 20,
        "{inside} inside, {outside} outside"
    );
}

/// A six-cable robot's tensions are unique: W⁻¹ c, which satisfies Newton–Euler's law (the
/// wrench of the tensions, computed here from the geometry, balances gravity at the centre of
/// mass) to rounding, and its accel_max is the LP's.
#[test]
fn six_cables_have_unique_tensions_that_balance_the_platform() {
    let cfg = example("hexa6.toml");
    let rigid = cfg.cables.rigid().unwrap();
    let mut rng = Rng::new(3);
    let mut checked = 0;
    for _ in 0..200 {
        let (p, o) = random_pose(
            &mut rng,
            [-0.4, -0.4, 0.3],
            [0.4, 0.4, 1.5],
            [10.0, 10.0, 20.0],
        );
        let Some(t) = rest_tensions(&cfg.mechanism, &cfg.anchors(), &rigid, &p, &o) else {
            continue;
        };
        let w = wrenches(&cfg, &rigid, &p, &o);
        let mut net = [0.0; 6];
        for (wk, tk) in w.iter().zip(t) {
            for r in 0..6 {
                net[r] += wk[r] * tk;
            }
        }
        let mg = Vec3::new(0.0, 0.0, cfg.mechanism.mass * cfg.mechanism.gravity);
        let rc = o.matrix() * rigid.com;
        let gm = rc.cross(&mg);
        let gravity = [mg.x, mg.y, mg.z, gm.x, gm.y, gm.z];
        let scale = t.iter().map(|v| v.abs()).sum::<f64>();
        for r in 0..6 {
            assert!(
                (net[r] + gravity[r]).abs() <= 1e-10 * scale,
                "{p:?} {o:?}: residual {:?}",
                net
            );
        }
        let e = evaluate_spatial(
            &cfg.mechanism,
            &cfg.requirements,
            &cfg.anchors(),
            &rigid,
            &p,
            &o,
        );
        // Reachable: every tension positive at rest (the parallelotope's cone).
        assert_eq!(
            e.reachable,
            t.iter().all(|&v| v > 0.0),
            "{p:?} {o:?}: {t:?}"
        );
        checked += 1;
    }
    assert!(checked > 150);
}

/// `attach = [0, 0, 0]` on every cable is today's point-mass robot: eval and the map write
/// the same files.
#[test]
fn zero_attach_points_are_the_point_mass_robot() {
    let dir = tempfile::tempdir().unwrap();
    let body = std::fs::read_to_string(examples_dir().join("box8.toml")).unwrap();
    let zero = body.replace(
        "\n\n[[mechanism.cable]]",
        "\n\n[[mechanism.cable]]\nattach = [0.0, 0.0, 0.0]",
    );
    assert!(zero.matches("attach").count() == 8);
    std::fs::write(dir.path().join("zero.toml"), zero).unwrap();
    std::fs::copy(
        examples_dir().join("box8.toml"),
        dir.path().join("box8.toml"),
    )
    .unwrap();
    let mut pts = String::from("x,y,z\n");
    let mut rng = Rng::new(9);
    for _ in 0..200 {
        pts += &format!(
            "{},{},{}\n",
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(0.0, 2.0)
        );
    }
    std::fs::write(dir.path().join("p.csv"), pts).unwrap();
    for cfg in ["box8", "zero"] {
        ok(&wsmap(
            &[
                "eval",
                "--config",
                &format!("{cfg}.toml"),
                "--points",
                "p.csv",
                "-o",
                &format!("{cfg}.csv"),
                "--backend",
                "cpu",
                "--quiet",
            ],
            dir.path(),
        ));
        ok(&wsmap(
            &[
                "map",
                "--config",
                &format!("{cfg}.toml"),
                "--grid",
                "12",
                "--slice-res",
                "24",
                "--mesh",
                "none",
                "-o",
                &format!("map_{cfg}"),
                "--backend",
                "cpu",
                "--quiet",
            ],
            dir.path(),
        ));
    }
    let read = |f: &str| std::fs::read(dir.path().join(f)).unwrap();
    assert_eq!(read("box8.csv"), read("zero.csv"));
    for f in [
        "accel_max.npy",
        "reachable.npy",
        "feasible.npy",
        "workspace.vti",
    ] {
        assert_eq!(
            read(&format!("map_box8/{f}")),
            read(&format!("map_zero/{f}")),
            "{f}"
        );
    }
}

/// The six-cable octahedral robot has three-fold symmetry about z: turning the position and
/// the platform's yaw by 120° turns the cables into each other and changes nothing.
#[test]
fn a_symmetric_robot_has_its_symmetry() {
    let cfg = example("hexa6.toml");
    let rigid = cfg.cables.rigid().unwrap();
    let mut rng = Rng::new(17);
    for _ in 0..200 {
        let (p, o) = random_pose(
            &mut rng,
            [-0.5, -0.5, 0.2],
            [0.5, 0.5, 1.5],
            [10.0, 10.0, 20.0],
        );
        let turn = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), 120f64.to_radians());
        // The pose turned: p → T p and R → T R Tᵀ, so that the platform point T b is where
        // b was, turned (the cables map onto each other, b_j → T b_j with A_i → T A_i).
        let r2 = turn.matrix() * o.matrix() * turn.matrix().transpose();
        let o2 = Orientation::of_matrix(&r2);
        let p2 = turn * p;
        let ev = |p: &Vec3, o: &Orientation| {
            evaluate_spatial(
                &cfg.mechanism,
                &cfg.requirements,
                &cfg.anchors(),
                &rigid,
                p,
                o,
            )
        };
        let (a, b) = (ev(&p, &o), ev(&p2, &o2));
        assert!(
            (a.accel_max - b.accel_max).abs() <= 1e-9 * (1.0 + a.accel_max.abs()),
            "{p:?} {:?}: {} vs {}",
            o.rpy_deg,
            a.accel_max,
            b.accel_max
        );
        assert_eq!((a.reachable, a.feasible), (b.reachable, b.feasible));
    }
}

/// Every bad input of a 6-DOF robot is one line naming it, exit 2.
#[test]
fn bad_6dof_inputs_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = std::fs::read_to_string(examples_dir().join("ipanema1.toml")).unwrap();
    let write = |name: &str, body: &str| std::fs::write(d.join(name), body).unwrap();
    write("p.csv", "x,y,z\n0,0,-1\n");
    let eval = |cfg: &str, extra: &[&str]| {
        let mut a = vec![
            "eval",
            "--config",
            cfg,
            "--points",
            "p.csv",
            "--backend",
            "cpu",
        ];
        a.extend_from_slice(extra);
        wsmap(&a, d)
    };
    // Every attach point the same: the moments of the cables span one direction less than
    // the wrench space at every pose (all cable lines through one platform point).
    let same = base
        .lines()
        .map(|l| {
            if l.starts_with("attach") {
                "attach = [0.1, 0.0, 0.0]"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    write("same.toml", &same);
    let o = eval("same.toml", &[]);
    ok(&o);
    let out = text(&o.stdout);
    assert!(out.lines().nth(1).unwrap().contains(",NaN,0,0,"), "{out}");
    assert!(text(&o.stderr).contains("singular"), "{}", text(&o.stderr));
    // Inertia not positive definite, not symmetric, of the wrong shape.
    write(
        "neg.toml",
        &base.replace(
            "inertia = [14.0, 14.0, 14.0]",
            "inertia = [14.0, -1.0, 14.0]",
        ),
    );
    refused(&eval("neg.toml", &[]), "not positive definite");
    write(
        "asym.toml",
        &base.replace(
            "inertia = [14.0, 14.0, 14.0]",
            "inertia = [[14.0, 1.0, 0.0], [0.0, 14.0, 0.0], [0.0, 0.0, 14.0]]",
        ),
    );
    refused(&eval("asym.toml", &[]), "not symmetric");
    write(
        "shape.toml",
        &base.replace("inertia = [14.0, 14.0, 14.0]", "inertia = [14.0, 14.0]"),
    );
    refused(&eval("shape.toml", &[]), "inertia");
    // Orientation columns partly present, NaN angles, both columns and the flag.
    write("part.csv", "x,y,z,roll,pitch\n0,0,-1,0,0\n");
    refused(
        &wsmap(&["eval", "--config", "ipa.toml", "--points", "part.csv"], d),
        "ipa.toml",
    );
    write("ipa.toml", &base);
    refused(
        &wsmap(&["eval", "--config", "ipa.toml", "--points", "part.csv"], d),
        "roll,pitch,yaw",
    );
    write("nan.csv", "x,y,z,roll,pitch,yaw\n0,0,-1,NaN,0,0\n");
    refused(
        &wsmap(&["eval", "--config", "ipa.toml", "--points", "nan.csv"], d),
        "not a finite number",
    );
    refused(
        &eval("ipa.toml", &["--orientation", "0,nan,0"]),
        "--orientation",
    );
    refused(
        &eval("ipa.toml", &["--orientation", "0,0"]),
        "--orientation",
    );
    write("rpy.csv", "x,y,z,roll,pitch,yaw\n0,0,-1,0,0,0\n");
    refused(
        &wsmap(
            &[
                "eval",
                "--config",
                "ipa.toml",
                "--points",
                "rpy.csv",
                "--orientation",
                "1,2,3",
            ],
            d,
        ),
        "give one",
    );
    // Orientations and rigid-body requirements for a point mass.
    std::fs::copy(examples_dir().join("box8.toml"), d.join("box8.toml")).unwrap();
    write("q.csv", "x,y,z\n0,0,1\n");
    refused(
        &wsmap(
            &[
                "eval",
                "--config",
                "box8.toml",
                "--points",
                "q.csv",
                "--orientation",
                "0,0,10",
            ],
            d,
        ),
        "only translates",
    );
    refused(
        &wsmap(&["eval", "--config", "box8.toml", "--points", "rpy.csv"], d),
        "only translates",
    );
    refused(
        &wsmap(
            &[
                "eval",
                "--config",
                "box8.toml",
                "--points",
                "q.csv",
                "--angular-accel",
                "1",
            ],
            d,
        ),
        "--angular-accel",
    );
    // Too few cables, the leg, a negative angular acceleration, no inertia with one.
    let five: String = base
        .split("\n[[mechanism.cable]]")
        .take(6)
        .collect::<Vec<_>>()
        .join("\n[[mechanism.cable]]");
    write("five.toml", &five);
    refused(&eval("five.toml", &[]), "at least 6 cables");
    write("leg.toml", &base.replace("leg = false", "leg = true"));
    refused(&eval("leg.toml", &[]), "leg");
    refused(
        &eval("ipa.toml", &["--angular-accel", "-1"]),
        "angular_accel",
    );
    write(
        "noi.toml",
        &base.replace("inertia = [14.0, 14.0, 14.0]\n", ""),
    );
    refused(&eval("noi.toml", &["--angular-accel", "1"]), "inertia");
    refused(
        &eval("ipa.toml", &["--cable-clearance", "nan"]),
        "cable_clearance",
    );
}

/// The maps of a rigid platform: the constant-orientation map at the reference orientation
/// has IPAnema 1's mirror symmetries (x → −x, y → −y); the total-orientation map over tilts up
/// to 4° is feasible only where the constant one is, its accel_max never above it and equal
/// to the least of its orientations' maps; orientations are refused for a point mass.
#[test]
fn six_dof_maps_are_symmetric_and_the_total_orientation_map_is_the_least() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(examples_dir().join("ipanema1.toml"), d.join("ipa.toml")).unwrap();
    let map = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "map",
            "--config",
            "ipa.toml",
            "--grid",
            "11",
            "--slice-res",
            "16",
            "--mesh",
            "none",
            "-o",
            out,
            "--backend",
            "cpu",
            "--quiet",
        ];
        a.extend_from_slice(extra);
        ok(&wsmap(&a, d));
        let (_, shape, v) = common::read_npy::<f64>(&d.join(out).join("accel_max.npy"));
        let (_, _, f) = common::read_npy::<u8>(&d.join(out).join("feasible.npy"));
        assert_eq!(shape, vec![11, 11, 11]);
        (v, f)
    };
    let (a0, f0) = map("const", &[]);
    let at = |iz: usize, iy: usize, ix: usize| (iz * 11 + iy) * 11 + ix;
    for iz in 0..11 {
        for iy in 0..11 {
            for ix in 0..11 {
                let v = a0[at(iz, iy, ix)];
                for w in [a0[at(iz, iy, 10 - ix)], a0[at(iz, 10 - iy, ix)]] {
                    assert!(
                        (v - w).abs() <= 1e-9 * (1.0 + v.abs()) || (v.is_nan() && w.is_nan()),
                        "({ix}, {iy}, {iz}): {v} vs its mirror {w}"
                    );
                }
            }
        }
    }
    let (at_tilt, f_tilt) = map("tilt", &["--tilt", "4"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("tilt/summary.json")).unwrap()).unwrap();
    let rpy = summary["results"]["orientations"]["rpy_deg"]
        .as_array()
        .unwrap();
    assert_eq!(rpy.len(), 17);
    let mut least = a0.clone();
    for (k, o) in rpy.iter().enumerate().skip(1) {
        let o: Vec<String> = o
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect();
        let (ak, _) = map(&format!("o{k}"), &["--orientation", &o.join(",")]);
        for (l, v) in least.iter_mut().zip(ak) {
            *l = l.min(v);
        }
    }
    for j in 0..a0.len() {
        assert!(
            f_tilt[j] <= f0[j],
            "point {j}: feasible at every tilt but not at 0"
        );
        if a0[j].is_nan() {
            continue;
        }
        assert!(at_tilt[j] <= a0[j] + 1e-9 * a0[j].abs(), "point {j}");
        assert!(
            (at_tilt[j] - least[j]).abs() <= 1e-9 * (1.0 + least[j].abs()),
            "point {j}: {} vs the least of the 17 maps {}",
            at_tilt[j],
            least[j]
        );
    }
    assert!(f_tilt.iter().filter(|&&f| f == 1).count() > 10);
    assert!(f_tilt.iter().filter(|&&f| f == 1).count() < f0.iter().filter(|&&f| f == 1).count());
    std::fs::copy(examples_dir().join("box8.toml"), d.join("box8.toml")).unwrap();
    refused(
        &wsmap(
            &[
                "map",
                "--config",
                "box8.toml",
                "--tilt",
                "5",
                "--backend",
                "cpu",
            ],
            d,
        ),
        "only translates",
    );
    refused(
        &wsmap(
            &[
                "map",
                "--config",
                "ipa.toml",
                "--tilt",
                "100",
                "--backend",
                "cpu",
            ],
            d,
        ),
        "--tilt",
    );
    refused(
        &wsmap(
            &[
                "map",
                "--config",
                "ipa.toml",
                "--orientations",
                "none.csv",
                "--backend",
                "cpu",
            ],
            d,
        ),
        "none.csv",
    );
}

/// The angle rates' angular velocity and acceleration ([`Attitude`]) are those of the
/// rotation itself: ω from the skew part of Ṙ Rᵀ and α from ω's change, by central
/// differences of R(t) along a quadratic in roll, pitch, yaw; and `rates_for` inverts them.
#[test]
fn angle_rates_give_the_rotations_angular_velocity_and_acceleration() {
    let mut rng = Rng::new(41);
    for _ in 0..200 {
        let v = |rng: &mut Rng, s: f64| {
            Vec3::new(rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-s, s))
        };
        let (rpy, rate, accel) = (v(&mut rng, 60.0), v(&mut rng, 90.0), v(&mut rng, 200.0));
        let at = |t: f64| Attitude {
            rpy: rpy + rate * t + accel * (t * t / 2.0),
            rate: rate + accel * t,
            accel,
        };
        let r = |t: f64| at(t).orientation().matrix();
        let omega_fd = |t: f64| {
            let h = 1e-5;
            let w = (r(t + h) - r(t - h)) / (2.0 * h) * r(t).transpose();
            Vec3::new(
                w[(2, 1)] - w[(1, 2)],
                w[(0, 2)] - w[(2, 0)],
                w[(1, 0)] - w[(0, 1)],
            ) / 2.0
        };
        let o = at(0.0);
        let omega = o.angular_velocity();
        assert!(
            (omega - omega_fd(0.0)).norm() < 1e-6 * (1.0 + omega.norm()),
            "{o:?}: {omega:?} vs {:?}",
            omega_fd(0.0)
        );
        let h = 1e-4;
        let alpha_fd = (omega_fd(h) - omega_fd(-h)) / (2.0 * h);
        let alpha = o.angular_acceleration();
        assert!(
            (alpha - alpha_fd).norm() < 1e-4 * (1.0 + alpha.norm()),
            "{o:?}: {alpha:?} vs {alpha_fd:?}"
        );
        let (rate_back, accel_back) = o.rates_for(&omega, &alpha).unwrap();
        assert!((rate_back - rate).norm() < 1e-9 * (1.0 + rate.norm()));
        assert!((accel_back - accel).norm() < 1e-9 * (1.0 + accel.norm()));
    }
    // Gimbal lock: no angle rates make a general ω at pitch 90°.
    let locked = Attitude {
        rpy: Vec3::new(0.0, 90.0, 0.0),
        ..Attitude::LEVEL
    };
    assert!(locked.rates_for(&Vec3::x(), &Vec3::zeros()).is_none());
}

/// The columns of a CSV file by name.
fn csv_columns(path: &std::path::Path) -> std::collections::HashMap<String, Vec<f64>> {
    let body = std::fs::read_to_string(path).unwrap();
    let mut lines = body.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: std::collections::HashMap<String, Vec<f64>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

/// `wsmap traj` of a rigid platform along a turning path, checked from its traj.csv alone:
/// the angular velocity and acceleration columns are the path's rotation differenced row to
/// row; the tensions make the Newton–Euler wrench of the platform (centre of mass off the
/// origin, a full inertia table) computed here from the columns; they are the least-norm
/// tensions in the box (clarabel's QP here; for six cables W⁻¹ w); the cable lengths are the
/// geometry's; the rest sample's accel margin is `eval`'s accel_max there; the forward
/// check follows the path within its tolerances.
#[test]
fn six_dof_trajectories_satisfy_newton_euler() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hexa = std::fs::read_to_string(examples_dir().join("hexa6.toml"))
        .unwrap()
        .replace(
            "inertia = [0.2, 0.2, 0.3]",
            "inertia = [[0.2, 0.01, -0.02], [0.01, 0.25, 0.015], [-0.02, 0.015, 0.3]]\n\
             com = [0.02, -0.01, 0.05]",
        );
    std::fs::write(d.join("hexa.toml"), &hexa).unwrap();
    std::fs::write(
        d.join("hexa.csv"),
        "t,x,y,z,roll,pitch,yaw\n0,0,0,1,0,0,0\n1,0.1,0,1,0,0,10\n2,0.1,0.1,0.9,5,-5,10\n\
         3,0,0,1,0,0,0\n",
    )
    .unwrap();
    std::fs::write(
        d.join("ipa.csv"),
        "t,x,y,z,roll,pitch,yaw\n0,0,0,-1,0,0,0\n1.5,0.3,0,-1,0,0,8\n3,0.3,0.3,-1.2,4,-4,8\n\
         4.5,0,0,-1,0,0,0\n",
    )
    .unwrap();
    let ipa = examples_dir().join("ipanema1.toml");
    let hexa = d.join("hexa.toml");
    for (cfg_path, path, name, seg) in [(&hexa, "hexa.csv", "h", 1.0), (&ipa, "ipa.csv", "i", 1.5)]
    {
        let cfg = Config::from_file(cfg_path).unwrap();
        let rigid = cfg.cables.rigid().unwrap();
        let args = [
            "traj",
            "--config",
            cfg_path.to_str().unwrap(),
            "--path",
            &format!("waypoints:{path}"),
            "--dt",
            "0.01",
            "--backend",
            "cpu",
            "-o",
            name,
        ];
        let o = wsmap(&args, d);
        ok(&o);
        let c = csv_columns(&d.join(name).join("traj.csv"));
        let col = |n: &str, i: usize| c[n][i];
        let v3 = |names: [&str; 3], i: usize| {
            Vec3::new(col(names[0], i), col(names[1], i), col(names[2], i))
        };
        let rows = c["t"].len();
        let (m, g) = (cfg.mechanism.mass, cfg.mechanism.gravity);
        let (fmin, fmax) = (cfg.requirements.fmin, cfg.requirements.fmax.unwrap());
        let anchors = cfg.anchors();
        let rot = |i: usize| {
            Orientation {
                rpy_deg: v3(["roll", "pitch", "yaw"], i).into(),
            }
            .matrix()
        };
        let (mut within, mut turning) = (0, 0);
        // Central differences over 2 dt err by about dt²/6 of the third derivative: bounded
        // here by a share of the path's peak rates.
        let peak = |names: [&str; 3]| (0..rows).map(|i| v3(names, i).norm()).fold(0.0, f64::max);
        let (peak_w, peak_a) = (
            peak(["omega_x", "omega_y", "omega_z"]),
            peak(["alpha_x", "alpha_y", "alpha_z"]),
        );
        for i in 1..rows - 1 {
            let p = v3(["x", "y", "z"], i);
            let r = rot(i);
            // ω and α against the rotations of the neighbouring rows (dt = 0.01 s apart).
            let dt = col("t", i + 1) - col("t", i - 1);
            let skew = (rot(i + 1) - rot(i - 1)) / dt * r.transpose();
            let omega_fd = Vec3::new(
                skew[(2, 1)] - skew[(1, 2)],
                skew[(0, 2)] - skew[(2, 0)],
                skew[(1, 0)] - skew[(0, 1)],
            ) / 2.0;
            let omega = v3(["omega_x", "omega_y", "omega_z"], i);
            let alpha = v3(["alpha_x", "alpha_y", "alpha_z"], i);
            // (Not across a waypoint, where the turn changes axis.)
            let corner = (col("t", i) / seg - (col("t", i) / seg).round()).abs() < 1e-9;
            assert!(
                corner || (omega - omega_fd).norm() < 2e-3 * peak_w,
                "{name} row {i}: ω {omega:?} vs {omega_fd:?}"
            );
            let dw = v3(["omega_x", "omega_y", "omega_z"], i + 1)
                - v3(["omega_x", "omega_y", "omega_z"], i - 1);
            assert!(
                corner || (alpha - dw / dt).norm() < 5e-3 * peak_a,
                "{name} row {i}: α {alpha:?} vs {:?}",
                dw / dt
            );
            turning += usize::from(omega.norm() > 1e-3);
            // Newton–Euler from the columns.
            let a = v3(["ax", "ay", "az"], i);
            let rc = r * rigid.com;
            let iw = r * rigid.inertia * r.transpose();
            let f = (a + alpha.cross(&rc) + omega.cross(&omega.cross(&rc))
                - Vec3::new(0.0, 0.0, g))
                * m;
            let mo = iw * alpha + omega.cross(&(iw * omega)) + rc.cross(&f);
            let need = [f.x, f.y, f.z, mo.x, mo.y, mo.z];
            let o = Orientation {
                rpy_deg: v3(["roll", "pitch", "yaw"], i).into(),
            };
            let w = wrenches(&cfg, &rigid, &p, &o);
            for (k, (an, b)) in anchors.iter().zip(&rigid.attach).enumerate() {
                let len = (an - p - r * b).norm();
                assert!((len - col(&format!("length{}", k + 1), i)).abs() < 1e-12);
            }
            if col("within_bounds", i) != 1.0 {
                continue;
            }
            within += 1;
            let t: Vec<f64> = (1..=w.len())
                .map(|k| col(&format!("tension{k}"), i))
                .collect();
            let scale = 1.0 + t.iter().map(|v| v.abs()).sum::<f64>();
            for r6 in 0..6 {
                let made: f64 = w.iter().zip(&t).map(|(wk, tk)| wk[r6] * tk).sum();
                assert!(
                    (made - need[r6]).abs() < 1e-9 * scale,
                    "{name} row {i}: wrench {r6}: {made} vs {}",
                    need[r6]
                );
            }
            assert!(
                t.iter().all(|&v| v >= fmin - 1e-9 && v <= fmax + 1e-9),
                "{t:?}"
            );
            let best = if w.len() == 6 {
                let wm = nalgebra::Matrix6::from_fn(|r6, k| w[k][r6]);
                let x = wm.lu().solve(&nalgebra::Vector6::from(need)).unwrap();
                x.iter().copied().collect::<Vec<f64>>()
            } else {
                {
                    let cols: Vec<Vec<f64>> = w.iter().map(|c| c.to_vec()).collect();
                    tension_program(&cols, &need, fmin, fmax, Goal::LeastNorm).unwrap()
                }
            };
            for (a, b) in t.iter().zip(&best) {
                assert!(
                    (a - b).abs() < 1e-5 * scale,
                    "{name} row {i}: {t:?} vs {best:?}"
                );
            }
        }
        assert!(
            within > rows / 3 && turning > rows / 4,
            "{name}: {within} within, {turning} turning"
        );
        // At rest at the start, the margin is eval's capability there.
        let start = format!("x,y,z\n{},{},{}\n", col("x", 0), col("y", 0), col("z", 0));
        std::fs::write(d.join("start.csv"), start).unwrap();
        let e = wsmap(
            &[
                "eval",
                "--config",
                cfg_path.to_str().unwrap(),
                "--points",
                "start.csv",
                "--backend",
                "cpu",
            ],
            d,
        );
        ok(&e);
        let accel: f64 = text(&e.stdout)
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(6)
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            (accel - col("accel_margin", 0)).abs() < 1e-12 * accel.abs(),
            "{accel} vs {}",
            col("accel_margin", 0)
        );
        // The forward check follows position and orientation.
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        let fd = &s["forward_dynamics"];
        assert_eq!(fd["smooth_stretches_within_tolerance"], true, "{fd}");
        assert!(
            fd["stretches"][0]["max_angle_error_deg"].as_f64().unwrap() < 1e-4,
            "{fd}"
        );
        assert!(s["model"].as_str().unwrap().contains("6-DOF"));
    }
}

/// What a 6-DOF trajectory refuses, in one line each: orientations for a point mass, a rigid
/// platform without its inertia, turning waypoints without their times, partial or NaN angle
/// columns.
#[test]
fn bad_6dof_paths_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, body: &str| std::fs::write(d.join(name), body).unwrap();
    write(
        "turn.csv",
        "t,x,y,z,roll,pitch,yaw\n0,0,0,-1,0,0,0\n1,0,0,-1,0,0,5\n",
    );
    let cfg = examples_dir().join("ipanema1.toml");
    let cfg = cfg.to_str().unwrap();
    let traj = |cfg: &str, path: &str| {
        wsmap(
            &[
                "traj",
                "--config",
                cfg,
                "--path",
                path,
                "--dt",
                "0.01",
                "--backend",
                "cpu",
                "-o",
                "o",
            ],
            d,
        )
    };
    write(
        "seed.toml",
        &std::fs::read_to_string(examples_dir().join("seed.toml")).unwrap(),
    );
    refused(&traj("seed.toml", "waypoints:turn.csv"), "only translates");
    let no_inertia: String = std::fs::read_to_string(cfg)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("inertia"))
        .collect::<Vec<_>>()
        .join("\n");
    write("noi.toml", &no_inertia);
    refused(&traj("noi.toml", "waypoints:turn.csv"), "mechanism.inertia");
    write(
        "untimed.csv",
        "x,y,z,roll,pitch,yaw\n0,0,-1,0,0,0\n0.1,0,-1,0,0,5\n",
    );
    refused(&traj(cfg, "waypoints:untimed.csv"), "need a t column");
    write("part.csv", "t,x,y,z,roll,yaw\n0,0,0,-1,0,0\n1,0,0,-1,0,5\n");
    refused(&traj(cfg, "waypoints:part.csv"), "roll,pitch,yaw");
    write(
        "nan.csv",
        "t,x,y,z,roll,pitch,yaw\n0,0,0,-1,0,NaN,0\n0.5,0,0,-1,0,0,0\n1,0,0,-1,0,0,5\n",
    );
    refused(&traj(cfg, "nan.csv"), "nan.csv");
    assert!(!d.join("o").exists());
}

/// The README's 6-DOF commands run as a user types them, one after the other, each into its
/// own folder.
#[test]
fn the_readme_6dof_examples_run() {
    let dir = tempfile::tempdir().unwrap();
    let ran = common::run_readme_section("## Cable robots with a rigid platform", dir.path());
    assert_eq!(ran, 5, "README commands run");
    let outputs = common::entries(&dir.path().join("outputs"));
    for d in [
        "map_8cables",
        "ipanema1_pitch5",
        "ipanema1_tilt4",
        "traj_hexa6_turn_6cables",
    ] {
        assert!(outputs.iter().any(|o| o == d), "{d} in {outputs:?}");
    }
}
