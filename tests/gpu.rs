//! GPU (WGSL, f32) against the f64 CPU reference, on whatever adapter wgpu finds (lavapipe in
//! CI). With `WSMAP_REQUIRE_GPU=1` (set by `.ci/run`) a missing adapter is a failure, so these
//! tests can never skip silently in CI.
//!
//! Tolerances (stated once, here):
//! - tensions: |gpu − cpu| ≤ max(1e-4 |cpu|, 1e-3 N, 4e-6 S), where S is the magnitude of the
//!   terms the bound is the sum of, S = max_i (k (L_s + S + p) (ρ_i + |w_i| |Σc_j|) / 3p +
//!   m |w_i · g| + m a |w_i|) (Σc_j = 0 but for three anchors off centre).
//!   The last floor only matters where those terms cancel: close to the singular base plane
//!   (|z| ≲ 1 cm, the terms grow like 1/z) and for stiff springs near the free length
//!   (F_k = k (L_s + S − p) with k up to 6000 N/m: L_s in f32 alone is off by ~1e-7 m).
//!   f32 cannot resolve such sums better than a few ulps of S. The test prints how many
//!   comparisons needed the floor; the spring force itself is held to 4e-6 k (L_s + S + p);
//! - accel_max: |gpu − cpu| ≤ max(1e-4 |cpu|, 1e-3 N · √3 / m): a tension error δT moves the
//!   capability by δT / (m |w_i|), and |w_i| ≥ 1/σ_max(U) ≥ 1/√3 for unit columns;
//! - flags must be identical except where the CPU value lies within a margin of the flag's
//!   threshold: 1e-6 relative on the spring range and the swing limit, the tension tolerance
//!   on T⁰ > 0, t_min ≥ f_min and t_max ≤ f_max, a factor 2 on the singularity rule.

mod common;

use common::{in_range_position, Rng};
use wsmap::backend::cpu::CpuBackend;
use wsmap::backend::gpu::GpuBackend;
use wsmap::backend::{Backend, EvalJob, Poses};
use wsmap::model::{Accel, Design, Mechanism, Requirements};
use wsmap::physics::*;
use wsmap::workspace::directions::fibonacci_sphere;
use wsmap::workspace::grid::{Cylinder, Grid};

const T_REL: f64 = 1e-4;
const T_ABS: f64 = 1e-3;

fn gpu() -> Option<GpuBackend> {
    common::gpu_or_skip("tests/gpu.rs")
}

/// f32 resolution floor relative to the term magnitude S (see the module docs).
const S_REL: f64 = 4e-6;

fn tension_ok(g: f64, c: f64) -> bool {
    tension_ok_scaled(g, c, 0.0)
}

fn tension_ok_scaled(g: f64, c: f64, scale: f64) -> bool {
    (g - c).abs() <= (T_REL * c.abs()).max(T_ABS).max(S_REL * scale)
}

/// S of the module docs for design `d` at `p` (f64 reference terms).
fn term_scale(mech: &Mechanism, d: &Design, req: &Requirements, p: &Vec3) -> f64 {
    let geom = pose_geometry(&winch_points(mech), p);
    let t = terms_from_geometry(mech, &geom, &Directions::Exact);
    let fk = d.k * (d.ls + mech.rod_length + t.leg);
    let sum = mech.anchor_sum().map_or(0.0, |s| Vec3::from(s).norm());
    (0..3)
        .map(|i| {
            let share = (t.len[i] + geom.w[i].norm() * sum) / (3.0 * t.leg);
            fk * share + t.weight[i].abs() + req.accel.value * t.hi[i]
        })
        .fold(0.0, f64::max)
}

fn accel_ok(g: f64, c: f64, mass: f64, scale: f64) -> bool {
    if c.is_infinite() || g.is_infinite() {
        return g == c;
    }
    (g - c).abs() <= (T_REL * c.abs()).max(T_ABS.max(S_REL * scale) * 3f64.sqrt() / mass)
}

