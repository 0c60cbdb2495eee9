//! `wsmap bench`: the sweep-shaped workload (candidates × grid positions, exact bounds and
//! sampled directions) on every available backend in one run, with throughput and the
//! f32-vs-f64 difference it saw, and the design workload of `sweep` (the exact curve, lines
//! against brute force). A benchmark, not a test: it asserts nothing. Like `paper`, it
//! composes another command's computation (`sweep`'s), so it sits above the commands.

use crate::backend::{
    cpu::CpuBackend, gpu::GpuBackend, Backend, CandidateReduction, EvalJob, Poses,
};
use crate::error::{Error, Result};
use crate::model::{Config, Design};
use crate::physics::Directions;
use crate::ui::RunOptions;
use crate::workspace::directions::fibonacci_sphere;
use crate::workspace::grid::Grid;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Largest relative difference between two reductions' extremes (denominator ≥ 1 N or m/s²).
fn max_rel_diff(a: &[CandidateReduction], b: &[CandidateReduction]) -> f64 {
    let rel = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            (x - y).abs() / y.abs().max(1.0)
        } else {
            0.0
        }
    };
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            rel(a.t_min, b.t_min)
                .max(rel(a.t_max, b.t_max))
                .max(rel(a.accel_min, b.accel_min))
        })
        .fold(0.0, f64::max)
}

/// The most candidate-positions a benchmark run may ask for.
pub const BENCH_MAX_WORK: f64 = 1e12;

/// The most runs per measurement: the best of 100 is as good as a timing on a shared machine
/// gets, and every repeat also runs the fixed-size sub-benchmarks (about 2 s on 2 cores).
pub const BENCH_MAX_REPEAT: usize = 100;

/// The candidate-positions of one repeat of the fixed-size sub-benchmarks, bounded above: the
/// design workload's rows by lines and by brute force at 64 and 4096 k values over 8 L_s
/// values and at most 24³ task points (the general robots' are smaller).
const FIXED_WORK_PER_REPEAT: f64 = 2.0 * 8.0 * (64.0 + 4096.0) * 13824.0;

/// What `wsmap bench` is asked to measure, checked.
#[derive(Clone, Debug)]
pub struct BenchPlan {
    pub config: Config,
    pub candidates: usize,
    pub grid: usize,
    pub dirs: usize,
    pub repeat: usize,
    pub run: RunOptions,
}

impl BenchPlan {
    pub fn new(
        config: Config,
        candidates: usize,
        grid: usize,
        dirs: usize,
        repeat: usize,
        run: RunOptions,
    ) -> Result<BenchPlan> {
        if candidates == 0 || grid < 2 || dirs == 0 || repeat == 0 {
            return Err(Error::input(
                "bench: --candidates, --dirs and --repeat must be ≥ 1 and --grid ≥ 2",
            ));
        }
        if repeat > BENCH_MAX_REPEAT {
            return Err(Error::input(format!(
                "bench: --repeat {repeat}: at most {BENCH_MAX_REPEAT} (each repeat \
                    runs every \
                    sub-benchmark; the best of {BENCH_MAX_REPEAT} is as good as a \
                    timing gets)"
            )));
        }
        // Exact and sampled bounds on each of two backends, then the fixed sub-benchmarks.
        let per_repeat = 4.0 * candidates as f64 * (grid as f64).powi(3) + FIXED_WORK_PER_REPEAT;
        let work = per_repeat * repeat as f64;
        if work > BENCH_MAX_WORK {
            return Err(Error::input(format!(
                "bench: --candidates {candidates} × --grid {grid}³ × --repeat \
                    {repeat}: {} \
                    candidate-positions with both backends and the fixed \
                    sub-benchmarks, at most {BENCH_MAX_WORK:e} (minutes on a fast GPU)",
                crate::io::readable(work)
            )));
        }
        Ok(BenchPlan {
            config,
            candidates,
            grid,
            dirs,
            repeat,
            run,
        })
    }
}

