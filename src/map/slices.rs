//! The map's slices: vertical planes through the axis and horizontal planes at the task
//! cylinder's faces, the initial height and more depths; each evaluated directly on its own
//! 2-D grid (no interpolation of the 3-D grid) and rendered as T_min, T_max, accel_max and
//! category images, plus a contact sheet and `slices.csv`.

use crate::backend::Backend;
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::io::push_num;
use crate::model::{Config, Design, Mechanism};
use crate::physics::{winch_points, Directions, PoseEval, Vec3};
use crate::render::colormap::ColorScale;
use crate::render::contour::boundary_segments;
use crate::render::{
    contact_sheet, render_slice, save_png, Legend, Overlays, Raster, SliceView, SLICE_SIZE,
};
use crate::workspace::grid::Cylinder;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// A slice plane.
#[derive(Clone, Debug, PartialEq)]
pub enum Plane {
    /// x–z plane at this y.
    Xz(f64),
    /// y–z plane at this x.
    Yz(f64),
    /// x–y plane at this depth z.
    Xy(f64),
}

#[derive(Clone, Debug)]
pub struct SliceSpec {
    /// File-name stem, e.g. `xz_y0` or `xy_z0.7000`.
    pub name: String,
    /// What the plane is, for titles (e.g. "task top face").
    pub what: String,
    pub plane: Plane,
    /// Ranges of the in-plane axes (u, v), m.
    pub u_range: (f64, f64),
    pub v_range: (f64, f64),
}

impl SliceSpec {
    fn point(&self, u: f64, v: f64) -> Vec3 {
        match self.plane {
            Plane::Xz(y) => Vec3::new(u, y, v),
            Plane::Yz(x) => Vec3::new(x, u, v),
            Plane::Xy(z) => Vec3::new(u, v, z),
        }
    }

    fn labels(&self) -> (&'static str, &'static str, bool) {
        match self.plane {
            Plane::Xz(_) => ("x (m)", "z (m, down)", true),
            Plane::Yz(_) => ("y (m)", "z (m, down)", true),
            Plane::Xy(_) => ("x (m)", "y (m)", false),
        }
    }

    fn plane_text(&self) -> String {
        match self.plane {
            Plane::Xz(y) => format!("x–z plane, y = {y:.3} m"),
            Plane::Yz(x) => format!("y–z plane, x = {x:.3} m"),
            Plane::Xy(z) => format!("x–y plane, z = {z:.4} m"),
        }
    }
}

/// The slices every map draws.
pub fn standard_slices(mech: &Mechanism, design: &Design, cyl: &Cylinder) -> Vec<SliceSpec> {
    let (lo, hi) = crate::workspace::grid::reachable_box(mech, design);
    let s = hi[0];
    let vz = (0.0, hi[2] * 1.02);
    let mut out = vec![
        SliceSpec {
            name: "xz_y0".into(),
            what: "through the axis".into(),
            plane: Plane::Xz(0.0),
            u_range: (-s, s),
            v_range: vz,
        },
        SliceSpec {
            name: "yz_x0".into(),
            what: "through the axis".into(),
            plane: Plane::Yz(0.0),
            u_range: (-s, s),
            v_range: vz,
        },
    ];
    let depths = [
        (lo[2] + 0.5 * (cyl.top - lo[2]), "above the task cylinder"),
        (cyl.top, "task cylinder top face (z = p_min)"),
        (0.5 * (cyl.top + cyl.bottom), "task cylinder mid-height"),
        (
            cyl.bottom,
            "task cylinder bottom face, z = p_min + H of eq. 11",
        ),
        (0.5 * (cyl.bottom + hi[2]), "below the task cylinder"),
        (hi[2] - 0.02 * (hi[2] - lo[2]), "near p_max"),
    ];
    for (z, what) in depths {
        out.push(SliceSpec {
            name: format!("xy_z{z:.4}"),
            what: what.into(),
            plane: Plane::Xy(z),
            u_range: (-s, s),
            v_range: (-s, s),
        });
    }
    out
}

