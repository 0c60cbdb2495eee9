//! The exact design curve against the brute force: k_min(L_s) from the closed form equals the
//! feasibility threshold found by bisection on k with the per-candidate evaluation, for every
//! `--task` kind and for exact and sampled directions; T_min(k_min) = f_min; every feasible
//! brute-force row lies inside [k_min, k_max]; the CLI writes design_curve.csv and
//! `optimum_exact`; GPU and CPU curves agree.

mod common;

use wsmap::backend::cpu::CpuBackend;
use wsmap::backend::{Backend, EvalJob};
use wsmap::model::{Accel, Config, Design, Requirements};
use wsmap::physics::Directions;
use wsmap::sweep::design::{self, CurvePoint};
use wsmap::sweep::task::TaskSpec;
use wsmap::sweep::SweepPlan;
use wsmap::workspace::directions::fibonacci_sphere;

fn plan(
    task: &str,
    accel_g: f64,
    fmax: Option<f64>,
    dirs: Directions,
    points: Option<&str>,
) -> SweepPlan {
    let text = match points {
        Some(p) => format!("points:{p}"),
        None => task.to_string(),
    };
    let cfg = Config {
        requirements: Requirements {
            accel: Accel::from_g(accel_g),
            fmin: 10.0,
            fmax,
            ..Default::default()
        },
        ..Default::default()
    };
    SweepPlan {
        cfg,
        dirs,
        ks: vec![1300.0],
        lss: vec![0.5, 0.6, 0.4 + 2.0 * (0.8 / 6.0), 0.8, 1.0],
        task: TaskSpec::parse(&text).unwrap(),
        task_text: text,
        grid: 10,
        min_height: 0.0,
        space: Default::default(),
    }
}

/// The brute force: is every task point of design (k, ls) feasible (the sweep's rule)?
fn feasible(p: &SweepPlan, be: &mut dyn Backend, k: f64, ls: f64) -> bool {
    let d = Design { k, ls };
    let tp = p.task.poses(&p.cfg.mechanism, &d, p.grid);
    let r = be
        .reduce(&EvalJob {
            mech: &p.cfg.mechanism,
            req: &p.cfg.requirements,
            dirs: &p.dirs,
            designs: &[d],
            poses: tp.as_poses(),
        })
        .unwrap()[0];
    r.all_reachable() && r.n_feasible == r.n_masked
}

fn check(p: &SweepPlan, pts: &[CurvePoint], be: &mut dyn Backend) -> usize {
    let mut bisected = 0;
    for c in pts {
        if !c.feasible {
            for k in [1.0, 1e3, 1e5, 1e7, 1e9] {
                assert!(
                    !feasible(p, be, k, c.ls),
                    "{}: L_s = {} infeasible by the curve ({}) but k = {k} works",
                    p.task_text,
                    c.ls,
                    c.reason
                );
            }
            continue;
        }
        // Feasible at k_min (attained) and just above; infeasible just below.
        let (k0, k1) = (c.k_min, c.k_max);
        assert!(k0 > 0.0 && k0 <= k1, "{c:?}");
        let hi = if k1.is_finite() {
            0.5 * (k0 + k1)
        } else {
            2.0 * k0
        };
        assert!(
            feasible(p, be, hi, c.ls),
            "{}: L_s = {} k = {hi} should work",
            p.task_text,
            c.ls
        );
        // Bisection of the brute-force threshold from below.
        let (mut a, mut b) = (k0 * 0.5, hi);
        assert!(
            !feasible(p, be, a, c.ls),
            "{}: k_min/2 works at L_s = {}",
            p.task_text,
            c.ls
        );
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            if feasible(p, be, m, c.ls) {
                b = m
            } else {
                a = m
            }
        }
        assert!(
            (b - k0).abs() <= 1e-9 * k0,
            "{}: L_s = {}: bisection {b} vs k_min {k0}",
            p.task_text,
            c.ls
        );
        if c.reason.contains("reaches f_min") {
            assert!(
                (c.t_min - 10.0).abs() <= 1e-9 * c.t_max.abs().max(10.0),
                "T_min(k_min) = {}",
                c.t_min
            );
        }
        bisected += 1;
    }
    bisected
}