/// One direction set's timing on one backend.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Throughput {
    /// Best of `repeat`, wall clock, including pose terms and readback.
    pub seconds: f64,
    pub candidate_positions_per_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub candidate_position_directions_per_s: Option<f64>,
    /// Against the f64 CPU reference (absent for the reference itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_rel_diff_vs_f64: Option<f64>,
}

/// One backend's row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchRow {
    pub backend: crate::backend::BackendInfo,
    pub exact: Throughput,
    pub sampled: Throughput,
}

/// The design workload (CPU): the exact curve, and the sweep rows by lines and by brute force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignBench {
    pub grid: usize,
    pub ls_values: usize,
    pub task: String,
    pub k_values: [usize; 2],
    pub curve_seconds: f64,
    pub curve_seconds_per_ls: f64,
    pub curve_positions_per_s: f64,
    pub lines_seconds: [f64; 2],
    pub lines_ratio: f64,
    pub brute_seconds: [f64; 2],
    pub brute_ratio: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workload {
    pub candidates: usize,
    pub positions: usize,
    pub grid: [usize; 3],
    pub sampled_directions: usize,
    pub operation: String,
    pub repeat: usize,
    pub timing: String,
}

/// The exact feasibility test of a general cable robot (hyperplane shifting) on one backend.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CableBench {
    pub backend: String,
    pub cables: usize,
    pub poses: usize,
    pub seconds: f64,
    pub poses_per_s: f64,
}

/// The least 2-norm tension distribution (`physics::distribution`) along a circle: samples
/// per second with the previous sample's active set tried first (as `traj` runs it), and with
/// clarabel's interior point at every sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensionBench {
    pub cables: usize,
    pub samples: usize,
    pub warm_start_per_s: f64,
    pub qp_every_sample_per_s: f64,
    /// Samples the previous active set solved (no QP).
    pub warm_start_hits: usize,
    /// Samples with a distribution in [f_min, f_max] at all.
    pub solved: usize,
}

/// What `wsmap bench --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchSummary {
    pub design: DesignBench,
    pub cables: Vec<CableBench>,
    pub tensions: Vec<TensionBench>,
    pub workload: Workload,
    pub results: Vec<BenchRow>,
}

/// The backends `--backend` asks for (`auto`: the CPU, and the GPU when one can be had).
fn backends(run: &RunOptions) -> Result<Vec<Box<dyn Backend>>> {
    use crate::backend::BackendChoice::*;
    let mut out: Vec<Box<dyn Backend>> = Vec::new();
    if matches!(run.backend, Auto | Cpu) {
        out.push(Box::new(CpuBackend::new()));
    }
    if matches!(run.backend, Auto | Gpu) {
        match GpuBackend::new() {
            Ok(g) => out.push(Box::new(g)),
            Err(e) if run.backend == Gpu => return Err(e),
            Err(e) => crate::ui::Log::new(run.quiet)
                .info(format!("bench: no GPU backend ({e}); CPU only")),
        }
    }
    Ok(out)
}

/// Times `job` on `be`, best of `repeat`.
fn best_of(
    be: &mut dyn Backend,
    job: &EvalJob,
    repeat: usize,
) -> Result<(f64, Vec<CandidateReduction>)> {
    let mut best = f64::INFINITY;
    let mut out = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        out = be.reduce(job)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok((best, out))
}

