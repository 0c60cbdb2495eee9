//! `wsmap sweep` on a general cable robot with the leg: the exact design curve from the
//! capability's lines in k against independent truths — the three-group model's exact curve
//! (three cables at the winch points), bisection on k with the f64 evaluation, the brute-force
//! rows, the GPU — and the CLI's files and refusals.

mod common;

use common::refused;
use wsmap::backend::cpu::CpuBackend;
use wsmap::model::{Config, Design};
use wsmap::physics::cables::evaluate_general;
use wsmap::physics::Directions;
use wsmap::sweep::general::{compute, GENERAL_CURVE_HEADER};
use wsmap::sweep::rows::{GeneralRow, GENERAL_SWEEP_HEADER};
use wsmap::sweep::{Method, SweepPlan};

fn ex(f: &str) -> String {
    format!("{}/examples/{f}", env!("CARGO_MANIFEST_DIR"))
}

fn example(name: &str) -> Config {
    let c = Config::from_file(std::path::Path::new(&ex(name))).unwrap();
    c.validate().unwrap();
    c
}

fn plan(cfg: Config, ks: Vec<f64>, lss: Vec<f64>, task: &str, grid: usize) -> SweepPlan {
    SweepPlan::new(cfg, Directions::Exact, ks, lss, task.into(), grid, 0.0).unwrap()
}

fn hidden() -> indicatif::ProgressBar {
    indicatif::ProgressBar::hidden()
}

/// Three cables at the seed's winch points with the leg: k_min(L_s) from the capability's
/// lines equals the three-group model's exact design curve (tension lines, eq. 14–27) to
/// 1e-9, for the inscribed task, a fixed cylinder and the paper's path, L_s values as users
/// type them.
#[test]
fn three_cables_give_the_seed_design_curve() {
    let lss: Vec<f64> = (0..7).map(|i| 0.4 + 0.8 * i as f64 / 6.0).collect();
    for task in [
        "inscribed",
        "inscribed:h=0.1",
        "cylinder:r=0.1,top=0.75,bottom=0.85",
        "path:paper",
    ] {
        let general = plan(example("seed.toml"), vec![1000.0], lss.clone(), task, 12);
        let seed = plan(Config::default(), vec![1000.0], lss.clone(), task, 12);
        let mut be = CpuBackend::new();
        let g = compute(&general, &mut be, Method::Lines, &hidden()).unwrap();
        let s = wsmap::sweep::design::curve(&seed, &mut be).unwrap();
        let mut compared = 0;
        for (a, b) in g.curve.iter().zip(&s) {
            assert_eq!(
                a.feasible, b.feasible,
                "{task} L_s = {}: {:?} vs {:?}",
                a.ls, a, b
            );
            if a.feasible {
                let rel = (a.k_min - b.k_min).abs() / b.k_min;
                assert!(
                    rel < 1e-9,
                    "{task} L_s = {}: {} vs {}",
                    a.ls,
                    a.k_min,
                    b.k_min
                );
                compared += 1;
            }
        }
        // The paper's inscribed task touches p_max, where the spring is free: no L_s works.
        if task == "inscribed" {
            assert_eq!(compared, 0, "{task}");
        } else {
            assert!(compared >= 2, "{task}: {compared} L_s values compared");
        }
    }
}

