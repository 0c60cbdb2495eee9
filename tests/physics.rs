//! The f64 reference physics against independent truths: Newton's law, the 120° symmetry of
//! the three groups, sampled bounds converging to the exact ones from inside, hand-derived
//! values on the base axis, the reachability limits and the singularity rule.

mod common;

use approx::assert_relative_eq;
use common::{in_range_position, Rng};
use wsmap::model::{Accel, Design, Mechanism, Requirements};
use wsmap::physics::*;
use wsmap::workspace::directions::fibonacci_sphere;

fn setup() -> (Mechanism, Design, Requirements) {
    (
        Mechanism::default(),
        Design::default(),
        Requirements::default(),
    )
}

#[test]
fn newton_law_holds_for_the_directions_that_attain_each_bound() {
    let (mech, design, req) = setup();
    let winches = winch_points(&mech);
    let mut rng = Rng::new(1);
    let a = req.accel.value;
    let mut checked = 0;
    for _ in 0..2000 {
        let p = in_range_position(&mut rng, &mech, &design);
        let geom = pose_geometry(&winches, &p);
        let terms = terms_from_geometry(&mech, &geom, &Directions::Exact);
        let ev = evaluate_candidate(&mech, &design, &req, &terms);
        if !ev.reachable {
            continue;
        }
        checked += 1;
        for i in 0..3 {
            // T_i is least for ε = −w_i/|w_i| and largest for ε = +w_i/|w_i|.
            for (sign, bound) in [(-1.0, ev.t_lo[i]), (1.0, ev.t_hi[i])] {
                let eps = geom.w[i].normalize() * sign;
                let accel = eps * a;
                let t = tensions(&mech, &design, &geom, &accel);
                let r = newton_residual(&mech, &design, &geom, &t, &accel);
                assert!(r.norm() < 1e-9, "residual {} N at {p}", r.norm());
                assert_relative_eq!(t[i], bound, epsilon = 1e-9, max_relative = 1e-12);
            }
        }
    }
    assert!(checked > 500, "only {checked} reachable samples");
}

#[test]
fn no_direction_beats_the_exact_bounds() {
    let (mech, design, req) = setup();
    let winches = winch_points(&mech);
    let mut rng = Rng::new(2);
    for _ in 0..200 {
        let p = in_range_position(&mut rng, &mech, &design);
        let geom = pose_geometry(&winches, &p);
        let ev = evaluate_candidate(
            &mech,
            &design,
            &req,
            &terms_from_geometry(&mech, &geom, &Directions::Exact),
        );
        for _ in 0..50 {
            let t = tensions(&mech, &design, &geom, &(rng.unit() * req.accel.value));
            for i in 0..3 {
                assert!(t[i] >= ev.t_lo[i] - 1e-9 && t[i] <= ev.t_hi[i] + 1e-9);
            }
        }
    }
}

#[test]
fn inverse_rows_match_an_independent_matrix_inverse() {
    let (mech, design, _) = setup();
    let winches = winch_points(&mech);
    let mut rng = Rng::new(3);
    for _ in 0..500 {
        let p = in_range_position(&mut rng, &mech, &design);
        let geom = pose_geometry(&winches, &p);
        let inv = jacobian(&geom.u).try_inverse().unwrap();
        for i in 0..3 {
            assert_relative_eq!(
                geom.w[i],
                inv.row(i).transpose(),
                max_relative = 1e-12,
                epsilon = 1e-12
            );
        }
        assert_relative_eq!(
            geom.det_u,
            jacobian(&geom.u).determinant(),
            max_relative = 1e-12
        );
    }
}

