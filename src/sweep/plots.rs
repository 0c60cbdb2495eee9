//! What every design map over (k, L_s) shares, for both robots' sweeps: the frame, the
//! overlays (unreachable candidates hatched, the feasible edge, the exact curve and optimum)
//! and the colour range.

use super::SweepPlan;
use crate::render::contour::level_segments;
use crate::render::{Overlays, Polyline, SliceView};

/// The frame of a map over (k, L_s): axes, ranges, the optimum's marker, the contour's name.
pub(crate) fn design_map_view(
    plan: &SweepPlan,
    title: String,
    marker: Option<((f64, f64), String)>,
    boundary_label: String,
) -> SliceView {
    let (nu, nv) = (plan.ks.len(), plan.lss.len());
    SliceView {
        title,
        u_label: "spring stiffness k (N/m)".into(),
        v_label: "spring free length L_s (m)".into(),
        u_range: (plan.ks[0], plan.ks[nu - 1]),
        v_range: (plan.lss[0], plan.lss[nv - 1]),
        v_down: false,
        boundary: Vec::new(),
        outlines: Vec::new(),
        // The optimum's numbers go into the legend, where no other label can overprint them.
        markers_label: marker.as_ref().map_or("design rule optimum".into(), |m| {
            format!("design rule optimum{}", m.1)
        }),
        markers: marker
            .into_iter()
            .map(|(p, _)| (p, String::new()))
            .collect(),
        boundary_label,
        outlines_label: String::new(),
        equal_aspect: false,
        extras: Default::default(),
    }
}

/// What every design map over (k, L_s) shows besides its colours, for either robot: candidates
/// whose task is not fully reachable hatched (with a key), the feasible candidates' outline,
/// the exact curve k_min(L_s) of `design_curve.csv` (`curve`: (L_s, k_min) where some k works,
/// NaN where none) and its optimum, and a statement when no candidate is feasible.
pub(crate) fn design_overlays(
    plan: &SweepPlan,
    reachable: &[bool],
    feasible: &[bool],
    curve: &[(f64, f64)],
    exact: Option<((f64, f64), String)>,
) -> Overlays {
    let (nu, nv) = (plan.ks.len(), plan.lss.len());
    let flags: Vec<f64> = feasible.iter().map(|&f| f64::from(u8::from(f))).collect();
    let du = if nu > 1 {
        (plan.ks[nu - 1] - plan.ks[0]) / (nu - 1) as f64
    } else {
        1.0
    };
    let dv = if nv > 1 {
        (plan.lss[nv - 1] - plan.lss[0]) / (nv - 1) as f64
    } else {
        1.0
    };
    let outline: Vec<Vec<(f64, f64)>> = level_segments(&flags, nu, nv, 0.5)
        .iter()
        .map(|s| {
            s.iter()
                .map(|&(a, b)| (plan.ks[0] + a * du, plan.lss[0] + b * dv))
                .collect()
        })
        .collect();
    let mut paths: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(ls, k) in curve {
        match (k.is_finite(), paths.last_mut()) {
            (true, Some(p)) => p.push((k, ls)),
            (false, Some(p)) if !p.is_empty() => paths.push(Vec::new()),
            _ => {}
        }
    }
    paths.retain(|p| !p.is_empty());
    let mut lines = Vec::new();
    if !outline.is_empty() {
        lines.push(Polyline {
            label: "edge of the feasible candidates".into(),
            color: [0, 110, 40],
            width: 3,
            paths: outline,
        });
    }
    if !paths.is_empty() {
        lines.push(Polyline {
            label: "exact k_min(L_s) (k continuous)".into(),
            color: [0, 70, 200],
            width: 2,
            paths,
        });
    }
    Overlays {
        lines,
        points_label: exact.as_ref().map_or(String::new(), |e| {
            format!("exact optimum (k continuous){}", e.1)
        }),
        points: exact.into_iter().map(|(p, _)| (p, String::new())).collect(),
        grey_label: None,
        hatched: Some((
            reachable.iter().map(|&r| !r).collect(),
            "task not fully reachable".into(),
        )),
        note: (!feasible.iter().any(|&f| f))
            .then(|| "no candidate is feasible (summary.json: no_feasible_design)".into()),
    }
}

/// The colour range of a design map: over the candidates whose task is reachable (an outlier
/// among the others would flatten their colours), over every finite value when none is.
pub(crate) fn shown_range(values: &[f64], reachable: &[bool]) -> (f64, f64) {
    let range = |all: bool| {
        values
            .iter()
            .zip(reachable)
            .filter(|(v, &r)| (all || r) && v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (&v, _)| {
                (a.min(v), b.max(v))
            })
    };
    match range(false) {
        (lo, hi) if lo <= hi => (lo, hi),
        _ => range(true),
    }
}
