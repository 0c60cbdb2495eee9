//! What every trajectory writes beside its traj.csv, for both robots (the three-group model's
//! samples and a cable robot's): the tension and length plots, the path drawn over two slices
//! of the workspace's feasibility categories, and the run's report. Each robot says what its
//! curves and its slice are; drawing and saving them is written once here.

use super::{jump_lines, report_tail, TrajPlan, TrajSummary};
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::render::lines::{render_lines, LinePlot, Series};
use crate::render::{render_slice, save_png, Legend, Raster, SliceView, SLICE_SIZE};

/// `traj.csv`: the `header` line, then one line of shortest round-trip numbers per row.
pub(crate) fn write_table(
    out: &OutputDir,
    header: &str,
    rows: impl Iterator<Item = Vec<f64>>,
) -> Result<()> {
    let mut csv = format!("{header}\n");
    for r in rows {
        let line: Vec<String> = r.iter().map(|&v| crate::io::num(v)).collect();
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    crate::io::outdir::write_file(&out.file("traj.csv"), csv.as_bytes())
}

/// The files every trajectory writes, as its summary's `files` lists them (the three-group
/// model's waypoint paths also draw `waypoint_lengths.png`).
pub(crate) const FILES: [&str; 5] = [
    "traj.csv",
    "tensions.png",
    "lengths.png",
    "path_xz.png",
    "path_xy.png",
];

/// The size of the line plots, pixels.
pub(crate) const PLOT_SIZE: (u32, u32) = (1000, 620);

/// One line plot along the path: its title, y label and curves; `bounds`: draw the tension
/// limits f_min and f_max across it.
pub(crate) struct Curves {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub bounds: bool,
}

/// One curve per index `0..n`, named `name(i)`, of `value(sample, i)` over the samples' times.
pub(crate) fn curves<S>(
    samples: &[S],
    time: impl Fn(&S) -> f64,
    n: usize,
    name: impl Fn(usize) -> String,
    value: impl Fn(&S, usize) -> f64,
) -> Vec<Series> {
    (0..n)
        .map(|i| Series {
            name: name(i),
            data: samples.iter().map(|x| (time(x), value(x, i))).collect(),
            points_only: false,
        })
        .collect()
}

/// `tensions.png` and `lengths.png`, with a vertical line at each jump (`jumps`: time, whether
/// the velocity jumps there).
pub(crate) fn write_plots(
    plan: &TrajPlan,
    out: &OutputDir,
    jumps: impl Iterator<Item = (f64, bool)>,
    tensions: Curves,
    lengths: Curves,
) -> Result<()> {
    let vlines = jump_lines(jumps);
    for (file, c) in [("tensions.png", tensions), ("lengths.png", lengths)] {
        let plot = LinePlot {
            title: c.title,
            x_label: "t (s)".into(),
            y_label: c.y_label,
            series: c.series,
            hlines: match c.bounds {
                true => super::bound_lines(&plan.cfg.requirements),
                false => Vec::new(),
            },
            vlines: vlines.clone(),
            ..Default::default()
        };
        save_png(&out.file(file), &render_lines(&plot, PLOT_SIZE)?, PLOT_SIZE)?;
    }
    Ok(())
}

/// The slice a path is drawn over: x–z at y = `at` (`xz`) or x–y at z = `at`, across the box
/// (`lo`, `hi`), sampled on a `RES` × `RES` grid.
pub(crate) struct PathSlice {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    pub xz: bool,
    pub at: f64,
}

impl PathSlice {
    pub const RES: usize = 150;

    /// The (u, v, fixed) axes.
    fn axes(&self) -> (usize, usize, usize) {
        if self.xz {
            (0, 2, 1)
        } else {
            (0, 1, 2)
        }
    }

    /// The grid's positions, u fastest (the raster's order), for the robot to evaluate.
    pub fn points(&self) -> Vec<crate::physics::Vec3> {
        let res = Self::RES;
        crate::workspace::grid::plane_points((self.lo, self.hi), self.axes(), self.at, res)
    }
}

/// The path over one slice: its categories `values` (one raster value per point of
/// [`PathSlice::points`]), the path's positions `track` with each sample within its limits or
/// not (`ok`), labelled markers (positions, projected), and the words for the categories' key.
pub(crate) struct PathView {
    pub title: String,
    pub slice: PathSlice,
    pub values: Vec<f64>,
    pub track: Vec<crate::physics::Vec3>,
    pub ok: Vec<bool>,
    pub markers: Vec<(crate::physics::Vec3, String)>,
    pub markers_label: String,
    pub background: String,
}

/// Draws `v` into the PNG file `file`.
pub(crate) fn save_path_view(v: PathView, file: &std::path::Path) -> Result<()> {
    let (ua, va, _) = v.slice.axes();
    let (lo, hi, xz) = (v.slice.lo, v.slice.hi, v.slice.xz);
    let project = |p: &crate::physics::Vec3| (p[ua], p[va]);
    let track: Vec<(f64, f64)> = v.track.iter().map(project).collect();
    let res = PathSlice::RES;
    let raster = Raster {
        nu: res,
        nv: res,
        shown: vec![true; v.values.len()],
        values: v.values,
    };
    let view = SliceView {
        title: v.title,
        u_label: "x (m)".into(),
        v_label: match xz {
            true => "z (m, down)".into(),
            false => "y (m)".into(),
        },
        u_range: (lo[ua], hi[ua]),
        v_range: (lo[va], hi[va]),
        v_down: xz,
        boundary: Vec::new(),
        outlines: Vec::new(),
        markers: v
            .markers
            .iter()
            .map(|(p, l)| (project(p), l.clone()))
            .collect(),
        boundary_label: String::new(),
        markers_label: v.markers_label,
        outlines_label: String::new(),
        equal_aspect: true,
        extras: crate::render::path_overlays(&track, &v.ok, v.background),
    };
    save_png(
        file,
        &render_slice(&view, &raster, &Legend::Categories)?,
        SLICE_SIZE,
    )
}

/// Writes `summary` and commits `out`, then reports: how many samples of which path (`robot`:
/// the words after the path's name, e.g. " (4 cables)") went where, each discontinuity, the
/// first limit violation, a forward check that left the path.
pub(crate) fn finish(
    plan: &TrajPlan,
    out: OutputDir,
    summary: &TrajSummary,
    robot: &str,
) -> Result<()> {
    crate::ui::finish(out, summary, &plan.run, |log, _| {
        log.info(format!(
            "{} samples of the {} path{robot} written to {}",
            summary.samples,
            plan.path.name(),
            plan.target.display()
        ));
        report_tail(
            log,
            summary.jumps.iter().map(|j| (j.t, j.meaning.as_str())),
            summary.limits.first_violation.as_ref(),
            &summary.forward_dynamics,
        );
    })
}