#[test]
fn k_min_equals_the_brute_force_threshold_for_every_task_kind() {
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("p.csv");
    std::fs::write(
        &pts,
        "x,y,z\n0,0,0.8\n0.1,0,0.8\n0.05,-0.1,0.85\n-0.1,0.1,0.75\n0.15,0.05,0.82\n",
    )
    .unwrap();
    let mut be = CpuBackend::new();
    let mut bisected = 0;
    for dirs in [Directions::Exact, Directions::Sampled(fibonacci_sphere(64))] {
        for (task, g, fmax) in [
            ("inscribed", 5.0, None),
            ("inscribed:h=0.1", 1.0, None),
            ("inscribed:h=0.1", 2.0, Some(400.0)),
            ("cylinder:r=0.15,top=0.75,bottom=0.85", 5.0, None),
            ("cylinder:r=0.15,top=0.75,bottom=0.85", 3.0, Some(120.0)),
            ("path:paper", 1.0, None),
        ] {
            let p = plan(task, g, fmax, dirs.clone(), None);
            let c = design::curve(&p, &mut be).unwrap();
            bisected += check(&p, &c, &mut be);
        }
        let p = plan("", 5.0, None, dirs.clone(), Some(pts.to_str().unwrap()));
        let c = design::curve(&p, &mut be).unwrap();
        bisected += check(&p, &c, &mut be);
    }
    assert!(
        bisected >= 20,
        "only {bisected} feasible curve points were bisected"
    );
}

#[test]
fn the_cli_writes_the_curve_and_the_exact_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &[
            "sweep",
            "--task",
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            "--k",
            "200..=6000",
            "--k-num",
            "59",
            "--ls",
            "0.3..=1.5",
            "--ls-num",
            "13",
            "--grid",
            "10",
            "--min-height",
            "0.05",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            "s",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("s/design_curve.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("ls,k_min,k_max,t_min,t_max,task_height,feasible"));
    assert_eq!(lines.count(), 13);
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s/summary.json")).unwrap()).unwrap();
    let (grid, exact) = (&v["optimum"]["candidate"], &v["optimum_exact"]);
    assert!(exact["k"].is_number(), "{v}");
    // The continuous optimum is no worse than the grid's, at no greater k.
    assert!(exact["t_max"].as_f64().unwrap() <= grid["t_max"].as_f64().unwrap() + 1e-9);
    assert!(exact["k"].as_f64().unwrap() <= grid["k"].as_f64().unwrap());
    assert_eq!(exact["inside_requested_k_range"], true);
    // Every feasible grid row lies inside its L_s's interval.
    let rows: Vec<wsmap::sweep::rows::Row> =
        std::fs::read_to_string(dir.path().join("s/sweep.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| wsmap::sweep::rows::Row::from_csv(l).unwrap())
            .collect();
    let curve: Vec<CurvePoint> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let x = |s: &str| {
                if s.is_empty() {
                    f64::INFINITY
                } else {
                    s.parse().unwrap()
                }
            };
            CurvePoint {
                ls: x(f[0]),
                k_min: x(f[1]),
                k_max: x(f[2]),
                t_min: x(f[3]),
                t_max: x(f[4]),
                task_height: x(f[5]),
                feasible: f[6] == "1",
                k_min_attained: f[7] == "1",
                n_points: f[8].parse().unwrap(),
                k_min_points: x(f[9]),
                k_min_at: [10, 11, 12].map(|i| x(f[i])),
                k_max_at: [13, 14, 15].map(|i| x(f[i])),
                t_max_at: [16, 17, 18].map(|i| x(f[i])),
                reason: String::new(),
            }
        })
        .collect();
    assert!(design::consistent(&rows, &curve));
    assert!(rows.iter().any(|r| r.feasible));
}

#[test]
fn gpu_and_cpu_design_curves_agree() {
    let Some(mut g) = common::gpu_or_skip("the design curve, GPU against CPU") else {
        return;
    };
    // The GPU's own max/min-reduction (k_bounds.wgsl, f32) against the f64 reference: the
    // same feasible L_s, k_min and k_max to f32 rounding (amplified by 1/α where the spring
    // share is small), T_min and T_max at k_min to the GPU tolerance. Exact and sampled
    // directions, with and without f_max, a fixed and an L_s-dependent task.
    let cases = [
        (
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            Some(150.0),
            Directions::Exact,
        ),
        (
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            None,
            Directions::Sampled(fibonacci_sphere(64)),
        ),
        ("inscribed", None, Directions::Exact),
    ];
    for (task, fmax, dirs) in cases {
        let p = plan(task, 3.0, fmax, dirs, None);
        let (a, b) = (
            design::curve(&p, &mut g).unwrap(),
            design::curve(&p, &mut CpuBackend::new()).unwrap(),
        );
        let close = |u: f64, v: f64, rel: f64| {
            (u.is_infinite() && v.is_infinite())
                || (u.is_nan() && v.is_nan())
                || (u - v).abs() <= rel * v.abs().max(1.0)
        };
        let mut feasible = 0;
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                x.feasible, y.feasible,
                "{task} L_s {}: {} vs {}",
                y.ls, x.reason, y.reason
            );
            if !y.feasible {
                continue;
            }
            feasible += 1;
            assert!(
                close(x.k_min, y.k_min, 1e-4),
                "{task}: k_min {} vs {}",
                x.k_min,
                y.k_min
            );
            assert!(
                close(x.k_max, y.k_max, 1e-4),
                "{task}: k_max {} vs {}",
                x.k_max,
                y.k_max
            );
            for (u, v) in [(x.t_min, y.t_min), (x.t_max, y.t_max)] {
                assert!(
                    (u - v).abs() <= (1e-4 * v.abs()).max(1e-3),
                    "{task}: {u} vs {v}"
                );
            }
        }
        // The inscribed task touches p_max, where the spring is free: no L_s on either.
        if task == "inscribed" {
            assert_eq!(feasible, 0, "{task}");
        } else {
            assert!(feasible > 0, "{task}: no feasible L_s to compare");
        }
    }
}

