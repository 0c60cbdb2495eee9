//! Paths from CSV samples `t,x,y,z` (and a rigid platform's `roll,pitch,yaw`, degrees):
//! velocities and accelerations by a Savitzky–Golay differentiator (a least-squares quadratic
//! in t over the 2W + 1 samples around each one, W = 3, fewer at the ends), then linear
//! interpolation between samples. Angles are unwrapped first (a step of more than 180°
//! between samples is read as the shorter turn the other way: yaw 179° then −179° is a 2° turn).

use crate::error::{Error, Result};
use crate::physics::Vec3;
use crate::workspace::path::{Attitude, Path, State};

/// Half-width W of the smoothing window, samples.
pub const SG_HALF_WIDTH: usize = 3;

#[derive(Clone, Debug)]
pub struct SampledPath {
    pub name: String,
    pub states: Vec<State>,
    /// The samples carry roll, pitch, yaw ([`SampledPath::turn`]).
    pub oriented: bool,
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
    /// Reads `t,x,y,z` samples (see [`read_txyz`]; at least 3 rows) and, where the header
    /// names them, `roll,pitch,yaw`.
    pub fn from_csv(path: &std::path::Path) -> Result<SampledPath> {
        let (rows, angles) = read_txyz(path)?;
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
        let mut path = SampledPath::from_samples(&stem, &rows);
        if let Some(a) = angles {
            path.turn(&a);
        }
        Ok(path)
    }

    /// The derivatives of `ys[c]` (rows of samples) at sample `i` by the differentiator.
    fn derivatives(ts: &[f64], ys: &[[f64; 3]], i: usize) -> (Vec3, Vec3) {
        let n = ts.len();
        let lo = i.saturating_sub(SG_HALF_WIDTH);
        let hi = (i + SG_HALF_WIDTH + 1).min(n);
        let mut v = [0.0; 3];
        let mut a = [0.0; 3];
        for c in 0..3 {
            let col: Vec<f64> = ys[lo..hi].iter().map(|r| r[c]).collect();
            (_, v[c], a[c]) = quadratic_fit(&ts[lo..hi], &col, ts[i]);
        }
        (Vec3::from(v), Vec3::from(a))
    }

    pub fn from_samples(name: &str, rows: &[[f64; 4]]) -> SampledPath {
        let ts: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let ps: Vec<[f64; 3]> = rows.iter().map(|r| [r[1], r[2], r[3]]).collect();
        let states = (0..rows.len())
            .map(|i| {
                // Keep the measured position; the fit supplies the derivatives.
                let (v, a) = Self::derivatives(&ts, &ps, i);
                State {
                    t: ts[i],
                    p: Vec3::from(ps[i]),
                    v,
                    a,
                    o: Attitude::LEVEL,
                }
            })
            .collect();
        SampledPath {
            name: name.into(),
            states,
            oriented: false,
        }
    }

    /// Gives the samples the orientations `rpy` (degrees, one per sample): unwrapped
    /// ([`unwrap_degrees`]), kept as measured, differentiated as the positions are.
    pub fn turn(&mut self, rpy: &[[f64; 3]]) {
        let ts: Vec<f64> = self.states.iter().map(|s| s.t).collect();
        let rpy = unwrap_degrees(rpy);
        self.oriented = true;
        for (i, s) in self.states.iter_mut().enumerate() {
            let (rate, accel) = Self::derivatives(&ts, &rpy, i);
            s.o = Attitude {
                rpy: Vec3::from(rpy[i]),
                rate,
                accel,
            };
        }
    }
}

/// Angles (degrees) with every step between neighbours brought within ±180° by whole turns:
/// the shorter way round, so that they can be differentiated.
pub fn unwrap_degrees(rpy: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(rpy.len());
    for r in rpy {
        let mut u = *r;
        if let Some(prev) = out.last() {
            for c in 0..3 {
                let turns = ((u[c] - prev[c]) / 360.0).round();
                u[c] -= 360.0 * turns;
            }
        }
        out.push(u);
    }
    out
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

/// A path file's rows `t,x,y,z` and, where its header names them, its `roll,pitch,yaw`.
pub type Timed = (Vec<[f64; 4]>, Option<Vec<[f64; 3]>>);

/// Reads rows `t,x,y,z` (header required, columns in any order; every value finite; t
/// strictly increasing) and the optional `roll,pitch,yaw` columns, in one read of the file.
/// The error names the file, line and column.
pub fn read_txyz(path: &std::path::Path) -> Result<Timed> {
    use crate::io::points::{angles_of, parse_columns, read_text};
    let (name, text) = read_text(path)?;
    let rows = parse_columns(text.as_slice(), &name, ["t", "x", "y", "z"])?;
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
            "{name}: row {}: samples {} s apart; f64 positions cannot be \
                differenced at \
                spacings below {} s (acceleration error ε|p|/Δt² > \
                {MAX_DIFF_NOISE} m/s²)",
            i + 2,
            crate::io::num(rows[i + 1][0] - rows[i][0]),
            crate::io::num(h_min)
        )));
    }
    Ok((rows, angles_of(&text, &name)?))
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
        let lerp = |x: Vec3, y: Vec3| x + (y - x) * f;
        State {
            t,
            p: lerp(a.p, b.p),
            v: lerp(a.v, b.v),
            a: lerp(a.a, b.a),
            o: Attitude {
                rpy: lerp(a.o.rpy, b.o.rpy),
                rate: lerp(a.o.rate, b.o.rate),
                accel: lerp(a.o.accel, b.o.accel),
            },
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.span().0, self.span().1]
    }
    fn oriented(&self) -> bool {
        self.oriented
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