/// The design curve of the 4-cable leg robot (with f_max) against bisection on k with the f64
/// evaluation at every task point: just below k_min some point is infeasible, just above every
/// point is; the same at k_max; and the capability at k_best is at least that at any sampled k
/// of [k_min, k_max] (the peak of a concave function).
#[test]
fn design_curve_matches_bisection_and_the_peak_is_a_peak() {
    let mut cfg = example("leg4.toml");
    cfg.requirements.accel.value = 9.81;
    cfg.requirements.fmax = Some(200.0);
    let p = plan(
        cfg.clone(),
        vec![500.0],
        vec![0.55, 0.7, 0.9],
        "cylinder:r=0.1,top=0.75,bottom=0.85",
        10,
    );
    let mut be = CpuBackend::new();
    let g = compute(&p, &mut be, Method::Lines, &hidden()).unwrap();
    let anchors = cfg.anchors();
    let mut checked = 0;
    for c in g.curve.iter().filter(|c| c.feasible) {
        // The task points and a dense sampling of the cylinder's rims and faces: the curve's
        // bounds hold on the continuous cylinder, which the points alone only sample.
        let mut points = p
            .task
            .poses(&cfg.mechanism, &Design { k: 1.0, ls: c.ls }, 10)
            .into_points();
        let n_task = points.len();
        let mut rng = common::Rng::new(23);
        for _ in 0..20_000 {
            let (r, th) = (0.1 * rng.uniform(0.0, 1.0).sqrt(), rng.uniform(0.0, 6.3));
            // A third on each face, where the extremes of k often are.
            let z = [0.75, 0.85, rng.uniform(0.75, 0.85)][rng.next_u64() as usize % 3];
            points.push(wsmap::physics::Vec3::new(r * th.cos(), r * th.sin(), z));
        }
        for i in 0..1500 {
            let th = std::f64::consts::TAU * i as f64 / 1500.0;
            for (r, z) in [
                (0.1, 0.75),
                (0.1, 0.85),
                (0.1, 0.8),
                (0.05, 0.75),
                (0.05, 0.85),
            ] {
                points.push(wsmap::physics::Vec3::new(r * th.cos(), r * th.sin(), z));
            }
        }
        let at = |k: f64| {
            let d = Design { k, ls: c.ls };
            points
                .iter()
                .map(|q| evaluate_general(&cfg.mechanism, &d, &cfg.requirements, &anchors, true, q))
                .collect::<Vec<_>>()
        };
        let all = |k: f64| at(k).iter().all(|e| e.feasible);
        // The capability at the task points (the rule's measure, as the envelope has it).
        let least = |k: f64| {
            at(k)[..n_task]
                .iter()
                .map(|e| e.accel_max)
                .fold(f64::INFINITY, f64::min)
        };
        assert!(
            all(c.k_min * (1.0 + 1e-9)),
            "L_s = {}: k_min⁺ infeasible",
            c.ls
        );
        assert!(
            !all(c.k_min * (1.0 - 2e-4)),
            "L_s = {}: k_min⁻ feasible",
            c.ls
        );
        assert!(c.k_max.is_finite(), "with f_max the interval is bounded");
        assert!(
            all(c.k_max * (1.0 - 1e-9)),
            "L_s = {}: k_max⁻ infeasible",
            c.ls
        );
        assert!(
            !all(c.k_max * (1.0 + 2e-4)),
            "L_s = {}: k_max⁺ feasible",
            c.ls
        );
        // Bisection from outside for k_min, to compare the value itself.
        let (mut lo, mut hi) = (c.k_min * 0.5, c.k_min * 2.0);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if all(m) {
                hi = m
            } else {
                lo = m
            }
        }
        // From inside: the dense sampling's threshold approaches the supremum from below (its
        // spacing of ~2 mm leaves up to ~1e-4 near a smooth maximum).
        assert!(
            hi <= c.k_min * (1.0 + 1e-12) && hi >= c.k_min * (1.0 - 2e-4),
            "{hi} vs {}",
            c.k_min
        );
        let best = least(c.k_best);
        assert!((best - c.accel_best).abs() < 1e-9 * best.abs().max(1.0));
        for i in 0..=40 {
            let k = c.k_min + (c.k_max - c.k_min) * i as f64 / 40.0;
            assert!(least(k) <= best + 1e-9 * best.abs(), "A({k}) > A(k_best)");
        }
        checked += 1;
    }
    assert!(checked >= 2, "{checked} L_s values checked");
}