/// Rows from the per-position lines equal the brute force on random (k, L_s) grids, byte for
/// byte: values, positions (the brute force's choice among poses that tie to rounding, as the
/// mirror-image poses of the symmetric tasks do), counts and flags.
#[test]
fn envelope_rows_equal_the_brute_force_on_random_grids() {
    use wsmap::sweep::{evaluate_with, Method};
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("p.csv");
    std::fs::write(
        &pts,
        "x,y,z\n0,0,0.8\n0.1,0,0.8\n0.05,-0.1,0.85\n-0.1,0.1,0.75\n0.15,0.05,0.82\n0,0,0.7\n",
    )
    .unwrap();
    let mut seed = 0x5eed_u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut be = CpuBackend::new();
    let mut compared = 0usize;
    let cases: Vec<(String, f64, Option<f64>, Directions)> = vec![
        ("inscribed".into(), 5.0, None, Directions::Exact),
        ("inscribed:h=0.1".into(), 1.0, None, Directions::Exact),
        (
            "inscribed:h=0.1".into(),
            2.0,
            Some(300.0),
            Directions::Sampled(fibonacci_sphere(64)),
        ),
        (
            "cylinder:r=0.15,top=0.75,bottom=0.85".into(),
            3.0,
            Some(150.0),
            Directions::Exact,
        ),
        (
            "cylinder:r=0.15,top=0.75,bottom=0.85".into(),
            5.0,
            None,
            Directions::Sampled(fibonacci_sphere(16)),
        ),
        ("path:paper".into(), 1.0, None, Directions::Exact),
        (
            format!("points:{}", pts.display()),
            5.0,
            Some(200.0),
            Directions::Exact,
        ),
    ];
    for (task, g, fmax, dirs) in cases {
        for grid in [8, 13] {
            let mut p = plan(&task, g, fmax, dirs.clone(), None);
            // Random, unsorted k and L_s values (17-digit floats), as users' lists; more k
            // values than the envelopes' chunk of 64 on the larger grid.
            let nk = if grid == 8 { 23 } else { 150 };
            p.ks = (0..nk).map(|_| 100.0 + 8000.0 * rnd()).collect();
            p.lss = (0..5).map(|_| 0.3 + 1.2 * rnd()).collect();
            p.grid = grid;
            let n = p.n_candidates();
            let hidden = indicatif::ProgressBar::hidden();
            let lines = evaluate_with(&p, &mut be, 0, n, &hidden, Method::Lines).unwrap();
            let brute = evaluate_with(&p, &mut be, 0, n, &hidden, Method::Brute).unwrap();
            for (a, b) in lines.iter().zip(&brute) {
                compared += 1;
                let at =
                    |r: &wsmap::sweep::rows::Row| r.at.map(|p| [p.x, p.y, p.z].map(f64::to_bits));
                assert_eq!(
                    (a.k, a.ls, a.n_points, a.n_reachable, a.n_feasible),
                    (b.k, b.ls, b.n_points, b.n_reachable, b.n_feasible),
                    "{task}"
                );
                assert_eq!(
                    (a.task_reachable, a.feasible),
                    (b.task_reachable, b.feasible),
                    "{task} k = {} L_s = {}",
                    b.k,
                    b.ls
                );
                assert_eq!(
                    [a.t_min, a.t_max, a.accel_min].map(f64::to_bits),
                    [b.t_min, b.t_max, b.accel_min].map(f64::to_bits),
                    "{task} grid {grid} k = {} L_s = {}: {:?} vs {:?}",
                    b.k,
                    b.ls,
                    [a.t_min, a.t_max, a.accel_min],
                    [b.t_min, b.t_max, b.accel_min]
                );
                assert_eq!(
                    at(a),
                    at(b),
                    "{task} grid {grid} k = {} L_s = {}",
                    b.k,
                    b.ls
                );
            }
        }
    }
    assert!(compared > 5000);
}