pub fn directions_label(dirs: &Directions) -> Value {
    match dirs {
        Directions::Exact => json!("exact"),
        Directions::Sampled(d) => json!({ "sampled": d.len() }),
    }
}

fn dirs_text(dirs: &Directions) -> String {
    match dirs {
        Directions::Exact => "all directions".into(),
        Directions::Sampled(d) => format!("{} directions", d.len()),
    }
}

/// Outline of the task cylinder in a slice, as closed polylines in (u, v).
fn outlines(spec: &SliceSpec, c: &Cylinder) -> Vec<Vec<(f64, f64)>> {
    match spec.plane {
        Plane::Xz(off) | Plane::Yz(off) if off.abs() < c.radius => {
            let hw = (c.radius * c.radius - off * off).sqrt();
            vec![vec![
                (-hw, c.top),
                (hw, c.top),
                (hw, c.bottom),
                (-hw, c.bottom),
                (-hw, c.top),
            ]]
        }
        Plane::Xy(z) if z >= c.top - 1e-12 && z <= c.bottom + 1e-12 => {
            vec![(0..=128)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 128.0;
                    (c.radius * a.cos(), c.radius * a.sin())
                })
                .collect()]
        }
        _ => Vec::new(),
    }
}

/// Winch points as seen in a slice; a `*` marks one projected onto the plane from off it.
/// Points that project onto the same spot share one marker.
fn markers(spec: &SliceSpec, mech: &Mechanism) -> Vec<((f64, f64), String)> {
    let mut out: Vec<((f64, f64), Vec<String>)> = Vec::new();
    for (i, c) in winch_points(mech).iter().enumerate() {
        let (uv, off) = match spec.plane {
            Plane::Xz(y) => ((c.x, c.z), c.y - y),
            Plane::Yz(x) => ((c.y, c.z), c.x - x),
            Plane::Xy(z) => ((c.x, c.y), c.z - z),
        };
        let (vlo, vhi) = (
            spec.v_range.0.min(spec.v_range.1),
            spec.v_range.0.max(spec.v_range.1),
        );
        if uv.0 < spec.u_range.0 || uv.0 > spec.u_range.1 || uv.1 < vlo || uv.1 > vhi {
            continue;
        }
        let label = format!("C{}{}", i + 1, if off.abs() > 1e-9 { "*" } else { "" });
        match out
            .iter_mut()
            .find(|(p, _)| (p.0 - uv.0).abs() < 1e-9 && (p.1 - uv.1).abs() < 1e-9)
        {
            Some((_, labels)) => labels.push(label),
            None => out.push((uv, vec![label])),
        }
    }
    out.into_iter()
        .map(|(uv, l)| (uv, format!(" {}", l.join(", "))))
        .collect()
}

/// One slice evaluated on its own 2-D grid of `res` × `res` points (u fastest).
pub struct SliceData {
    pub spec: SliceSpec,
    pub res: usize,
    pub points: Vec<Vec3>,
    pub evals: Vec<PoseEval>,
}

/// A slice as `summary.json` records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SliceRecord {
    pub name: String,
    pub what: String,
    pub plane: String,
    pub resolution: [usize; 2],
    pub u_range: [f64; 2],
    pub v_range: [f64; 2],
    pub reachable_fraction: f64,
    /// The three-group model's group tensions (a cable robot's maps show accel_max only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_min_range: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_max_range: Option<[f64; 2]>,
    pub accel_max_range: [f64; 2],
    /// The PNG files drawn of it.
    pub images: Vec<String>,
}