fn candidates(rng: &mut Rng, n: usize) -> Vec<Design> {
    (0..n)
        .map(|_| Design {
            k: rng.uniform(200.0, 6000.0),
            ls: rng.uniform(0.3, 1.5),
        })
        .collect()
}

/// Positions inside and outside the reachable workspace, near its boundaries and near the
/// singular base plane, for the designs `ds`.
fn test_positions(rng: &mut Rng, mech: &Mechanism, ds: &[Design], n: usize) -> Vec<Vec3> {
    let winches = winch_points(mech);
    let mut pts = vec![Vec3::zeros(), winches[0], Vec3::new(0.1, 0.2, 0.0)];
    while pts.len() < n {
        let d = &ds[pts.len() % ds.len()];
        let p = match pts.len() % 6 {
            // Inside the spring range and swing cone.
            0 | 1 => in_range_position(rng, mech, d),
            // Anywhere in a box around the robot, above the base included.
            2 => Vec3::new(
                rng.uniform(-1.5, 1.5),
                rng.uniform(-1.5, 1.5),
                rng.uniform(-0.5, 2.0),
            ),
            // On the spring-range boundaries.
            3 => {
                let q = in_range_position(rng, mech, d).normalize();
                let leg = if rng.uniform(0.0, 1.0) < 0.5 {
                    d.leg_min(mech)
                } else {
                    d.leg_max(mech)
                };
                q * leg * (1.0 + rng.uniform(-1e-3, 1e-3))
            }
            // On the swing limit.
            4 => {
                let th = mech.swing_limit_deg.to_radians() * (1.0 + rng.uniform(-1e-3, 1e-3));
                let phi = rng.uniform(0.0, std::f64::consts::TAU);
                let leg = rng.uniform(d.leg_min(mech), d.leg_max(mech));
                Vec3::new(
                    leg * th.sin() * phi.cos(),
                    leg * th.sin() * phi.sin(),
                    leg * th.cos(),
                )
            }
            // Close to the base plane z = 0 (near-singular U).
            _ => Vec3::new(
                rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5),
                rng.uniform(-1e-2, 1e-2),
            ),
        };
        pts.push(p);
    }
    pts
}

/// Whether the CPU value of some flag of `e` at `p` lies within the stated margin of its
/// threshold (flags may then differ).
fn near_threshold(
    mech: &Mechanism,
    d: &Design,
    req: &Requirements,
    p: &Vec3,
    e: &PoseEval,
) -> bool {
    let winches = winch_points(mech);
    let geom = pose_geometry(&winches, p);
    let near = |v: f64, t: f64, tol: f64| (v - t).abs() <= tol;
    let det_near = geom.det_u.abs() < 2.0 * DET_EPS && geom.det_u.abs() > 0.5 * DET_EPS;
    let leg = e.leg;
    let spring = near(leg, d.leg_min(mech), 1e-6 * leg) || near(leg, d.leg_max(mech), 1e-6 * leg);
    let swing = near(p.z / leg, mech.swing_cos(), 1e-6);
    let tol = |t: f64| (T_REL * t.abs()).max(T_ABS);
    let rest = near(e.t_rest_min, 0.0, tol(e.t_rest_min))
        || near(e.t_rest_min, req.fmin, tol(e.t_rest_min));
    let tmin = near(e.t_min, req.fmin, tol(e.t_min));
    let tmax = req.fmax.is_some_and(|f| near(e.t_max, f, tol(e.t_max)));
    det_near || spring || swing || rest || tmin || tmax
}