/// `--refine` also searches L_s continuously: inside the requested range, no worse than the
/// curve's best L_s, and it names the constraint that stops it (here p_min reaching the task's
/// top face).
#[test]
fn refine_finds_the_continuous_ls_and_names_its_boundary() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &[
            "sweep",
            "--task",
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            "--k-num",
            "30",
            "--ls",
            "0.3..=1.5",
            "--ls-num",
            "31",
            "--grid",
            "10",
            "--min-height",
            "0.05",
            "--refine",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            "s",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s/summary.json")).unwrap()).unwrap();
    let r = &v["refined"]["exact_ls_continuous"];
    let ls = r["ls"].as_f64().unwrap();
    assert!((0.3..=1.5).contains(&ls), "{r}");
    assert!(
        r["t_max"].as_f64().unwrap() <= v["optimum_exact"]["t_max"].as_f64().unwrap() + 1e-9,
        "{r}"
    );
    assert!(
        r["constraint_boundary"]
            .as_str()
            .unwrap()
            .contains("outside the spring range"),
        "{r}"
    );
    // p_min = (1 − 0.5) L_s + S reaches the top face z = 0.75 m near L_s = 0.7.
    assert!((ls - 0.7).abs() < 0.01, "{ls}");
    assert_eq!(r["on_range_end"], false);
}

/// The worked example of docs/MODEL.md §7 (from the project's model notes, derived by hand):
/// task r = 0.2 m, z from 0.8 to 0.95 m, 21-point grid, 5 g, f_min = 10 N:
/// k_min(0.7) = 1702.13 N/m with T_max = 244.26 N.
#[test]
fn the_model_notes_worked_example() {
    let mut p = plan(
        "cylinder:r=0.2,top=0.8,bottom=0.95",
        5.0,
        None,
        Directions::Exact,
        None,
    );
    p.grid = 21;
    let c = design::point(&p, &mut CpuBackend::new(), 0.7).unwrap();
    assert!(c.feasible);
    assert!((c.k_min - 1702.13).abs() < 0.005, "{}", c.k_min);
    assert!((c.t_max - 244.26).abs() < 0.005, "{}", c.t_max);
    assert!((c.t_min - 10.0).abs() < 1e-9);
}

/// The fixed cylinder of the issue (r = 0.17 m, z 0.75–0.9 m, L_s = 0.7 m), whose worst
/// points lie on its rim: k_min on the bottom rim, T_max on the top rim at ±60°/180°.
fn rim_plan(grid: usize, fmax: Option<f64>, dirs: Directions) -> SweepPlan {
    let mut p = plan("cylinder:r=0.17,top=0.75,bottom=0.9", 5.0, fmax, dirs, None);
    p.grid = grid;
    p.lss = vec![0.7];
    p
}

