//! Offscreen PNG rendering (no display, no window, no fontconfig): slice heat maps with axes,
//! ticks, titles, colour bars with units, the feasibility boundary, the task cylinder's
//! outline and the winch points; categorical maps; contact sheets; line plots.
//! Text uses DejaVu Sans embedded in the binary.

pub mod colormap;
pub mod contour;
pub mod lines;

use crate::error::{Error, Result};
use colormap::{ColorScale, Rgb, CATEGORY_COLOURS, CATEGORY_NAMES, GREY};
use plotters::prelude::*;
use std::path::Path;

/// Image size of one slice plot, pixels.
pub const SLICE_SIZE: (u32, u32) = (960, 720);

/// Registers the embedded font once (plotters' `sans-serif`).
pub fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let font = dejavu::sans::regular();
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            let _ = plotters::style::register_font("sans-serif", style, font);
        }
    });
}

pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> Error {
    Error::render(e)
}

/// A 2-D field on a regular grid of a slice plane, row-major (`v * nu + u`).
#[derive(Clone, Debug)]
pub struct Raster {
    pub nu: usize,
    pub nv: usize,
    /// Values; NaN where undefined.
    pub values: Vec<f64>,
    /// Cells drawn in colour (the rest in neutral grey): the reachable workspace.
    pub shown: Vec<bool>,
}

/// Geometry and annotations of one slice plot.
#[derive(Clone, Debug)]
pub struct SliceView {
    pub title: String,
    pub u_label: String,
    pub v_label: String,
    /// Data ranges of the sample centres on each axis, m.
    pub u_range: (f64, f64),
    pub v_range: (f64, f64),
    /// The v axis is z (down): drawn increasing downwards, as the robot hangs.
    pub v_down: bool,
    /// Feasibility boundary segments in (u, v) data coordinates.
    pub boundary: Vec<[(f64, f64); 2]>,
    /// Task cylinder outline(s) as closed polylines, (u, v).
    pub outlines: Vec<Vec<(f64, f64)>>,
    /// Labelled markers (winch points), (u, v).
    pub markers: Vec<((f64, f64), String)>,
    /// Legend names of the boundary and the markers.
    pub boundary_label: String,
    pub markers_label: String,
    pub outlines_label: String,
    /// u and v are lengths in one unit (a spatial slice): drawn at equal aspect, a metre as
    /// long along u as along v on the page. False for (k, L_s) maps.
    pub equal_aspect: bool,
    /// Further labelled lines and markers, a key for the grey cells, a note (design maps).
    pub extras: Overlays,
}

/// Annotations beyond a slice's own: what a design map over (k, L_s) adds.
#[derive(Clone, Debug, Default)]
pub struct Overlays {
    pub lines: Vec<Polyline>,
    /// Round markers with their texts, under one legend entry `points_label`.
    pub points: Vec<((f64, f64), String)>,
    pub points_label: String,
    /// The legend's name for grey cells (None: no entry).
    pub grey_label: Option<String>,
    /// Cells drawn in colour but struck through (hatched), row-major as the raster, and the
    /// legend's name for them.
    pub hatched: Option<(Vec<bool>, String)>,
    /// A statement drawn across the top of the plot (e.g. "no candidate is feasible").
    pub note: Option<String>,
}

/// Labelled polylines in data coordinates, one legend entry.
#[derive(Clone, Debug)]
pub struct Polyline {
    pub label: String,
    pub color: Rgb,
    pub width: u32,
    pub paths: Vec<Vec<(f64, f64)>>,
}

/// Where data coordinates land in a rendered image: the pixels of two data corners.
#[derive(Clone, Copy, Debug)]
pub struct PixelMap {
    pub data: [(f64, f64); 2],
    pub pixels: [(i32, i32); 2],
}

