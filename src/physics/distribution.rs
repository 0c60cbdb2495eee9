//! The tension distribution of a general cable robot (docs/MODEL.md §10.4). With more than
//! three cables the tensions that make a wrench w (U T = w) are not unique; wsmap takes the
//! **least 2-norm** tensions inside the box:
//!
//! ```text
//! minimise ½ |T|²  subject to  U T = w,  f_min ≤ T_i ≤ f_max
//! ```
//!
//! a strictly convex QP, so the answer is unique and continuous along a trajectory. Its KKT
//! conditions say T = clamp(Uᵀλ, f_min, f_max) for a multiplier λ ∈ R^D: each cable is free
//! (T_i = u_i·λ), at f_min (u_i·λ ≤ f_min) or at f_max (u_i·λ ≥ f_max). Given which cables
//! are at a bound (the active set), λ solves the D × D system Σ_free u_i u_iᵀ λ = w − Σ_bound
//! u_i T_i, and the conditions can be checked exactly. D is the wrench space's dimension: 3
//! for a translating platform (u_i the unit cable directions, `Vec3`), 6 for a rigid one (u_i
//! its cables' scaled unit wrenches, docs/MODEL.md §11) — one solver for both.
//! [`least_norm`] tries the active set it is given (a trajectory's previous sample), else
//! solves the QP with the interior-point solver `clarabel`, reads the active set off its
//! answer and solves that exactly
//! ("polishing": U T = w then holds to rounding, which the forward-dynamics check needs).
//! Whether any T exists at all is the hyperplane-shifting test ([`super::cables`]): w inside the
//! zonotope of the box.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Where one cable's tension sits in the least-norm solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Free,
    Lower,
    Upper,
}

/// How the returned tensions were found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Found {
    /// The given active set met the KKT conditions (no QP solved).
    ActiveSet,
    /// The QP solved by clarabel, then polished on its active set.
    Polished,
    /// The QP solved by clarabel; polishing failed (a degenerate active set), so U T = w
    /// holds to the solver's tolerance only.
    InteriorPoint,
    /// No bounds at all ([`least_norm_unbounded`]).
    Unbounded,
}

/// A tension distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution {
    pub tension: Vec<f64>,
    pub bounds: Vec<Bound>,
    pub found: Found,
}

/// The most cables near a bound whose 2^k readings polishing tries.
const MAX_FENCE: usize = 10;

/// The relative tolerance of the KKT checks (of the size of the wrench and the bounds).
const KKT_REL: f64 = 1e-9;

fn scale<const D: usize>(w: &SVector<f64, D>, fmin: f64, fmax: f64) -> f64 {
    let mut s = w.norm().max(fmin).max(1.0);
    if fmax.is_finite() {
        s = s.max(fmax);
    }
    s
}

/// The exact least-norm tensions for a given active set, if it meets the KKT conditions:
/// λ from Σ_free u_i u_iᵀ λ = w − Σ_bound u_i T_i; every free tension inside the box, every
/// bound one on the right side of u_i·λ. `None` when a condition fails or the free cables
/// span less than a plane.
pub fn solve_active_set<const D: usize>(
    u: &[SVector<f64, D>],
    w: &SVector<f64, D>,
    fmin: f64,
    fmax: f64,
    bounds: &[Bound],
) -> Option<Vec<f64>> {
    let tol = KKT_REL * scale(w, fmin, fmax);
    let mut m = SMatrix::<f64, D, D>::from_element(0.0);
    let mut r = *w;
    for (uk, b) in u.iter().zip(bounds) {
        match b {
            Bound::Free => m += uk * uk.transpose(),
            Bound::Lower => r -= uk * fmin,
            Bound::Upper if fmax.is_finite() => r -= uk * fmax,
            Bound::Upper => return None,
        }
    }
    let lambda = multiplier(&m, &r, u, bounds, fmin, fmax, tol)?;
    let mut t = Vec::with_capacity(u.len());
    for (uk, b) in u.iter().zip(bounds) {
        let s = uk.dot(&lambda);
        let ok = match b {
            Bound::Free => s >= fmin - tol && s <= fmax + tol,
            Bound::Lower => s <= fmin + tol,
            Bound::Upper => s >= fmax - tol,
        };
        if !ok {
            return None;
        }
        t.push(match b {
            Bound::Free => s.clamp(fmin, fmax),
            Bound::Lower => fmin,
            Bound::Upper => fmax,
        });
    }
    Some(t)
}

