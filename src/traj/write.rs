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

/// The path over one slice: the slice (x–z when `xz`, else x–y) over `u_range` × `v_range`,
/// its categories `raster`, the path's projection `track` with each sample within its limits
/// or not (`ok`), labelled markers, and the words for the categories' key.
pub(crate) struct PathView {
    pub title: String,
    pub xz: bool,
    pub u_range: (f64, f64),
    pub v_range: (f64, f64),
    pub raster: Raster,
    pub track: Vec<(f64, f64)>,
    pub ok: Vec<bool>,
    pub markers: Vec<((f64, f64), String)>,
    pub markers_label: String,
    pub background: String,
}

/// Draws `v` into the PNG file `file`.
pub(crate) fn save_path_view(v: PathView, file: &std::path::Path) -> Result<()> {
    let view = SliceView {
        title: v.title,
        u_label: "x (m)".into(),
        v_label: match v.xz {
            true => "z (m, down)".into(),
            false => "y (m)".into(),
        },
        u_range: v.u_range,
        v_range: v.v_range,
        v_down: v.xz,
        boundary: Vec::new(),
        outlines: Vec::new(),
        markers: v.markers,
        boundary_label: String::new(),
        markers_label: v.markers_label,
        outlines_label: String::new(),
        equal_aspect: true,
        extras: crate::render::path_overlays(&v.track, &v.ok, v.background),
    };
    save_png(
        file,
        &render_slice(&view, &v.raster, &Legend::Categories)?,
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