/// The rows from the lines equal the brute force (every candidate through the f64
/// evaluation) on the CPU, and the GPU's brute force agrees within f32.
#[test]
fn rows_from_lines_equal_the_brute_force_and_the_gpu() {
    let mut cfg = example("leg4.toml");
    cfg.requirements.accel.value = 9.81;
    cfg.requirements.fmax = Some(200.0);
    let ks: Vec<f64> = (0..9).map(|i| 200.0 + 5800.0 * i as f64 / 8.0).collect();
    let lss: Vec<f64> = (0..5).map(|i| 0.4 + 0.8 * i as f64 / 4.0).collect();
    let p = plan(cfg, ks, lss, "inscribed:h=0.08", 8);
    let mut cpu = CpuBackend::new();
    let lines = compute(&p, &mut cpu, Method::Lines, &hidden())
        .unwrap()
        .rows;
    let brute = compute(&p, &mut cpu, Method::Brute, &hidden())
        .unwrap()
        .rows;
    let close = |a: &GeneralRow, b: &GeneralRow, tol: f64| {
        (a.accel_min - b.accel_min).abs() <= tol * a.accel_min.abs().max(10.0)
    };
    assert_eq!(lines.len(), brute.len());
    assert!(lines.iter().any(|r| r.feasible) && lines.iter().any(|r| !r.feasible));
    for (a, b) in lines.iter().zip(&brute) {
        assert!(close(a, b, 1e-9), "{a:?} vs {b:?}");
        assert_eq!(
            (a.n_reachable, a.feasible),
            (b.n_reachable, b.feasible),
            "{a:?} vs {b:?}"
        );
        assert!(a.n_feasible.abs_diff(b.n_feasible) <= 1, "{a:?} vs {b:?}");
    }
    let Some(mut gpu) = common::gpu_or_skip("the general sweep's GPU half") else {
        return;
    };
    let g = compute(&p, &mut gpu, Method::Brute, &hidden())
        .unwrap()
        .rows;
    for (a, b) in lines.iter().zip(&g) {
        assert!(close(a, b, 1e-4), "{a:?} vs GPU {b:?}");
        let n = a.n_points.max(1);
        assert!(
            a.n_feasible.abs_diff(b.n_feasible) * 50 <= n,
            "{a:?} vs GPU {b:?}"
        );
    }
}

/// The CLI: files and headers, the exact optimum inside the summary, three shards merged into
/// the unsharded files byte for byte, refusals that write nothing (no leg, --refine, sampled
/// directions).
#[test]
fn general_sweep_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "--config",
        &ex("leg4.toml"),
        "--task",
        "cylinder:r=0.1,top=0.75,bottom=0.85",
        "--accel",
        "1g",
        "--fmax",
        "200",
        "--min-height",
        "0.05",
        "--k",
        "200..=6000",
        "--k-num",
        "12",
        "--ls",
        "0.4..=1.2",
        "--ls-num",
        "7",
        "--grid",
        "8",
        "--quiet",
        "--backend",
        "cpu",
        "-o",
        "s",
    ];
    common::ok(&common::wsmap(&args, dir.path()));
    let d = dir.path().join("s");
    for f in [
        "sweep.csv",
        "design_curve.csv",
        "accel_min.png",
        "summary.json",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    let sweep = std::fs::read_to_string(d.join("sweep.csv")).unwrap();
    assert_eq!(sweep.lines().next(), Some(GENERAL_SWEEP_HEADER));
    assert_eq!(sweep.lines().count(), 1 + 12 * 7);
    let curve = std::fs::read_to_string(d.join("design_curve.csv")).unwrap();
    assert_eq!(curve.lines().next(), Some(GENERAL_CURVE_HEADER));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["schema"], "wsmap.sweep/2");
    let e = &s["optimum_exact"];
    let g = &s["optimum"]["candidate"];
    // Inside the rule's limits: the capability's margin is the grid optimum's accel_min − a.
    let m = &s["optimum"]["margins"];
    assert_eq!(s["inputs"]["requirements"]["accel"], "1g");
    let a = 9.81;
    let margin = g["accel_min"].as_f64().unwrap() - a;
    assert!(
        margin >= 0.0 && m["accel_min_minus_a"].as_f64() == Some(margin),
        "{m}"
    );
    assert!(e["k"].as_f64().unwrap() > 0.0, "{s}");
    // The grid optimum is feasible, so its k is at least the exact k_min at its L_s.
    assert!(g["feasible"].as_bool().unwrap());
    assert!(
        e["spring_force_max"].as_f64().unwrap() <= g["spring_force_max"].as_f64().unwrap() + 1e-9
    );
    // Three shards, then merged: the same files to the byte as the unsharded run (the same
    // method in every shard; lines and brute force differ in the last bits).
    for i in 0..3 {
        let mut a: Vec<&str> = args[..args.len() - 2].to_vec();
        let index = i.to_string();
        a.extend([
            "-o",
            "shards",
            "--shard-index",
            &index,
            "--shard-count",
            "3",
        ]);
        common::ok(&common::wsmap(&a, dir.path()));
    }
    common::ok(&common::wsmap(
        &["merge", "shards", "-o", "merged", "--quiet"],
        dir.path(),
    ));
    for f in ["sweep.csv", "design_curve.csv", "accel_min.png"] {
        let a = std::fs::read(d.join(f)).unwrap();
        let b = std::fs::read(dir.path().join("merged").join(f)).unwrap();
        assert!(
            a == b,
            "{f}: the merged file differs from the unsharded one"
        );
    }
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("merged/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["optimum"], s["optimum"]);
    assert_eq!(m["optimum_exact"], s["optimum_exact"]);
    assert_eq!(m["timings_s"]["shards"], 3);
    for (extra, needle) in [
        (vec!["--refine"], "--refine"),
        (vec!["--dirs", "64"], "--dirs"),
    ] {
        let mut a: Vec<&str> = args[..args.len() - 2].to_vec();
        a.extend(["-o", "refused"]);
        a.extend(extra);
        refused(&common::wsmap(&a, dir.path()), needle);
    }
    refused(
        &common::wsmap(
            &["sweep", "--config", &ex("box8.toml"), "-o", "refused"],
            dir.path(),
        ),
        "no spring leg",
    );
    assert!(
        !dir.path().join("refused").exists(),
        "a refusal writes nothing"
    );
}

