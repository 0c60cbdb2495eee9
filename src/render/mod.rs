//! Offscreen PNG rendering (no display, no window, no fontconfig): slice heat maps with axes,
//! ticks, titles, colour bars with units, the feasibility boundary, the task cylinder's
//! outline and the winch points; categorical maps; contact sheets; line plots.
//! Text uses DejaVu Sans embedded in the binary.

pub mod colormap;
pub mod contour;
pub mod lines;
pub mod view3d;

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

/// A trajectory drawn by its own per-sample feasibility over a slice (`track` in the slice's
/// coordinates, `ok[i]`: sample i within every limit): the stretches within the limits and
/// those where a limit is violated in two colours, and its start and end marked.
pub fn path_overlays(track: &[(f64, f64)], ok: &[bool], background: String) -> Overlays {
    let mut good: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut bad: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, w) in track.windows(2).enumerate() {
        // A segment is a violation when either end is.
        let list = if ok[i] && ok[i + 1] {
            &mut good
        } else {
            &mut bad
        };
        match list.last_mut() {
            Some(p) if p.last() == Some(&w[0]) => p.push(w[1]),
            _ => list.push(vec![w[0], w[1]]),
        }
    }
    let lines = [
        (good, "path: within every limit", [20, 20, 120], 3),
        (
            bad,
            "path: a limit violated (traj.csv margins)",
            [230, 0, 0],
            4,
        ),
    ]
    .into_iter()
    .filter(|(p, ..)| !p.is_empty())
    .map(|(paths, label, color, width)| Polyline {
        label: label.into(),
        color,
        width,
        paths,
    })
    .collect();
    let ends = match (track.first(), track.last()) {
        (Some(&a), Some(&b)) => vec![(a, " start".to_string()), (b, " end".to_string())],
        _ => Vec::new(),
    };
    Overlays {
        lines,
        points: ends,
        points_label: format!("path start and end | background: {background}"),
        ..Default::default()
    }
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
        // Room for markers on or near the frame (winch points at z = 0): 3 % beyond them.
        let marks = view
            .markers
            .iter()
            .chain(&view.extras.points)
            .map(|(p, _)| (p.0, view.pv(p.1)));
        let (mut u0, mut u1, mut v0, mut v1) = (u0, u1, v0, v1);
        let (pu, pvv) = (0.03 * (u1 - u0), 0.03 * (v1 - v0));
        for (u, v) in marks {
            if u - pu < u0 && u >= u0 - pu {
                u0 = u - pu;
            }
            if u + pu > u1 && u <= u1 + pu {
                u1 = u + pu;
            }
            if v - pvv < v0 && v >= v0 - pvv {
                v0 = v - pvv;
            }
            if v + pvv > v1 && v <= v1 + pvv {
                v1 = v + pvv;
            }
        }
        let (mw, _) = main.dim_in_pixel();
        let title = wrap_title(&main, &view.title, mw);
        let key = keys(view, raster, legend);
        let (cols, rows) = key_layout(&main, &key, mw);
        let title_h = TITLE_ROW * title.len() as u32 + 6;
        let key_h = if key.is_empty() {
            0
        } else {
            KEY_ROW * rows + 8
        };
        for (i, line) in title.iter().enumerate() {
            let font: TextStyle = ("sans-serif", TITLE_FONT).into();
            let tw = main.estimate_text_size(line, &font).map_or(0, |s| s.0);
            main.draw(&Text::new(
                line.clone(),
                (
                    (mw.saturating_sub(tw) / 2) as i32,
                    4 + (i as u32 * TITLE_ROW) as i32,
                ),
                font,
            ))
            .map_err(draw_err)?;
        }
        let (_, mh) = main.dim_in_pixel();
        let (plot_area, key_area) = main.split_vertically(mh - key_h);
        let plot_area = plot_area.margin(title_h, 0, 0, 0);
        draw_keys(&key_area, &key, cols)?;
        let main = plot_area;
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
        // Every cell's colour, once: for the cells and for the hatching's ink over them.
        let colors: Vec<RGBColor> = (0..raster.values.len())
            .map(|k| cell_color(raster, legend, k))
            .collect();
        chart
            .draw_series(cells(view, raster, &colors, du, dv))
            .map_err(draw_err)?;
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
    colors: &[RGBColor],
    du: f64,
    dv: f64,
) -> Vec<Rectangle<(f64, f64)>> {
    let color_of = |k: usize| colors[k];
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

/// How one entry of a plot's key is drawn.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Glyph {
    Line(RGBColor, u32),
    Triangle(RGBColor),
    Circle(RGBColor),
    Square(RGBColor),
    Hatch,
    Note,
}

