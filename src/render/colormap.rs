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

/// The category index of an evaluation (see [`CATEGORY_NAMES`]), as a raster value.
pub fn category(e: &crate::physics::PoseEval) -> f64 {
    if !e.reachable {
        0.0
    } else if e.feasible {
        2.0
    } else {
        1.0
    }
}

/// matplotlib's viridis at nine evenly spaced anchors (interpolated linearly between them).
const VIRIDIS: [Rgb; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 82, 139],
    [44, 114, 142],
    [33, 145, 140],
    [40, 174, 128],
    [94, 201, 98],
    [173, 220, 48],
    [253, 231, 37],
];

/// ColorBrewer RdBu (red below the centre, blue above), five anchors.
const RDBU: [Rgb; 5] = [
    [178, 24, 43],
    [239, 138, 98],
    [247, 247, 247],
    [103, 169, 207],
    [33, 102, 172],
];

fn lerp_table(table: &[Rgb], t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (table.len() - 1) as f64;
    let i = (x.floor() as usize).min(table.len() - 2);
    let f = x - i as f64;
    std::array::from_fn(|c| {
        (table[i][c] as f64 * (1.0 - f) + table[i + 1][c] as f64 * f).round() as u8
    })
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
            ColorScale::Sequential { .. } => lerp_table(&VIRIDIS, self.unit(v)),
            ColorScale::Diverging { .. } => lerp_table(&RDBU, self.unit(v)),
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
        assert_eq!(s.color(0.0), VIRIDIS[0]);
        assert_eq!(s.color(10.0), VIRIDIS[8]);
        assert_eq!(s.color(-5.0), VIRIDIS[0]);
        let d = ColorScale::Diverging {
            min: -50.0,
            max: 100.0,
            center: 10.0,
        };
        assert_eq!(d.color(10.0), RDBU[2]);
        assert_eq!(d.color(100.0), RDBU[4]);
        assert!(d.color(-50.0)[0] > 200, "below the centre is red");
    }
}
