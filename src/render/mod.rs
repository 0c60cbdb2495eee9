//! Offscreen PNG rendering (no display, no window, no fontconfig): slice heat maps with axes,
//! ticks, titles, colour bars with units, the feasibility boundary, the task cylinder's
//! outline and the winch points; categorical maps; contact sheets; line plots.
//! Text uses DejaVu Sans embedded in the binary.

pub mod colormap;
pub mod contour;
pub mod lines;
mod slice;
mod view;
pub mod view3d;

pub use slice::*;
pub use view::*;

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

/// Writes an RGB buffer as PNG: the fast deflate and one filter (Paeth) for every row, which
/// on our figures (flat fills, smooth ramps, text) compresses about as well as choosing a
/// filter per row, at a fraction of the encoding time.
pub fn save_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<()> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let failed = |e: &dyn std::fmt::Display| {
        Error::render(format!("{}: cannot write PNG: {e}", path.display()))
    };
    let file = std::fs::File::create(path).map_err(|e| failed(&e))?;
    let mut out = std::io::BufWriter::new(file);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Paeth)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| failed(&e))?;
    let file = out.into_inner().map_err(|e| failed(&e.into_error()))?;
    crate::io::outdir::start_writeback(&file);
    Ok(())
}

/// A contact sheet: thumbnails of `images` (each `size`), `cols` per row, with captions.
pub fn contact_sheet(
    images: &[(String, &[u8])],
    size: (u32, u32),
    cols: usize,
    title: &str,
) -> Result<(Vec<u8>, (u32, u32))> {
    contact_sheet_scaled(images, size, cols, title, 3)
}

/// [`contact_sheet`] with thumbnails `scale` times smaller than the images (a box filter).
pub fn contact_sheet_scaled(
    images: &[(String, &[u8])],
    size: (u32, u32),
    cols: usize,
    title: &str,
    scale: u32,
) -> Result<(Vec<u8>, (u32, u32))> {
    ensure_font();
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