/// The key of a slice plot, drawn in a strip below the plot, never over the data: one entry
/// per kind of line or marker shown, grey cells, hatching, and a note.
fn keys(view: &SliceView, raster: &Raster, legend: &Legend) -> Vec<(Glyph, String)> {
    let mut k = Vec::new();
    if !view.boundary.is_empty() {
        k.push((Glyph::Line(BLACK, 2), view.boundary_label.clone()));
    }
    if !view.outlines.is_empty() {
        k.push((Glyph::Line(MAGENTA, 2), view.outlines_label.clone()));
    }
    if !view.markers.is_empty() {
        k.push((Glyph::Triangle(MARKER_RED), view.markers_label.clone()));
    }
    let x = &view.extras;
    if let Some((cells, label)) = &x.hatched {
        if cells.iter().any(|&h| h) {
            k.push((Glyph::Hatch, label.clone()));
        }
    }
    for line in x.lines.iter().filter(|l| !l.paths.is_empty()) {
        k.push((Glyph::Line(rgb(line.color), line.width), line.label.clone()));
    }
    if !x.points.is_empty() {
        k.push((Glyph::Circle(POINT_BLUE), x.points_label.clone()));
    }
    let grey = (0..raster.values.len()).any(|i| !raster.shown[i] || raster.values[i].is_nan());
    if grey && matches!(legend, Legend::Scale { .. }) {
        let label = x.grey_label.clone().unwrap_or_else(|| "no value".into());
        k.push((Glyph::Square(rgb(GREY)), label));
    }
    if let Some(note) = &x.note {
        k.push((Glyph::Note, note.clone()));
    }
    k
}

const MAGENTA: RGBColor = RGBColor(200, 0, 160);
const MARKER_RED: RGBColor = RGBColor(220, 0, 0);
const POINT_BLUE: RGBColor = RGBColor(0, 70, 200);
/// Height of one line of the key and of the title, px.
const KEY_ROW: u32 = 20;
const TITLE_ROW: u32 = 19;
const KEY_FONT: u32 = 13;
const TITLE_FONT: u32 = 15;

/// Columns and rows of the key in an area `width` px wide: two columns where every entry fits
/// half the width.
pub(crate) fn key_layout(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    keys: &[(Glyph, String)],
    width: u32,
) -> (u32, u32) {
    let font: TextStyle = ("sans-serif", KEY_FONT).into();
    let widest = keys
        .iter()
        .map(|(_, l)| area.estimate_text_size(l, &font).map_or(0, |s| s.0))
        .max()
        .unwrap_or(0);
    let cols = if keys.len() > 1 && widest + 40 <= width / 2 {
        2
    } else {
        1
    };
    let rows = (keys.len() as u32).div_ceil(cols);
    (cols, rows)
}

pub(crate) fn draw_keys(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    keys: &[(Glyph, String)],
    cols: u32,
) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let col_w = (w / cols) as i32;
    for (i, (glyph, label)) in keys.iter().enumerate() {
        let (c, r) = (i as i32 % cols as i32, i as i32 / cols as i32);
        let (x, y) = (8 + c * col_w, 4 + r * KEY_ROW as i32 + KEY_ROW as i32 / 2);
        let e = |r: std::result::Result<(), _>| r.map_err(draw_err);
        match *glyph {
            Glyph::Line(col, width) => e(area.draw(&PathElement::new(
                vec![(x, y), (x + 20, y)],
                col.stroke_width(width),
            )))?,
            Glyph::Triangle(col) => {
                e(area.draw(&TriangleMarker::new((x + 10, y), 6, col.filled())))?
            }
            Glyph::Circle(col) => e(area.draw(&Circle::new((x + 10, y), 5, col.filled())))?,
            Glyph::Square(col) => {
                e(area.draw(&Rectangle::new(
                    [(x + 2, y - 6), (x + 18, y + 6)],
                    col.filled(),
                )))?;
                e(area.draw(&Rectangle::new([(x + 2, y - 6), (x + 18, y + 6)], BLACK)))?
            }
            Glyph::Hatch => {
                e(area.draw(&Rectangle::new([(x + 2, y - 6), (x + 18, y + 6)], BLACK)))?;
                for d in [-6, 0, 6] {
                    e(area.draw(&PathElement::new(
                        vec![
                            (x + 2 + d.max(0), y + 6 - (-d).max(0)),
                            (x + 18 + d.min(0), y - 6 + d.max(0)),
                        ],
                        RGBColor(60, 60, 60).stroke_width(1),
                    )))?;
                }
            }
            Glyph::Note => e(area.draw(&Text::new(
                "!",
                (x + 7, y - 8),
                ("sans-serif", 16).into_font(),
            )))?,
        }
        e(area.draw(&Text::new(
            label.clone(),
            (x + 28, y - 7),
            ("sans-serif", KEY_FONT).into_font(),
        )))?;
    }
    Ok(())
}

