//! `wsmap bench`: the sweep-shaped workload (candidates × grid positions, exact bounds and
//! sampled directions) on every available backend in one run, with throughput and the
//! f32-vs-f64 difference it saw. A benchmark, not a test: it asserts nothing.

use crate::backend::{
    cpu::CpuBackend, gpu::GpuBackend, Backend, CandidateReduction, EvalJob, Poses,
};
use crate::cli::BenchArgs;
use crate::error::{Error, Result};
use crate::model::{Config, Design};
use crate::physics::Directions;
use crate::workspace::directions::fibonacci_sphere;
use crate::workspace::grid::Grid;
use serde_json::json;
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

/// Runs the benchmark and prints a table (or JSON with `--json`).
pub fn run(args: &BenchArgs) -> Result<()> {
    let cfg: Config = args.model.to_config()?;
    if args.candidates == 0 || args.grid < 2 || args.dirs == 0 || args.repeat == 0 {
        return Err(Error::input(
            "bench: --candidates, --dirs and --repeat must be ≥ 1 and --grid ≥ 2",
        ));
    }
    let work = args.candidates as f64 * (args.grid as f64).powi(3) * args.repeat as f64;
    if work > BENCH_MAX_WORK {
        return Err(Error::input(format!(
            "bench: --candidates {} × --grid {}³ × --repeat {} = {work:.1e} candidate-positions: at most {BENCH_MAX_WORK:e} (minutes on a fast GPU)",
            args.candidates, args.grid, args.repeat
        )));
    }
    let mech = cfg.mechanism;
    let d0 = cfg.design;
    // Candidates: a √n × √n block of (k, L_s) around the configured design.
    let side = (args.candidates as f64).sqrt().ceil() as usize;
    let designs: Vec<Design> = (0..args.candidates)
        .map(|i| Design {
            k: d0.k * (0.5 + (i % side) as f64 / side as f64),
            ls: d0.ls * (0.8 + 0.4 * (i / side) as f64 / side as f64),
        })
        .collect();
    // Positions: the bounding box of the spring range and swing cone of the configured design.
    let (lo, hi) = crate::workspace::grid::reachable_box(&mech, &d0);
    let n = args.grid;
    let grid = Grid::spanning(lo, hi, [n, n, n]);
    let poses = Poses::Grid(&grid);
    let sampled = Directions::Sampled(fibonacci_sphere(args.dirs));

    let mut backends: Vec<Box<dyn Backend>> = Vec::new();
    let want = args.run.backend;
    use crate::backend::BackendChoice::*;
    if matches!(want, Auto | Cpu) {
        backends.push(Box::new(CpuBackend::new()));
    }
    if matches!(want, Auto | Gpu) {
        match GpuBackend::new() {
            Ok(g) => backends.push(Box::new(g)),
            Err(e) if want == Gpu => return Err(e),
            Err(e) => {
                if !args.run.quiet {
                    eprintln!("wsmap: bench: no GPU backend ({e}); CPU only");
                }
            }
        }
    }
    let pairs = (designs.len() * grid.len()) as f64;
    let mut rows = Vec::new();
    let mut reference: Vec<Vec<CandidateReduction>> = Vec::new();
    for be in backends.iter_mut() {
        let info = be.info();
        let mut row = json!({ "backend": info });
        for (label, dirs) in [("exact", &Directions::Exact), ("sampled", &sampled)] {
            let job = EvalJob {
                mech: &mech,
                req: &cfg.requirements,
                dirs,
                designs: &designs,
                poses,
            };
            let mut best = f64::INFINITY;
            let mut out = Vec::new();
            for _ in 0..args.repeat {
                let t = Instant::now();
                out = be.reduce(&job)?;
                best = best.min(t.elapsed().as_secs_f64());
            }
            let slot = usize::from(label == "sampled");
            let err = if info.kind == "cpu" {
                reference.push(out);
                None
            } else {
                reference.get(slot).map(|r| max_rel_diff(&out, r))
            };
            let mut r = json!({
                "seconds": best,
                "candidate_positions_per_s": pairs / best,
            });
            if label == "sampled" {
                r["candidate_position_directions_per_s"] = json!(pairs * args.dirs as f64 / best);
            }
            if let Some(e) = err {
                r["max_rel_diff_vs_f64"] = json!(e);
            }
            row[label] = r;
        }
        rows.push(row);
    }
    let design = design_bench(&cfg, args.repeat)?;
    let summary = json!({
        "design": design,
        "workload": {
            "candidates": designs.len(),
            "positions": grid.len(),
            "grid": [n, n, n],
            "sampled_directions": args.dirs,
            "operation": "per-candidate reduction (min t_min, max t_max, min accel_max with positions) over every grid position",
            "repeat": args.repeat,
            "timing": "best of repeat, wall clock, including pose terms and readback",
        },
        "results": rows,
    });
    if args.run.json {
        crate::ui::stdout(
            serde_json::to_string_pretty(&summary).map_err(|e| Error::json("bench summary", e))?,
        )?;
        return Ok(());
    }
    crate::ui::stdout(format!(
        "workload: {} candidates x {} positions ({n}^3 grid), exact bounds and {} sampled directions, best of {}",
        designs.len(),
        grid.len(),
        args.dirs,
        args.repeat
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
    for r in &rows {
        let e = &r["exact"];
        let s = &r["sampled"];
        let diff = e["max_rel_diff_vs_f64"]
            .as_f64()
            .map_or("reference".to_string(), |d| {
                format!(
                    "{:.1e}",
                    d.max(s["max_rel_diff_vs_f64"].as_f64().unwrap_or(0.0))
                )
            });
        crate::ui::stdout(format!(
            "{:<44} {:>9.4} {:>14.3e} {:>9.4} {:>14.3e} {:>18.3e} {:>12}",
            r["backend"]["name"].as_str().unwrap_or("?"),
            e["seconds"].as_f64().unwrap_or(f64::NAN),
            e["candidate_positions_per_s"].as_f64().unwrap_or(f64::NAN),
            s["seconds"].as_f64().unwrap_or(f64::NAN),
            s["candidate_positions_per_s"].as_f64().unwrap_or(f64::NAN),
            s["candidate_position_directions_per_s"]
                .as_f64()
                .unwrap_or(f64::NAN),
            diff
        ))?;
    }
    crate::ui::stdout(format!(
        "design (CPU, inscribed task, grid {}, {} L_s values): exact curve {:.4} s ({:.2} ms per L_s, {:.3e} task positions/s); sweep rows at {} / {} k values: lines {:.4} / {:.4} s (ratio {:.2}), brute {:.4} / {:.4} s (ratio {:.2})",
        design["grid"], design["ls_values"],
        design["curve_seconds"].as_f64().unwrap_or(f64::NAN),
        1e3 * design["curve_seconds_per_ls"].as_f64().unwrap_or(f64::NAN),
        design["curve_positions_per_s"].as_f64().unwrap_or(f64::NAN),
        design["k_values"][0], design["k_values"][1],
        design["lines_seconds"][0].as_f64().unwrap_or(f64::NAN),
        design["lines_seconds"][1].as_f64().unwrap_or(f64::NAN),
        design["lines_ratio"].as_f64().unwrap_or(f64::NAN),
        design["brute_seconds"][0].as_f64().unwrap_or(f64::NAN),
        design["brute_seconds"][1].as_f64().unwrap_or(f64::NAN),
        design["brute_ratio"].as_f64().unwrap_or(f64::NAN),
    ))?;
    if rows.len() == 2 {
        let ratio = |k: &str| {
            rows[1][k]["candidate_positions_per_s"]
                .as_f64()
                .unwrap_or(0.0)
                / rows[0][k]["candidate_positions_per_s"]
                    .as_f64()
                    .unwrap_or(1.0)
        };
        crate::ui::stdout(format!(
            "gpu/cpu throughput ratio: exact {:.2}, sampled {:.2}",
            ratio("exact"),
            ratio("sampled")
        ))?;
    }
    Ok(())
}

/// The design workload on the CPU backend: the exact curve (one max-reduction per L_s) and the
/// sweep rows at 64 and 4096 k values by the lines and by the brute force, best of `repeat`.
fn design_bench(cfg: &Config, repeat: usize) -> Result<serde_json::Value> {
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
    let hidden = indicatif::ProgressBar::hidden();
    let mut time = |n: usize, m: Method| -> Result<f64> {
        let p = plan(n);
        best(&mut || evaluate_with(&p, &mut be, 0, p.n_candidates(), &hidden, m).map(|_| ()))
    };
    let (l64, l4096) = (time(64, Method::Lines)?, time(4096, Method::Lines)?);
    let (b64, b4096) = (time(64, Method::Brute)?, time(4096, Method::Brute)?);
    Ok(json!({
        "grid": grid, "ls_values": n_ls, "task": "inscribed", "k_values": [64, 4096],
        "curve_seconds": curve_s, "curve_seconds_per_ls": curve_s / n_ls as f64, "curve_positions_per_s": points as f64 / curve_s,
        "lines_seconds": [l64, l4096], "lines_ratio": l4096 / l64,
        "brute_seconds": [b64, b4096], "brute_ratio": b4096 / b64,
    }))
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
        eprintln!("wsmap: no GPU adapter found (WGPU_BACKEND={}); install a driver, e.g. lavapipe: apt-get install mesa-vulkan-drivers libvulkan1", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "unset".into()));
    }
    for a in &list {
        crate::ui::stdout(format!(
            "{}\n  backend {}, type {}, driver {} {}\n  shader_f64 {}, max storage binding {} B, max buffer {} B, max workgroups/dim {}, max invocations/workgroup {}",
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
