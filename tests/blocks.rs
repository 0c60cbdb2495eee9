//! The sweep's one pass over a task's points computes a block of positions at a time
//! (`physics::block`, vectorised) and keeps only the best starts of each search
//! (`sweep::continuous::Starts`): each against what it replaces, bit for bit.

mod common;

use common::Rng;
use wsmap::model::{Accel, Design, Mechanism, Requirements};
use wsmap::physics::block::{TermsBlock, LANES};
use wsmap::physics::{
    candidate_tensions, classify, in_spring_range, pose_k, pose_terms, spring_force, winch_points,
    Directions, PoseTerms, RobotTerms, Vec3,
};
use wsmap::sweep::continuous::{sup_of_values, Starts};
use wsmap::workspace::directions::fibonacci_sphere;

/// Every field's bits (NaN equal to NaN).
fn bits(t: &PoseTerms) -> Vec<u64> {
    let mut v = vec![t.leg.to_bits()];
    for a in [t.len, t.share, t.weight, t.lo, t.hi, t.inv_lo, t.inv_hi] {
        v.extend(a.map(f64::to_bits));
    }
    v.push(u64::from(t.swing_ok));
    v.push(t.singular.map_or(0, |s| 1 + s as u64));
    v
}

/// Positions a sweep meets, and its edges: the base centre, the base plane, a winch point, the
/// spring's free length, the swing limit; a count that is not a multiple of the block.
fn positions(mech: &Mechanism, rng: &mut Rng) -> Vec<Vec3> {
    let c = winch_points(mech);
    let mut p = vec![
        Vec3::zeros(),
        Vec3::new(0.05, -0.02, 0.0),
        c[1],
        Vec3::new(0.0, 0.0, 1.0 + mech.rod_length),
        Vec3::new(0.7, 0.0, 0.7),
    ];
    while p.len() < 3 * LANES + 17 {
        p.push(Vec3::new(
            rng.uniform(-0.4, 0.4),
            rng.uniform(-0.4, 0.4),
            rng.uniform(0.0, 1.6),
        ));
    }
    p
}

#[test]
fn a_block_of_terms_is_pose_terms_bit_for_bit() {
    let mut rng = Rng::new(7);
    let off_centre = Mechanism {
        anchors: Some([[0.31, 0.02, 0.0], [-0.14, -0.27, 0.01], [-0.16, 0.25, 0.0]]),
        ..Mechanism::default()
    };
    let req = Requirements {
        fmax: Some(350.0),
        ..Requirements::default()
    };
    for mech in [Mechanism::default(), off_centre] {
        let robot = RobotTerms::of(&mech);
        let points = positions(&mech, &mut rng);
        for dirs in [Directions::Exact, Directions::Sampled(fibonacci_sphere(26))] {
            let mut block = TermsBlock::default();
            for (b, chunk) in points.chunks(LANES).enumerate() {
                block.fill(&robot, &dirs, chunk);
                block.fill_k(&mech, 0.9, &req);
                assert_eq!(block.len(), chunk.len());
                for (i, p) in chunk.iter().enumerate() {
                    let want = pose_terms(&mech, &winch_points(&mech), &dirs, p);
                    assert_eq!(bits(&block.get(i)), bits(&want), "{p:?} (block {b})");
                    assert_eq!(block.k(i).0, pose_k(&mech, 0.9, &want, &req), "{p:?}");
                }
            }
        }
    }
}