/// Compares GPU and CPU results pairwise; returns the worst tension error relative to the
/// tolerance and the number of flag differences excused by the margin.
fn compare(
    mech: &Mechanism,
    req: &Requirements,
    designs: &[Design],
    points: &[Vec3],
    g: &[PoseEval],
    c: &[PoseEval],
) -> (f64, usize) {
    assert_eq!(g.len(), c.len());
    let n = points.len();
    let (mut worst, mut excused, mut scaled) = (0.0f64, 0usize, 0usize);
    for (k, (ge, ce)) in g.iter().zip(c).enumerate() {
        let (d, p) = (&designs[k / n], &points[k % n]);
        let near = near_threshold(mech, d, req, p, ce);
        if ge.singular != ce.singular {
            assert!(
                near,
                "singularity differs at {p}: gpu {:?} cpu {:?}",
                ge.singular, ce.singular
            );
            excused += 1;
            continue;
        }
        let spring_scale = d.k * (d.ls + mech.rod_length + ce.leg);
        assert!(
            tension_ok(ge.leg, ce.leg)
                && tension_ok_scaled(ge.spring_force, ce.spring_force, spring_scale),
            "leg/spring at {p}: {} vs {}",
            ge.spring_force,
            ce.spring_force
        );
        if ce.singular.is_some() {
            assert!(ge.t_min.is_nan() && !ge.reachable);
            continue;
        }
        let pairs = ge
            .t_lo
            .iter()
            .zip(&ce.t_lo)
            .chain(ge.t_hi.iter().zip(&ce.t_hi))
            .chain([(&ge.t_min, &ce.t_min), (&ge.t_max, &ce.t_max)]);
        let mut scale = 0.0;
        for (&a, &b) in pairs {
            if !tension_ok(a, b) {
                if scale == 0.0 {
                    scale = term_scale(mech, d, req, p);
                    scaled += 1;
                }
                assert!(
                    tension_ok_scaled(a, b, scale),
                    "tension gpu {a} cpu {b} at {p} for {d:?} (term scale {scale} N)"
                );
            }
            worst = worst.max((a - b).abs() / (T_REL * b.abs()).max(T_ABS).max(S_REL * scale));
        }
        if !accel_ok(ge.accel_max, ce.accel_max, mech.mass, 0.0) {
            let scale = term_scale(mech, d, req, p);
            assert!(
                accel_ok(ge.accel_max, ce.accel_max, mech.mass, scale),
                "accel gpu {} cpu {} at {p} for {d:?}",
                ge.accel_max,
                ce.accel_max
            );
            scaled += 1;
        }
        let flags = |e: &PoseEval| (e.reachable, e.static_feasible, e.feasible);
        if flags(ge) != flags(ce) {
            assert!(
                near,
                "flags differ at {p} for {d:?}: gpu {:?} cpu {:?} ({ce:?})",
                flags(ge),
                flags(ce)
            );
            excused += 1;
        }
    }
    if scaled > 0 {
        eprintln!(
            "{scaled} of {} pairs needed the f32 term-scale floor",
            g.len()
        );
    }
    (worst, excused)
}

#[test]
fn gpu_matches_cpu_on_100k_positions_8_candidates_exact_and_sampled() {
    let Some(mut gpu) = gpu() else { return };
    gpu_matches_cpu(&mut gpu, &Mechanism::default(), 100_000);
}

/// The same for a square robot whose three anchors are off centre (examples/tripod.toml):
/// the spring shares' general form (ρ_i − w_i · Σc_j)/(3p) on both backends.
#[test]
fn gpu_matches_cpu_for_three_anchors_off_centre() {
    let Some(mut gpu) = gpu() else { return };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tripod.toml");
    let cfg = wsmap::model::Config::from_file(std::path::Path::new(path)).unwrap();
    assert!(
        cfg.mechanism.anchor_sum().is_some(),
        "the anchors sum off zero"
    );
    gpu_matches_cpu(&mut gpu, &cfg.mechanism, 30_000);
}