impl PixelMap {
    /// The pixel (column, row) of data point (u, v) (v as plotted: see [`SliceView::pv`]).
    pub fn pixel(&self, u: f64, v: f64) -> (i32, i32) {
        let [(u0, v0), (u1, v1)] = self.data;
        let [(x0, y0), (x1, y1)] = self.pixels;
        let lerp = |t: f64, a: i32, b: i32| (a as f64 + t * (b - a) as f64).round() as i32;
        (
            lerp((u - u0) / (u1 - u0), x0, x1),
            lerp((v - v0) / (v1 - v0), y0, y1),
        )
    }
}

impl SliceView {
    fn step(&self, r: &Raster) -> (f64, f64) {
        let du = if r.nu > 1 {
            (self.u_range.1 - self.u_range.0) / (r.nu - 1) as f64
        } else {
            1.0
        };
        let dv = if r.nv > 1 {
            (self.v_range.1 - self.v_range.0) / (r.nv - 1) as f64
        } else {
            1.0
        };
        (du, dv)
    }

    /// Maps a data v to the plotted coordinate (negated when drawn downwards).
    fn pv(&self, v: f64) -> f64 {
        if self.v_down {
            -v
        } else {
            v
        }
    }

    /// Converts marching-squares segments (sample coordinates) into data coordinates.
    pub fn segments_from_samples(&mut self, segs: &[[(f64, f64); 2]], r: &Raster) {
        let (du, dv) = self.step(r);
        let (u0, v0) = (self.u_range.0, self.v_range.0);
        self.boundary = segs
            .iter()
            .map(|s| s.map(|(a, b)| (u0 + a * du, v0 + b * dv)))
            .collect();
    }
}

/// What the colours mean.
#[derive(Clone, Debug)]
pub enum Legend {
    /// A continuous field with a colour bar labelled `label` (with units).
    Scale { scale: ColorScale, label: String },
    /// Categories 0, 1, 2 of [`CATEGORY_NAMES`] (values are the category index).
    Categories,
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// A tick label with `d` decimals; values that round to zero print without a sign.
fn tick(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Decimals that resolve ticks over an axis span (about ten ticks).
fn tick_decimals(span: f64) -> usize {
    let step = span.abs() / 10.0;
    if step >= 1.0 || step == 0.0 || !step.is_finite() {
        0
    } else {
        (-step.log10().floor()) as usize
    }
}

/// Renders one slice plot into an RGB buffer of [`SLICE_SIZE`].
pub fn render_slice(view: &SliceView, raster: &Raster, legend: &Legend) -> Result<Vec<u8>> {
    render_slice_mapped(view, raster, legend).map(|(buf, _)| buf)
}

/// [`render_slice`], and where the data coordinates landed (for tests that read pixels back).
pub fn render_slice_mapped(
    view: &SliceView,
    raster: &Raster,
    legend: &Legend,
) -> Result<(Vec<u8>, PixelMap)> {
    ensure_font();
    let map;
    let (w, h) = SLICE_SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (main, side) = root.split_horizontally(w - 190);
        let (du, dv) = view.step(raster);
        let (u0, u1) = (view.u_range.0 - du / 2.0, view.u_range.1 + du / 2.0);
        let (va, vb) = (
            view.pv(view.v_range.0 - dv / 2.0),
            view.pv(view.v_range.1 + dv / 2.0),
        );
        let (v0, v1) = axis_range(va, vb);
        let (u0, u1) = axis_range(u0, u1);
        let main = main
            .titled(&view.title, ("sans-serif", 14))
            .map_err(draw_err)?;
        let main = if view.equal_aspect {
            equal_aspect(main, u1 - u0, v1 - v0)
        } else {
            main
        };
        let mut chart = ChartBuilder::on(&main)
            .margin(CHART_MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(u0..u1, v0..v1)
            .map_err(draw_err)?;
        let down = view.v_down;
        let (xd, yd) = (tick_decimals(u1 - u0), tick_decimals(v1 - v0));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&view.u_label)
            .y_desc(&view.v_label)
            .x_label_formatter(&|x| tick(*x, xd))
            .y_label_formatter(&|y| tick(if down { -*y } else { *y }, yd))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(draw_err)?;
        chart
            .draw_series(cells(view, raster, legend, du, dv))
            .map_err(draw_err)?;
        let colors: Vec<RGBColor> = (0..raster.values.len())
            .map(|k| cell_color(raster, legend, k))
            .collect();
        draw_overlays(&mut chart, view, (du, dv, raster.nu), &colors)?;
        draw_legend(&side, legend)?;
        map = PixelMap {
            data: [(u0, v0), (u1, v1)],
            pixels: [
                chart.backend_coord(&(u0, v0)),
                chart.backend_coord(&(u1, v1)),
            ],
        };
        root.present().map_err(draw_err)?;
    }
    Ok((buf, map))
}

/// The chart's margin and label areas, px (the plotting area is what remains).
const CHART_MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 64;

/// Shrinks `area` (centred) so that the plotting area ChartBuilder leaves inside it has the
/// aspect of the data, `width` × `height` in one unit: equal scale on both axes.
fn equal_aspect<'a>(
    area: DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>,
    width: f64,
    height: f64,
) -> DrawingArea<BitMapBackend<'a>, plotters::coord::Shift> {
    let (aw, ah) = area.dim_in_pixel();
    let pw = aw.saturating_sub(2 * CHART_MARGIN + Y_LABEL_AREA) as f64;
    let ph = ah.saturating_sub(2 * CHART_MARGIN + X_LABEL_AREA) as f64;
    if !(width > 0.0 && height > 0.0 && pw > 0.0 && ph > 0.0) {
        return area;
    }
    let scale = (pw / width).min(ph / height);
    let (extra_w, extra_h) = (pw - scale * width, ph - scale * height);
    let (l, r) = ((extra_w / 2.0).floor(), (extra_w / 2.0).ceil());
    let (t, b) = ((extra_h / 2.0).floor(), (extra_h / 2.0).ceil());
    area.margin(t as u32, b as u32, l as u32, r as u32)
}

