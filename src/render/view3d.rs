//! `view_3d.png`: the workspaces in 3-D from a stated isometric viewpoint — the feasible
//! workspace opaque, the reachable one translucent, the task cylinder, the base circle, the
//! winch points and the leg's base — shaded by one light, with axes, a scale bar in metres, a
//! title and a legend. Drawn offscreen without a window: the surfaces by [`rasterize`] (a
//! z-buffer at twice the resolution, averaged down), the lines, markers and words on top.
//!
//! The translucent surface is blended order-independently: a pixel covered by n of its
//! fragments in front of the opaque surface shows the mean of their shades with weight
//! 1 − (1 − α)ⁿ over what lies behind, so the picture does not depend on the order the
//! triangles are drawn in.

use super::colormap::{Rgb, CATEGORY_COLOURS};
use super::draw_err;
use crate::error::Result;
use crate::mesh::{cross, dot, Mesh};
use plotters::prelude::*;

/// Image size, pixels (that of the slices).
pub const VIEW_SIZE: (u32, u32) = super::SLICE_SIZE;
/// Supersampling per axis of the surfaces.
pub const SS: usize = 2;
/// Opacity of one layer of the translucent (reachable) surface.
const GLASS_ALPHA: f32 = 0.28;
/// The isometric elevation, degrees: atan(1/√2), the view along a cube's diagonal.
pub const ISO_ELEVATION_DEG: f64 = 35.264_389_682_754_654;
/// The default azimuth of the view (about the vertical, from +x towards +y), degrees.
pub const ISO_AZIMUTH_DEG: f64 = 45.0;

const BACKGROUND: [f32; 3] = [1.0, 1.0, 1.0];
const CYLINDER: Rgb = [31, 90, 200];
const BASE: Rgb = [90, 90, 90];
const ANCHOR: Rgb = [200, 30, 40];

/// What the view shows (wsmap's frame, metres, z down: drawn with −z up).
pub struct Scene3d<'a> {
    /// The feasible workspace (opaque) and the reachable one (translucent).
    pub solid: &'a Mesh,
    pub glass: &'a Mesh,
    /// Legend names of the two, e.g. `feasible (a = 5 g)`.
    pub solid_label: String,
    pub glass_label: String,
    /// Task cylinder: radius, top z, bottom z.
    pub cylinder: Option<(f64, f64, f64)>,
    /// The base circle's radius (z = 0).
    pub base_circle: Option<f64>,
    /// Winch points / anchors, labelled.
    pub anchors: Vec<(String, [f64; 3])>,
    pub leg_base: Option<[f64; 3]>,
    /// The box the view frames (the grid's box).
    pub frame: ([f64; 3], [f64; 3]),
    pub title: String,
}

/// An orthographic camera looking at the frame's centre from azimuth/elevation.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    right: [f64; 3],
    up: [f64; 3],
    toward: [f64; 3],
    centre: [f64; 3],
    /// Pixels per metre and the image point of the centre (at full resolution).
    scale: f64,
    origin: (f64, f64),
}