/// Evaluates every slice on the backend; `pb` counts slices.
pub fn evaluate_all(
    be: &mut dyn Backend,
    cfg: &Config,
    dirs: &Directions,
    specs: &[SliceSpec],
    res: usize,
    pb: &dyn crate::progress::Progress,
) -> Result<Vec<SliceData>> {
    let (mech, design, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
    let coord = |i: usize, n: usize, r: (f64, f64)| r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64;
    specs
        .iter()
        .map(|spec| {
            let points: Vec<Vec3> = (0..res * res)
                .map(|k| {
                    spec.point(
                        coord(k % res, res, spec.u_range),
                        coord(k / res, res, spec.v_range),
                    )
                })
                .collect();
            let evals = be.evaluate_points(mech, req, dirs, *design, &points)?;
            pb.inc(1);
            Ok(SliceData {
                spec: spec.clone(),
                res,
                points,
                evals,
            })
        })
        .collect()
}

/// Writes `slices.csv` (the rows formatted in parallel: shortest round-trip floats are the
/// slow part).
fn write_csv(slices: &[SliceData], out: &OutputDir) -> Result<()> {
    use rayon::prelude::*;
    use std::borrow::Cow;
    const HEADER: &str = "slice,x,y,z,reachable,static_feasible,feasible,t_min,t_max,accel_max\n";
    let mut pieces: Vec<Cow<[u8]>> = vec![Cow::Borrowed(HEADER.as_bytes())];
    for s in slices {
        // Rows formatted in parallel, CHUNK to a chunk, each chunk one String.
        let chunks: Vec<String> = s
            .points
            .par_chunks(CHUNK)
            .zip(s.evals.par_chunks(CHUNK))
            .enumerate()
            .map(|(c, (ps, es))| {
                let mut out = String::with_capacity(ps.len() * 96);
                let mut coords = CoordCache::new(s.res);
                for (k, (p, e)) in ps.iter().zip(es).enumerate() {
                    out.push_str(&s.spec.name);
                    coords.push(&mut out, (c * CHUNK + k) % s.res, p);
                    for f in [e.reachable, e.static_feasible, e.feasible] {
                        out.push_str(if f { ",1" } else { ",0" });
                    }
                    for v in [e.t_min, e.t_max, e.accel_max] {
                        out.push(',');
                        push_num(&mut out, v);
                    }
                    out.push('\n');
                }
                out
            })
            .collect();
        pieces.extend(chunks.into_iter().map(|c| Cow::Owned(c.into_bytes())));
    }
    crate::io::blocks::write_files(&[(out.file("slices.csv"), &pieces[..])])
}

/// Rows of `slices.csv` formatted together.
const CHUNK: usize = 4096;

/// The coordinates of a slice's points as CSV text, each formatted once per column of the
/// slice's grid: a slice point's coordinates repeat along its rows and columns (one fixed, one
/// per row, one per column), and formatting a float is the slow part of the file. Per column
/// (index `k % res`) and axis the last value's bits and text are kept and reused when the
/// bits are the same, so the text is that of [`push_num`] whatever the points are.
struct CoordCache {
    bits: Vec<[u64; 3]>,
    text: Vec<[String; 3]>,
}

impl CoordCache {
    fn new(res: usize) -> CoordCache {
        CoordCache {
            // NaN bits no coordinate has: the first look-up of every entry formats.
            bits: vec![[u64::MAX; 3]; res],
            text: vec![Default::default(); res],
        }
    }

    /// Appends `,x,y,z` of `p`, the point in column `col`.
    fn push(&mut self, out: &mut String, col: usize, p: &Vec3) {
        for (a, v) in [p.x, p.y, p.z].into_iter().enumerate() {
            let (bits, text) = (&mut self.bits[col][a], &mut self.text[col][a]);
            if *bits != v.to_bits() {
                *bits = v.to_bits();
                text.clear();
                push_num(text, v);
            }
            out.push(',');
            out.push_str(text);
        }
    }
}

/// The range of `f` over a slice's reachable positions (finite values only).
fn reachable_range(evals: &[PoseEval], f: &dyn Fn(&PoseEval) -> f64) -> (f64, f64) {
    evals
        .iter()
        .filter(|e| e.reachable)
        .map(f)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// One slice's four images (T_min, T_max, accel_max, category) to draw, and its record.
/// (Most of its length is the table of the four images and their colour scales.)
fn slice_images(
    cfg: &Config,
    cyl: &Cylinder,
    slice: &SliceData,
    design_text: &str,
    shared: &[(f64, f64); 3],
) -> (Vec<ImageJob>, SliceRecord) {
    let (mech, req) = (&cfg.mechanism, &cfg.requirements);
    let SliceData {
        spec, res, evals, ..
    } = slice;
    let mut jobs = Vec::new();
    let (nu, nv) = (*res, *res);
    let shown: Vec<bool> = evals.iter().map(|e| e.reachable).collect();
    let feasible: Vec<bool> = evals.iter().map(|e| e.feasible).collect();
    let range = |f: &dyn Fn(&PoseEval) -> f64| reachable_range(evals, f);
    let (u_label, v_label, v_down) = spec.labels();
    let mut view = SliceView {
        title: String::new(),
        u_label: u_label.into(),
        v_label: v_label.into(),
        u_range: spec.u_range,
        v_range: spec.v_range,
        v_down,
        boundary: Vec::new(),
        outlines: outlines(spec, cyl),
        markers: markers(spec, mech),
        boundary_label: "feasibility boundary".into(),
        markers_label: "winch points C_i (* projected)".into(),
        outlines_label: "task cylinder".into(),
        equal_aspect: true,
        extras: Overlays {
            grey_label: Some("unreachable".into()),
            ..Default::default()
        },
    };
    let raster_of = |f: &dyn Fn(&PoseEval) -> f64| Raster {
        nu,
        nv,
        values: evals.iter().map(f).collect(),
        shown: shown.clone(),
    };
    view.segments_from_samples(
        &boundary_segments(&feasible, nu, nv),
        &raster_of(&|e| e.t_min),
    );
    // The slice's own ranges (its record), and the colour scales shared by every slice of
    // the map, so that one colour means one value across index.png.
    let (tmin_lo, tmin_hi) = range(&|e| e.t_min);
    let (tmax_lo, tmax_hi) = range(&|e| e.t_max);
    let (acc_lo, acc_hi) = range(&|e| e.accel_max);
    let [(c_tmin_lo, c_tmin_hi), (c_tmax_lo, c_tmax_hi), (c_acc_lo, c_acc_hi)] = *shared;
    let reachable_count = shown.iter().filter(|&&s| s).count();
    let images: [(&str, &str, Raster, Legend); 4] = [
        (
            "t_min",
            "T_min",
            raster_of(&|e| e.t_min),
            Legend::Scale {
                scale: ColorScale::Diverging {
                    min: c_tmin_lo.min(req.fmin),
                    max: c_tmin_hi.max(req.fmin),
                    center: req.fmin,
                },
                label: format!("T_min (N), white: {} N", req.fmin),
            },
        ),
        (
            "t_max",
            "T_max",
            raster_of(&|e| e.t_max),
            Legend::Scale {
                scale: ColorScale::Sequential {
                    min: c_tmax_lo,
                    max: c_tmax_hi,
                },
                label: "T_max (N)".into(),
            },
        ),
        (
            "accel_max",
            "accel_max",
            raster_of(&|e| e.accel_max),
            Legend::Scale {
                scale: ColorScale::Capability {
                    min: c_acc_lo,
                    max: c_acc_hi,
                    required: req.accel.value,
                },
                label: "accel_max (m/s²)".into(),
            },
        ),
        (
            "category",
            "feasibility",
            raster_of(&|e| crate::physics::Category::of(e).raster_value()),
            Legend::Categories,
        ),
    ];
    let mut files = Vec::new();
    for (metric, what, mut raster, legend) in images {
        if metric == "category" {
            raster.shown = vec![true; nu * nv];
        }
        let mut view = view.clone();
        view.title = format!(
            "{what} | {design_text} | {} ({})",
            spec.plane_text(),
            spec.what
        );
        let fname = format!("{}_{metric}.png", spec.name);
        jobs.push((
            fname.clone(),
            format!("{} {metric}", spec.name),
            view,
            raster,
            legend,
        ));
        files.push(fname);
    }
    let record = SliceRecord {
        name: spec.name.clone(),
        what: spec.what.clone(),
        plane: spec.plane_text(),
        resolution: [nu, nv],
        u_range: [spec.u_range.0, spec.u_range.1],
        v_range: [spec.v_range.0, spec.v_range.1],
        reachable_fraction: reachable_count as f64 / (nu * nv) as f64,
        t_min_range: Some([tmin_lo, tmin_hi]),
        t_max_range: Some([tmax_lo, tmax_hi]),
        accel_max_range: [acc_lo, acc_hi],
        images: files,
    };
    (jobs, record)
}

/// An image to draw: (file, label on the contact sheet, view, raster, legend).
type ImageJob = (String, String, SliceView, Raster, Legend);

/// Draws every evaluated slice (T_min, T_max, accel_max and category images, the contact
/// sheet) and writes `slices.csv`; returns the slices' records.
pub fn write_all(
    cfg: &Config,
    dirs: &Directions,
    cyl: &Cylinder,
    slices: &[SliceData],
    out: &OutputDir,
) -> Result<Vec<SliceRecord>> {
    let (design, req) = (&cfg.design, &cfg.requirements);
    // Every slice image, drawn after all slices are evaluated: (file, label, view, raster, legend).
    let mut jobs: Vec<ImageJob> = Vec::new();
    let mut manifest = Vec::new();
    let design_text = format!(
        "k = {} N/m, L_s = {} m, a = {} over {}",
        design.k,
        design.ls,
        req.accel,
        dirs_text(dirs)
    );
    let fields: [&(dyn Fn(&PoseEval) -> f64 + Sync); 3] =
        [&|e| e.t_min, &|e| e.t_max, &|e| e.accel_max];
    let shared = fields.map(|f| {
        slices
            .iter()
            .map(|s| reachable_range(&s.evals, f))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (lo, hi)| {
                (a.min(lo), b.max(hi))
            })
    });
    for slice in slices {
        let (images, record) = slice_images(cfg, cyl, slice, &design_text, &shared);
        jobs.extend(images);
        manifest.push(record);
    }
    // All images drawn and saved in parallel, kept in their order for the contact sheet,
    // while another thread writes the CSV (its rows formatted on the same rayon threads).
    use rayon::prelude::*;
    let (csv, sheet) = std::thread::scope(|s| {
        let csv = s.spawn(|| write_csv(slices, out));
        let sheet: Result<Vec<(String, Vec<u8>)>> = jobs
            .into_par_iter()
            .map(|(fname, label, view, raster, legend)| -> Result<_> {
                let rgb = render_slice(&view, &raster, &legend)?;
                save_png(&out.file(&fname), &rgb, SLICE_SIZE)?;
                Ok((label, rgb))
            })
            .collect();
        (csv.join().expect("the CSV writer does not panic"), sheet)
    });
    csv?;
    let sheet = sheet?;
    let refs: Vec<(String, &[u8])> = sheet
        .iter()
        .map(|(n, b)| (n.clone(), b.as_slice()))
        .collect();
    let (rgb, size) = contact_sheet(
        &refs,
        SLICE_SIZE,
        4,
        &format!("wsmap slices — {design_text}"),
    )?;
    save_png(&out.file("index.png"), &rgb, size)?;
    Ok(manifest)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cached coordinates are the text of `push_num` for every point, whether a column's
    /// value repeats or not (0.0 and −0.0 differ in bits and in text).
    #[test]
    fn coordinate_cache_gives_the_plain_text() {
        let res = 3;
        let pts: Vec<Vec3> = (0..20)
            .map(|k| {
                let u = [0.1, -0.0, 0.0][k % res];
                let w = if k % 7 == 0 { f64::NAN } else { 1.0 / 3.0 };
                Vec3::new(u, (k / res) as f64 * 0.7, w)
            })
            .collect();
        let mut cache = CoordCache::new(res);
        for (k, p) in pts.iter().enumerate() {
            let (mut got, mut want) = (String::new(), String::new());
            cache.push(&mut got, k % res, p);
            for v in [p.x, p.y, p.z] {
                want.push(',');
                push_num(&mut want, v);
            }
            assert_eq!(got, want, "point {k}");
        }
    }
}