/// The colour of cell `k`: grey outside the workspace or where undefined, else the legend's.
fn cell_color(raster: &Raster, legend: &Legend, k: usize) -> RGBColor {
    let v = raster.values[k];
    if !raster.shown[k] || v.is_nan() {
        return rgb(GREY);
    }
    match legend {
        Legend::Scale { scale, .. } => rgb(scale.color(v)),
        Legend::Categories => rgb(CATEGORY_COLOURS[(v as usize).min(2)]),
    }
}

/// A stroke colour that reads over `c`: dark grey on light colours, light grey on dark ones.
fn ink_on(c: RGBColor) -> RGBColor {
    let lum = 0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2);
    if lum > 110.0 {
        RGBColor(60, 60, 60)
    } else {
        RGBColor(225, 225, 225)
    }
}

/// The raster as rectangles: one per run of equal colour along a row (grey outside the
/// workspace, and the 8-bit colours of a smooth field, come in long runs): the same pixels as
/// one rectangle per cell, a fraction of the drawing calls.
fn cells(
    view: &SliceView,
    raster: &Raster,
    legend: &Legend,
    du: f64,
    dv: f64,
) -> Vec<Rectangle<(f64, f64)>> {
    let color_of = |k: usize| cell_color(raster, legend, k);
    let mut cells = Vec::new();
    for iv in 0..raster.nv {
        let v = view.v_range.0 + iv as f64 * dv;
        let (pa, pb) = (view.pv(v - dv / 2.0), view.pv(v + dv / 2.0));
        let mut iu = 0;
        while iu < raster.nu {
            let c = color_of(iv * raster.nu + iu);
            let start = iu;
            while iu + 1 < raster.nu && color_of(iv * raster.nu + iu + 1) == c {
                iu += 1;
            }
            let (ua, ub) = (
                view.u_range.0 + start as f64 * du - du / 2.0,
                view.u_range.0 + iu as f64 * du + du / 2.0,
            );
            cells.push(Rectangle::new([(ua, pa), (ub, pb)], c.filled()));
            iu += 1;
        }
    }
    cells
}

