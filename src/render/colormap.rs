//! Colour maps: viridis (perceptual, sequential), a red–white–blue diverging map centred on a
//! threshold, the neutral grey for positions outside the reachable workspace, and the
//! categorical colours of the feasibility classes.

/// RGB colour.
pub type Rgb = [u8; 3];

/// Neutral grey for positions outside the reachable workspace.
pub const GREY: Rgb = [189, 189, 189];
/// Categories: unreachable, reachable but infeasible, feasible.
pub const CATEGORY_COLOURS: [Rgb; 3] = [GREY, [253, 174, 97], [26, 152, 80]];
pub const CATEGORY_NAMES: [&str; 3] = ["unreachable", "reachable, infeasible", "feasible"];

/// The category of an evaluation as a raster value: its index in [`CATEGORY_NAMES`].
pub fn category(e: &crate::physics::PoseEval) -> f64 {
    crate::physics::Category::of(e) as u8 as f64
}

/// A colour of a maintained table (`colorous`, the matplotlib and ColorBrewer data) at t ∈ [0, 1].
fn sample(g: colorous::Gradient, t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let c = g.eval_continuous(t);
    [c.r, c.g, c.b]
}

/// How values become colours.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorScale {
    /// Viridis from `min` (dark) to `max` (yellow).
    Sequential { min: f64, max: f64 },
    /// Red below `center`, white at it, blue above, symmetric about the centre over
    /// [center − span, center + span] with span = max(max − center, center − min).
    Diverging { min: f64, max: f64, center: f64 },
}

impl ColorScale {
    pub fn range(&self) -> (f64, f64) {
        match *self {
            ColorScale::Sequential { min, max } => (min, max),
            ColorScale::Diverging { min, max, .. } => (min, max),
        }
    }

    /// Position of `v` on the colour axis, 0–1.
    pub fn unit(&self, v: f64) -> f64 {
        match *self {
            ColorScale::Sequential { min, max } => {
                if max > min {
                    (v - min) / (max - min)
                } else {
                    0.5
                }
            }
            ColorScale::Diverging { min, max, center } => {
                let span = (max - center).max(center - min);
                if span > 0.0 {
                    0.5 + 0.5 * (v - center) / span
                } else {
                    0.5
                }
            }
        }
    }

    pub fn color(&self, v: f64) -> Rgb {
        match self {
            ColorScale::Sequential { .. } => sample(colorous::VIRIDIS, self.unit(v)),
            // Red below the centre, white at it, blue above.
            ColorScale::Diverging { .. } => sample(colorous::RED_BLUE, self.unit(v)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_centre() {
        let s = ColorScale::Sequential {
            min: 0.0,
            max: 10.0,
        };
        // matplotlib's viridis table: first entry #440154, last #fde725.
        assert_eq!(s.color(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(s.color(10.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(s.color(-5.0), [0x44, 0x01, 0x54]);
        let d = ColorScale::Diverging {
            min: -50.0,
            max: 100.0,
            center: 10.0,
        };
        let white = d.color(10.0);
        // RdBu's centre is near-white (d3's interpolation of ColorBrewer: ≈ (241, 239, 237)).
        assert!(
            white.iter().all(|&c| c > 230),
            "the centre is white: {white:?}"
        );
        let top = d.color(100.0);
        assert!(top[2] > top[0], "above the centre is blue: {top:?}");
        assert!(d.color(-50.0)[0] > 100, "below the centre is red");
    }
}