/// Measures the sweep-shaped workload and the design workload.
pub fn measure(plan: &BenchPlan) -> Result<BenchSummary> {
    let cfg = &plan.config;
    let (mech, d0) = (cfg.mechanism, cfg.design);
    // Candidates: a √n × √n block of (k, L_s) around the configured design.
    let side = (plan.candidates as f64).sqrt().ceil() as usize;
    let designs: Vec<Design> = (0..plan.candidates)
        .map(|i| Design {
            k: d0.k * (0.5 + (i % side) as f64 / side as f64),
            ls: d0.ls * (0.8 + 0.4 * (i / side) as f64 / side as f64),
        })
        .collect();
    // Positions: the bounding box of the spring range and swing cone of the configured design.
    let (lo, hi) = crate::workspace::grid::reachable_box(&mech, &d0);
    let n = plan.grid;
    let grid = Grid::spanning(lo, hi, [n, n, n]);
    let sampled = Directions::Sampled(fibonacci_sphere(plan.dirs));
    let pairs = (designs.len() * grid.len()) as f64;
    let mut rows = Vec::new();
    let mut cables = Vec::new();
    // The f64 CPU reductions (exact, sampled) the others are compared with.
    let mut reference: Vec<Vec<CandidateReduction>> = Vec::new();
    for mut be in backends(&plan.run)? {
        let info = be.info();
        let mut timing = |dirs: &Directions, slot: usize| -> Result<Throughput> {
            let job = EvalJob {
                mech: &mech,
                req: &cfg.requirements,
                dirs,
                designs: &designs,
                poses: Poses::Grid(&grid),
            };
            let (seconds, out) = best_of(be.as_mut(), &job, plan.repeat)?;
            let diff = if info.kind == crate::backend::BackendKind::Cpu {
                reference.push(out);
                None
            } else {
                reference.get(slot).map(|r| max_rel_diff(&out, r))
            };
            Ok(Throughput {
                seconds,
                candidate_positions_per_s: pairs / seconds,
                candidate_position_directions_per_s: (slot == 1)
                    .then(|| pairs * plan.dirs as f64 / seconds),
                max_rel_diff_vs_f64: diff,
            })
        };
        let exact = timing(&Directions::Exact, 0)?;
        let sampled = timing(&sampled, 1)?;
        cables.extend(cable_bench(be.as_mut(), &grid, plan.repeat)?);
        rows.push(BenchRow {
            backend: info,
            exact,
            sampled,
        });
    }
    Ok(BenchSummary {
        cables,
        tensions: tension_bench(plan.repeat),
        design: design_bench(cfg, plan.repeat)?,
        workload: Workload {
            candidates: designs.len(),
            positions: grid.len(),
            grid: [n, n, n],
            sampled_directions: plan.dirs,
            operation: "per-candidate reduction (min t_min, max t_max, min accel_max with \
                positions) over every grid position"
                .into(),
            repeat: plan.repeat,
            timing: "best of repeat, wall clock, including pose terms and readback".into(),
        },
        results: rows,
    })
}

/// `wsmap bench --config FILE` on a general cable robot: that robot's exact test on every
/// backend, and with a leg its design sweep (rows from the lines at 64 and 4096 k values, the
/// brute force at 64).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotBench {
    pub cables: usize,
    pub leg: bool,
    /// The poses: a grid³ over this box, m.
    pub box_lo: [f64; 3],
    pub box_hi: [f64; 3],
    pub exact: Vec<CableBench>,
    /// Backends left out, and why (a GPU kernel that cannot hold this many cables).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<RobotSweepBench>,
}

/// A leg robot's sweep, timed on the CPU: 8 L_s values, the inscribed task at grid 24.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotSweepBench {
    pub task: String,
    pub grid: usize,
    pub ls_values: usize,
    pub k_values: [usize; 2],
    pub lines_seconds: [f64; 2],
    pub lines_ratio: f64,
    pub brute_seconds_at_64: f64,
}

/// The box the robot bench grids: the map's default box (the anchors' bounding box, or the
/// leg's range), and where the anchors are flat along an axis, that axis spanned by the
/// largest of the other extents (below the anchors along z, which points down; centred along
/// x or y).
fn robot_box(cfg: &Config) -> ([f64; 3], [f64; 3]) {
    if let Ok(b) = crate::map::general::default_box(cfg) {
        return b;
    }
    let (mut lo, mut hi) = cfg.anchor_bounds();
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1.0);
    for k in 0..3 {
        if hi[k] - lo[k] <= 1e-9 {
            if k == 2 {
                hi[k] = lo[k] + span;
            } else {
                (lo[k], hi[k]) = (lo[k] - span / 2.0, hi[k] + span / 2.0);
            }
        }
    }
    (lo, hi)
}