fn gpu_matches_cpu(gpu: &mut GpuBackend, mech: &Mechanism, n: usize) {
    let mech = *mech;
    let mut rng = Rng::new(11);
    let designs = candidates(&mut rng, 8);
    let points = test_positions(&mut rng, &mech, &designs, n);
    let mut cpu = CpuBackend::new();
    let mut user = vec![
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, -1.0, 0.0),
    ];
    user.extend((0..8).map(|_| rng.unit()));
    let sets = [
        Directions::Exact,
        Directions::Sampled(fibonacci_sphere(256)),
        Directions::Sampled(user),
    ];
    let reqs = [
        Requirements::default(),
        Requirements {
            fmax: Some(250.0),
            ..Requirements::default()
        },
    ];
    for (dirs, req) in sets.iter().zip(reqs.iter().cycle()) {
        let job = EvalJob {
            mech: &mech,
            req,
            dirs,
            designs: &designs,
            poses: Poses::Points {
                points: &points,
                mask: None,
            },
        };
        let g = gpu.evaluate(&job).unwrap();
        let c = cpu.evaluate(&job).unwrap();
        let (worst, excused) = compare(&mech, req, &designs, &points, &g, &c);
        eprintln!("{} dirs: worst tension error {worst:.3} of tolerance, {excused} flag differences within the margin", match dirs { Directions::Exact => "exact".to_string(), Directions::Sampled(d) => d.len().to_string() });
        assert!(
            excused < g.len() / 100,
            "too many near-threshold differences: {excused}"
        );
        let feasible = c.iter().filter(|e| e.feasible).count();
        assert!(
            feasible > g.len() / 200,
            "test set has too few feasible poses: {feasible}"
        );
        assert!(
            c.iter().filter(|e| !e.reachable).count() > g.len() / 5,
            "test set has too few unreachable poses"
        );
    }
}

#[test]
fn gpu_grid_generation_matches_the_cpu_grid() {
    let Some(mut gpu) = gpu() else { return };
    let mech = Mechanism::default();
    let designs = [Design::default(), Design { k: 2500.0, ls: 0.9 }];
    let req = Requirements::default();
    let grid = Grid::spanning([-0.6, -0.6, 0.5], [0.6, 0.6, 1.1], [24, 20, 16]);
    let job = EvalJob {
        mech: &mech,
        req: &req,
        dirs: &Directions::Exact,
        designs: &designs,
        poses: Poses::Grid(&grid),
    };
    let g = gpu.evaluate(&job).unwrap();
    let c = CpuBackend::new().evaluate(&job).unwrap();
    let points: Vec<Vec3> = (0..grid.len()).map(|j| grid.point(j)).collect();
    compare(&mech, &req, &designs, &points, &g, &c);
}

#[test]
fn chunked_batches_equal_one_batch_and_batches_larger_than_a_binding_work() {
    let Some(gpu_full) = gpu() else { return };
    let mech = Mechanism::default();
    let mut rng = Rng::new(12);
    let designs = candidates(&mut rng, 5);
    let points = test_positions(&mut rng, &mech, &designs, 5000);
    let req = Requirements::default();
    let dirs = Directions::Sampled(fibonacci_sphere(64));
    let job = EvalJob {
        mech: &mech,
        req: &req,
        dirs: &dirs,
        designs: &designs,
        poses: Poses::Points {
            points: &points,
            mask: None,
        },
    };
    let mut small = GpuBackend::new().unwrap().with_max_binding(16 * 1024);
    let mut full = gpu_full;
    let a = full.evaluate(&job).unwrap();
    let b = small.evaluate(&job).unwrap();
    let bits = |v: &[PoseEval]| v.iter().map(|e| format!("{e:?}")).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b), "chunked evaluation differs");
    assert_eq!(
        full.reduce(&job).unwrap(),
        small.reduce(&job).unwrap(),
        "chunked reduction differs"
    );

    // More result bytes than one binding of the device holds (128 MiB on lavapipe).
    let limit = full.context().max_binding();
    let pairs_needed = (limit / 48 + 1) as usize;
    let many: Vec<Design> = (0..pairs_needed.div_ceil(points.len()))
        .map(|i| Design {
            k: 500.0 + i as f64,
            ls: 0.6,
        })
        .collect();
    if pairs_needed <= 8_000_000 {
        let job = EvalJob {
            designs: &many,
            ..job
        };
        let g = full.evaluate(&job).unwrap();
        let c = CpuBackend::new().evaluate(&job).unwrap();
        assert!(g.len() * 48 > limit as usize);
        compare(&mech, &req, &many, &points, &g, &c);
    }
}

