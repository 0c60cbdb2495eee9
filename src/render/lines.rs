//! Line plots with axes, units and legends (tensions and lengths against time, Pareto fronts).

use super::{draw_err, ensure_font, SliceChart};
use crate::error::Result;
use plotters::prelude::*;

/// One named series of (x, y) points; `points_only` draws markers instead of a line.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub data: Vec<(f64, f64)>,
    pub points_only: bool,
}

/// A line plot: series, optional horizontal reference lines (value, label) and vertical
/// markers (x, label).
#[derive(Clone, Debug, Default)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub hlines: Vec<(f64, String)>,
    pub vlines: Vec<(f64, String)>,
    /// A categorical x axis: x = 0, 1, … are these names (ticks only there, points marked).
    pub x_categories: Option<Vec<String>>,
    /// Said in the picture when no series has a finite point (why there is nothing to show).
    pub empty_message: String,
}

/// For each series, the earlier series it coincides with (same x, y within 1e-9 of the
/// plot's y span), if any: drawn dashed over it and named "(= …)" so neither hides.
fn coincident(series: &[Series]) -> Vec<Option<usize>> {
    let (lo, hi) = finite_range(series.iter().flat_map(|s| s.data.iter().map(|p| p.1)));
    let tol = 1e-9 * (hi - lo).abs().max(1e-300);
    (0..series.len())
        .map(|j| {
            (0..j).find(|&i| {
                let (a, b) = (&series[i].data, &series[j].data);
                !a.is_empty()
                    && a.len() == b.len()
                    && a.iter()
                        .zip(b)
                        .all(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= tol)
            })
        })
        .collect()
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn finite_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = (0.05 * hi - 0.05 * lo).max(1e-9 + lo.abs() * 1e-3);
    super::axis_range(lo - pad, hi + pad)
}

/// Renders the plot into an RGB buffer of `size`.
pub fn render_lines(plot: &LinePlot, size: (u32, u32)) -> Result<Vec<u8>> {
    ensure_font();
    let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let xs = plot
            .series
            .iter()
            .flat_map(|s| s.data.iter().map(|p| p.0))
            .chain(plot.vlines.iter().map(|v| v.0));
        let ys = plot
            .series
            .iter()
            .flat_map(|s| s.data.iter().map(|p| p.1))
            .chain(plot.hlines.iter().map(|h| h.0));
        let (x0, x1) = match &plot.x_categories {
            Some(c) => (-0.5, c.len().max(1) as f64 - 0.5),
            None => finite_range(xs),
        };
        // The y range is the data's (and f_min's, the limit the plots are read against); a
        // reference line far outside the data is named at the edge instead of squashing it.
        let data_y = finite_range(plot.series.iter().flat_map(|s| s.data.iter().map(|p| p.1)));
        let span = data_y.1 - data_y.0;
        let near = |v: f64| v >= data_y.0 - 0.3 * span && v <= data_y.1 + 0.3 * span;
        let ys = ys.filter(|&v| plot.hlines.iter().all(|h| h.0 != v) || near(v));
        let (y0, y1) = finite_range(ys);
        let key = line_keys(plot);
        let (w, _) = size;
        let key_w = 190.min(w / 3);
        let (root, key_area) = root.split_horizontally(w - key_w);
        let (cols, _) = super::key_layout(&key_area, &key, key_w);
        super::draw_keys(&key_area.margin(40, 0, 0, 0), &key, cols.min(1))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&plot.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        let categories = plot.x_categories.clone().unwrap_or_default();
        let category_tick = |x: &f64| -> String {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                categories.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&plot.x_label)
            .y_desc(&plot.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235));
        if plot.x_categories.is_some() {
            // One tick per category, labelled by its name.
            mesh.x_labels(categories.len().max(2) * 2 - 1)
                .x_label_formatter(&category_tick);
        }
        mesh.draw().map_err(draw_err)?;
        let empty = plot
            .series
            .iter()
            .all(|s| !s.data.iter().any(|p| p.0.is_finite() && p.1.is_finite()));
        if empty {
            let msg = if plot.empty_message.is_empty() {
                "nothing to show".to_string()
            } else {
                plot.empty_message.clone()
            };
            // One text per line ('\n' separates them), from the upper middle down.
            let lines: Vec<&str> = msg.lines().collect();
            chart
                .draw_series(lines.iter().enumerate().map(|(i, l)| {
                    Text::new(
                        l.to_string(),
                        (
                            x0 + 0.08 * (x1 - x0),
                            y0 + (0.6 - 0.06 * i as f64) * (y1 - y0),
                        ),
                        ("sans-serif", 18).into_font(),
                    )
                }))
                .map_err(draw_err)?;
        } else {
            draw_curves(&mut chart, plot)?;
            draw_references(&mut chart, plot, (x0, x1), (y0, y1))?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// Colours of the horizontal reference lines (f_min, f_max, …), apart from the series'.
const REFERENCE: [RGBColor; 3] = [
    RGBColor(170, 0, 0),
    RGBColor(0, 60, 160),
    RGBColor(90, 90, 90),
];

/// The plot's key, drawn beside the plot: every series (named "(= …)" where it coincides with
/// an earlier one) and every reference line.
fn line_keys(plot: &LinePlot) -> Vec<(super::Glyph, String)> {
    let same = coincident(&plot.series);
    let mut k: Vec<(super::Glyph, String)> = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let c = PALETTE[i % PALETTE.len()];
            let name = match same[i] {
                Some(j) => format!("{} (= {})", s.name, plot.series[j].name),
                None => s.name.clone(),
            };
            let glyph = if s.points_only {
                super::Glyph::Circle(c)
            } else {
                super::Glyph::Line(c, 2)
            };
            (glyph, name)
        })
        .collect();
    for (i, (_, label)) in plot.hlines.iter().enumerate() {
        k.push((
            super::Glyph::Line(REFERENCE[i % REFERENCE.len()], 2),
            label.clone(),
        ));
    }
    k
}