fn robot_bench(plan: &BenchPlan) -> Result<RobotBench> {
    let cfg = &plan.config;
    let anchors = cfg.anchors();
    let (lo, hi) = robot_box(cfg);
    let n = plan.grid;
    let grid = Grid::spanning(lo, hi, [n, n, n]);
    let points: Vec<crate::physics::Vec3> = (0..grid.len()).map(|i| grid.point(i)).collect();
    let rigid = cfg.cables.rigid();
    let job = crate::backend::CableJob::of(cfg, &anchors, &points);
    // A rigid platform at its reference orientation (the constant-orientation workspace).
    let job = match &rigid {
        Some(r) => job.rigid(r, crate::backend::Orientations::REFERENCE),
        None => job,
    };
    let (mut exact, mut skipped) = (Vec::new(), Vec::new());
    let max = match rigid {
        Some(_) => crate::backend::gpu::layout::MAX_SPATIAL_CABLES as usize,
        None => crate::backend::gpu::layout::MAX_CABLES as usize,
    };
    for mut be in backends(&plan.run)? {
        if be.info().kind == crate::backend::BackendKind::Gpu && anchors.len() > max {
            skipped.push(format!(
                "{}: skipped, its kernel holds at most {max} cables and this robot \
                    has {}",
                be.info().name,
                anchors.len()
            ));
            continue;
        }
        let mut best = f64::INFINITY;
        for _ in 0..plan.repeat {
            let t = Instant::now();
            be.evaluate_cables(&job)?;
            best = best.min(t.elapsed().as_secs_f64());
        }
        exact.push(CableBench {
            backend: be.info().name,
            cables: anchors.len(),
            poses: points.len(),
            seconds: best,
            poses_per_s: points.len() as f64 / best,
        });
    }
    let sweep = if cfg.cables.has_leg() {
        Some(robot_sweep_bench(cfg, plan.repeat)?)
    } else {
        None
    };
    Ok(RobotBench {
        cables: anchors.len(),
        leg: cfg.cables.has_leg(),
        box_lo: lo,
        box_hi: hi,
        exact,
        skipped,
        sweep,
    })
}

fn robot_sweep_bench(cfg: &Config, repeat: usize) -> Result<RobotSweepBench> {
    use crate::sweep::{general, Method, SweepPlan};
    let (grid, n_ls) = (24, 8);
    let lss: Vec<f64> = (0..n_ls)
        .map(|i| 0.5 + 0.8 * i as f64 / (n_ls - 1) as f64)
        .collect();
    let plan = |nk: usize| {
        let ks = (0..nk)
            .map(|i| 200.0 + 5800.0 * i as f64 / (nk - 1) as f64)
            .collect();
        SweepPlan::new(
            cfg.clone(),
            Directions::Exact,
            ks,
            lss.clone(),
            "inscribed".into(),
            grid,
            0.25,
        )
    };
    let mut be = CpuBackend::new();
    let hidden = crate::progress::Silent;
    let mut time = |nk: usize, m: Method| -> Result<f64> {
        let p = plan(nk)?;
        let mut best = f64::INFINITY;
        for _ in 0..repeat {
            let t = Instant::now();
            general::compute(&p, &mut be, m, &hidden)?;
            best = best.min(t.elapsed().as_secs_f64());
        }
        Ok(best)
    };
    let (l64, l4096) = (time(64, Method::Lines)?, time(4096, Method::Lines)?);
    let b64 = time(64, Method::Brute)?;
    Ok(RobotSweepBench {
        task: "inscribed".into(),
        grid,
        ls_values: n_ls,
        k_values: [64, 4096],
        lines_seconds: [l64, l4096],
        lines_ratio: l4096 / l64,
        brute_seconds_at_64: b64,
    })
}