#[test]
fn even_and_odd_grids_give_the_continuous_bounds_to_1e_9() {
    let mut be = CpuBackend::new();
    for (fmax, dirs) in [
        (None, Directions::Exact),
        (Some(260.0), Directions::Exact),
        (Some(260.0), Directions::Sampled(fibonacci_sphere(50))),
    ] {
        let curves: Vec<CurvePoint> = [8usize, 9, 12, 13, 24]
            .iter()
            .map(|&n| design::point(&rim_plan(n, fmax, dirs.clone()), &mut be, 0.7).unwrap())
            .collect();
        let c0 = &curves[0];
        assert!(c0.feasible, "{}", c0.reason);
        // The points alone miss T_max on some grid: the top rim's worst angle lies between them.
        let mut points_missed = false;
        for (n, c) in [8usize, 9, 12, 13, 24].iter().zip(&curves) {
            for (what, u, v) in [
                ("k_min", c.k_min, c0.k_min),
                ("k_max", c.k_max, c0.k_max),
                ("t_max", c.t_max, c0.t_max),
                ("t_min", c.t_min, c0.t_min),
            ] {
                assert!(
                    (u.is_infinite() && v.is_infinite()) || (u - v).abs() <= 1e-9 * v.abs(),
                    "grid {n} {fmax:?}: {what} {u} vs {v}"
                );
            }
            assert!(c.k_min_points <= c.k_min * (1.0 + 1e-12));
            let p = rim_plan(*n, fmax, dirs.clone());
            let d = Design {
                k: c.k_min,
                ls: 0.7,
            };
            let tp = p.task.poses(&p.cfg.mechanism, &d, p.grid);
            let red = be
                .reduce(&EvalJob {
                    mech: &p.cfg.mechanism,
                    req: &p.cfg.requirements,
                    dirs: &p.dirs,
                    designs: &[d],
                    poses: tp.as_poses(),
                })
                .unwrap()[0];
            assert!(red.t_max <= c.t_max * (1.0 + 1e-12));
            points_missed |= red.t_max < c.t_max * (1.0 - 1e-9);
        }
        assert!(
            points_missed,
            "{fmax:?}: every grid hit the worst T_max point"
        );
    }
    // With 12 sampled directions k_min's worst point lies on the rim between the points of
    // an 8-point grid; the curve still gives the same k_min as on a 9-point grid.
    let dirs = Directions::Sampled(fibonacci_sphere(12));
    let c8 = design::point(&rim_plan(8, None, dirs.clone()), &mut be, 0.7).unwrap();
    let c9 = design::point(&rim_plan(9, None, dirs), &mut be, 0.7).unwrap();
    assert!(
        c8.k_min_points < c8.k_min * (1.0 - 1e-5),
        "{} {}",
        c8.k_min_points,
        c8.k_min
    );
    assert!(
        (c8.k_min - c9.k_min).abs() <= 1e-9 * c9.k_min,
        "{} {}",
        c8.k_min,
        c9.k_min
    );
}

/// The continuous bounds are never beaten by a dense independent sampling of the cylinder
/// (random interior points, and dense rims and faces): each point's least feasible k (pose_k)
/// ≤ k_min, largest ≥ k_max, and T_max at k_min ≤ the curve's t_max.
#[test]
fn the_continuous_bounds_hold_on_a_dense_sampling() {
    use wsmap::physics::{evaluate_candidate, pose_k, pose_terms, winch_points, Vec3};
    let mut be = CpuBackend::new();
    let p = rim_plan(8, Some(260.0), Directions::Exact);
    let c = design::point(&p, &mut be, 0.7).unwrap();
    assert!(c.feasible, "{}", c.reason);
    let (mech, req) = (&p.cfg.mechanism, &p.cfg.requirements);
    let w = winch_points(mech);
    let mut rng = common::Rng::new(19);
    let mut pts: Vec<Vec3> = (0..100_000)
        .map(|_| {
            let (r, th) = (0.17 * rng.uniform(0.0, 1.0).sqrt(), rng.uniform(0.0, 6.3));
            Vec3::new(r * th.cos(), r * th.sin(), rng.uniform(0.75, 0.9))
        })
        .collect();
    for i in 0..20_000 {
        let th = std::f64::consts::TAU * i as f64 / 20_000.0;
        for z in [0.75, 0.9, rng.uniform(0.75, 0.9)] {
            pts.push(Vec3::new(0.17 * th.cos(), 0.17 * th.sin(), z));
        }
    }
    let d = Design {
        k: c.k_min,
        ls: 0.7,
    };
    let tol = 1e-12;
    for q in &pts {
        let t = pose_terms(mech, &w, &p.dirs, q);
        let b = pose_k(mech, 0.7, &t, req);
        assert!(!b.never, "{q:?}");
        assert!(
            b.lo <= c.k_min * (1.0 + tol),
            "{q:?}: {} > k_min {}",
            b.lo,
            c.k_min
        );
        assert!(
            b.hi >= c.k_max * (1.0 - tol),
            "{q:?}: {} < k_max {}",
            b.hi,
            c.k_max
        );
        let e = evaluate_candidate(mech, &d, req, &t);
        assert!(
            e.t_max <= c.t_max * (1.0 + tol),
            "{q:?}: {} > {}",
            e.t_max,
            c.t_max
        );
        assert!(
            e.t_min >= c.t_min - tol * c.t_max,
            "{q:?}: {} < {}",
            e.t_min,
            c.t_min
        );
    }
}

