//! Line plots with axes, units and legends (tensions and lengths against time, Pareto fronts).

use super::{draw_err, ensure_font};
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
        let (x0, x1) = finite_range(xs);
        let (y0, y1) = finite_range(ys);
        let mut chart = ChartBuilder::on(&root)
            .caption(&plot.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(&plot.x_label)
            .y_desc(&plot.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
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
                    .map_err(draw_err)?
                    .label(&s.name)
                    .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
            } else {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(draw_err)?
                    .label(&s.name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
        }
        for (v, label) in &plot.hlines {
            chart
                .draw_series(LineSeries::new(
                    vec![(x0, *v), (x1, *v)],
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(draw_err)?
                .label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.6)));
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
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}
