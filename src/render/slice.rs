//! Drawing a slice plot ([`render_slice`]): the heat map or categories on equal axes, the
//! boundary, outlines, markers and hatching, the key below the plot and the colour bar.

use super::*;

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
        if let Some(cells) = cell_pixels(&chart, view, raster, legend, (du, dv), (w, h)) {
            root.draw(&cells).map_err(draw_err)?;
        }
        draw_overlays(&mut chart, view)?;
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

/// The raster's cells and the hatching over them as one bitmap over the cells' pixels, for
/// one blit under the overlays: per row of cells, each run of equal colour filled as plotters
/// fills a rectangle with corners at the run's cell edges (the pixels from the lesser corner
/// up to, not including, the greater), then each hatched cell struck through from its lower
/// left corner to its upper right ([`stroke`], in [`ink_on`] its colour). Drawn as plotters
/// elements, the strokes cost ~4000 instructions each (a blended `draw_pixel` per pixel).
/// `None` where no cell covers a pixel of the `size` image.
fn cell_pixels(
    chart: &SliceChart,
    view: &SliceView,
    raster: &Raster,
    legend: &Legend,
    (du, dv): (f64, f64),
    size: (u32, u32),
) -> Option<BitMapElement<'static, (i32, i32)>> {
    let (nu, nv) = (raster.nu, raster.nv);
    let u = |iu: usize| view.u_range.0 + iu as f64 * du;
    let v = |iv: usize| view.v_range.0 + iv as f64 * dv;
    let x = |u: f64| chart.backend_coord(&(u, 0.0)).0;
    let y = |v: f64| chart.backend_coord(&(0.0, view.pv(v))).1;
    // Each cell's column edges (left, right) and row edges (bottom, top) in pixels.
    let cols: Vec<(i32, i32)> = (0..nu)
        .map(|iu| (x(u(iu) - du / 2.0), x(u(iu) + du / 2.0)))
        .collect();
    let rows: Vec<(i32, i32)> = (0..nv)
        .map(|iv| (y(v(iv) - dv / 2.0), y(v(iv) + dv / 2.0)))
        .collect();
    let span = |e: &[(i32, i32)], limit: u32| {
        let lo = e.iter().map(|p| p.0.min(p.1)).min()?.max(0);
        let hi = e.iter().map(|p| p.0.max(p.1)).max()?.min(limit as i32);
        (lo < hi).then_some((lo, hi))
    };
    let ((x0, x1), (y0, y1)) = (span(&cols, size.0)?, span(&rows, size.1)?);
    let mut px = Pixels {
        origin: (x0, y0),
        size: ((x1 - x0) as usize, (y1 - y0) as usize),
        rgb: vec![255; (x1 - x0) as usize * (y1 - y0) as usize * 3],
    };
    let colors: Vec<RGBColor> = (0..raster.values.len())
        .map(|k| cell_color(raster, legend, k))
        .collect();
    for (iv, &(ya, yb)) in rows.iter().enumerate() {
        let color = |iu: usize| colors[iv * nu + iu];
        let mut iu = 0;
        while iu < nu {
            let start = iu;
            while iu + 1 < nu && color(iu + 1) == color(start) {
                iu += 1;
            }
            let (xa, xb) = (cols[start].0, cols[iu].1);
            px.fill(
                (xa.min(xb), ya.min(yb)),
                (xa.max(xb), ya.max(yb)),
                color(start),
            );
            iu += 1;
        }
    }
    if let Some((hatched, _)) = &view.extras.hatched {
        for (k, _) in hatched.iter().enumerate().filter(|(_, &h)| h) {
            let ((xa, xb), (ya, yb)) = (cols[k % nu], rows[k / nu]);
            stroke(&mut px, (xa, ya), (xb, yb), ink_on(colors[k]));
        }
    }
    BitMapElement::with_owned_buffer(
        (x0, y0),
        (x1 as u32 - x0 as u32, y1 as u32 - y0 as u32),
        px.rgb,
    )
}