#[test]
fn gpu_reduction_matches_cpu_reduction_with_a_mask() {
    let Some(mut gpu) = gpu() else { return };
    let mech = Mechanism::default();
    let mut rng = Rng::new(13);
    let designs = candidates(&mut rng, 40);
    let req = Requirements::default();
    let mut grid = Grid::spanning([-0.45, -0.45, 0.6], [0.45, 0.45, 1.2], [33, 33, 25]);
    grid.mask = Some(Cylinder {
        radius: 0.4,
        top: 0.75,
        bottom: 1.0,
    });
    for dirs in [
        Directions::Exact,
        Directions::Sampled(fibonacci_sphere(100)),
    ] {
        let job = EvalJob {
            mech: &mech,
            req: &req,
            dirs: &dirs,
            designs: &designs,
            poses: Poses::Grid(&grid),
        };
        let g = gpu.reduce(&job).unwrap();
        let c = CpuBackend::new().reduce(&job).unwrap();
        let full = CpuBackend::new().evaluate(&job).unwrap();
        let n = grid.len();
        for (i, (g, c)) in g.iter().zip(&c).enumerate() {
            assert_eq!(g.n_masked, c.n_masked);
            assert!(c.n_masked > 1000);
            assert!(
                tension_ok(g.t_min, c.t_min) && tension_ok(g.t_max, c.t_max),
                "{g:?} vs {c:?}"
            );
            assert!(accel_ok(g.accel_min, c.accel_min, mech.mass, 0.0));
            // The GPU's argmin may be another pose with a value equal within the tolerance.
            let at = |j: u32| &full[i * n + j as usize];
            assert!(tension_ok(at(g.t_min_at).t_min, c.t_min) && grid.masked(g.t_min_at as usize));
            assert!(tension_ok(at(g.t_max_at).t_max, c.t_max));
            let tol = (c.n_masked / 200).max(3);
            assert!(
                g.n_reachable.abs_diff(c.n_reachable) <= tol
                    && g.n_feasible.abs_diff(c.n_feasible) <= tol,
                "{g:?} vs {c:?}"
            );
        }
    }
}