/// Every KKT point, by trying all 3ⁿ active sets with [`solve_active_set`]: the brute-force
/// reference [`least_norm`] is held to in the tests (exponential in n: for a few cables).
/// Each point found gives the same tensions (the QP is strictly convex; a cable exactly at a
/// bound may pass both ways).
pub fn all_kkt_points<const D: usize>(
    u: &[SVector<f64, D>],
    w: &SVector<f64, D>,
    fmin: f64,
    fmax: f64,
) -> Vec<Vec<f64>> {
    let n = u.len();
    (0..3usize.pow(n as u32))
        .filter_map(|code| {
            let b: Vec<Bound> = (0..n)
                .map(|i| match code / 3usize.pow(i as u32) % 3 {
                    0 => Bound::Free,
                    1 => Bound::Lower,
                    _ => Bound::Upper,
                })
                .collect();
            solve_active_set(u, w, fmin, fmax, &b)
        })
        .collect()
}

/// The KKT multiplier λ for the active set: the solution of M λ = r (M = Σ_free u_i u_iᵀ)
/// when the free cables span the wrench space. When they span a hyperplane (normal n: in 3-D
/// two free cables, or coplanar ones), r must lie in it and λ = λ₀ + s n for any s that puts
/// every bound cable on its side (u_i·λ ≤ f_min at f_min, ≥ f_max at f_max): a 1-D interval,
/// checked here; the free tensions u_i·λ do not depend on s. `None` otherwise (a lower span:
/// the interior point's tensions then stand, `Found::InteriorPoint`).
fn multiplier<const D: usize>(
    m: &SMatrix<f64, D, D>,
    r: &SVector<f64, D>,
    u: &[SVector<f64, D>],
    bounds: &[Bound],
    fmin: f64,
    fmax: f64,
    tol: f64,
) -> Option<SVector<f64, D>> {
    // The eigen-decomposition of the D × D matrix (nalgebra's is the same algorithm for any
    // size; dynamic storage spares the type-level dimension arithmetic).
    let md = DMatrix::from_column_slice(D, D, m.as_slice());
    let eig = md.clone().symmetric_eigen();
    let mut order: [usize; D] = std::array::from_fn(|k| k);
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let e = order.map(|k| eig.eigenvalues[k]);
    let v =
        order.map(|k| SVector::<f64, D>::from_iterator(eig.eigenvectors.column(k).iter().copied()));
    let top = e[D - 1];
    if top.is_nan() || top <= 0.0 {
        return None;
    }
    if e[0] > 1e-10 * top {
        let x = md
            .cholesky()?
            .solve(&DVector::from_column_slice(r.as_slice()));
        return Some(SVector::from_iterator(x.iter().copied()));
    }
    if e[1].is_nan() || e[1] <= 1e-10 * top {
        return None;
    }
    let n = v[0];
    if r.dot(&n).abs() > tol {
        return None;
    }
    let lambda0: SVector<f64, D> = (1..D).map(|k| v[k] * (v[k].dot(r) / e[k])).sum();
    // s in [lo, hi] from the bound cables' conditions a + s b ≤ c (or ≥).
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (uk, b) in u.iter().zip(bounds) {
        let (a, slope) = (uk.dot(&lambda0), uk.dot(&n));
        // The condition as slope · s ≤ room.
        let (slope, room) = match b {
            Bound::Free => continue,
            Bound::Lower => (slope, fmin + tol - a),
            Bound::Upper => (-slope, a - (fmax - tol)),
        };
        if slope.abs() <= 1e-12 {
            if room < 0.0 {
                return None;
            }
        } else if slope > 0.0 {
            hi = hi.min(room / slope);
        } else {
            lo = lo.max(room / slope);
        }
    }
    if lo > hi {
        return None;
    }
    let s = if lo.is_finite() && hi.is_finite() {
        0.5 * (lo + hi)
    } else if lo.is_finite() {
        lo
    } else if hi.is_finite() {
        hi
    } else {
        0.0
    };
    Some(lambda0 + n * s)
}