/// The lines `wsmap bench --config FILE` prints for a general robot.
fn print_robot(r: &RobotBench) -> Result<()> {
    crate::ui::stdout(format!(
        "general robot from the config: {} cables{}, {} poses over the box \
            [{:.3}, {:.3}] x \
            [{:.3}, {:.3}] x [{:.3}, {:.3}] m",
        r.cables,
        if r.leg { " and the leg" } else { "" },
        r.exact.first().map_or(0, |e| e.poses),
        r.box_lo[0],
        r.box_hi[0],
        r.box_lo[1],
        r.box_hi[1],
        r.box_lo[2],
        r.box_hi[2]
    ))?;
    for c in &r.exact {
        crate::ui::stdout(format!(
            "exact test (hyperplane shifting), {}: {:.4} s = {:.3e} poses/s",
            c.backend, c.seconds, c.poses_per_s
        ))?;
    }
    for note in &r.skipped {
        crate::ui::stdout(format!("exact test (hyperplane shifting), {note}"))?;
    }
    if let Some(s) = &r.sweep {
        crate::ui::stdout(format!(
            "leg design sweep (CPU, {} task, grid {}, {} L_s values): rows \
                from the lines at 64 \
                / 4096 k values {:.4} / {:.4} s (ratio {:.2}); brute force at 64 \
                k values {:.4} s ({:.1}x the lines)",
            s.task,
            s.grid,
            s.ls_values,
            s.lines_seconds[0],
            s.lines_seconds[1],
            s.lines_ratio,
            s.brute_seconds_at_64,
            s.brute_seconds_at_64 / s.lines_seconds[0]
        ))?;
    }
    Ok(())
}

/// Runs the benchmark and prints a table (or JSON with `--json`): the three-group workload,
/// or for a general cable robot's config that robot's ([`RobotBench`]).
pub fn run(plan: &BenchPlan) -> Result<()> {
    if !plan.config.cables.is_square() {
        let r = robot_bench(plan)?;
        if plan.run.json {
            let text =
                serde_json::to_string_pretty(&r).map_err(|e| Error::json("bench summary", e))?;
            return crate::ui::stdout(text);
        }
        return print_robot(&r);
    }
    let s = measure(plan)?;
    if plan.run.json {
        let value = serde_json::to_value(&s).map_err(|e| Error::json("bench summary", e))?;
        return crate::ui::stdout(
            serde_json::to_string_pretty(&value).map_err(|e| Error::json("bench summary", e))?,
        );
    }
    print_table(&s)
}

/// The anchors of the cable camera (4) and the cube (8) of `examples/`, m.
const CAMERA: [(f64, f64, f64); 4] = [
    (2.0, 1.5, 0.0),
    (-2.0, 1.5, 0.0),
    (-2.0, -1.5, 0.0),
    (2.0, -1.5, 0.0),
];
const CUBE: [(f64, f64, f64); 8] = [
    (1.0, 1.0, 0.0),
    (-1.0, 1.0, 0.0),
    (-1.0, -1.0, 0.0),
    (1.0, -1.0, 0.0),
    (1.0, 1.0, 2.0),
    (-1.0, 1.0, 2.0),
    (-1.0, -1.0, 2.0),
    (1.0, -1.0, 2.0),
];