/// A chart with f64 axes drawn into an RGB buffer (slices and line plots).
pub(crate) type SliceChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The feasibility boundary, the task outlines, the labelled markers and their key;
/// `hatch_grid` (cell sizes and columns) places the hatched cells.
fn draw_overlays<'a>(
    chart: &mut SliceChart<'a, 'a>,
    view: &SliceView,
    hatch_grid: (f64, f64, usize),
    cell_colors: &[RGBColor],
) -> Result<()> {
    let pv = |p: &(f64, f64)| (p.0, view.pv(p.1));
    if !view.boundary.is_empty() {
        chart
            .draw_series(
                view.boundary
                    .iter()
                    .map(|s| PathElement::new(vec![pv(&s[0]), pv(&s[1])], BLACK.stroke_width(2))),
            )
            .map_err(draw_err)?
            .label(view.boundary_label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    }
    if !view.outlines.is_empty() {
        let magenta = RGBColor(200, 0, 160);
        chart
            .draw_series(view.outlines.iter().map(|o| {
                PathElement::new(
                    o.iter().map(pv).collect::<Vec<_>>(),
                    magenta.stroke_width(2),
                )
            }))
            .map_err(draw_err)?
            .label(view.outlines_label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], magenta.stroke_width(2))
            });
    }
    if !view.markers.is_empty() {
        let red = RGBColor(220, 0, 0);
        chart
            .draw_series(
                view.markers
                    .iter()
                    .map(|(p, _)| TriangleMarker::new(pv(p), 7, red.filled())),
            )
            .map_err(draw_err)?
            .label(view.markers_label.as_str())
            .legend(move |(x, y)| TriangleMarker::new((x + 9, y), 6, red.filled()));
        chart
            .draw_series(view.markers.iter().map(|(p, name)| {
                Text::new(
                    name.clone(),
                    (pv(p).0, pv(p).1),
                    ("sans-serif", 14).into_font(),
                )
            }))
            .map_err(draw_err)?;
    }
    let x = &view.extras;
    if let Some((cells, label)) = &x.hatched {
        let (du, dv, nu) = hatch_grid;
        let u0 = view.u_range.0;
        let strokes: Vec<PathElement<(f64, f64)>> = cells
            .iter()
            .enumerate()
            .filter(|(_, &h)| h)
            .map(|(k, _)| {
                let (iu, iv) = ((k % nu) as f64, (k / nu) as f64);
                let (u, v) = (u0 + iu * du, view.v_range.0 + iv * dv);
                PathElement::new(
                    vec![
                        (u - du / 2.0, view.pv(v - dv / 2.0)),
                        (u + du / 2.0, view.pv(v + dv / 2.0)),
                    ],
                    ink_on(cell_colors[k]).stroke_width(1),
                )
            })
            .collect();
        chart
            .draw_series(strokes)
            .map_err(draw_err)?
            .label(label.as_str())
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y + 6), (x + 12, y - 6)],
                    RGBColor(60, 60, 60).stroke_width(1),
                )
            });
    }
    for line in &x.lines {
        let c = rgb(line.color);
        let w = line.width;
        chart
            .draw_series(
                line.paths.iter().map(|p| {
                    PathElement::new(p.iter().map(pv).collect::<Vec<_>>(), c.stroke_width(w))
                }),
            )
            .map_err(draw_err)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w)));
    }
    if !x.points.is_empty() {
        let blue = RGBColor(0, 70, 200);
        chart
            .draw_series(
                x.points
                    .iter()
                    .map(|(p, _)| Circle::new(pv(p), 6, blue.filled())),
            )
            .map_err(draw_err)?
            .label(x.points_label.as_str())
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, blue.filled()));
        chart
            .draw_series(
                x.points.iter().map(|(p, name)| {
                    Text::new(name.clone(), pv(p), ("sans-serif", 14).into_font())
                }),
            )
            .map_err(draw_err)?;
    }
    if let Some(label) = &x.grey_label {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(draw_err)?
            .label(label.as_str())
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], rgb(GREY).filled()));
    }
    if let Some(note) = &x.note {
        // A legend entry of its own: on the legend's white ground it reads over any colour.
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(draw_err)?
            .label(note.as_str())
            .legend(|(x, y)| Text::new("!", (x + 6, y - 7), ("sans-serif", 14).into_font()));
    }
    let any_extra = !x.lines.is_empty()
        || !x.points.is_empty()
        || x.grey_label.is_some()
        || x.hatched.is_some()
        || x.note.is_some();
    if any_extra
        || !(view.boundary.is_empty() && view.outlines.is_empty() && view.markers.is_empty())
    {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The colour bar (with ticks and units) or the category key, in the side panel.
/// An axis range plotters can draw: finite, increasing, and wider than rounding at its
/// magnitude. (A degenerate range — equal ends, an end at ±inf or NaN, or a width below the
/// spacing of f64 at that magnitude — makes plotters' tick search loop forever: `--dirs 1`,
/// `--ls 0.02` and one-row sweeps produced such colour bars.)
pub(crate) fn axis_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo),
        (false, true) => (hi, hi),
        (false, false) => (0.0, 1.0),
    };
    let (lo, hi) = (lo.clamp(-1e300, 1e300), hi.clamp(-1e300, 1e300));
    let width = (lo.abs().max(hi.abs()) * 1e-6).max(1e-9);
    if hi - lo >= width {
        (lo, hi)
    } else {
        let mid = 0.5 * lo + 0.5 * hi;
        (mid - width, mid + width)
    }
}