/// The least 2-norm tensions in [`fmin`, `fmax`] (`fmax` +∞ for none) with U T = `w`, `u` the
/// unit cable directions; `guess` an active set to try first. `None` when no tensions in the
/// box make `w` (the QP is infeasible).
pub fn least_norm<const D: usize>(
    u: &[SVector<f64, D>],
    w: &SVector<f64, D>,
    fmin: f64,
    fmax: f64,
    guess: Option<&[Bound]>,
) -> Option<Distribution> {
    if let Some(g) = guess.filter(|g| g.len() == u.len()) {
        if let Some(tension) = solve_active_set(u, w, fmin, fmax, g) {
            return Some(Distribution {
                tension,
                bounds: g.to_vec(),
                found: Found::ActiveSet,
            });
        }
    }
    let t = interior_point(u, w, fmin, fmax)?;
    // The cables the interior point leaves near a bound: each may be at it or just free
    // (degenerate optima sit on the fence); try every combination, nearest reading first.
    let near = 1e-4 * scale(w, fmin, fmax);
    let side = |ti: f64| {
        if ti - fmin <= near {
            Bound::Lower
        } else if fmax.is_finite() && fmax - ti <= near {
            Bound::Upper
        } else {
            Bound::Free
        }
    };
    let nearest: Vec<Bound> = t.iter().map(|&ti| side(ti)).collect();
    let fence: Vec<usize> = (0..t.len())
        .filter(|&k| nearest[k] != Bound::Free)
        .collect();
    if fence.len() <= MAX_FENCE {
        for mask in 0..1usize << fence.len() {
            let mut bounds = nearest.clone();
            for (bit, &k) in fence.iter().enumerate() {
                if mask >> bit & 1 == 1 {
                    bounds[k] = Bound::Free;
                }
            }
            if let Some(tension) = solve_active_set(u, w, fmin, fmax, &bounds) {
                return Some(Distribution {
                    tension,
                    bounds,
                    found: Found::Polished,
                });
            }
        }
    }
    let bounds = nearest;
    Some(Distribution {
        tension: t.iter().map(|&ti| ti.clamp(fmin, fmax)).collect(),
        bounds,
        found: Found::InteriorPoint,
    })
}

/// The least 2-norm tensions with U T = `w` and no bounds, T = Uᵀ (U Uᵀ)⁻¹ w (for three
/// cables the unique T = U⁻¹ w); `None` when the cables do not span space.
pub fn least_norm_unbounded<const D: usize>(
    u: &[SVector<f64, D>],
    w: &SVector<f64, D>,
) -> Option<Vec<f64>> {
    let m: SMatrix<f64, D, D> = u.iter().map(|uk| uk * uk.transpose()).sum();
    let md = DMatrix::from_column_slice(D, D, m.as_slice());
    let e = md.clone().symmetric_eigenvalues();
    if e.min().is_nan() || e.min() <= 1e-10 * e.max() {
        return None;
    }
    let x = md
        .cholesky()?
        .solve(&DVector::from_column_slice(w.as_slice()));
    let lambda = SVector::<f64, D>::from_iterator(x.iter().copied());
    Some(u.iter().map(|uk| uk.dot(&lambda)).collect())
}