/// The tension distribution of the camera (2 kg, f ∈ [5, 400] N, as examples/cable_camera.toml)
/// and the cube (1 kg, f ∈ [10, 150] N, as examples/box8.toml) along a horizontal circle of
/// radius 0.4 m at z = 1 m, one turn in 4 s (0.99 m/s² inwards), 2000 samples.
fn tension_bench(repeat: usize) -> Vec<TensionBench> {
    use crate::physics::cables::cable_units;
    use crate::physics::distribution::least_norm;
    use crate::physics::Vec3;
    let g = 9.81;
    let n = 2000;
    let w = std::f64::consts::TAU / 4.0;
    let samples: Vec<(Vec3, Vec3)> = (0..n)
        .map(|i| {
            let t = 4.0 * i as f64 / n as f64;
            let (s, c) = (w * t).sin_cos();
            let p = Vec3::new(0.4 * c, 0.4 * s, 1.0);
            let a = Vec3::new(-0.4 * w * w * c, -0.4 * w * w * s, 0.0);
            (p, a - Vec3::new(0.0, 0.0, g))
        })
        .collect();
    let mut out = Vec::new();
    for (anchors, mass, fmin, fmax) in [
        (&CAMERA[..], 2.0, 5.0, 400.0),
        (&CUBE[..], 1.0, 10.0, 150.0),
    ] {
        let anchors: Vec<Vec3> = anchors
            .iter()
            .map(|&(x, y, z)| Vec3::new(x, y, z))
            .collect();
        let units: Vec<Vec<Vec3>> = samples
            .iter()
            .map(|(p, _)| cable_units(&anchors, p).expect("off the anchors"))
            .collect();
        let run = |warm: bool| {
            let mut best = f64::INFINITY;
            let (mut hits, mut solved) = (0, 0);
            for _ in 0..repeat.max(1) {
                let t = Instant::now();
                let mut last = None;
                (hits, solved) = (0, 0);
                for (u, (_, accel)) in units.iter().zip(&samples) {
                    let d = least_norm(u, &(accel * mass), fmin, fmax, last.as_deref());
                    if let Some(d) = d {
                        solved += 1;
                        hits +=
                            usize::from(d.found == crate::physics::distribution::Found::ActiveSet);
                        if warm {
                            last = Some(d.bounds);
                        }
                    }
                }
                best = best.min(t.elapsed().as_secs_f64());
            }
            (n as f64 / best, hits, solved)
        };
        let (warm, hits, solved) = run(true);
        let (cold, _, _) = run(false);
        out.push(TensionBench {
            cables: anchors.len(),
            samples: n,
            warm_start_per_s: warm,
            qp_every_sample_per_s: cold,
            warm_start_hits: hits,
            solved,
        });
    }
    out
}

/// The cable camera (4 cables) and the cube (8 cables) of `examples/`, 1 kg, f ∈ [10, 150] N,
/// at the grid's positions (shifted into the frames): poses per second of the exact test.
fn cable_bench(be: &mut dyn Backend, grid: &Grid, repeat: usize) -> Result<Vec<CableBench>> {
    use crate::physics::Vec3;
    let (camera, cube) = (CAMERA, CUBE);
    let mech = crate::model::Mechanism {
        mass: 1.0,
        ..Default::default()
    };
    let req = crate::model::Requirements {
        fmin: 10.0,
        fmax: Some(150.0),
        ..Default::default()
    };
    let points: Vec<Vec3> = (0..grid.len())
        .map(|i| grid.point(i) + Vec3::new(0.0, 0.0, 0.3))
        .collect();
    let mut out = Vec::new();
    for anchors in [&camera[..], &cube[..]] {
        let anchors: Vec<Vec3> = anchors
            .iter()
            .map(|&(x, y, z)| Vec3::new(x, y, z))
            .collect();
        let job = crate::backend::CableJob {
            mech: &mech,
            design: Design::default(),
            req: &req,
            anchors: &anchors,
            leg: false,
            points: &points,
            rigid: None,
            orientations: crate::backend::Orientations::REFERENCE,
            spatial: false,
        };
        let mut best = f64::INFINITY;
        for _ in 0..repeat {
            let t = Instant::now();
            be.evaluate_cables(&job)?;
            best = best.min(t.elapsed().as_secs_f64());
        }
        out.push(CableBench {
            backend: be.info().name,
            cables: anchors.len(),
            poses: points.len(),
            seconds: best,
            poses_per_s: points.len() as f64 / best,
        });
    }
    Ok(out)
}