/// An RGB bitmap placed at `origin` of a larger image (pixel coordinates of that image).
struct Pixels {
    origin: (i32, i32),
    size: (usize, usize),
    rgb: Vec<u8>,
}

impl Pixels {
    /// The pixels from `a` up to, not including, `b` in colour `c` (clipped to the bitmap).
    fn fill(&mut self, a: (i32, i32), b: (i32, i32), c: RGBColor) {
        let clip = |p: i32, o: i32, n: usize| (p - o).clamp(0, n as i32) as usize;
        let (xa, xb) = (
            clip(a.0, self.origin.0, self.size.0),
            clip(b.0, self.origin.0, self.size.0),
        );
        let (ya, yb) = (
            clip(a.1, self.origin.1, self.size.1),
            clip(b.1, self.origin.1, self.size.1),
        );
        if xa >= xb {
            return;
        }
        let line: Vec<u8> = [c.0, c.1, c.2].repeat(xb - xa);
        for row in ya..yb {
            let at = (row * self.size.0 + xa) * 3;
            self.rgb[at..at + line.len()].copy_from_slice(&line);
        }
    }

    /// Pixel `p` blended towards `c` by `a`/256 (`a` ≤ 256); nothing outside the bitmap.
    fn blend(&mut self, p: (i32, i32), c: RGBColor, a: u32) {
        let (x, y) = (p.0 - self.origin.0, p.1 - self.origin.1);
        if x < 0 || y < 0 || x as usize >= self.size.0 || y as usize >= self.size.1 {
            return;
        }
        let i = (y as usize * self.size.0 + x as usize) * 3;
        for (old, new) in self.rgb[i..i + 3].iter_mut().zip([c.0, c.1, c.2]) {
            *old = ((u32::from(*old) * (256 - a) + u32::from(new) * a + 128) >> 8) as u8;
        }
    }
}