fn draw_legend(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    legend: &Legend,
) -> Result<()> {
    match legend {
        Legend::Scale { scale, label } => {
            let (lo, hi) = scale.range();
            let (lo, hi) = axis_range(lo, hi);
            let mut bar = ChartBuilder::on(area)
                .margin_top(60)
                .margin_bottom(60)
                .margin_right(12)
                .y_label_area_size(70)
                .caption(label, ("sans-serif", 13))
                .build_cartesian_2d(0.0..1.0, lo..hi)
                .map_err(draw_err)?;
            bar.configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_labels(8)
                .y_label_formatter(&|v| {
                    format!("{v:.4}")
                        .trim_end_matches('0')
                        .trim_end_matches('.')
                        .to_string()
                })
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(draw_err)?;
            let steps = 200;
            bar.draw_series((0..steps).map(|i| {
                let a = lo + (hi - lo) * i as f64 / steps as f64;
                let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    rgb(scale.color(0.5 * (a + b))).filled(),
                )
            }))
            .map_err(draw_err)?;
        }
        Legend::Categories => {
            for (i, (name, c)) in CATEGORY_NAMES.iter().zip(CATEGORY_COLOURS).enumerate() {
                let y = 120 + 40 * i as i32;
                area.draw(&Rectangle::new([(10, y), (34, y + 24)], rgb(c).filled()))
                    .map_err(draw_err)?;
                area.draw(&Rectangle::new([(10, y), (34, y + 24)], BLACK))
                    .map_err(draw_err)?;
                area.draw(&Text::new(
                    name.to_string(),
                    (40, y + 4),
                    ("sans-serif", 13).into_font(),
                ))
                .map_err(draw_err)?;
            }
        }
    }
    Ok(())
}

/// Writes an RGB buffer as PNG.
pub fn save_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<()> {
    image::save_buffer(path, rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| Error::render(format!("{}: cannot write PNG: {e}", path.display())))
}