/// A batch of geometries on the device (`reduce_space`: one pose-terms and one reduction
/// dispatch per chunk for all of them) gives each geometry exactly what its own `reduce`
/// gives, and the CPU's within f32: geometries of other base radii, masses, requirements and
/// a square robot's off-centre anchors, on a masked grid and on points, with a binding small
/// enough that the batch is split into several pose chunks.
#[test]
fn a_batch_of_geometries_equals_each_geometrys_reduction() {
    if gpu().is_none() {
        return;
    }
    let tripod = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tripod.toml");
    let tripod = wsmap::model::Config::from_file(std::path::Path::new(tripod)).unwrap();
    let geometries: Vec<(Mechanism, Requirements)> = vec![
        (Mechanism::default(), Requirements::default()),
        (
            Mechanism {
                base_radius: 0.36,
                mass: 0.9,
                ..Default::default()
            },
            Requirements {
                accel: Accel::from_g(3.0),
                fmax: Some(250.0),
                ..Default::default()
            },
        ),
        (
            Mechanism {
                rod_length: 0.3,
                gravity: 0.0,
                ..Default::default()
            },
            Requirements {
                fmin: 0.0,
                ..Default::default()
            },
        ),
        (tripod.mechanism, Requirements::default()),
    ];
    let mut rng = Rng::new(29);
    let designs = candidates(&mut rng, 24);
    let mut grid = Grid::spanning([-0.45, -0.45, 0.5], [0.45, 0.45, 1.2], [21, 21, 17]);
    grid.mask = Some(Cylinder {
        radius: 0.4,
        top: 0.7,
        bottom: 1.0,
    });
    let points: Vec<Vec3> = (0..3000)
        .map(|_| {
            Vec3::new(
                rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5),
                rng.uniform(0.4, 1.3),
            )
        })
        .collect();
    let dirs = Directions::Exact;
    for poses in [
        Poses::Grid(&grid),
        Poses::Points {
            points: &points,
            mask: None,
        },
    ] {
        let jobs: Vec<EvalJob> = geometries
            .iter()
            .map(|(mech, req)| EvalJob {
                mech,
                req,
                dirs: &dirs,
                designs: &designs,
                poses,
            })
            .collect();
        // Small bindings: the batch's terms (G × chunk) split the poses into several chunks.
        let mut small = GpuBackend::new().unwrap().with_max_binding(600 * 96);
        let batch = small.reduce_space(&jobs).unwrap();
        let cpu = CpuBackend::new().reduce_space(&jobs).unwrap();
        assert_eq!(batch.len(), jobs.len());
        for (g, job) in jobs.iter().enumerate() {
            let own = small.reduce(job).unwrap();
            assert_eq!(
                batch[g], own,
                "geometry {g}: the batch differs from its own reduction"
            );
            for (a, b) in batch[g].iter().zip(&cpu[g]) {
                assert_eq!(a.n_masked, b.n_masked);
                let scale = |x: f64| x.abs().max(1.0);
                assert!(
                    (a.t_min - b.t_min).abs() <= 1e-3 * scale(b.t_min)
                        && (a.t_max - b.t_max).abs() <= 1e-3 * scale(b.t_max),
                    "geometry {g}: {a:?} vs {b:?}"
                );
            }
        }
        // The geometries differ: a batch that mixed them up could not pass the above.
        assert_ne!(batch[0], batch[1]);
        assert_ne!(batch[0], batch[3]);
    }
}