#[test]
fn rotating_by_120_degrees_permutes_the_groups() {
    let (mech, design, req) = setup();
    let mut rng = Rng::new(4);
    for dirs in [Directions::Exact, Directions::Sampled(Vec::new())] {
        for _ in 0..300 {
            let p = in_range_position(&mut rng, &mech, &design);
            // A direction set symmetric under the rotation: a random set and its two rotations.
            let dirs = match &dirs {
                Directions::Exact => Directions::Exact,
                Directions::Sampled(_) => {
                    let base: Vec<Vec3> = (0..5).map(|_| rng.unit()).collect();
                    let mut all = base.clone();
                    all.extend(base.iter().map(|d| rotate_z(d, 120.0)));
                    all.extend(base.iter().map(|d| rotate_z(d, -120.0)));
                    Directions::Sampled(all)
                }
            };
            let e0 = evaluate(&mech, &design, &req, &dirs, &p);
            let e1 = evaluate(&mech, &design, &req, &dirs, &rotate_z(&p, 120.0));
            let e2 = evaluate(&mech, &design, &req, &dirs, &rotate_z(&p, -120.0));
            // p' = Rz(+120°) p: group i of p' sees what group i+1 of p sees.
            for i in 0..3 {
                let j = (i + 1) % 3;
                let k = (i + 2) % 3;
                assert_relative_eq!(e1.len[i], e0.len[j], max_relative = 1e-12);
                assert_relative_eq!(e1.t_lo[i], e0.t_lo[j], max_relative = 1e-9, epsilon = 1e-9);
                assert_relative_eq!(e1.t_hi[i], e0.t_hi[j], max_relative = 1e-9, epsilon = 1e-9);
                assert_relative_eq!(e2.t_lo[i], e0.t_lo[k], max_relative = 1e-9, epsilon = 1e-9);
                assert_relative_eq!(e2.t_hi[i], e0.t_hi[k], max_relative = 1e-9, epsilon = 1e-9);
            }
            assert_relative_eq!(
                e1.accel_max,
                e0.accel_max,
                max_relative = 1e-9,
                epsilon = 1e-9
            );
            assert_eq!(e1.reachable, e0.reachable);
        }
    }
}

#[test]
fn sampled_bounds_lie_inside_the_exact_ones_and_converge() {
    let (mech, design, req) = setup();
    let winches = winch_points(&mech);
    let mut rng = Rng::new(5);
    let ns = [16, 64, 256, 1024, 4096, 16384];
    let sets: Vec<Directions> = ns
        .iter()
        .map(|&n| Directions::Sampled(fibonacci_sphere(n)))
        .collect();
    let mut worst = vec![0.0f64; ns.len()];
    for _ in 0..100 {
        let p = in_range_position(&mut rng, &mech, &design);
        let exact = evaluate(&mech, &design, &req, &Directions::Exact, &p);
        for (s, set) in sets.iter().enumerate() {
            let e = evaluate_candidate(&mech, &design, &req, &pose_terms(&mech, &winches, set, &p));
            for i in 0..3 {
                assert!(e.t_lo[i] >= exact.t_lo[i] - 1e-9, "sampled min below exact");
                assert!(e.t_hi[i] <= exact.t_hi[i] + 1e-9, "sampled max above exact");
                let gap = (e.t_lo[i] - exact.t_lo[i]).max(exact.t_hi[i] - e.t_hi[i]);
                worst[s] = worst[s].max(gap);
            }
            // Fewer directions constrain less: more capability (when rest meets the limits).
            if exact.accel_max >= 0.0 {
                assert!(e.accel_max >= exact.accel_max - 1e-9);
            }
        }
    }
    // Monotone convergence and the expected rate: the gap of a support function sampled with
    // spacing ~ √(4π/N) shrinks like 1/N (second order in the angle).
    for s in 1..ns.len() {
        assert!(worst[s] < worst[s - 1], "{worst:?}");
    }
    assert!(worst[ns.len() - 1] < 0.02, "{worst:?}");
    assert!(worst[0] / worst[ns.len() - 1] > 200.0, "{worst:?}");
}

#[test]
fn hand_derived_values_on_the_base_axis() {
    // On x = y = 0 the three groups are equal. With ρ = √(R² + z²) and p = z:
    //   rows of U⁻¹: w_i = 2ρ/(3R²) c_i − ρ/(3z) e_z, |w_i| = (ρ/3)√(4/R² + 1/z²);
    //   rest tension T⁰ = (F_k + m g) ρ / (3z);  bounds T⁰ ∓ m a |w_i|;
    //   capability a = (T⁰ − f_min) / (m |w_i|).
    let (mech, design, req) = setup();
    let (r, m, g, a) = (mech.base_radius, mech.mass, mech.gravity, req.accel.value);
    for z in [0.71, 0.8, 0.875, 0.95, 0.999] {
        let e = evaluate(
            &mech,
            &design,
            &req,
            &Directions::Exact,
            &Vec3::new(0.0, 0.0, z),
        );
        let rho = (r * r + z * z).sqrt();
        let fk = design.k * (design.ls + mech.rod_length - z);
        let t0 = (fk + m * g) * rho / (3.0 * z);
        let wn = rho / 3.0 * (4.0 / (r * r) + 1.0 / (z * z)).sqrt();
        for i in 0..3 {
            assert_relative_eq!(e.len[i], rho, max_relative = 1e-14);
            assert_relative_eq!(e.t_lo[i], t0 - m * a * wn, max_relative = 1e-12);
            assert_relative_eq!(e.t_hi[i], t0 + m * a * wn, max_relative = 1e-12);
        }
        assert_relative_eq!(
            e.accel_max,
            (t0 - req.fmin) / (m * wn),
            max_relative = 1e-12
        );
        assert_relative_eq!(e.spring_force, fk, max_relative = 1e-14);
    }
    // The paper's design at its initial position h = 0.95 m, worked by hand:
    // ρ = 0.996243, F_k = 65 N, T⁰ = 24.779 N, |w| = 2.24134, T_min = −41.183 N at 5 g.
    let e = evaluate(
        &mech,
        &design,
        &req,
        &Directions::Exact,
        &Vec3::new(0.0, 0.0, 0.95),
    );
    assert!((e.t_min - (-41.1826)).abs() < 1e-3, "{}", e.t_min);
    assert!(e.reachable && !e.feasible);
}