/// The table `wsmap bench` prints.
fn print_table(s: &BenchSummary) -> Result<()> {
    let (w, design, rows) = (&s.workload, &s.design, &s.results);
    crate::ui::stdout(format!(
        "workload: {} candidates x {} positions ({}^3 grid), exact bounds \
            and {} sampled \
            directions, best of {}",
        w.candidates, w.positions, w.grid[0], w.sampled_directions, w.repeat
    ))?;
    crate::ui::stdout(format!(
        "{:<44} {:>9} {:>14} {:>9} {:>14} {:>18} {:>12}",
        "backend",
        "exact s",
        "cand*pos/s",
        "sampled s",
        "cand*pos/s",
        "cand*pos*dir/s",
        "f32 vs f64"
    ))?;
    for r in rows {
        let (e, s) = (&r.exact, &r.sampled);
        let diff = e.max_rel_diff_vs_f64.map_or("reference".to_string(), |d| {
            format!("{:.1e}", d.max(s.max_rel_diff_vs_f64.unwrap_or(0.0)))
        });
        crate::ui::stdout(format!(
            "{:<44} {:>9.4} {:>14.3e} {:>9.4} {:>14.3e} {:>18.3e} {:>12}",
            r.backend.name,
            e.seconds,
            e.candidate_positions_per_s,
            s.seconds,
            s.candidate_positions_per_s,
            s.candidate_position_directions_per_s.unwrap_or(f64::NAN),
            diff
        ))?;
    }
    crate::ui::stdout(format!(
        "design (CPU, inscribed task, grid {}, {} L_s values): exact curve \
            {:.4} s ({:.2} ms \
            per L_s, {:.3e} task positions/s); sweep rows at {} / {} k \
            values: lines {:.4} / {:.4} s (ratio {:.2}), brute {:.4} / {:.4} \
            s (ratio {:.2})",
        design.grid,
        design.ls_values,
        design.curve_seconds,
        1e3 * design.curve_seconds_per_ls,
        design.curve_positions_per_s,
        design.k_values[0],
        design.k_values[1],
        design.lines_seconds[0],
        design.lines_seconds[1],
        design.lines_ratio,
        design.brute_seconds[0],
        design.brute_seconds[1],
        design.brute_ratio,
    ))?;
    for t in &s.tensions {
        crate::ui::stdout(format!(
            "general robot, {} cables, least 2-norm tensions along a circle \
                (f64 CPU, {} of {} \
                samples solvable): {:.3e} samples/s with the previous active set \
                ({} hit), {:.3e} samples/s with a QP at every sample ({:.0}x)",
            t.cables,
            t.solved,
            t.samples,
            t.warm_start_per_s,
            t.warm_start_hits,
            t.qp_every_sample_per_s,
            t.warm_start_per_s / t.qp_every_sample_per_s
        ))?;
    }
    for c in &s.cables {
        crate::ui::stdout(format!(
            "general robot, {} cables, exact test (hyperplane shifting), {}: \
                {} poses in {:.4} \
                s = {:.3e} poses/s",
            c.cables, c.backend, c.poses, c.seconds, c.poses_per_s
        ))?;
    }
    if let [cpu, gpu] = rows.as_slice() {
        crate::ui::stdout(format!(
            "gpu/cpu throughput ratio: exact {:.2}, sampled {:.2}",
            gpu.exact.candidate_positions_per_s / cpu.exact.candidate_positions_per_s,
            gpu.sampled.candidate_positions_per_s / cpu.sampled.candidate_positions_per_s
        ))?;
    }
    Ok(())
}

