//! The figures of a sweep over a design space: the (k, L_s) contour maps of every geometry as
//! small multiples, and k_min at each geometry's best L_s against each varied parameter.

use super::design::CurvePoint;
use super::SweepPlan;
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::render::lines::{render_lines, LinePlot, Series};
use crate::render::{contact_sheet_scaled, save_png};
use std::path::Path;

/// The most panels one small-multiples figure holds (6 × 6).
pub const MAX_PANELS: usize = 36;

/// The contour figure a sweep draws over (k, L_s).
pub enum Figure {
    /// None, and why (the values are not evenly spaced, or too many geometries).
    Skip(String),
    /// One map: a (k, L_s) sweep.
    Single,
    /// Small multiples, one panel per geometry.
    Panels,
}

/// Which [`Figure`] `plan` gets: maps need at least two evenly spaced values of both k and
/// L_s, and small multiples at most [`MAX_PANELS`] geometries.
pub fn figure(plan: &SweepPlan) -> Figure {
    let even = super::values::evenly_spaced(&plan.ks) && super::values::evenly_spaced(&plan.lss);
    let space = &plan.space;
    if !even {
        Figure::Skip(
            "contour maps need at least two evenly spaced values of both k and L_s; none drawn"
                .into(),
        )
    } else if space.is_empty() {
        Figure::Single
    } else if space.len() > MAX_PANELS {
        Figure::Skip(format!(
            "contour maps: {} geometries, more than the {MAX_PANELS} panels one figure shows; \
                none drawn (the rows are all in sweep.csv)",
            space.len()
        ))
    } else {
        Figure::Panels
    }
}

/// The most series one k_min plot draws: one per combination of the other axes' values.
const MAX_SERIES: usize = 8;

/// The panels (each `size`, one per geometry, in the sweep's order) tiled into one figure at
/// `path`, each captioned with its geometry; half size up to 3 × 3 panels, a third beyond.
pub fn save_panels(
    plan: &SweepPlan,
    panels: &[Vec<u8>],
    size: (u32, u32),
    what: &str,
    path: &Path,
) -> Result<()> {
    let n = panels.len();
    let cols = (n as f64).sqrt().ceil() as usize;
    let scale = if cols <= 3 { 2 } else { 3 };
    let images: Vec<(String, &[u8])> = panels
        .iter()
        .enumerate()
        .map(|(g, p)| (plan.space.label(g), p.as_slice()))
        .collect();
    let title = format!(
        "{what} over (k, L_s), one panel per geometry: {}",
        plan.space.describe()
    );
    let (rgb, dims) = contact_sheet_scaled(&images, size, cols, &title, scale)?;
    save_png(path, &rgb, dims)
}

/// `k_min_<name>.png` for each varied parameter of a closed-form sweep: [`k_min_plots_of`]
/// with each geometry's k_min at the L_s of its rule's exact optimum.
pub fn k_min_plots(plan: &SweepPlan, curve: &[CurvePoint], out: &OutputDir) -> Result<Vec<String>> {
    let nl = plan.lss.len();
    let best: Vec<Option<f64>> = (0..plan.space.len())
        .map(|g| {
            let c = &curve[g * nl..(g + 1) * nl];
            super::design::optimum(c, plan.min_height).map(|j| c[j].k_min)
        })
        .collect();
    let overall = super::design::optimum(curve, plan.min_height).map(|j| j / nl);
    k_min_plots_of(plan, &best, overall, out)
}

/// `k_min_<name>.png` for each varied parameter: `best[g]`, geometry g's k_min at its best
/// L_s (`None`: no feasible L_s), against the parameter, one series per combination of the
/// other axes' values (up to [`MAX_SERIES`]; beyond, the series through `overall`, the whole
/// sweep's exact optimum's geometry). Returns the file names.
pub fn k_min_plots_of(
    plan: &SweepPlan,
    best: &[Option<f64>],
    overall: Option<usize>,
    out: &OutputDir,
) -> Result<Vec<String>> {
    let space = &plan.space;
    let mut files = Vec::new();
    for (a, axis) in space.axes.iter().enumerate() {
        // Geometries by the values of the other axes: one series each.
        let others = |g: usize| {
            let mut p = space.point(g);
            p.remove(a);
            p
        };
        let mut groups: Vec<(Vec<f64>, Vec<usize>)> = Vec::new();
        for g in 0..space.len() {
            let key = others(g);
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, v)) => v.push(g),
                None => groups.push((key, vec![g])),
            }
        }
        let mut note = String::new();
        if groups.len() > MAX_SERIES {
            let keep = overall.map(others);
            note = format!(
                " (of {} combinations of the other axes, the exact optimum's)",
                groups.len()
            );
            groups.retain(|(k, _)| Some(k) == keep.as_ref());
        }
        let series = groups
            .iter()
            .map(|(_, gs)| Series {
                name: other_label(plan, a, gs[0]),
                data: gs
                    .iter()
                    .filter_map(|&g| best[g].map(|k| (space.point(g)[a], k)))
                    .collect(),
                points_only: false,
            })
            .collect();
        let name = axis.name.name();
        let plot = LinePlot {
            title: format!("k_min at each geometry's best L_s against {name}{note}"),
            x_label: format!("{name} ({})", axis.name.unit()),
            y_label: "k_min at the best L_s (N/m)".into(),
            series,
            hlines: Vec::new(),
            vlines: Vec::new(),
            x_categories: None,
            empty_message: format!(
                "no geometry has a feasible L_s (the rule's exact optimum is empty for every \
                    {name}); why: design_curve.csv's infeasible points in summary.json"
            ),
        };
        let file = format!("k_min_{name}.png");
        let size = (900, 640);
        save_png(&out.file(&file), &render_lines(&plot, size)?, size)?;
        files.push(file);
    }
    Ok(files)
}

/// The other axes' values at geometry `g` (all but axis `a`), as a series name.
fn other_label(plan: &SweepPlan, a: usize, g: usize) -> String {
    let p = plan.space.point(g);
    let parts: Vec<String> = plan
        .space
        .axes
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != a)
        .map(|(i, ax)| format!("{} = {}", ax.name.name(), crate::io::readable(p[i])))
        .collect();
    match parts.is_empty() {
        true => "k_min".into(),
        false => parts.join(", "),
    }
}