impl Camera {
    /// The camera that fits `points` into the rectangle `area` (x0, y0, x1, y1 pixels).
    pub fn fitting(
        azimuth_deg: f64,
        elevation_deg: f64,
        points: &[[f64; 3]],
        area: (f64, f64, f64, f64),
    ) -> Camera {
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        // Towards the viewer; the world's up is −z.
        let toward = [el.cos() * az.cos(), el.cos() * az.sin(), -el.sin()];
        let world_up = [0.0, 0.0, -1.0];
        let forward = toward.map(|x| -x);
        let right = crate::mesh::unit(cross(forward, world_up));
        let up = cross(right, forward);
        let n = points.len().max(1) as f64;
        let centre: [f64; 3] =
            std::array::from_fn(|a| points.iter().map(|p| p[a]).sum::<f64>() / n);
        let mut cam = Camera {
            azimuth_deg,
            elevation_deg,
            right,
            up,
            toward,
            centre,
            scale: 1.0,
            origin: (0.0, 0.0),
        };
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            let (u, v, _) = cam.view(*p);
            lo = [lo[0].min(u), lo[1].min(v)];
            hi = [hi[0].max(u), hi[1].max(v)];
        }
        let (w, h) = (area.2 - area.0, area.3 - area.1);
        let span = [(hi[0] - lo[0]).max(1e-9), (hi[1] - lo[1]).max(1e-9)];
        cam.scale = (w / span[0]).min(h / span[1]);
        let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        cam.origin = (
            (area.0 + area.2) / 2.0 - mid[0] * cam.scale,
            (area.1 + area.3) / 2.0 + mid[1] * cam.scale,
        );
        cam
    }

    /// View coordinates (right, up, towards the viewer), m, about the centre.
    fn view(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let d = [
            p[0] - self.centre[0],
            p[1] - self.centre[1],
            p[2] - self.centre[2],
        ];
        (dot(d, self.right), dot(d, self.up), dot(d, self.toward))
    }

    /// Pixel coordinates (full resolution) and depth (larger is nearer).
    pub fn project(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let (u, v, d) = self.view(p);
        (
            self.origin.0 + u * self.scale,
            self.origin.1 - v * self.scale,
            d,
        )
    }

    /// Pixels per metre.
    pub fn pixels_per_metre(&self) -> f64 {
        self.scale
    }

    /// The view's axes (right, up, towards the viewer), the point it is centred on, and the
    /// image point (pixels) of that centre: what a GPU rasterizer needs to project alike.
    pub fn frame(&self) -> ([[f64; 3]; 3], [f64; 3], (f64, f64)) {
        ([self.right, self.up, self.toward], self.centre, self.origin)
    }

    /// Screen direction of a world axis (pixels per metre, y down).
    fn axis(&self, a: usize) -> (f64, f64) {
        let mut e = [0.0; 3];
        e[a] = 1.0;
        (dot(e, self.right), -dot(e, self.up))
    }

    /// The light's direction (towards it): from above left, in front.
    pub fn light(&self) -> [f64; 3] {
        let l: [f64; 3] = std::array::from_fn(|a| {
            -0.35 * self.right[a] + 0.55 * self.up[a] + 0.75 * self.toward[a]
        });
        crate::mesh::unit(l)
    }
}

/// The surfaces rasterized at `SS`× resolution: the opaque surface's shaded colour over the
/// background and its depth, and the translucent fragments in front of it (sum of shades,
/// count).
pub struct Layers {
    pub w: usize,
    pub h: usize,
    pub color: Vec<[f32; 3]>,
    pub depth: Vec<f32>,
    pub glass_sum: Vec<[f32; 3]>,
    pub glass_n: Vec<f32>,
}

/// The surfaces' colours: the feasible workspace's (opaque) and the reachable one's.
pub fn surface_colour(glass: bool) -> Rgb {
    CATEGORY_COLOURS[if glass { 1 } else { 2 }]
}

/// Lambert shading of `base` for a unit normal (both faces lit: the translucent surface shows
/// its inside).
fn shade(base: Rgb, n: [f64; 3], light: [f64; 3]) -> [f32; 3] {
    let l = dot(n, light).abs();
    let k = (0.38 + 0.62 * l) as f32;
    base.map(|c| (c as f32 / 255.0 * k).min(1.0))
}

/// Which rasterizer drew the surfaces: a GPU's render pipeline, or [`rasterize`] (the CPU).
pub type Rasterizer<'a> = dyn FnMut(&Scene3d, &Camera, (usize, usize)) -> Result<Layers> + 'a;

/// Rasterizes the scene's two surfaces on the CPU, into layers of `SS`× the image size
/// (`w`, `h`). WGSL twin: `shaders/view3d.wgsl`.
pub fn rasterize(scene: &Scene3d, cam: &Camera, (w, h): (usize, usize)) -> Layers {
    use rayon::prelude::*;
    let (w, h) = (w * SS, h * SS);
    let mut l = Layers {
        w,
        h,
        color: vec![BACKGROUND; w * h],
        depth: vec![f32::NEG_INFINITY; w * h],
        glass_sum: vec![[0.0; 3]; w * h],
        glass_n: vec![0.0; w * h],
    };
    let light = cam.light();
    // Each surface projected once, its triangles sorted into bands of rows; the bands are
    // drawn in parallel, each the opaque surface first, then the translucent one.
    let surfaces: Vec<Projected> = [(scene.solid, false), (scene.glass, true)]
        .into_iter()
        .map(|(mesh, glass)| Projected::new(mesh, cam, glass, h))
        .collect();
    let rows = BAND * w;
    l.color
        .par_chunks_mut(rows)
        .zip(l.depth.par_chunks_mut(rows))
        .zip(l.glass_sum.par_chunks_mut(rows))
        .zip(l.glass_n.par_chunks_mut(rows))
        .enumerate()
        .for_each(|(band, (((color, depth), glass_sum), glass_n))| {
            let mut px = BandPixels {
                y0: band * BAND,
                w,
                color,
                depth,
                glass_sum,
                glass_n,
            };
            for s in &surfaces {
                for &t in &s.bands[band] {
                    s.draw(t as usize, light, &mut px);
                }
            }
        });
    l
}