/// The series: lines (dashed and named "(= …)" where one coincides with an earlier one),
/// markers for point series and at every category of a categorical axis.
fn draw_curves<'a>(chart: &mut SliceChart<'a, 'a>, plot: &LinePlot) -> Result<()> {
    let same = coincident(&plot.series);
    let marked = plot.x_categories.is_some();
    for (i, s) in plot.series.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .data
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        if s.points_only {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(draw_err)?;
            continue;
        }
        if same[i].is_some() {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 8, 6, c.stroke_width(2)))
                .map_err(draw_err)?;
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(draw_err)?;
        }
        if marked {
            // A marker at every category, hollow for a coinciding series so both show.
            let r = if same[i].is_some() { 6 } else { 4 };
            let style = if same[i].is_some() {
                c.stroke_width(2)
            } else {
                c.filled()
            };
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, r, style)))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// The horizontal reference lines (limits) and the labelled vertical markers (jumps).
fn draw_references<'a>(
    chart: &mut SliceChart<'a, 'a>,
    plot: &LinePlot,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<()> {
    for (i, (v, label)) in plot.hlines.iter().enumerate() {
        let c = REFERENCE[i % REFERENCE.len()];
        if *v >= y0 && *v <= y1 {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, *v), (x1, *v)],
                    10,
                    5,
                    c.stroke_width(2),
                ))
                .map_err(draw_err)?;
        } else {
            // Beyond the data: named at the edge it lies past.
            let (at, arrow) = if *v > y1 { (y1, "▲") } else { (y0, "▼") };
            let y = at - 0.04 * (y1 - y0) * if *v > y1 { 1.0 } else { -1.0 };
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{arrow} {label} (off the scale)"),
                    (x0 + 0.02 * (x1 - x0), y),
                    ("sans-serif", 13).into_font().color(&c),
                )))
                .map_err(draw_err)?;
        }
    }
    for (v, label) in &plot.vlines {
        let red = RGBColor(200, 0, 0);
        chart
            .draw_series(LineSeries::new(
                vec![(*v, y0), (*v, y1)],
                red.mix(0.6).stroke_width(1),
            ))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*v, y1),
                ("sans-serif", 12).into_font(),
            )))
            .map_err(draw_err)?;
    }
    Ok(())
}