/// The design workload on the CPU backend: the exact curve (one max-reduction per L_s) and the
/// sweep rows at 64 and 4096 k values by the lines and by the brute force, best of `repeat`.
fn design_bench(cfg: &Config, repeat: usize) -> Result<DesignBench> {
    use crate::sweep::{design, evaluate_with, Method, SweepPlan};
    let (grid, n_ls) = (24, 8);
    let lss: Vec<f64> = (0..n_ls)
        .map(|i| 0.5 + 0.8 * i as f64 / (n_ls - 1) as f64)
        .collect();
    let ks = |n: usize| {
        (0..n)
            .map(|i| 200.0 + 5800.0 * i as f64 / (n - 1) as f64)
            .collect::<Vec<_>>()
    };
    let plan = |n: usize| SweepPlan {
        cfg: cfg.clone(),
        dirs: Directions::Exact,
        ks: ks(n),
        lss: lss.clone(),
        task_text: "inscribed".into(),
        task: crate::sweep::task::TaskSpec::Inscribed { height: None },
        grid,
        min_height: 0.25,
        space: Default::default(),
    };
    let mut be = CpuBackend::new();
    let best = |f: &mut dyn FnMut() -> Result<()>| -> Result<f64> {
        let mut b = f64::INFINITY;
        for _ in 0..repeat {
            let t = Instant::now();
            f()?;
            b = b.min(t.elapsed().as_secs_f64());
        }
        Ok(b)
    };
    let p64 = plan(64);
    let mut points = 0u64;
    let curve_s = best(&mut || {
        points = design::curve(&p64, &mut be)?
            .iter()
            .map(|c| c.n_points)
            .sum();
        Ok(())
    })?;
    let hidden = crate::progress::Silent;
    let mut time = |n: usize, m: Method| -> Result<f64> {
        let p = plan(n);
        best(&mut || evaluate_with(&p, &mut be, 0, p.n_candidates(), &hidden, m).map(|_| ()))
    };
    let (l64, l4096) = (time(64, Method::Lines)?, time(4096, Method::Lines)?);
    let (b64, b4096) = (time(64, Method::Brute)?, time(4096, Method::Brute)?);
    Ok(DesignBench {
        grid,
        ls_values: n_ls,
        task: "inscribed".into(),
        k_values: [64, 4096],
        curve_seconds: curve_s,
        curve_seconds_per_ls: curve_s / n_ls as f64,
        curve_positions_per_s: points as f64 / curve_s,
        lines_seconds: [l64, l4096],
        lines_ratio: l4096 / l64,
        brute_seconds: [b64, b4096],
        brute_ratio: b4096 / b64,
    })
}

/// `wsmap devices`: every adapter wgpu sees, with its key limits.
pub fn devices(json_out: bool) -> Result<()> {
    let list = crate::backend::gpu::context::list_adapters();
    if json_out {
        crate::ui::stdout(
            serde_json::to_string_pretty(&list).map_err(|e| Error::json("adapter list", e))?,
        )?;
        return Ok(());
    }
    if list.is_empty() {
        eprintln!(
            "wsmap: no GPU adapter found (WGPU_BACKEND={}); install a driver, e.g. \
            lavapipe: apt-get install mesa-vulkan-drivers libvulkan1",
            std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "unset".into())
        );
    }
    for a in &list {
        crate::ui::stdout(format!(
            "{}\n  backend {}, type {}, driver {} {}\n  shader_f64 {}, max \
                storage binding {} \
                B, max buffer {} B, max workgroups/dim {}, max \
                invocations/workgroup {}",
            a["name"].as_str().unwrap_or("?"),
            a["backend"].as_str().unwrap_or("?"),
            a["device_type"].as_str().unwrap_or("?"),
            a["driver"].as_str().unwrap_or(""),
            a["driver_info"].as_str().unwrap_or(""),
            a["shader_f64"],
            a["max_storage_buffer_binding_size"],
            a["max_buffer_size"],
            a["max_compute_workgroups_per_dimension"],
            a["max_compute_invocations_per_workgroup"],
        ))?;
    }
    Ok(())
}