#[test]
fn no_downward_acceleration_above_g_at_the_free_length() {
    // MODEL.md §7: at |p| = p_max the spring force is zero and every cable pulls up, so a
    // downward acceleration a > g needs negative tensions.
    let (mech, design, _) = setup();
    let winches = winch_points(&mech);
    let pmax = design.leg_max(&mech);
    for deg in [0.0, 10.0, 30.0, 44.0] {
        let th = f64::to_radians(deg);
        let p = Vec3::new(pmax * th.sin(), 0.0, pmax * th.cos());
        let geom = pose_geometry(&winches, &p);
        let t = tensions(
            &mech,
            &design,
            &geom,
            &Vec3::new(0.0, 0.0, 1.01 * mech.gravity),
        );
        assert!(t.iter().any(|&ti| ti < 0.0), "{t:?} at {deg}°");
    }
}

#[test]
fn acceleration_capability_is_where_the_bound_meets_the_limit() {
    let (mech, design, _) = setup();
    let mut rng = Rng::new(6);
    for fmax in [None, Some(150.0)] {
        for _ in 0..300 {
            let p = in_range_position(&mut rng, &mech, &design);
            let req = Requirements {
                accel: Accel::from_mps2(0.0),
                fmin: 10.0,
                fmax,
                ..Default::default()
            };
            let cap = evaluate(&mech, &design, &req, &Directions::Exact, &p).accel_max;
            if !(cap > 0.0 && cap.is_finite()) {
                continue;
            }
            let at = |a: f64| {
                let r = Requirements {
                    accel: Accel::from_mps2(a),
                    ..req
                };
                evaluate(&mech, &design, &r, &Directions::Exact, &p)
            };
            let e = at(cap);
            let slack = (e.t_min - 10.0)
                .abs()
                .min(fmax.map_or(f64::INFINITY, |f| (e.t_max - f).abs()));
            assert!(slack < 1e-9, "no limit active at the capability: {slack}");
            assert!(at(cap * 0.999).feasible || !at(0.0).reachable);
            assert!(!at(cap * 1.001).feasible);
        }
    }
}

#[test]
fn reachability_at_the_spring_range_and_swing_limits() {
    let (mech, design, _) = setup();
    let req = Requirements {
        fmin: 0.0,
        ..Requirements::default()
    };
    let (pmin, pmax) = (design.leg_min(&mech), design.leg_max(&mech));
    let eval = |p: Vec3| evaluate(&mech, &design, &req, &Directions::Exact, &p);
    let axis = |z: f64| Vec3::new(0.0, 0.0, z);
    // The boundary rule (LIMIT_TOL = 1e-6 of the limit): on a limit and within the tolerance
    // beyond it is inside; twice the tolerance beyond is outside.
    assert_eq!(LIMIT_TOL, 1e-6);
    for f in [1.0 + 1e-12, 1.0, 1.0 - 1e-9, 1.0 - 0.9e-6] {
        assert!(eval(axis(pmin * f)).reachable, "p_min × {f}");
    }
    assert!(!eval(axis(pmin * (1.0 - 2e-6))).reachable);
    for f in [1.0 - 1e-12, 1.0, 1.0 + 1e-9, 1.0 + 0.9e-6] {
        assert!(eval(axis(pmax * f)).reachable, "p_max × {f}");
    }
    assert!(!eval(axis(pmax * (1.0 + 2e-6))).reachable);
    let leg = 0.5 * (pmin + pmax);
    let at_angle = |deg: f64| {
        let t = f64::to_radians(deg);
        Vec3::new(leg * t.sin() * 0.6, leg * t.sin() * 0.8, leg * t.cos())
    };
    assert!(eval(at_angle(44.999)).reachable);
    assert!(!eval(at_angle(45.001)).reachable);
    // Above the base (z < 0): outside the swing cone.
    assert!(!eval(Vec3::new(0.0, 0.0, -0.8)).reachable);
}