/// The CPU brute force evaluates each candidate from the point's lines in k (its facets
/// computed once for every candidate): at every point and k it equals the exact test itself
/// (`evaluate_general`, the facets' distances at that k's rest wrench) to rounding, flags
/// exactly, with and without f_max.
#[test]
fn a_pose_s_lines_at_k_equal_the_exact_test() {
    let mut rng = common::Rng::new(11);
    for fmax in [None, Some(120.0)] {
        let mut cfg = example("leg4.toml");
        cfg.requirements.fmax = fmax;
        let anchors = cfg.anchors();
        let mut compared = 0;
        for _ in 0..3000 {
            let ls = rng.uniform(0.3, 1.3);
            let k = rng.uniform(50.0, 8000.0);
            let pt = wsmap::physics::Vec3::new(
                rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5),
                rng.uniform(0.3, 1.5),
            );
            let lines = wsmap::physics::lines::PoseLines::at(
                (&cfg.mechanism, &cfg.requirements),
                &anchors,
                ls,
                &pt,
            );
            let (m, a) = (cfg.mechanism.mass, cfg.requirements.accel.value);
            let got = lines.at_k(k, m, a);
            let d = Design { k, ls };
            let want = evaluate_general(&cfg.mechanism, &d, &cfg.requirements, &anchors, true, &pt);
            if want.singular {
                assert!(got.accel_max.is_nan() && !got.reachable);
                continue;
            }
            assert_eq!(
                (got.reachable, got.feasible),
                (want.reachable, want.feasible),
                "{pt:?} k {k}"
            );
            let close = got.accel_max == want.accel_max
                || (got.accel_max - want.accel_max).abs() <= 1e-12 * want.accel_max.abs().max(1.0);
            assert!(
                close,
                "{pt:?} k {k}: {} vs {}",
                got.accel_max, want.accel_max
            );
            compared += 1;
        }
        assert!(compared > 2500, "{compared}");
    }
}