/// Rows per band of the parallel rasterizer.
const BAND: usize = 32;

/// One surface projected for the rasterizer: screen positions (`SS`× pixels) and depths, vertex
/// normals, and its triangles by the bands of rows they touch.
struct Projected<'a> {
    mesh: &'a Mesh,
    glass: bool,
    base: Rgb,
    screen: Vec<(f64, f64, f64)>,
    normals: &'a [[f64; 3]],
    bands: Vec<Vec<u32>>,
}

/// One band's rows of the layers.
struct BandPixels<'a> {
    y0: usize,
    w: usize,
    color: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
    glass_sum: &'a mut [[f32; 3]],
    glass_n: &'a mut [f32],
}

impl<'a> Projected<'a> {
    fn new(mesh: &'a Mesh, cam: &Camera, glass: bool, h: usize) -> Projected<'a> {
        let screen: Vec<(f64, f64, f64)> = mesh
            .vertices
            .iter()
            .map(|p| {
                let (x, y, d) = cam.project(*p);
                (x * SS as f64, y * SS as f64, d)
            })
            .collect();
        let mut bands = vec![Vec::new(); h.div_ceil(BAND)];
        for (n, t) in mesh.triangles.iter().enumerate() {
            let ys = t.map(|i| screen[i as usize].1);
            let lo = ys[0].min(ys[1]).min(ys[2]).floor().max(0.0) as usize;
            let hi = ys[0].max(ys[1]).max(ys[2]).ceil();
            if hi < 0.0 || lo >= h {
                continue;
            }
            let hi = (hi as usize).min(h - 1);
            for b in bands.iter_mut().take(hi / BAND + 1).skip(lo / BAND) {
                b.push(n as u32);
            }
        }
        Projected {
            mesh,
            glass,
            base: surface_colour(glass),
            normals: mesh.vertex_normals(),
            screen,
            bands,
        }
    }

    /// Draws triangle `t` into the band's pixels: a pixel is covered when its centre is inside
    /// (barycentric weights ≥ 0); the opaque surface keeps the nearest fragment, the
    /// translucent one adds every fragment in front of it.
    fn draw(&self, t: usize, light: [f64; 3], px: &mut BandPixels) {
        let tri = self.mesh.triangles[t];
        let [a, b, c] = tri.map(|i| self.screen[i as usize]);
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area.abs() < 1e-12 {
            return;
        }
        let rows = px.depth.len() / px.w;
        let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as usize;
        let x1 = (a.0.max(b.0).max(c.0).ceil() as isize).min(px.w as isize - 1);
        let y0 = (a.1.min(b.1).min(c.1).floor().max(0.0) as usize).max(px.y0);
        let y1 = (a.1.max(b.1).max(c.1).ceil() as isize).min((px.y0 + rows) as isize - 1);
        if x1 < 0 || y1 < y0 as isize {
            return;
        }
        let ns = tri.map(|i| self.normals[i as usize]);
        for y in y0..=y1 as usize {
            let py = y as f64 + 0.5;
            for x in x0..=x1 as usize {
                let pxc = x as f64 + 0.5;
                let w0 = ((b.0 - pxc) * (c.1 - py) - (b.1 - py) * (c.0 - pxc)) / area;
                let w1 = ((c.0 - pxc) * (a.1 - py) - (c.1 - py) * (a.0 - pxc)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let d = (w0 * a.2 + w1 * b.2 + w2 * c.2) as f32;
                let k = (y - px.y0) * px.w + x;
                if d <= px.depth[k] {
                    continue;
                }
                let n: [f64; 3] =
                    std::array::from_fn(|ax| w0 * ns[0][ax] + w1 * ns[1][ax] + w2 * ns[2][ax]);
                let s = shade(self.base, crate::mesh::unit(n), light);
                if self.glass {
                    for ch in 0..3 {
                        px.glass_sum[k][ch] += s[ch];
                    }
                    px.glass_n[k] += 1.0;
                } else {
                    px.depth[k] = d;
                    px.color[k] = s;
                }
            }
        }
    }
}

/// The final RGB image of the surfaces (`SS`× averaged down) and the opaque depth per pixel.
fn composite(l: &Layers) -> (Vec<u8>, Vec<f32>) {
    let (w, h) = (l.w / SS, l.h / SS);
    let mut rgb = vec![0u8; w * h * 3];
    let mut depth = vec![f32::NEG_INFINITY; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for sy in 0..SS {
                for sx in 0..SS {
                    let k = (y * SS + sy) * l.w + x * SS + sx;
                    let n = l.glass_n[k];
                    let keep = (1.0 - GLASS_ALPHA).powf(n);
                    for ch in 0..3 {
                        let glass = if n > 0.0 { l.glass_sum[k][ch] / n } else { 0.0 };
                        acc[ch] += l.color[k][ch] * keep + glass * (1.0 - keep);
                    }
                    depth[y * w + x] = depth[y * w + x].max(l.depth[k]);
                }
            }
            for ch in 0..3 {
                rgb[(y * w + x) * 3 + ch] = (acc[ch] / (SS * SS) as f32 * 255.0)
                    .round()
                    .clamp(0.0, 255.0) as u8;
            }
        }
    }
    (rgb, depth)
}

/// A line in 3-D drawn over the surfaces: solid where it is in front of the opaque surface,
/// dotted behind it.
fn line3d(
    rgb: &mut [u8],
    depth: &[f32],
    (w, h): (usize, usize),
    cam: &Camera,
    (p, q): ([f64; 3], [f64; 3]),
    color: Rgb,
) {
    let (a, b) = (cam.project(p), cam.project(q));
    let len = ((b.0 - a.0).hypot(b.1 - a.1)).ceil().max(1.0) as usize;
    for s in 0..=len {
        let t = s as f64 / len as f64;
        let (x, y, d) = (
            a.0 + t * (b.0 - a.0),
            a.1 + t * (b.1 - a.1),
            a.2 + t * (b.2 - a.2),
        );
        for (ox, oy) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
            let (xi, yi) = ((x + ox - 0.25).floor(), (y + oy - 0.25).floor());
            if xi < 0.0 || yi < 0.0 || xi >= w as f64 || yi >= h as f64 {
                continue;
            }
            let k = yi as usize * w + xi as usize;
            let hidden = (d as f32) < depth[k] - 1e-4;
            if hidden && (s / 4) % 2 == 1 {
                continue;
            }
            let mix = if hidden { 0.45 } else { 1.0 };
            for ch in 0..3 {
                let old = rgb[k * 3 + ch] as f64;
                rgb[k * 3 + ch] = (old + (color[ch] as f64 - old) * mix).round() as u8;
            }
        }
    }
}