#[test]
fn singular_poses_are_flagged_never_returned_as_numbers() {
    let (mech, design, req) = setup();
    let winches = winch_points(&mech);
    let cases = [
        (Vec3::zeros(), Singularity::LegZero),
        (winches[1], Singularity::AtWinch),
        (Vec3::new(0.1, 0.05, 0.0), Singularity::Coplanar),
        (Vec3::new(0.5, -0.7, 1e-12), Singularity::Coplanar),
    ];
    for (p, why) in cases {
        let e = evaluate(&mech, &design, &req, &Directions::Exact, &p);
        assert_eq!(e.singular, Some(why), "{p}");
        assert!(e.t_lo.iter().chain(&e.t_hi).all(|t| t.is_nan()));
        assert!(e.accel_max.is_nan() && e.t_min.is_nan());
        assert!(!e.reachable && !e.feasible);
    }
    // Just off the base plane U is invertible and the closed form still accurate.
    let p = Vec3::new(0.1, 0.05, 1e-6);
    let geom = pose_geometry(&winches, &p);
    assert!(geom.singular.is_none());
    let accel = Vec3::new(3.0, -1.0, 2.0);
    let t = tensions(&mech, &design, &geom, &accel);
    let r = newton_residual(&mech, &design, &geom, &t, &accel);
    let scale = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        r.norm() < 1e-12 * scale,
        "residual {} at tension scale {scale}",
        r.norm()
    );
}

/// The singularity rule in its order (|p|, then every ρ_i, then det U; NaN fails each test)
/// on values on, beside and across the thresholds, and NaN in every place.
#[test]
fn the_singularity_rule_goes_in_order_and_fails_nan() {
    let in_order = |leg: f64, len: &[f64; 3], det: f64| {
        if leg.is_nan() || leg < LENGTH_EPS {
            Some(Singularity::LegZero)
        } else if len.iter().any(|&l| l.is_nan() || l < LENGTH_EPS) {
            Some(Singularity::AtWinch)
        } else if det.is_nan() || det.abs() < DET_EPS {
            Some(Singularity::Coplanar)
        } else {
            None
        }
    };
    let e = LENGTH_EPS;
    let lengths = [
        f64::NAN,
        -1.0,
        0.0,
        e.next_down(),
        e,
        e.next_up(),
        0.3,
        f64::INFINITY,
    ];
    let d = DET_EPS;
    let dets = [
        f64::NAN,
        -1.0,
        -d,
        (-d).next_up(),
        0.0,
        -0.0,
        d.next_down(),
        d,
        2.0,
    ];
    let mut seen = std::collections::HashSet::new();
    for &leg in &lengths {
        for (x, &a) in lengths.iter().enumerate() {
            for &b in &lengths[x % 3..] {
                for &c in &lengths[(x + 2) % 5..] {
                    for len in [[a, b, c], [c, a, b], [b, c, a]] {
                        for &det in &dets {
                            let want = in_order(leg, &len, det);
                            assert_eq!(singularity(leg, &len, det), want, "{leg} {len:?} {det}");
                            seen.insert(format!("{want:?}"));
                        }
                    }
                }
            }
        }
    }
    assert_eq!(seen.len(), 4, "every outcome: {seen:?}");
}

/// Over every direction a pose's −lo is its hi to the bit, so its terms' two reciprocal rates
/// are one number: `inv_lo` is the reciprocal rate of −lo as defined, at regular, singular
/// and far positions.
#[test]
fn the_exact_directions_reciprocal_rates_are_those_of_minus_lo_and_hi() {
    let (mut mech, _, _) = setup();
    let mut rng = Rng::new(7);
    for case in 0..4000 {
        mech.mass = [1.0, 0.37, 1e-6, 1e9][case % 4];
        let winches = winch_points(&mech);
        let p = match case % 5 {
            0 => winches[case % 3],
            1 => Vec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.0),
            _ => Vec3::new(
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-0.5, 2.0),
            ),
        };
        let t = pose_terms(&mech, &winches, &Directions::Exact, &p);
        for i in 0..3 {
            let want = reciprocal_rate(-t.lo[i]);
            assert_eq!(t.inv_lo[i].to_bits(), want.to_bits(), "{p} group {i}");
            assert_eq!(t.inv_hi[i].to_bits(), reciprocal_rate(t.hi[i]).to_bits());
        }
    }
}
