//! Paths from CSV samples `t,x,y,z`: velocities and accelerations by a Savitzky–Golay
//! differentiator (a least-squares quadratic in t over the 2W + 1 samples around each one,
//! W = 3, fewer at the ends), then linear interpolation between samples.

use crate::error::{Error, Result};
use crate::physics::Vec3;
use crate::workspace::path::{Path, State};

/// Half-width W of the smoothing window, samples.
pub const SG_HALF_WIDTH: usize = 3;

#[derive(Clone, Debug)]
pub struct SampledPath {
    pub name: String,
    pub states: Vec<State>,
}

/// Least-squares quadratic p(t) ≈ c0 + c1 (t − t_i) + c2 (t − t_i)² over the window; returns
/// (p, ṗ, p̈) at t_i for one coordinate.
fn quadratic_fit(ts: &[f64], ys: &[f64], ti: f64) -> (f64, f64, f64) {
    // Normal equations of the 3-parameter fit.
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for (&t, &y) in ts.iter().zip(ys) {
        let d = t - ti;
        let phi = [1.0, d, d * d];
        for r in 0..3 {
            for c in 0..3 {
                a[r][c] += phi[r] * phi[c];
            }
            b[r] += phi[r] * y;
        }
    }
    let m = nalgebra::Matrix3::from_fn(|r, c| a[r][c]);
    match m.lu().solve(&nalgebra::Vector3::from(b)) {
        Some(c) => (c[0], c[1], 2.0 * c[2]),
        None => (ys[ys.len() / 2], 0.0, 0.0),
    }
}

impl SampledPath {
    /// Reads `t,x,y,z` samples (see [`read_txyz`]; at least 3 rows).
    pub fn from_csv(path: &std::path::Path) -> Result<SampledPath> {
        let rows = read_txyz(path)?;
        if rows.len() < 3 {
            return Err(Error::input(format!(
                "{}: need at least 3 samples",
                path.display()
            )));
        }
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "file".into());
        Ok(SampledPath::from_samples(&stem, &rows))
    }

    pub fn from_samples(name: &str, rows: &[[f64; 4]]) -> SampledPath {
        let n = rows.len();
        let states = (0..n)
            .map(|i| {
                let lo = i.saturating_sub(SG_HALF_WIDTH);
                let hi = (i + SG_HALF_WIDTH + 1).min(n);
                let ts: Vec<f64> = rows[lo..hi].iter().map(|r| r[0]).collect();
                let mut p = [0.0; 3];
                let mut v = [0.0; 3];
                let mut a = [0.0; 3];
                for c in 0..3 {
                    let ys: Vec<f64> = rows[lo..hi].iter().map(|r| r[c + 1]).collect();
                    (p[c], v[c], a[c]) = quadratic_fit(&ts, &ys, rows[i][0]);
                }
                // Keep the measured position; the fit supplies the derivatives.
                State {
                    t: rows[i][0],
                    p: Vec3::new(rows[i][1], rows[i][2], rows[i][3]),
                    v: Vec3::from(v),
                    a: Vec3::from(a),
                }
            })
            .collect();
        SampledPath {
            name: name.into(),
            states,
        }
    }
}

/// Whether the CSV file's header names a column `name` (case-insensitive).
pub fn has_column(path: &std::path::Path, name: &str) -> Result<bool> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let header = rdr
        .headers()
        .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    Ok(header.iter().any(|h| h.eq_ignore_ascii_case(name)))
}

/// The largest acceleration error the differentiator may add by rounding, m/s².
pub const MAX_DIFF_NOISE: f64 = 1e-3;

/// Reads rows `t,x,y,z` (header required, columns in any order; every value finite; t
/// strictly increasing). The error names the file, line and column.
pub fn read_txyz(path: &std::path::Path) -> Result<Vec<[f64; 4]>> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let rows = crate::io::points::parse_columns(file, &name, ["t", "x", "y", "z"])?;
    if let Some(i) = rows.windows(2).position(|w| w[1][0] <= w[0][0]) {
        return Err(Error::input(format!(
            "{name}: row {}: t = {} does not increase",
            i + 2,
            rows[i + 1][0]
        )));
    }
    // Twice differencing positions stored to 16 digits at spacing h leaves an acceleration
    // error of about ε |p| / h²: refuse spacings where that exceeds 1e-3 m/s².
    let p_max = rows
        .iter()
        .map(|r| r[1].abs().max(r[2].abs()).max(r[3].abs()))
        .fold(1e-3, f64::max);
    let h_min = (f64::EPSILON * p_max / MAX_DIFF_NOISE).sqrt();
    if let Some(i) = rows.windows(2).position(|w| w[1][0] - w[0][0] < h_min) {
        return Err(Error::input(format!(
            "{name}: row {}: samples {} s apart; f64 positions cannot be differenced at \
                spacings below {} s (acceleration error ε|p|/Δt² > {MAX_DIFF_NOISE} m/s²)",
            i + 2,
            crate::io::num(rows[i + 1][0] - rows[i][0]),
            crate::io::num(h_min)
        )));
    }
    Ok(rows)
}

impl Path for SampledPath {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn span(&self) -> (f64, f64) {
        (self.states[0].t, self.states[self.states.len() - 1].t)
    }
    fn state(&self, t: f64) -> State {
        let s = &self.states;
        let i = s.partition_point(|x| x.t <= t).clamp(1, s.len() - 1);
        let (a, b) = (&s[i - 1], &s[i]);
        let f = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
        State {
            t,
            p: a.p + (b.p - a.p) * f,
            v: a.v + (b.v - a.v) * f,
            a: a.a + (b.a - a.a) * f,
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.span().0, self.span().1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differentiator_recovers_a_quadratic_exactly() {
        let rows: Vec<[f64; 4]> = (0..20)
            .map(|i| {
                let t = 0.01 * i as f64;
                [t, 1.0 + 2.0 * t + 3.0 * t * t, -t, 0.5]
            })
            .collect();
        let p = SampledPath::from_samples("q", &rows);
        for s in &p.states {
            assert!((s.v.x - (2.0 + 6.0 * s.t)).abs() < 1e-9, "{s:?}");
            assert!((s.a.x - 6.0).abs() < 1e-6 && (s.v.y + 1.0).abs() < 1e-9);
        }
    }
}