/// A circle about the z axis at height `z`, as segments.
fn circle(r: f64, z: f64, n: usize) -> Vec<([f64; 3], [f64; 3])> {
    let at = |i: usize| {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        [r * a.cos(), r * a.sin(), z]
    };
    (0..n).map(|i| (at(i), at(i + 1))).collect()
}

/// A "nice" scale-bar length (1, 2 or 5 × 10ⁿ m) near `target` metres.
pub fn nice_length(target: f64) -> f64 {
    let e = 10f64.powf(target.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .rfind(|&l| l <= target * 1.0001)
        .unwrap_or(e)
}

fn rgbc(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// The plot area of the view within the image (x0, y0, x1, y1).
fn plot_area() -> (f64, f64, f64, f64) {
    let (w, h) = VIEW_SIZE;
    (40.0, 80.0, w as f64 - 250.0, h as f64 - 60.0)
}

/// The camera of `scene` seen from `azimuth_deg` at the isometric elevation.
pub fn camera(scene: &Scene3d, azimuth_deg: f64) -> Camera {
    let (lo, hi) = scene.frame;
    let mut pts: Vec<[f64; 3]> = (0..8)
        .map(|c| std::array::from_fn(|a| if (c >> a) & 1 == 1 { hi[a] } else { lo[a] }))
        .collect();
    pts.extend(scene.anchors.iter().map(|(_, p)| *p));
    if let Some(r) = scene.base_circle {
        pts.extend(circle(r, 0.0, 16).into_iter().map(|(p, _)| p));
    }
    pts.extend(scene.leg_base);
    Camera::fitting(azimuth_deg, ISO_ELEVATION_DEG, &pts, plot_area())
}

/// Renders the view from `azimuth_deg` as an RGB buffer of [`VIEW_SIZE`], the surfaces drawn
/// by `raster` (a GPU's, or `|s, c, size| Ok(rasterize(s, c, size))`).
pub fn render_view(scene: &Scene3d, azimuth_deg: f64, raster: &mut Rasterizer) -> Result<Vec<u8>> {
    let cam = camera(scene, azimuth_deg);
    let (w, h) = (VIEW_SIZE.0 as usize, VIEW_SIZE.1 as usize);
    let layers = raster(scene, &cam, (w, h))?;
    let (mut rgb, depth) = composite(&layers);
    let mut segs = Vec::new();
    if let Some((r, top, bottom)) = scene.cylinder {
        for z in [top, bottom] {
            segs.extend(circle(r, z, 96).into_iter().map(|s| (s, CYLINDER)));
        }
        for i in 0..8 {
            let a = std::f64::consts::TAU * i as f64 / 8.0;
            let (x, y) = (r * a.cos(), r * a.sin());
            segs.push((([x, y, top], [x, y, bottom]), CYLINDER));
        }
    }
    if let Some(r) = scene.base_circle {
        segs.extend(circle(r, 0.0, 128).into_iter().map(|s| (s, BASE)));
    }
    if let Some(o) = scene.leg_base {
        for (_, p) in &scene.anchors {
            segs.push(((o, [p[0], p[1], o[2]]), [170, 170, 170]));
        }
    }
    for (s, c) in segs {
        line3d(&mut rgb, &depth, (w, h), &cam, s, c);
    }
    overlays(&mut rgb, scene, &cam)?;
    Ok(rgb)
}

/// Markers, labels, axes, scale bar, title and legend.
fn overlays(rgb: &mut [u8], scene: &Scene3d, cam: &Camera) -> Result<()> {
    super::ensure_font();
    let (w, h) = VIEW_SIZE;
    let root = BitMapBackend::with_buffer(rgb, (w, h)).into_drawing_area();
    let font = |s: u32| ("sans-serif", s).into_font();
    let px = |p: [f64; 3]| {
        let (x, y, _) = cam.project(p);
        (x.round() as i32, y.round() as i32)
    };
    for (label, p) in &scene.anchors {
        let at = px(*p);
        root.draw(&Circle::new(at, 5, rgbc(ANCHOR).filled()))
            .map_err(draw_err)?;
        root.draw(&Text::new(label.clone(), (at.0 + 7, at.1 - 16), font(13)))
            .map_err(draw_err)?;
    }
    if let Some(o) = scene.leg_base {
        let at = px(o);
        root.draw(&Rectangle::new(
            [(at.0 - 5, at.1 - 5), (at.0 + 5, at.1 + 5)],
            BLACK.filled(),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new("leg base", (at.0 + 8, at.1 + 2), font(13)))
            .map_err(draw_err)?;
    }
    // Title and viewpoint.
    root.draw(&Text::new(scene.title.clone(), (20, 14), font(17)))
        .map_err(draw_err)?;
    root.draw(&Text::new(
        format!(
            "isometric view: azimuth {:.0}° (from +x towards +y), elevation {:.1}°, \
                orthographic; wsmap's frame, z down, drawn with −z up",
            cam.azimuth_deg, cam.elevation_deg
        ),
        (20, 40),
        font(12),
    ))
    .map_err(draw_err)?;
    // Axes: the three unit directions from a corner.
    let o = (70, h as i32 - 80);
    for (a, name) in ["x", "y", "z (down)"].iter().enumerate() {
        let (dx, dy) = cam.axis(a);
        let tip = (
            o.0 + (dx * 45.0).round() as i32,
            o.1 + (dy * 45.0).round() as i32,
        );
        root.draw(&PathElement::new(vec![o, tip], BLACK.stroke_width(2)))
            .map_err(draw_err)?;
        root.draw(&Circle::new(tip, 3, BLACK.filled()))
            .map_err(draw_err)?;
        root.draw(&Text::new(
            name.to_string(),
            (
                tip.0 + (dx * 12.0) as i32 - 4,
                tip.1 + (dy * 12.0) as i32 - 6,
            ),
            font(13),
        ))
        .map_err(draw_err)?;
    }
    // Scale bar: a nice length near a fifth of the plot's width.
    let area = plot_area();
    let ppm = cam.pixels_per_metre();
    let len = nice_length((area.2 - area.0) / 5.0 / ppm);
    let bar = (len * ppm).round() as i32;
    let (bx, by) = (area.2 as i32 - bar, h as i32 - 40);
    root.draw(&Rectangle::new(
        [(bx, by), (bx + bar, by + 6)],
        BLACK.filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Text::new(
        format!("{} m (in the image plane)", crate::io::readable(len)),
        (bx, by + 10),
        font(12),
    ))
    .map_err(draw_err)?;
    legend(&root, scene)?;
    root.present().map_err(draw_err)?;
    Ok(())
}

/// The legend at the right: the two surfaces' swatches, then the lines and markers drawn.
fn legend(
    root: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    scene: &Scene3d,
) -> Result<()> {
    let (w, _) = VIEW_SIZE;
    let font = |s: u32| ("sans-serif", s).into_font();
    let lx = w as i32 - 230;
    let mut y = 110;
    let swatch = |root: &DrawingArea<_, _>, y: i32, c: Rgb, label: &str| -> Result<()> {
        root.draw(&Rectangle::new(
            [(lx, y), (lx + 24, y + 18)],
            rgbc(c).filled(),
        ))
        .map_err(draw_err)?;
        root.draw(&Rectangle::new([(lx, y), (lx + 24, y + 18)], BLACK))
            .map_err(draw_err)?;
        root.draw(&Text::new(label.to_string(), (lx + 32, y + 2), font(13)))
            .map_err(draw_err)?;
        Ok(())
    };
    let glass_c = {
        let c = CATEGORY_COLOURS[1];
        let k = GLASS_ALPHA;
        c.map(|x| (x as f32 * k + 255.0 * (1.0 - k)).round() as u8)
    };
    let empty = |m: &Mesh| if m.is_empty() { " — empty" } else { "" };
    swatch(
        root,
        y,
        CATEGORY_COLOURS[2],
        &format!("{}{} (opaque)", scene.solid_label, empty(scene.solid)),
    )?;
    y += 30;
    swatch(
        root,
        y,
        glass_c,
        &format!("{}{} (translucent)", scene.glass_label, empty(scene.glass)),
    )?;
    y += 30;
    let line_key = |root: &DrawingArea<_, _>, y: i32, c: Rgb, label: &str| -> Result<()> {
        root.draw(&PathElement::new(
            vec![(lx, y + 9), (lx + 24, y + 9)],
            rgbc(c).stroke_width(2),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new(label.to_string(), (lx + 32, y + 2), font(13)))
            .map_err(draw_err)?;
        Ok(())
    };
    if scene.cylinder.is_some() {
        line_key(root, y, CYLINDER, "task cylinder")?;
        y += 30;
    }
    if scene.base_circle.is_some() {
        line_key(root, y, BASE, "base circle (z = 0)")?;
        y += 30;
    }
    if !scene.anchors.is_empty() {
        root.draw(&Circle::new((lx + 12, y + 9), 5, rgbc(ANCHOR).filled()))
            .map_err(draw_err)?;
        root.draw(&Text::new(
            "winch points / anchors",
            (lx + 32, y + 2),
            font(13),
        ))
        .map_err(draw_err)?;
        y += 30;
    }
    if scene.leg_base.is_some() {
        root.draw(&Rectangle::new(
            [(lx + 7, y + 4), (lx + 17, y + 14)],
            BLACK.filled(),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new("leg base", (lx + 32, y + 2), font(13)))
            .map_err(draw_err)?;
        y += 30;
    }
    root.draw(&Text::new(
        "dotted: behind the opaque surface",
        (lx, y + 4),
        font(11),
    ))
    .map_err(draw_err)?;
    Ok(())
}