/// A contact sheet: thumbnails of `images` (each `size`), `cols` per row, with captions.
pub fn contact_sheet(
    images: &[(String, &[u8])],
    size: (u32, u32),
    cols: usize,
    title: &str,
) -> Result<(Vec<u8>, (u32, u32))> {
    ensure_font();
    let scale = 3u32;
    let (tw, th) = (size.0 / scale, size.1 / scale);
    let rows = images.len().div_ceil(cols.max(1)) as u32;
    let (w, h) = (tw * cols as u32 + 20, (th + 24) * rows + 60);
    // Thumbnails in parallel (box filter over scale × scale source pixels), then copied in.
    use rayon::prelude::*;
    let thumbs: Vec<Vec<u8>> = images
        .par_iter()
        .map(|(_, img)| {
            let mut t = vec![0u8; (tw * th * 3) as usize];
            for y in 0..th {
                for x in 0..tw {
                    let mut acc = [0u32; 3];
                    for sy in 0..scale {
                        let row = (((y * scale + sy) * size.0 + x * scale) * 3) as usize;
                        for px in img[row..row + 3 * scale as usize].chunks_exact(3) {
                            for c in 0..3 {
                                acc[c] += px[c] as u32;
                            }
                        }
                    }
                    let d = ((y * tw + x) * 3) as usize;
                    for c in 0..3 {
                        t[d + c] = (acc[c] / (scale * scale)) as u8;
                    }
                }
            }
            t
        })
        .collect();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    for (n, t) in thumbs.iter().enumerate() {
        let (cx, cy) = (
            (n % cols) as u32 * tw + 10,
            (n / cols) as u32 * (th + 24) + 60,
        );
        for y in 0..th {
            let d = (((cy + y) * w + cx) * 3) as usize;
            let s = (y * tw * 3) as usize;
            buf[d..d + (tw * 3) as usize].copy_from_slice(&t[s..s + (tw * 3) as usize]);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.draw(&Text::new(
            title.to_string(),
            (10, 15),
            ("sans-serif", 22).into_font(),
        ))
        .map_err(draw_err)?;
        for (n, (name, _)) in images.iter().enumerate() {
            let (cx, cy) = (
                (n % cols) as u32 * tw + 10,
                (n / cols) as u32 * (th + 24) + 60 + th + 4,
            );
            root.draw(&Text::new(
                name.clone(),
                (cx as i32, cy as i32),
                ("sans-serif", 13).into_font(),
            ))
            .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok((buf, (w, h)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_no_negative_zero_and_enough_decimals() {
        assert_eq!(tick(-1e-17, 1), "0.0");
        assert_eq!(tick(-0.0, 2), "0.00");
        assert_eq!(tick(-0.25, 2), "-0.25");
        assert_eq!(tick_decimals(1.4), 1);
        assert_eq!(tick_decimals(5800.0), 0);
        assert_eq!(tick_decimals(0.04), 3);
    }

    #[test]
    fn a_slice_renders_to_the_stated_size_with_its_colours() {
        let n = 20;
        let view = SliceView {
            title: "test".into(),
            u_label: "x (m)".into(),
            v_label: "z (m)".into(),
            u_range: (-1.0, 1.0),
            v_range: (0.0, 1.0),
            v_down: true,
            boundary: vec![[(0.0, 0.2), (0.5, 0.7)]],
            outlines: vec![vec![
                (-0.5, 0.2),
                (0.5, 0.2),
                (0.5, 0.8),
                (-0.5, 0.8),
                (-0.5, 0.2),
            ]],
            markers: vec![((0.3, 0.0), " C1".into())],
            boundary_label: "b".into(),
            markers_label: "m".into(),
            outlines_label: "o".into(),
            equal_aspect: true,
            extras: Default::default(),
        };
        let raster = Raster {
            nu: n,
            nv: n,
            values: (0..n * n).map(|k| k as f64).collect(),
            shown: (0..n * n).map(|k| k % 3 != 0).collect(),
        };
        let legend = Legend::Scale {
            scale: ColorScale::Sequential {
                min: 0.0,
                max: (n * n) as f64,
            },
            label: "v (N)".into(),
        };
        let rgb = render_slice(&view, &raster, &legend).unwrap();
        assert_eq!(rgb.len(), (SLICE_SIZE.0 * SLICE_SIZE.1 * 3) as usize);
        let has = |c: [u8; 3]| rgb.chunks(3).any(|p| p == c);
        assert!(has(GREY), "hidden cells are grey");
        let scale = ColorScale::Sequential {
            min: 0.0,
            max: (n * n) as f64,
        };
        assert!(
            has(scale.color(200.0)) && has(scale.color(301.0)),
            "shown cells carry their colour"
        );
    }
}