/// The rest requirements' interval holds exactly the k at which the brute force calls the pose
/// reachable (T⁰ > 0 for every group), away from its ends.
#[test]
fn the_rest_interval_is_where_the_brute_force_reaches() {
    let mut rng = Rng::new(11);
    let mech = Mechanism::default();
    let req = Requirements {
        accel: Accel::from_g(3.0),
        ..Requirements::default()
    };
    let robot = RobotTerms::of(&mech);
    let points = positions(&mech, &mut rng);
    let mut block = TermsBlock::default();
    let (mut inside, mut outside) = (0, 0);
    for chunk in points.chunks(LANES) {
        block.fill(&robot, &Directions::Exact, chunk);
        let ls = 0.8;
        block.fill_k(&mech, ls, &req);
        for i in 0..chunk.len() {
            let (t, rest) = (block.get(i), block.k(i).1);
            for k in [1.0, 30.0, 150.0, 700.0, 3000.0, 2e4, 1e6] {
                let near = |e: f64| e.is_finite() && (k - e).abs() <= 1e-9 * k.max(e.abs());
                if near(rest.lo) || near(rest.hi) {
                    continue;
                }
                let c = candidate_tensions::<false>(
                    spring_force(&mech, &Design { k, ls }, t.leg),
                    t.share,
                    t.weight,
                    t.lo,
                    t.hi,
                    t.inv_lo,
                    t.inv_hi,
                    req.accel.value,
                    req.fmin,
                    f64::INFINITY,
                );
                let reach = t.singular.is_none()
                    && classify(
                        in_spring_range(&mech, &Design { k: 1.0, ls }, t.leg),
                        t.swing_ok,
                        &c,
                        req.fmin,
                        f64::INFINITY,
                    )
                    .0;
                let held = !rest.never && rest.lo < k && k < rest.hi;
                assert_eq!(held, reach, "k = {k} at {:?}: {rest:?}", chunk[i]);
                if held {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
        }
    }
    assert!(
        inside > 100 && outside > 100,
        "{inside} inside, {outside} outside"
    );
}

/// Streamed starts, one value or a block of values at a time, are the sort's first eight (value
/// descending by `total_cmp`, ties the lower index, NaN as −∞) and the first largest by `>`, on
/// values with ties, ±0, ±∞ and NaN.
#[test]
fn streamed_starts_equal_a_sort_of_every_value() {
    let mut rng = Rng::new(3);
    for n in [0usize, 1, 5, 8, 9, 64, 1000] {
        let pool = [
            1.5,
            -0.0,
            0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            2.0,
            2.0,
        ];
        let values: Vec<f64> = (0..n)
            .map(|_| match rng.next_u64() % 3 {
                0 => pool[(rng.next_u64() % pool.len() as u64) as usize],
                _ => rng.uniform(-3.0, 3.0).round(),
            })
            .collect();
        let s = Starts::of_values(&values);
        let v = |i: usize| {
            if values[i].is_nan() {
                f64::NEG_INFINITY
            } else {
                values[i]
            }
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| v(b).total_cmp(&v(a)).then(a.cmp(&b)));
        let want: Vec<(u64, usize)> = order.iter().take(8).map(|&i| (v(i).to_bits(), i)).collect();
        let got: Vec<(u64, usize)> = s.best().iter().map(|&(x, i)| (x.to_bits(), i)).collect();
        assert_eq!(got, want, "{n} values");
        let points: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
        let (a, b) = (s.first_max(&points), sup_of_values(&points, &values));
        assert_eq!(
            a.map(|x| (x.value.to_bits(), x.at)),
            b.map(|x| (x.value.to_bits(), x.at))
        );
        // The same values a block at a time (blocks of uneven sizes, as a task's last block).
        let mut blocks = Starts::default();
        let mut base = 0;
        for size in [3usize, LANES, 1, 17].into_iter().cycle() {
            if base >= n {
                break;
            }
            let end = (base + size).min(n);
            blocks.push_block(&values[base..end], base);
            base = end;
        }
        let by_blocks: Vec<(u64, usize)> = blocks
            .best()
            .iter()
            .map(|&(x, i)| (x.to_bits(), i))
            .collect();
        assert_eq!(by_blocks, want, "{n} values in blocks");
        assert_eq!(
            blocks.first_max(&points).map(|x| (x.value.to_bits(), x.at)),
            b.map(|x| (x.value.to_bits(), x.at))
        );
    }
    // +0 after eight −0: equal as floats, above them in total order, so it enters.
    let mut values = vec![-0.0; 8];
    values.push(0.0);
    let mut blocks = Starts::default();
    blocks.push_block(&values, 0);
    assert_eq!(blocks.best()[0].1, 8);
    assert_eq!(
        blocks.best().iter().map(|b| b.1).collect::<Vec<_>>(),
        Starts::of_values(&values)
            .best()
            .iter()
            .map(|b| b.1)
            .collect::<Vec<_>>()
    );
}
