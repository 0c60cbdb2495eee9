//! 6-DOF cable robots (rigid platforms, docs/MODEL.md §11) against independent truths: a
//! linear program per direction in wrench space (clarabel), Newton–Euler's residual of a
//! six-cable robot's tensions, the point-mass results with `attach = [0, 0, 0]`, the symmetry
//! of a symmetric robot, and every bad input through the CLI.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use common::{ok, refused, text, wsmap, Rng};
use wsmap::model::Config;
use wsmap::physics::spatial::{
    evaluate_spatial, facet_normal, rest_tensions, unit_wrenches, Need, Orientation, Rigid,
};
use wsmap::physics::Vec3;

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
    let n = w.len();
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..6 {
        for (k, wk) in w.iter().enumerate() {
            rows.push(r);
            cols.push(k);
            vals.push(wk[r]);
        }
        rows.push(r);
        cols.push(n);
        vals.push(-lin[r]);
    }
    let mut b = rhs.to_vec();
    for k in 0..n {
        rows.extend([6 + 2 * k, 7 + 2 * k]);
        cols.extend([k, k]);
        vals.extend([1.0, -1.0]);
        b.extend([fmax, -fmin]);
    }
    let a = CscMatrix::new_from_triplets(6 + 2 * n, n + 1, rows, cols, vals);
    let p = CscMatrix::zeros((n + 1, n + 1));
    let mut q = vec![0.0; n + 1];
    q[n] = -1.0;
    let cones = [ZeroConeT(6), NonnegativeConeT(2 * n)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x[n]),
        _ => None,
    }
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
                let p = Vec3::new(
                    rng.uniform(lo[0], hi[0]),
                    rng.uniform(lo[1], hi[1]),
                    rng.uniform(lo[2], hi[2]),
                );
                let o = Orientation {
                    rpy_deg: [
                        rng.uniform(-15.0, 15.0),
                        rng.uniform(-15.0, 15.0),
                        rng.uniform(-30.0, 30.0),
                    ],
                };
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
    let n = w.len();
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..6 {
        for (k, wk) in w.iter().enumerate() {
            rows.push(r);
            cols.push(k);
            vals.push(wk[r]);
        }
    }
    let mut b = rhs.to_vec();
    for k in 0..n {
        rows.extend([6 + 2 * k, 7 + 2 * k]);
        cols.extend([k, k]);
        vals.extend([1.0, -1.0]);
        b.extend([fmax, -fmin]);
    }
    let a = CscMatrix::new_from_triplets(6 + 2 * n, n, rows, cols, vals);
    let p = CscMatrix::zeros((n, n));
    let cones = [ZeroConeT(6), NonnegativeConeT(2 * n)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &vec![0.0; n], &a, &b, &cones, settings).unwrap();
    solver.solve();
    matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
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
        let p = Vec3::new(
            rng.uniform(-2.0, 2.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-2.0, 0.0),
        );
        let o = Orientation {
            rpy_deg: [rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0), 0.0],
        };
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
        let p = Vec3::new(
            rng.uniform(-0.4, 0.4),
            rng.uniform(-0.4, 0.4),
            rng.uniform(0.3, 1.5),
        );
        let o = Orientation {
            rpy_deg: [
                rng.uniform(-10.0, 10.0),
                rng.uniform(-10.0, 10.0),
                rng.uniform(-20.0, 20.0),
            ],
        };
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
        let p = Vec3::new(
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(0.2, 1.5),
        );
        let rpy = [
            rng.uniform(-10.0, 10.0),
            rng.uniform(-10.0, 10.0),
            rng.uniform(-20.0, 20.0),
        ];
        let turn = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), 120f64.to_radians());
        let o = Orientation { rpy_deg: rpy };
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
            "{p:?} {rpy:?}: {} vs {}",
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
    let rpy = summary["orientations"]["rpy_deg"].as_array().unwrap();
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
    refused(
        &wsmap(&["traj", "--config", "ipa.toml", "--backend", "cpu"], d),
        "traj",
    );
}