/// `Backend::reduce_cables` (each point's facets found once as lines in k, every candidate
/// judged from them and reduced on the backend) against the exact test run at every candidate
/// and point (`evaluate_general`, folded here by hand): the least capability and where, the
/// counts of points, reachable, feasible and singular ones. Four cables with and without
/// f_max and eight cables, singular points (the base centre, on an anchor) among random
/// ones, more candidates than one row of lanes; on the CPU to rounding, on the GPU within f32,
/// also with its points and candidates split over many dispatches.
#[test]
fn reduce_cables_equals_the_exact_test_at_every_candidate_on_every_backend() {
    use wsmap::backend::{CableJob, Orientations};
    let mut rng = common::Rng::new(23);
    let mut robots = Vec::new();
    for fmax in [None, Some(200.0)] {
        let mut cfg = example("leg4.toml");
        cfg.requirements.fmax = fmax;
        cfg.requirements.accel.value = 4.0;
        robots.push(("leg4", cfg));
    }
    let mut box8 = example("box8.toml");
    box8.cables.leg = Some(true);
    box8.requirements.accel.value = 2.0;
    robots.push(("box8 with the leg", box8));
    let mut backends = common::backends("reduce_cables");
    if let Some(g) = common::gpu_or_skip("reduce_cables in small dispatches") {
        backends.push(("gpu, 8 KiB bindings", Box::new(g.with_max_binding(8 << 10))));
    }
    for (name, cfg) in &robots {
        let anchors = cfg.anchors();
        let ls = 0.7;
        let mut points: Vec<wsmap::physics::Vec3> = (0..400)
            .map(|_| {
                let r = rng.uniform(0.0, 0.45);
                let t = rng.uniform(0.0, std::f64::consts::TAU);
                wsmap::physics::Vec3::new(r * t.cos(), r * t.sin(), rng.uniform(0.4, 1.4))
            })
            .collect();
        points.insert(7, wsmap::physics::Vec3::zeros());
        points.insert(100, anchors[1]);
        let ks: Vec<f64> = (0..70).map(|i| 100.0 + 90.0 * i as f64).collect();
        let a = cfg.requirements.accel.value;
        // The truth: every (k, point) through the exact test, the first least value's point.
        let want: Vec<(f64, Option<usize>, [usize; 3])> = ks
            .iter()
            .map(|&k| {
                let d = Design { k, ls };
                let (mut least, mut at, mut n) = (f64::NAN, None, [0usize; 3]);
                for (j, p) in points.iter().enumerate() {
                    let e =
                        evaluate_general(&cfg.mechanism, &d, &cfg.requirements, &anchors, true, p);
                    if e.singular {
                        n[2] += 1;
                        continue;
                    }
                    if at.is_none() || e.accel_max < least {
                        (least, at) = (e.accel_max, Some(j));
                    }
                    n[0] += usize::from(e.reachable);
                    n[1] += usize::from(e.reachable && e.accel_max >= a);
                }
                (least, at, n)
            })
            .collect();
        assert!(
            want.iter().any(|w| w.2[1] > 0) && want.iter().any(|w| w.2[1] < 300),
            "{name}"
        );
        for (be_name, be) in backends.iter_mut() {
            let job = CableJob {
                mech: &cfg.mechanism,
                design: Design { k: 1.0, ls },
                req: &cfg.requirements,
                anchors: &anchors,
                leg: true,
                points: &points,
                rigid: None,
                orientations: Orientations::REFERENCE,
                spatial: false,
            };
            let got = be.reduce_cables(&job, &ks, None).unwrap();
            assert_eq!(got.len(), ks.len());
            let f32_ = be_name.starts_with("gpu");
            for ((k, w), g) in ks.iter().zip(&want).zip(&got) {
                let what = format!("{name}, {be_name}, k = {k}: {g:?} vs {w:?}");
                assert_eq!(g.n_masked as usize, points.len(), "{what}");
                assert_eq!(g.n_singular as usize, w.2[2], "{what}");
                let tol = if f32_ { 1e-4 } else { 1e-12 };
                assert!(
                    (g.accel_min - w.0).abs() <= tol * w.0.abs().max(10.0) || g.accel_min == w.0,
                    "{what}"
                );
                let at = g.accel_min_at as usize;
                let e = evaluate_general(
                    &cfg.mechanism,
                    &Design { k: *k, ls },
                    &cfg.requirements,
                    &anchors,
                    true,
                    &points[at],
                );
                assert!(
                    (e.accel_max - w.0).abs() <= tol * w.0.abs().max(10.0) || e.accel_max == w.0,
                    "{what}: the least capability is not at point {at}"
                );
                let counts = [g.n_reachable as usize, g.n_feasible as usize];
                if f32_ {
                    for (c, wc) in counts.iter().zip(&w.2) {
                        assert!(c.abs_diff(*wc) <= 2, "{what}");
                    }
                } else {
                    assert_eq!(counts, [w.2[0], w.2[1]], "{what}");
                }
            }
        }
    }
}
