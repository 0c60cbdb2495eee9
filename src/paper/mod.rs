//! `wsmap paper`: runs the paper's whole analysis with its parameters and writes `report.md`,
//! one row per number the paper prints beside wsmap's value, the relative difference and the
//! reason for every difference. The paper's printed values are the only constants here;
//! every wsmap value is computed when the report is made (with the f64 CPU reference).

mod rows;
use rows::{closing_sections, model_rows, run_rows};

use crate::error::{Error, Result};
use crate::io::outdir::{write_file, OutputDir};
use crate::map::MapPlan;
use crate::model::config::ValuesSpec;
use crate::model::Config;
use crate::model::{Accel, Design, Mechanism, Requirements};
use crate::physics::{evaluate, Directions, PoseEval, Vec3};
use crate::render::colormap::ColorScale;
use crate::render::{render_slice, save_png, Legend, Raster, SliceView, SLICE_SIZE};
use crate::sweep::summary::SweepSummary;
use crate::sweep::{Method, SweepPlan, SweepRun};
use crate::traj::{AtTime, Timing, TrajPlan};
use crate::ui::RunOptions;
use crate::workspace::grid::Cylinder;
use crate::workspace::task::task_points;
use crate::workspace::task::{task_height, task_height_eq12};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Numbers the paper prints (ZHU et al. 2021).
mod printed {
    pub const H_EQ12_FORM: &str = "(√30 − 1) L_s / 10";
    pub const H_CHOSEN: f64 = 0.25;
    pub const LS_MIN_FOR_H: f64 = 0.56;
    pub const H_INITIAL: f64 = 0.95;
    pub const K: f64 = 1300.0;
    pub const LS: f64 = 0.6;
    pub const T_MIN: f64 = 10.0;
    pub const T_MAX: f64 = 280.0;
    pub const A_MAX_FMIN: f64 = 288.6;
    pub const A_MIN_FMIN: f64 = 50.4;
    pub const A_MAX_FMAX: f64 = 217.4;
    pub const A_MIN_FMAX: f64 = 49.7;
}

/// Extremes of a function over a cylinder's task points (grid, rim, axis; f64 reference).
struct Scan {
    min: (f64, Vec3),
    max: (f64, Vec3),
}

fn scan(cyl: &Cylinder, n: usize, f: &dyn Fn(&Vec3) -> f64) -> Scan {
    let mut s = Scan {
        min: (f64::INFINITY, Vec3::zeros()),
        max: (f64::NEG_INFINITY, Vec3::zeros()),
    };
    for p in task_points(cyl, n) {
        let v = f(&p);
        if v < s.min.0 {
            s.min = (v, p);
        }
        if v > s.max.0 {
            s.max = (v, p);
        }
    }
    s
}

fn rel(w: f64, p: f64) -> String {
    if p == 0.0 || !w.is_finite() {
        "—".into()
    } else {
        format!("{:+.1} %", 100.0 * (w - p) / p.abs())
    }
}

fn p3(v: &Vec3) -> String {
    format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z)
}