/// The paper's inscribed task touches p_max on its bottom rim, where the spring is free: no k
/// works for any L_s on either backend (the rim is a task point on odd and even grids; its
/// |p| = p_max only to rounding, α ≈ 1e-17, which once gave k_min ≈ 1e18 N/m).
#[test]
fn the_inscribed_task_is_infeasible_for_every_ls_on_both_backends() {
    for (_, be) in common::backends("the inscribed task on both backends").iter_mut() {
        for grid in [9usize, 24, 41] {
            let mut p = plan("inscribed", 5.0, None, Directions::Exact, None);
            p.grid = grid;
            p.lss = (0..7).map(|i| 0.4 + i as f64 * (0.8 / 6.0)).collect();
            for c in design::curve(&p, be.as_mut()).unwrap() {
                assert!(!c.feasible, "grid {grid} L_s {}: k_min {}", c.ls, c.k_min);
                assert!(c.k_min.is_nan());
                assert!(
                    c.reason.contains("spring is free") || c.reason.contains("slack"),
                    "{}",
                    c.reason
                );
            }
        }
    }
}

/// The CPU sweep's one pass (each L_s's pose terms computed once for its rows and its curve
/// point) gives exactly what the separate passes give: the rows of the lines, the curve of the
/// backend's reduction and the continuous searches, bit for bit, including k values placed
/// exactly on the curve's k_min and k_max (interval ends, where the counts change).
#[test]
fn one_pass_rows_and_curve_equal_the_separate_passes() {
    use wsmap::sweep::{evaluate_with, pass, Method};
    let mut be = CpuBackend::new();
    let hidden = indicatif::ProgressBar::hidden();
    for (task, g, fmax, dirs) in [
        ("inscribed", 5.0, None, Directions::Exact),
        (
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            3.0,
            Some(150.0),
            Directions::Exact,
        ),
        (
            "inscribed:h=0.1",
            2.0,
            Some(300.0),
            Directions::Sampled(fibonacci_sphere(16)),
        ),
        ("path:paper", 1.0, None, Directions::Exact),
    ] {
        let mut p = plan(task, g, fmax, dirs, None);
        p.grid = 9;
        p.lss = vec![0.45, 0.61, 0.83, 1.07];
        let curve = design::curve(&p, &mut be).unwrap();
        // Users' k values, and the curve's own ends (the points' and the continuous task's).
        let mut ks = vec![150.5, 777.7, 1300.0, 2500.25, 5999.0];
        for c in &curve {
            ks.extend(
                [c.k_min, c.k_max, c.k_min_points]
                    .iter()
                    .filter(|k| k.is_finite()),
            );
        }
        ks.sort_by(f64::total_cmp);
        ks.dedup();
        p.ks = ks;
        let n = p.n_candidates();
        let lines = evaluate_with(&p, &mut be, 0, n, &hidden, Method::Lines).unwrap();
        let brute = evaluate_with(&p, &mut be, 0, n, &hidden, Method::Brute).unwrap();
        let mut never = |_: usize, _: usize| -> wsmap::Result<Vec<wsmap::sweep::rows::Row>> {
            panic!("{task}: every L_s here is linear in k")
        };
        let mut fallback = |c0: usize, c1: usize| {
            evaluate_with(&p, &mut CpuBackend::new(), c0, c1, &hidden, Method::Brute)
        };
        let sampled = matches!(p.dirs, Directions::Sampled(_));
        let (rows, one_curve, _) = if sampled {
            pass::rows_and_curve(&p, &hidden, &mut fallback).unwrap()
        } else {
            pass::rows_and_curve(&p, &hidden, &mut never).unwrap()
        };
        let csv = |r: &[wsmap::sweep::rows::Row]| r.iter().map(|r| r.to_csv()).collect::<Vec<_>>();
        assert_eq!(csv(&rows), csv(&lines), "{task}");
        assert_eq!(design::to_csv(&one_curve), design::to_csv(&curve), "{task}");
        // Counts on the interval ends agree with the brute force's per-pose classification.
        for (a, b) in rows.iter().zip(&brute) {
            assert_eq!(
                (a.n_reachable, a.n_feasible, a.feasible),
                (b.n_reachable, b.n_feasible, b.feasible),
                "{task} k = {} L_s = {}",
                b.k,
                b.ls
            );
        }
    }
}
