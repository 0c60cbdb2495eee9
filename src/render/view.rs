//! What a slice plot shows, as data: the raster of values ([`Raster`]), the plot's axes,
//! outlines, markers and overlays ([`SliceView`]), and what its colours mean ([`Legend`]).

use super::*;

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
    pub(crate) fn step(&self, r: &Raster) -> (f64, f64) {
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
    pub(crate) fn pv(&self, v: f64) -> f64 {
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