/// The QP by clarabel: variables T (n), cost ½ TᵀT, cones: U T = w (zero cone), then
/// T ≤ f_max (if finite) and −T ≤ −f_min (non-negative cone on b − A T).
fn interior_point<const D: usize>(
    u: &[SVector<f64, D>],
    w: &SVector<f64, D>,
    fmin: f64,
    fmax: f64,
) -> Option<Vec<f64>> {
    let n = u.len();
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..D {
        for (k, uk) in u.iter().enumerate() {
            rows.push(r);
            cols.push(k);
            vals.push(uk[r]);
        }
    }
    let mut b: Vec<f64> = w.iter().copied().collect();
    let mut row = D;
    for k in 0..n {
        if fmax.is_finite() {
            rows.push(row);
            cols.push(k);
            vals.push(1.0);
            b.push(fmax);
            row += 1;
        }
        rows.push(row);
        cols.push(k);
        vals.push(-1.0);
        b.push(-fmin);
        row += 1;
    }
    let a = CscMatrix::new_from_triplets(row, n, rows, cols, vals);
    let p = CscMatrix::new_from_triplets(n, n, (0..n).collect(), (0..n).collect(), vec![1.0; n]);
    let q = vec![0.0; n];
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(D), NonnegativeConeT(row - D)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x.clone()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::Vec3;

    /// Every active set (3ⁿ of them) against the KKT check: each that passes gives the same
    /// tensions (the QP is strictly convex; a cable exactly at a bound may pass both ways),
    /// and they are what `least_norm` returns.
    #[test]
    fn least_norm_is_the_one_kkt_point() {
        let u: Vec<Vec3> = [
            [1.0, 0.2, -1.0],
            [-0.7, 0.9, -1.0],
            [-0.5, -1.0, -0.8],
            [0.8, -0.6, -1.2],
            [0.1, 0.1, 1.0],
        ]
        .iter()
        .map(|a| Vec3::from(*a).normalize())
        .collect();
        for (w, fmin, fmax) in [
            (Vec3::new(0.0, 0.0, -20.0), 1.0, 40.0),
            (Vec3::new(3.0, -2.0, -20.0), 5.0, 12.0),
            (Vec3::new(-6.0, 1.0, -9.0), 0.5, f64::INFINITY),
        ] {
            let passing = all_kkt_points(&u, &w, fmin, fmax);
            assert!(!passing.is_empty(), "{w:?}");
            let d = least_norm(&u, &w, fmin, fmax, None).unwrap();
            assert_eq!(d.found, Found::Polished);
            for t in &passing {
                for (a, b) in t.iter().zip(&d.tension) {
                    assert!((a - b).abs() < 1e-9, "{t:?} vs {:?}", d.tension);
                }
            }
            let made: Vec3 = u.iter().zip(&d.tension).map(|(uk, t)| uk * *t).sum();
            assert!((made - w).norm() < 1e-12 * w.norm(), "{made:?} vs {w:?}");
        }
    }

    /// The same in the 6-D wrench space of a rigid platform (eight cables): every KKT point of
    /// the 3⁸ active sets gives `least_norm`'s tensions, which make the wrench.
    #[test]
    fn least_norm_in_six_dimensions_is_the_one_kkt_point() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..4 {
            let u: Vec<SVector<f64, 6>> = (0..8)
                .map(|_| {
                    let mut v = SVector::<f64, 6>::from_fn(|_, _| next());
                    v[2] -= 1.5; // cables pulling up, as a hanging platform's
                    v.normalize()
                })
                .collect();
            // A wrench the cables make with tensions inside the box.
            let t0: Vec<f64> = (0..8).map(|_| 20.0 + 10.0 * next()).collect();
            let w: SVector<f64, 6> = u.iter().zip(&t0).map(|(uk, t)| uk * *t).sum();
            let (fmin, fmax) = (5.0, if case % 2 == 0 { 40.0 } else { f64::INFINITY });
            let d = least_norm(&u, &w, fmin, fmax, None).unwrap();
            let made: SVector<f64, 6> = u.iter().zip(&d.tension).map(|(uk, t)| uk * *t).sum();
            assert!((made - w).norm() < 1e-10 * w.norm(), "{made:?} vs {w:?}");
            let passing = all_kkt_points(&u, &w, fmin, fmax);
            assert!(!passing.is_empty());
            for t in &passing {
                for (a, b) in t.iter().zip(&d.tension) {
                    assert!((a - b).abs() < 1e-8, "{t:?} vs {:?}", d.tension);
                }
            }
            let norm = |t: &[f64]| t.iter().map(|v| v * v).sum::<f64>();
            assert!(norm(&d.tension) <= norm(&t0) + 1e-9);
        }
    }
}