/// `title` as lines that fit `width` px: broken at its " | " separators, and at spaces where
/// one part alone is too wide, so no word is ever cut off at the image's edge.
fn wrap_title(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    title: &str,
    width: u32,
) -> Vec<String> {
    let font: TextStyle = ("sans-serif", TITLE_FONT).into();
    let fits = |t: &str| {
        area.estimate_text_size(t, &font)
            .map_or(true, |s| s.0 + 16 <= width)
    };
    let mut lines: Vec<String> = Vec::new();
    let push = |piece: &str, sep: &str, lines: &mut Vec<String>| match lines.last_mut() {
        Some(l) if fits(&format!("{l}{sep}{piece}")) => {
            l.push_str(sep);
            l.push_str(piece);
        }
        _ => lines.push(piece.to_string()),
    };
    for part in title.split(" | ") {
        if fits(part) {
            push(part, " | ", &mut lines);
            continue;
        }
        lines.push(String::new());
        for word in part.split(' ') {
            if lines.last().is_some_and(|l| l.is_empty()) {
                *lines.last_mut().expect("a line") = word.to_string();
            } else {
                push(word, " ", &mut lines);
            }
        }
    }
    lines
}

/// The boundary, the task outlines, the markers, the hatched cells, the extra lines and
/// points (their key is drawn apart, by [`draw_keys`]); `hatch_grid` (cell sizes and columns)
/// places the hatched cells.
fn draw_overlays<'a>(
    chart: &mut SliceChart<'a, 'a>,
    view: &SliceView,
    hatch_grid: (f64, f64, usize),
    cell_colors: &[RGBColor],
) -> Result<()> {
    let pv = |p: &(f64, f64)| (p.0, view.pv(p.1));
    let x = &view.extras;
    if let Some((cells, _)) = &x.hatched {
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
        chart.draw_series(strokes).map_err(draw_err)?;
    }
    chart
        .draw_series(
            view.boundary
                .iter()
                .map(|s| PathElement::new(vec![pv(&s[0]), pv(&s[1])], BLACK.stroke_width(2))),
        )
        .map_err(draw_err)?;
    chart
        .draw_series(view.outlines.iter().map(|o| {
            PathElement::new(
                o.iter().map(pv).collect::<Vec<_>>(),
                MAGENTA.stroke_width(2),
            )
        }))
        .map_err(draw_err)?;
    for line in &x.lines {
        let c = rgb(line.color);
        chart
            .draw_series(line.paths.iter().map(|p| {
                PathElement::new(
                    p.iter().map(pv).collect::<Vec<_>>(),
                    c.stroke_width(line.width),
                )
            }))
            .map_err(draw_err)?;
    }
    chart
        .draw_series(
            view.markers
                .iter()
                .map(|(p, _)| TriangleMarker::new(pv(p), 7, MARKER_RED.filled())),
        )
        .map_err(draw_err)?;
    chart
        .draw_series(
            x.points
                .iter()
                .map(|(p, _)| Circle::new(pv(p), 6, POINT_BLUE.filled())),
        )
        .map_err(draw_err)?;
    chart
        .draw_series(
            merged_labels(view)
                .into_iter()
                .map(|(p, name)| Text::new(name, pv(&p), ("sans-serif", 14).into_font())),
        )
        .map_err(draw_err)?;
    Ok(())
}

/// The markers' labels, those at one place joined into one ("A2, A3") so none overprints
/// another.
fn merged_labels(view: &SliceView) -> Vec<((f64, f64), String)> {
    let (su, sv) = (
        (view.u_range.1 - view.u_range.0).abs().max(1e-300),
        (view.v_range.1 - view.v_range.0).abs().max(1e-300),
    );
    let mut out: Vec<((f64, f64), Vec<String>)> = Vec::new();
    for (p, name) in view.markers.iter().chain(&view.extras.points) {
        let name = name.trim();
        if name.is_empty() {
            continue;
        }
        let near = |q: &(f64, f64)| (q.0 - p.0).abs() < 1e-3 * su && (q.1 - p.1).abs() < 1e-3 * sv;
        match out.iter_mut().find(|(q, _)| near(q)) {
            Some((_, names)) => names.push(name.to_string()),
            None => out.push((*p, vec![name.to_string()])),
        }
    }
    out.into_iter()
        .map(|(p, n)| (p, format!(" {}", n.join(", "))))
        .collect()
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
            // The required level: a line across the bar, or an arrow at the end it lies beyond.
            if let Some((level, name)) = scale.mark() {
                let text = format!("{name} {}", crate::io::readable(level));
                let font = ("sans-serif", 12).into_font();
                if level >= lo && level <= hi {
                    bar.draw_series(std::iter::once(PathElement::new(
                        vec![(-0.1, level), (1.1, level)],
                        RED.stroke_width(3),
                    )))
                    .map_err(draw_err)?;
                    let above = level + 0.035 * (hi - lo);
                    bar.draw_series(std::iter::once(Text::new(text, (0.05, above), font)))
                        .map_err(draw_err)?;
                } else {
                    let (at, arrow) = if level > hi { (hi, "▲") } else { (lo, "▼") };
                    bar.draw_series(std::iter::once(Text::new(
                        format!("{arrow} {text} (beyond the bar)"),
                        (
                            0.02,
                            at - 0.04 * (hi - lo) * if level > hi { -1.0 } else { 1.0 },
                        ),
                        font,
                    )))
                    .map_err(draw_err)?;
                }
            }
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