/// A one-pixel antialiased line from pixel `from` to pixel `to` in colour `c`: a pixel a step
/// along the longer axis, the line's exact place across it (a fraction of a pixel, in
/// integers) sharing the ink between the two pixels it falls between (Wu's line).
fn stroke(px: &mut Pixels, from: (i32, i32), to: (i32, i32), c: RGBColor) {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let n = dx.abs().max(dy.abs());
    let steep = dy.abs() > dx.abs();
    let (major, minor, d_major, d_minor) = if steep {
        (from.1, from.0, dy.signum(), dx)
    } else {
        (from.0, from.1, dx.signum(), dy)
    };
    for i in 0..=n {
        // The minor coordinate at step i: minor + i d_minor / n, whole pixels and a remainder.
        let (q, r) = if n == 0 {
            (0, 0)
        } else {
            ((i * d_minor).div_euclid(n), (i * d_minor).rem_euclid(n))
        };
        let at = |m: i32| {
            let a = major + i * d_major;
            if steep {
                (m, a)
            } else {
                (a, m)
            }
        };
        let share = if n == 0 {
            0
        } else {
            (r as u32 * 256) / n as u32
        };
        px.blend(at(minor + q), c, 256 - share);
        if share > 0 {
            px.blend(at(minor + q + 1), c, share);
        }
    }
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

/// The boundary, the task outlines, the markers, the extra lines and points over the cells
/// (their key is drawn apart, by [`draw_keys`]; the hatching is the cells', [`cell_pixels`]).
fn draw_overlays<'a>(chart: &mut SliceChart<'a, 'a>, view: &SliceView) -> Result<()> {
    let pv = |p: &(f64, f64)| (p.0, view.pv(p.1));
    let x = &view.extras;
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

#[cfg(test)]
mod tests {
    use super::{stroke, Pixels, RGBColor};

    fn white(origin: (i32, i32), size: (usize, usize)) -> Pixels {
        Pixels {
            origin,
            size,
            rgb: vec![255; size.0 * size.1 * 3],
        }
    }

    /// Darkness (255 − red) of each pixel, row by row, in the bitmap's own coordinates.
    fn ink(px: &Pixels) -> Vec<Vec<i32>> {
        (0..px.size.1)
            .map(|y| {
                (0..px.size.0)
                    .map(|x| 255 - i32::from(px.rgb[(y * px.size.0 + x) * 3]))
                    .collect()
            })
            .collect()
    }

    /// A fill covers the pixels from the lesser corner up to, not including, the greater,
    /// clipped to the bitmap (placed off the image's origin).
    #[test]
    fn a_fill_is_half_open_and_clipped() {
        let mut px = white((10, 20), (6, 4));
        px.fill((12, 21), (14, 23), RGBColor(0, 0, 0));
        px.fill((5, 23), (11, 99), RGBColor(0, 0, 0));
        let got = ink(&px);
        for (y, row) in got.iter().enumerate() {
            for (x, &d) in row.iter().enumerate() {
                let inside = (2..4).contains(&x) && (1..3).contains(&y) || x == 0 && y == 3;
                assert_eq!(d, if inside { 255 } else { 0 }, "({x}, {y})");
            }
        }
    }

    /// Wu's line: a pixel a step along the longer axis, the ink of each step (all but the
    /// rounding) shared by the two pixels about the exact line, nearer pixel darker; both
    /// ends drawn, nothing beyond them; parts outside the bitmap dropped.
    #[test]
    fn a_stroke_shares_each_steps_ink_between_the_pixels_about_the_line() {
        for (from, to) in [
            ((0, 0), (10, 4)),
            ((1, 9), (5, 0)),
            ((0, 3), (9, 3)),
            ((2, 2), (2, 2)),
        ] {
            let mut px = white((0, 0), (12, 12));
            stroke(&mut px, from, to, RGBColor(0, 0, 0));
            let got = ink(&px);
            let (dx, dy) = (to.0 - from.0, to.1 - from.1);
            let steep = dy.abs() > dx.abs();
            let n = dx.abs().max(dy.abs());
            for i in 0..=n {
                let t = if n == 0 {
                    0.0
                } else {
                    f64::from(i) / f64::from(n)
                };
                let (x, y) = (
                    f64::from(from.0) + t * f64::from(dx),
                    f64::from(from.1) + t * f64::from(dy),
                );
                // The step's pixels across the line, and the exact place across it.
                let (across, exact): (Vec<i32>, f64) = if steep {
                    (got[y as usize].clone(), x)
                } else {
                    ((0..12).map(|r| got[r][x as usize]).collect(), y)
                };
                let total: i32 = across.iter().sum();
                assert!(
                    (total - 255).abs() <= 1,
                    "{from:?}->{to:?} step {i}: {across:?}"
                );
                let darkest = (0..12).max_by_key(|&j| across[j]).unwrap();
                assert!(
                    (darkest as f64 - exact).abs() <= 0.5,
                    "{from:?}->{to:?} step {i}"
                );
            }
            let (x0, x1) = (from.0.min(to.0), from.0.max(to.0));
            let (y0, y1) = (from.1.min(to.1), from.1.max(to.1));
            for (y, row) in got.iter().enumerate() {
                for (x, &d) in row.iter().enumerate() {
                    let (x, y) = (x as i32, y as i32);
                    let near = (x0 - 1..=x1 + 1).contains(&x) && (y0 - 1..=y1 + 1).contains(&y);
                    assert!(near || d == 0, "{from:?}->{to:?}: ink at ({x}, {y})");
                }
            }
        }
        let mut px = white((5, 5), (4, 4));
        stroke(&mut px, (0, 0), (20, 20), RGBColor(0, 0, 0));
        let got = ink(&px);
        assert!((0..4).all(|i| got[i][i] == 255), "{got:?}");
    }
}