/// The free length at which eq. (11)'s exact H reaches `h` (bisection; H grows with L_s).
fn ls_for_height(mech: &Mechanism, h: f64) -> f64 {
    let (mut lo, mut hi) = (1e-6, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if task_height(mech, &Design { k: 1.0, ls: mid }) < h {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// An x–y slice image of a function over a task cylinder's face (for Fig. 9).
fn accel_slice(
    cyl: &Cylinder,
    z: f64,
    f: &dyn Fn(&Vec3) -> f64,
    title: &str,
    label: &str,
    path: &Path,
) -> Result<()> {
    let res = 160;
    let r = cyl.radius;
    let coord = |i: usize| -r + 2.0 * r * i as f64 / (res - 1) as f64;
    let pts: Vec<Vec3> = (0..res * res)
        .map(|k| Vec3::new(coord(k % res), coord(k / res), z))
        .collect();
    let values: Vec<f64> = pts.iter().map(f).collect();
    let shown: Vec<bool> = pts.iter().map(|p| cyl.contains(p)).collect();
    let (lo, hi) = values
        .iter()
        .zip(&shown)
        .filter(|(v, s)| **s && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (v, _)| {
            (a.min(*v), b.max(*v))
        });
    let view = SliceView {
        title: title.into(),
        u_label: "x (m)".into(),
        v_label: "y (m)".into(),
        u_range: (-r, r),
        v_range: (-r, r),
        v_down: false,
        boundary: Vec::new(),
        outlines: vec![(0..=128)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 128.0;
                (r * a.cos(), r * a.sin())
            })
            .collect()],
        markers: Vec::new(),
        boundary_label: String::new(),
        markers_label: String::new(),
        outlines_label: "task cylinder".into(),
        equal_aspect: true,
        extras: Default::default(),
    };
    let rgb = render_slice(
        &view,
        &Raster {
            nu: res,
            nv: res,
            values,
            shown,
        },
        &Legend::Scale {
            scale: ColorScale::Sequential { min: lo, max: hi },
            label: label.into(),
        },
    )?;
    save_png(path, &rgb, SLICE_SIZE)
}

/// What `wsmap paper` is asked to do, checked.
#[derive(Clone, Debug)]
pub struct PaperPlan {
    /// Grid points per axis of the map and of the sweeps' task grids.
    pub grid: usize,
    pub sweep_k_num: usize,
    pub sweep_ls_num: usize,
    pub target: PathBuf,
    pub run: RunOptions,
}

impl PaperPlan {
    /// Every flag is checked before any work, naming the flag the user wrote.
    pub fn new(
        grid: usize,
        sweep_k_num: usize,
        sweep_ls_num: usize,
        output: Option<PathBuf>,
        run: RunOptions,
    ) -> Result<PaperPlan> {
        if !(4..=256).contains(&grid) {
            return Err(Error::input(format!(
                "--grid {grid}: must be between 4 and 256"
            )));
        }
        for (flag, v) in [
            ("--sweep-k-num", sweep_k_num),
            ("--sweep-ls-num", sweep_ls_num),
        ] {
            if !(2..=2000).contains(&v) {
                return Err(Error::input(format!(
                    "{flag} {v}: must be between 2 and 2000"
                )));
            }
        }
        Ok(PaperPlan {
            grid,
            sweep_k_num,
            sweep_ls_num,
            target: output.unwrap_or_else(|| "outputs/paper".into()),
            run,
        })
    }
}

/// A number as JSON writes it (`200.0`, `0.6`): the report's text predates the typed results.
fn jnum(x: f64) -> String {
    serde_json::Value::from(x).to_string()
}

/// Runs `wsmap paper`: the map, three sweeps and two trajectories run here (typed results,
/// no command lines), then the report built from their results and the f64 reference.
/// The outputs of the runs the report reads: the map, the three sweeps, the two trajectories.
struct Parts {
    map: crate::map::MapSummary,
    sweeps: Vec<SweepSummary>,
    traj_paper: crate::traj::TrajSummary,
    traj_door: crate::traj::TrajSummary,
}

/// The three sweeps: folder, `--task`, `--min-height`.
const SWEEPS: [(&str, &str, f64); 3] = [
    ("sweep_inscribed", "inscribed", 0.25),
    ("sweep_h025", "inscribed:h=0.25", 0.25),
    ("sweep_path", "path:paper", 0.0),
];

/// `summary.json` of the report.
#[derive(Serialize)]
struct PaperSummary {
    command: &'static str,
    schema: &'static str,
    wsmap_version: &'static str,
    threads: usize,
    grid: usize,
    sweep: [usize; 2],
    backend: String,
    rows: usize,
}

/// The report under construction: its text and the row counter of the table.
struct Report {
    text: String,
}

impl Report {
    /// One row of the table: quantity, the paper's value, wsmap's, the relative difference
    /// and the reason for it.
    fn row(&mut self, q: &str, p: String, w: String, diff: String, why: &str) {
        let k = self.rows() + 1;
        let _ = writeln!(self.text, "| {k} | {q} | {p} | {w} | {diff} | {why} |");
    }

    fn rows(&self) -> usize {
        self.text.matches("\n| ").count().saturating_sub(1)
    }
}

/// Runs `wsmap paper`: the map, three sweeps and two trajectories run here (typed results,
/// no command lines), then the report built from their results and the f64 reference.
pub fn run(args: &PaperPlan) -> Result<()> {
    let (target, n) = (&args.target, args.grid);
    let out = OutputDir::create(target, args.run.force)?;
    let backend = format!("{:?}", args.run.backend).to_lowercase();
    let mut be = crate::backend::select(args.run.backend, args.run.quiet)?;
    let parts = run_parts(args, be.as_mut(), &out)?;
    fig9(&out)?;
    let (kn, ln) = (args.sweep_k_num, args.sweep_ls_num);
    let mut r = Report {
        text: String::new(),
    };
    let _ = writeln!(r.text, "# wsmap against ZHU et al. 2021\n");
    let _ = writeln!(
        r.text,
        "Generated by `wsmap paper` (wsmap {}), backend `{backend}` for \
        the runs below and the f64 CPU reference for every number in the \
        table; task grids of {n} points per axis, sweeps of {kn} × {ln} \
        candidates (k from 200 to 6000 N/m, L_s from 0.3 to 1.5 m). \
        Parameters: Table 1 (R = 0.3 m, r = 0.1 m, m = 0.6 kg, S = 0.4 m, \
        g = 9.81 m/s²), f_min = 10 N, a = 5 g = 49.05 m/s² in every \
        direction, exact bounds (eq. 20–22). The model and its known \
        misprints: `docs/MODEL.md`.\n",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(r.text, "## Every printed number beside wsmap's\n");
    let _ = writeln!(
        r.text,
        "| # | quantity | paper | wsmap | difference | reason \
            |\n|---|---|---|---|---|---|"
    );
    model_rows(&mut r, n);
    run_rows(&mut r, &parts, n);
    closing_sections(&mut r, &parts);
    write_file(&out.file("report.md"), r.text.as_bytes())?;
    let summary = PaperSummary {
        command: "paper",
        schema: crate::schema::PAPER,
        wsmap_version: env!("CARGO_PKG_VERSION"),
        threads: rayon::current_num_threads(),
        grid: n,
        sweep: [kn, ln],
        backend,
        rows: r.rows(),
    };
    crate::ui::finish(out, &summary, &args.run, |log, _| {
        log.info(format!(
            "report written to {}",
            target.join("report.md").display()
        ))
    })
}

/// Stage 1: The runs (the map for Fig. 4–6, the sweeps for Fig. 7 and the design, the trajectories
/// for Fig. 10 and 13), each into its sub-folder of the staged report folder.
fn run_parts(
    args: &PaperPlan,
    be: &mut dyn crate::backend::Backend,
    out: &OutputDir,
) -> Result<Parts> {
    let n = args.grid;

    // The parts run quietly into sub-folders of the staged report folder.
    let part = |name: &str| {
        (
            RunOptions {
                quiet: true,
                json: false,
                force: false,
                ..args.run
            },
            out.file(name),
        )
    };

    // 1. Runs: the map (Fig. 4–6), the sweeps (Fig. 7 and the design), the trajectories
    // (Fig. 10, 13).
    let paper_design = Config {
        design: Design { k: 1300.0, ls: 0.6 },
        ..Config::default()
    };
    let (map_run, map_dir) = part("map");
    let map_plan = MapPlan::new(
        paper_design.clone(),
        Directions::Exact,
        n,
        crate::map::Drawings::slices((4 * n).min(200)),
        Some(map_dir.clone()),
        None,
        map_run,
    )?;
    let map = crate::map::run_on(&map_plan, &mut *be, OutputDir::create(&map_dir, false)?)?;
    let values = |text: &str, num: usize, what: &str| {
        crate::sweep::values::expand(&ValuesSpec::Text(text.into()), Some(num), None, num, what)
    };
    let mut sw: Vec<SweepSummary> = Vec::new();
    for (dir, task, min_height) in SWEEPS {
        let (run, target) = part(dir);
        let job = SweepRun {
            plan: SweepPlan::new(
                Config::default(),
                Directions::Exact,
                values("200..=6000", args.sweep_k_num, "k")?,
                values("0.3..=1.5", args.sweep_ls_num, "ls")?,
                task.into(),
                n,
                min_height,
            )?,
            method: Method::Auto,
            refine: false,
            shard_index: None,
            shard_count: None,
            merge_into: None,
            allow_mixed: false,
            target: target.clone(),
            run,
        };
        sw.push(crate::sweep::run_on(
            &job,
            &mut *be,
            OutputDir::create(&target, false)?,
        )?);
    }
    let traj = |be: &mut dyn crate::backend::Backend, name: &str, dir: &str, timing| {
        let (run, target) = part(dir);
        let plan = TrajPlan::new(
            Config::default(),
            name,
            timing,
            1e-3,
            1e-4,
            0.0,
            Some(target.clone()),
            run,
        )?;
        crate::traj::run_on(&plan, be, OutputDir::create(&target, false)?)
    };
    let tp = traj(&mut *be, "paper", "traj_paper", Timing::default())?;
    let td = traj(
        &mut *be,
        "door",
        "traj_door",
        Timing {
            duration: Some(3.0),
            ..Timing::default()
        },
    )?;
    Ok(Parts {
        map,
        sweeps: sw,
        traj_paper: tp,
        traj_door: td,
    })
}

/// Fig. 9's two limits, each alone: T_i ≥ 10 N (no upper limit), and T_i ≤ 280 N (no lower).
fn fig9_limits() -> (Requirements, Requirements) {
    let base = Requirements {
        accel: Accel::from_mps2(0.0),
        fmin: printed::T_MIN,
        fmax: None,
        ..Default::default()
    };
    (
        base,
        Requirements {
            fmin: f64::NEG_INFINITY,
            fmax: Some(printed::T_MAX),
            ..base
        },
    )
}

/// Fig. 9: acceleration capability maps on the H = 0.25 m task cylinder's mid-height.
/// Fig. 9 for the paper's design over the H = 0.25 m task cylinder's mid-depth plane.
fn fig9(out: &OutputDir) -> Result<()> {
    let mech = &Mechanism::default();
    let d = &Design {
        k: printed::K,
        ls: printed::LS,
    };
    let pmin = d.leg_min(mech);
    let cyl = &Cylinder {
        radius: 2.0 * printed::H_CHOSEN,
        top: pmin,
        bottom: pmin + printed::H_CHOSEN,
    };
    let z = 0.5 * (cyl.top + cyl.bottom);
    let (only_fmin, only_fmax) = fig9_limits();
    for (req, file, what) in [
        (only_fmin, "fig9_fmin10.png", "f_min = 10 N"),
        (only_fmax, "fig9_fmax280.png", "f_max = 280 N"),
    ] {
        let f = |p: &Vec3| {
            let e = evaluate(mech, d, &req, &Directions::Exact, p);
            if e.reachable {
                e.accel_max
            } else {
                f64::NAN
            }
        };
        accel_slice(
            cyl,
            z,
            &f,
            &format!(
                "acceleration capability with {what} | k = {} N/m, L_s \
            = {} m | z = {z:.3} m (H = 0.25 m task, mid-height)",
                d.k, d.ls
            ),
            "accel_max (m/s²)",
            &out.file(file),
        )?;
    }
    Ok(())
}