#[test]
fn eval_cli_gpu_matches_cpu_csv() {
    if gpu().is_none() {
        return;
    }
    let run = |backend: &str| {
        let o = common::wsmap(
            &[
                "eval",
                "--points",
                "examples/door.csv",
                "--backend",
                backend,
                "--dirs",
                "64",
            ],
            std::path::Path::new("."),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let (g, c) = (run("gpu"), run("cpu"));
    let (gl, cl): (Vec<_>, Vec<_>) = (g.lines().collect(), c.lines().collect());
    assert_eq!(gl[0], cl[0]);
    assert_eq!(gl.len(), cl.len());
    for (a, b) in gl[1..].iter().zip(&cl[1..]) {
        for (x, y) in a.split(',').zip(b.split(',')) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(tension_ok(x, y), "{x} vs {y}");
        }
    }
}

/// The boundary rule (`physics::LIMIT_TOL`) holds on both backends: every `--task` kind's task
/// positions — whose faces and rims lie exactly on |p| = p_min and p_max — get identical
/// reachable flags on the GPU and the CPU, and identical feasible flags except where t_min or
/// t_max is within the tension tolerance of its limit.
#[test]
fn task_grids_of_every_kind_get_identical_flags_on_both_backends() {
    use wsmap::sweep::task::TaskSpec;
    let Some(mut g) = gpu() else { return };
    let mut c = CpuBackend::new();
    let mech = Mechanism::default();
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("p.csv");
    // On the limits: |p| = p_min and p_max of L_s = 0.6, and the swing cone (45°).
    let s = std::f64::consts::FRAC_1_SQRT_2;
    std::fs::write(
        &pts,
        format!(
            "x,y,z\n0,0,0.7\n0,0,1\n0,0,1.0000000001\n0,0,0.6999999999\n{},0,{}\n0.1,0.1,0.8\n",
            0.8 * s,
            0.8 * s
        ),
    )
    .unwrap();
    let tasks = [
        "inscribed".to_string(),
        "inscribed:h=0.1".into(),
        "cylinder:r=0.15,top=0.75,bottom=0.85".into(),
        "path:paper".into(),
        format!("points:{}", pts.display()),
    ];
    let (mut compared, mut margin) = (0usize, 0usize);
    for accel in [Accel::from_g(1.0), Accel::from_g(5.0)] {
        let req = Requirements {
            accel,
            ..Default::default()
        };
        for t in &tasks {
            let task = TaskSpec::parse(t).unwrap();
            for ls in [0.6, 0.4 + 2.0 * (0.8 / 6.0), 1.2] {
                let designs = [Design { k: 1300.0, ls }, Design { k: 3100.0, ls }];
                let tp = task.poses(&mech, &designs[0], 24);
                let job = EvalJob {
                    mech: &mech,
                    req: &req,
                    dirs: &Directions::Exact,
                    designs: &designs,
                    poses: tp.as_poses(),
                };
                let (eg, ec) = (g.evaluate(&job).unwrap(), c.evaluate(&job).unwrap());
                assert_eq!(eg.len(), ec.len());
                for (i, (a, b)) in eg.iter().zip(&ec).enumerate() {
                    compared += 1;
                    assert_eq!(
                        a.reachable, b.reachable,
                        "{t} L_s = {ls} pose {i}: reachable (cpu {b:?})"
                    );
                    if a.feasible != b.feasible {
                        let near = |v: f64, lim: f64| {
                            (v - lim).abs() <= (T_REL * lim.abs()).max(T_ABS) * 4.0
                        };
                        assert!(
                            near(b.t_min, req.fmin),
                            "{t} L_s = {ls} pose {i}: feasible differs away from f_min"
                        );
                        margin += 1;
                    }
                }
            }
        }
    }
    eprintln!("{compared} pose × design pairs compared; {margin} feasible flags differ within the tension tolerance of f_min");
}

/// The cases that disagreed before the boundary rule: eval on the limits, and the sweep that
/// found no design on the GPU where the CPU found one.
#[test]
fn limits_and_the_inscribed_sweep_agree_between_backends() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.csv"),
        "x,y,z\n0,0,0.7\n0,0,1.0000000001\n0,0,1\n",
    )
    .unwrap();
    let run = |args: &[&str]| {
        let o = common::wsmap(args, dir.path());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let col = |csv: &str, name: &str| -> Vec<String> {
        let mut l = csv.lines();
        let h: Vec<&str> = l.next().unwrap().split(',').collect();
        let i = h.iter().position(|c| *c == name).unwrap();
        l.map(|r| r.split(',').nth(i).unwrap().to_string())
            .collect()
    };
    let e = |b: &str| run(&["eval", "--points", "p.csv", "--ls", "0.6", "--backend", b]);
    let (eg, ec) = (e("gpu"), e("cpu"));
    assert_eq!(col(&eg, "reachable"), col(&ec, "reachable"));
    assert_eq!(
        col(&ec, "reachable"),
        ["1", "1", "1"],
        "on the limits is inside"
    );
    let s = |b: &str| {
        run(&[
            "sweep",
            "--task",
            "inscribed:h=0.1",
            "--accel",
            "1g",
            "--min-height",
            "0.05",
            "--k-num",
            "12",
            "--ls-num",
            "8",
            "--grid",
            "12",
            "--backend",
            b,
            "-o",
            b,
            "--quiet",
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_slice(
            &std::fs::read(dir.path().join(b).join("summary.json")).unwrap(),
        )
        .unwrap();
        let csv = std::fs::read_to_string(dir.path().join(b).join("sweep.csv")).unwrap();
        (
            v["optimum"]["candidate"]["k"].clone(),
            v["optimum"]["candidate"]["ls"].clone(),
            col(&csv, "task_reachable"),
            col(&csv, "feasible"),
        )
    };
    let (g, c) = (s("gpu"), s("cpu"));
    assert!(!c.0.is_null(), "the CPU finds a design");
    assert_eq!(g, c);
}

/// The 6-DOF kernel (`shaders/spatial.wgsl`) against the f64 reference on IPAnema 1, CoGiRo
/// (centre of mass off the origin, a full inertia table) and the six-cable robot, at random
/// positions and orientations, with an angular acceleration, one orientation per point and a
/// set of orientations combined: accel_max within f32's rounding of the capability scale, the
/// flags equal except within that rounding of a threshold.
#[test]
fn gpu_matches_cpu_for_rigid_platforms() {
    use wsmap::backend::{CableJob, Orientations};
    use wsmap::physics::spatial::Orientation;
    let Some(mut gpu) = gpu() else { return };
    let mut cpu = CpuBackend::new();
    let mut rng = Rng::new(29);
    for (name, lo, hi) in [
        ("ipanema1.toml", [-2.0, -1.5, -2.0], [2.0, 1.5, 0.0]),
        ("cogiro.toml", [-6.0, -4.5, -5.0], [6.0, 4.5, -0.5]),
        ("hexa6.toml", [-0.6, -0.6, 0.2], [0.6, 0.6, 1.6]),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name);
        let mut cfg = wsmap::model::Config::from_file(&path).unwrap();
        cfg.requirements.angular_accel = 0.5;
        cfg.validate().unwrap();
        let rigid = cfg.cables.rigid().unwrap();
        let anchors = cfg.anchors();
        let n = 3000;
        let points: Vec<Vec3> = (0..n)
            .map(|_| {
                Vec3::new(
                    rng.uniform(lo[0], hi[0]),
                    rng.uniform(lo[1], hi[1]),
                    rng.uniform(lo[2], hi[2]),
                )
            })
            .collect();
        let each: Vec<Orientation> = (0..n)
            .map(|_| Orientation {
                rpy_deg: [
                    rng.uniform(-8.0, 8.0),
                    rng.uniform(-8.0, 8.0),
                    rng.uniform(-30.0, 30.0),
                ],
            })
            .collect();
        let set = [
            Orientation::IDENTITY,
            Orientation {
                rpy_deg: [3.0, 0.0, 0.0],
            },
            Orientation {
                rpy_deg: [0.0, -3.0, 2.0],
            },
        ];
        for orientations in [Orientations::Each(&each), Orientations::Every(&set)] {
            let job = CableJob::of(&cfg, &anchors, &points).rigid(&rigid, orientations);
            let g = gpu.evaluate_cables(&job).unwrap();
            let c = cpu.evaluate_cables(&job).unwrap();
            let scale = cfg.requirements.fmax.unwrap() / cfg.mechanism.mass;
            let (mut compared, mut excused, mut feasible) = (0, 0, 0);
            for (j, (a, b)) in g.iter().zip(&c).enumerate() {
                assert_eq!(a.singular, b.singular, "{name} {:?}", points[j]);
                if b.singular {
                    continue;
                }
                compared += 1;
                feasible += usize::from(b.feasible);
                // f32 rounding of the supports (sums of f_max ν·w) grows with how far the
                // pose is from the facet: relative 1e-3 far outside, 1e-4 of f_max/m near.
                let tol = 1e-4 * scale + 1e-3 * b.accel_max.abs();
                assert!(
                    (a.accel_max - b.accel_max).abs() <= tol || a.accel_max == b.accel_max,
                    "{name} {:?} {:?}: GPU {} vs CPU {}",
                    points[j],
                    orientations.of(j),
                    a.accel_max,
                    b.accel_max
                );
                assert_eq!(a.clearance, b.clearance);
                let near = (b.accel_max - cfg.requirements.accel.value).abs() <= tol
                    || b.rest_accel.abs() <= tol;
                if (a.reachable, a.feasible) != (b.reachable, b.feasible) {
                    assert!(
                        near,
                        "{name} {:?}: flags differ away from a threshold",
                        points[j]
                    );
                    excused += 1;
                }
            }
            eprintln!(
                "{name}: {compared} poses compared, {feasible} feasible, {excused} flags excused"
            );
            assert!(
                compared > n / 2 && feasible > n / 100,
                "{name}: {compared}, {feasible}"
            );
            assert!(excused < n / 100, "{name}: {excused} flag differences");
        }
    }
}
