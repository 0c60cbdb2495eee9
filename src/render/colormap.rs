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
    /// An acceleration capability: viridis from 0 (dark) to `max` (yellow); negative values
    /// (rest already violates a limit) in reds, darker the more negative, so they never pass
    /// for small positive ones; `required` (the asked acceleration) marked on the colour bar.
    Capability { min: f64, max: f64, required: f64 },
}

impl ColorScale {
    pub fn range(&self) -> (f64, f64) {
        match *self {
            ColorScale::Sequential { min, max } => (min, max),
            ColorScale::Diverging { min, max, .. } => (min, max),
            ColorScale::Capability { min, max, .. } => (min.min(0.0), max.max(0.0)),
        }
    }

    /// A level marked on the colour bar, with its name.
    pub fn mark(&self) -> Option<(f64, String)> {
        match *self {
            ColorScale::Capability { required, .. } => Some((required, "required".into())),
            _ => None,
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
            ColorScale::Capability { min, max, .. } => {
                let (lo, hi) = (min.min(0.0), max.max(0.0));
                if hi > lo {
                    (v - lo) / (hi - lo)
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
            &ColorScale::Capability { min, max, .. } => {
                if v < 0.0 {
                    let depth = if min < 0.0 {
                        (v / min).clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    sample(colorous::REDS, 0.35 + 0.6 * depth)
                } else {
                    sample(colorous::VIRIDIS, if max > 0.0 { v / max } else { 0.0 })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capability_draws_negatives_in_reds_apart_from_small_positives() {
        let s = ColorScale::Capability {
            min: -6.0,
            max: 26.0,
            required: 49.05,
        };
        let (neg, zero, top) = (s.color(-0.1), s.color(0.0), s.color(26.0));
        // Red, and nothing like viridis' dark purple at 0.
        assert!(
            neg[0] > 200 && neg[0] > neg[1] + 80 && neg[0] > neg[2] + 80,
            "{neg:?}"
        );
        assert_eq!(zero, sample(colorous::VIRIDIS, 0.0));
        assert_eq!(top, sample(colorous::VIRIDIS, 1.0));
        assert!(s.color(-6.0)[1] < neg[1], "deeper red below");
        assert_eq!(s.mark(), Some((49.05, "required".into())));
        assert_eq!(s.range(), (-6.0, 26.0));
    }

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
