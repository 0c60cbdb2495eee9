//! The sweep's one pass over a task's points computes a block of positions at a time
//! (`physics::block`, vectorised) and keeps only the best starts of each search
//! (`sweep::continuous::Starts`): each against what it replaces, bit for bit.

mod common;

use common::Rng;
use wsmap::model::{Accel, Design, Mechanism, Requirements};
use wsmap::physics::block::{spread_order, TermsBlock, LANES};
use wsmap::physics::{
    candidate_tensions, classify, in_spring_range, pose_k, pose_k_and_rest, pose_terms,
    spring_extension, spring_force, winch_points, Directions, PoseK, PoseTerms, RobotTerms, Vec3,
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

/// The starts' best values (their bits) and indices.
fn best_bits(s: &Starts) -> Vec<(u64, usize)> {
    s.best().iter().map(|&(x, i)| (x.to_bits(), i)).collect()
}

/// A first largest value's bits and position.
fn max_bits(a: Option<wsmap::sweep::continuous::Attained>) -> Option<(u64, Vec3)> {
    a.map(|x| (x.value.to_bits(), x.at))
}

/// 0 … n − 1 in a random order.
fn shuffled(n: usize, rng: &mut Rng) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    order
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
        assert_eq!(best_bits(&s), want, "{n} values");
        let points: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
        let (a, b) = (s.first_max(&|i| points[i]), sup_of_values(&points, &values));
        assert_eq!(max_bits(a), max_bits(b));
        // The same values a block at a time (blocks of uneven sizes, as a task's last block).
        let mut blocks = Starts::default();
        let mut base = 0;
        for size in [3usize, LANES, 1, 17].into_iter().cycle() {
            if base >= n {
                break;
            }
            let end = (base + size).min(n);
            blocks.push_block(&values[base..end], base..end);
            base = end;
        }
        assert_eq!(best_bits(&blocks), want, "{n} values in blocks");
        assert_eq!(max_bits(blocks.first_max(&|i| points[i])), max_bits(b));
        // In any order (a pass over one of each pair of mirror images pushes each pair's second
        // point early): ties go by index, not by arrival.
        let order = shuffled(n, &mut rng);
        let mut any_order = Starts::default();
        let picked: Vec<f64> = order.iter().map(|&i| values[i]).collect();
        any_order.push_block(&picked, order.iter().copied());
        assert_eq!(best_bits(&any_order), want, "{n} values in any order");
        assert_eq!(max_bits(any_order.first_max(&|i| points[i])), max_bits(b));
    }
    // +0 after eight −0: equal as floats, above them in total order, so it enters.
    let mut values = vec![-0.0; 8];
    values.push(0.0);
    let mut blocks = Starts::default();
    blocks.push_block(&values, 0..9);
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

/// The seed robot is its own mirror image in the plane y = 0 (groups 2 and 3 swapped), to the
/// bit: the terms of (x, −y, z) are those of (x, y, z) with groups 2 and 3 swapped, one
/// position at a time and a block at a time, and so are its k intervals (the sweep's pass
/// evaluates one of each pair of images, `sweep::task::PassPoints`). A robot whose anchors
/// are not symmetric, or a sampled direction set, is not taken for one.
#[test]
fn a_mirror_image_pose_has_the_swapped_terms_bit_for_bit() {
    let mut rng = Rng::new(23);
    let mech = Mechanism::default();
    let robot = RobotTerms::of(&mech);
    assert!(robot.mirror_symmetric(&Directions::Exact));
    assert!(!robot.mirror_symmetric(&Directions::Sampled(fibonacci_sphere(26))));
    let tilted = Mechanism {
        anchors: Some([[0.3, 0.0, 0.0], [-0.15, -0.26, 0.0], [-0.15, 0.27, 0.0]]),
        ..Mechanism::default()
    };
    assert!(!RobotTerms::of(&tilted).mirror_symmetric(&Directions::Exact));
    let req = Requirements {
        fmax: Some(350.0),
        ..Requirements::default()
    };
    let swap = |t: &PoseTerms| {
        let s = |a: [f64; 3]| [a[0], a[2], a[1]];
        PoseTerms {
            len: s(t.len),
            share: s(t.share),
            weight: s(t.weight),
            lo: s(t.lo),
            hi: s(t.hi),
            inv_lo: s(t.inv_lo),
            inv_hi: s(t.inv_hi),
            ..*t
        }
    };
    let points = positions(&mech, &mut rng);
    let images: Vec<Vec3> = points.iter().map(|p| Vec3::new(p.x, -p.y, p.z)).collect();
    let (mut a, mut b) = (TermsBlock::default(), TermsBlock::default());
    for (chunk, image) in points.chunks(LANES).zip(images.chunks(LANES)) {
        a.fill(&robot, &Directions::Exact, chunk);
        b.fill(&robot, &Directions::Exact, image);
        a.fill_k(&mech, 0.9, &req);
        b.fill_k(&mech, 0.9, &req);
        for (i, (p, q)) in chunk.iter().zip(image).enumerate() {
            let (tp, tq) = (
                robot.at(&Directions::Exact, p),
                robot.at(&Directions::Exact, q),
            );
            assert_eq!(bits(&tq), bits(&swap(&tp)), "{p:?}");
            assert_eq!(bits(&b.get(i)), bits(&swap(&a.get(i))), "{p:?} in a block");
            assert_eq!(b.k(i), a.k(i), "{p:?}: the k intervals");
        }
    }
}

/// The sweep's pass over a cylinder task evaluates one point of each pair of mirror images for
/// the seed robot with the exact directions (the task's points on the plane y = 0 alone), and
/// every point otherwise.
#[test]
fn the_pass_takes_one_point_of_each_pair_of_images() {
    use wsmap::sweep::task::PassPoints;
    use wsmap::sweep::task::TaskSpec;
    let mech = Mechanism::default();
    let robot = RobotTerms::of(&mech);
    for grid in [8usize, 9, 41] {
        let task =
            TaskSpec::Inscribed { height: None }.poses(&mech, &Design { k: 1.0, ls: 0.7 }, grid);
        let n = task.len();
        let on_plane = task.points().iter().filter(|p| p.y == 0.0).count();
        assert_eq!(
            PassPoints::of(&task, &robot, &Directions::Exact).len(),
            (n + on_plane) / 2
        );
        let sampled = Directions::Sampled(fibonacci_sphere(26));
        assert_eq!(
            PassPoints::of(&task, &robot, &sampled).len(),
            n,
            "grid {grid}"
        );
        // Points with no known symmetry are passed over whole.
        let plain = wsmap::sweep::task::TaskPoses::of(task.points().to_vec());
        assert_eq!(
            PassPoints::of(&plain, &robot, &Directions::Exact).len(),
            n,
            "grid {grid}"
        );
    }
}

/// The starts of a point and its mirror image pushed together (`Starts::push_pairs`, the
/// sweep's pass over one of each pair) are the starts of every point pushed in order: ties
/// (equal values, NaN as −∞, ±0) go by index, blocks of any size, pairs or single points.
#[test]
fn starts_of_pairs_are_the_starts_of_every_point() {
    let mut rng = Rng::new(41);
    let pool = [
        f64::NAN,
        f64::NEG_INFINITY,
        -0.0,
        0.0,
        1.5,
        2.0,
        f64::INFINITY,
    ];
    for n in [1usize, 2, 9, 64, 65, 300, 1000] {
        for _ in 0..20 {
            let mut values: Vec<f64> = (0..n)
                .map(|_| match rng.next_u64() % 3 {
                    0 => pool[(rng.next_u64() % pool.len() as u64) as usize],
                    _ => rng.uniform(-3.0, 3.0).round(),
                })
                .collect();
            // Pair points at random (the lower index first), the image taking its point's value.
            let order = shuffled(n, &mut rng);
            let mut pairs: Vec<(u32, u32)> = Vec::new();
            for two in order.chunks(2) {
                match *two {
                    [p, q] if !rng.next_u64().is_multiple_of(4) => {
                        let (p, q) = (p.min(q), p.max(q));
                        values[q] = values[p];
                        pairs.push((p as u32, q as u32));
                    }
                    _ => pairs.extend(two.iter().map(|&p| (p as u32, p as u32))),
                }
            }
            pairs.sort();
            let want = Starts::of_values(&values);
            let mut blocks = Vec::new();
            let mut from = 0;
            for size in [5usize, LANES, 1, 17].into_iter().cycle() {
                if from >= pairs.len() {
                    break;
                }
                let to = (from + size).min(pairs.len());
                let at: Vec<u32> = pairs[from..to].iter().map(|p| p.0).collect();
                let twin: Vec<u32> = pairs[from..to].iter().map(|p| p.1).collect();
                let v: Vec<f64> = at.iter().map(|&i| values[i as usize]).collect();
                blocks.push((v, at, twin));
                from = to;
            }
            // The blocks in order, and in the order a pass takes them (later blocks first:
            // lower indices arrive after higher ones).
            let spread: Vec<usize> = spread_order(blocks.len()).collect();
            for order in [(0..blocks.len()).collect::<Vec<_>>(), spread] {
                let mut got = Starts::default();
                for &b in &order {
                    let (v, at, twin) = &blocks[b];
                    got.push_pairs(v, at, twin);
                }
                assert_eq!(best_bits(&got), best_bits(&want), "{n} values");
                let points: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
                assert_eq!(
                    max_bits(got.first_max(&|i| points[i])),
                    max_bits(want.first_max(&|i| points[i])),
                    "{n} values: the first largest"
                );
            }
        }
    }
}

/// `pose_k_and_rest` as the rule reads (docs/MODEL.md §7), one requirement after another with
/// branches: per group T⁰ > 0 (into both), T^lo ≥ f_min and, with f_max, −T^hi ≥ −f_max; a
/// tie keeps the earlier bound unless the later one is strict; a zero or NaN slope rules
/// every k out where its intercept fails; nothing where the geometry fails.
fn pose_k_in_order(mech: &Mechanism, ls: f64, t: &PoseTerms, req: &Requirements) -> [PoseK; 2] {
    let start = PoseK {
        lo: 0.0,
        lo_strict: true,
        hi: f64::INFINITY,
        hi_strict: false,
        never: false,
    };
    let unit = Design { k: 1.0, ls };
    if t.singular.is_some() || !in_spring_range(mech, &unit, t.leg) || !t.swing_ok {
        let never = PoseK {
            never: true,
            ..start
        };
        return [never, never];
    }
    let and = |out: &mut PoseK, slope: f64, icpt: f64, f: f64, strict: bool| {
        let k = (f - icpt) / slope;
        if slope > 0.0 {
            if k > out.lo || (k == out.lo && strict && !out.lo_strict) {
                (out.lo, out.lo_strict) = (k, strict);
            }
        } else if slope < 0.0 {
            if k < out.hi || (k == out.hi && strict && !out.hi_strict) {
                (out.hi, out.hi_strict) = (k, strict);
            }
        } else if !(icpt > f || (!strict && icpt == f)) {
            out.never = true;
        }
    };
    let (mut out, mut rest) = (start, start);
    let (ext, a) = (spring_extension(mech, ls, t.leg), req.accel.value);
    for i in 0..3 {
        let (alpha, beta) = (ext * t.share[i], -t.weight[i]);
        and(&mut out, alpha, beta, 0.0, true);
        and(&mut rest, alpha, beta, 0.0, true);
        and(&mut out, alpha, beta + a * t.lo[i], req.fmin, false);
        if let Some(fmax) = req.fmax {
            and(&mut out, -alpha, -(beta + a * t.hi[i]), -fmax, false);
        }
    }
    [out, rest]
}

/// A [`PoseK`]'s bits (the sign of a zero bound included).
fn k_bits(k: &PoseK) -> (u64, bool, u64, bool, bool) {
    (
        k.lo.to_bits(),
        k.lo_strict,
        k.hi.to_bits(),
        k.hi_strict,
        k.never,
    )
}

/// The branch-free fold of `pose_k_and_rest` (one pose, and a block's lanes at once) is the rule
/// in order, bit for bit, on terms drawn from values that make ties (groups alike, f_min = 0,
/// bounds at ±0, at ±∞) and undefined lines (zero, NaN and infinite slopes and intercepts).
#[test]
fn the_branch_free_k_interval_is_the_rule_in_order_bit_for_bit() {
    let mut rng = Rng::new(29);
    let mech = Mechanism::default();
    let ls = 0.9;
    let unit = Design { k: 1.0, ls };
    let legs = [
        unit.leg_min(&mech),
        unit.leg_max(&mech),
        0.5 * (unit.leg_min(&mech) + unit.leg_max(&mech)),
        unit.leg_max(&mech) * (1.0 + 1e-13),
        unit.leg_max(&mech) * 1.1,
        f64::NAN,
    ];
    let values = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        2.5,
        -0.4,
        1e-300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let pick = |v: &[f64], rng: &mut Rng| match rng.next_u64() % 4 {
        0 => rng.uniform(-3.0, 3.0),
        _ => v[(rng.next_u64() % v.len() as u64) as usize],
    };
    let reqs: Vec<Requirements> = (0..36)
        .map(|r| Requirements {
            accel: Accel::from_g([0.0, 1.0, 2.0][r % 3]),
            fmin: [0.0, 5.0, -0.0][(r / 3) % 3],
            fmax: [None, Some(0.0), Some(40.0), Some(-0.0)][(r / 9) % 4],
            ..Requirements::default()
        })
        .collect();
    let mut lanes: Vec<Vec<(PoseTerms, [PoseK; 2])>> = vec![Vec::new(); reqs.len()];
    let mut seen_strict_tie = 0;
    for case in 0..60_000 {
        let req = &reqs[case % reqs.len()];
        let mut g = || {
            [
                pick(&values, &mut rng),
                pick(&values, &mut rng),
                pick(&values, &mut rng),
                pick(&values, &mut rng),
            ]
        };
        let mut groups = [g(), g(), g()];
        // Groups alike make the same line twice: a tie between a strict and a loose bound.
        if case % 5 == 0 {
            groups[1] = groups[0];
            groups[2][3] = 0.0;
        }
        let t = PoseTerms {
            leg: legs[case % legs.len()],
            len: [1.0; 3],
            share: groups.map(|g| g[0]),
            weight: groups.map(|g| g[1]),
            lo: groups.map(|g| g[2]),
            hi: groups.map(|g| g[3]),
            inv_lo: [1.0; 3],
            inv_hi: [1.0; 3],
            swing_ok: case % 7 != 0,
            singular: None,
        };
        let want = pose_k_in_order(&mech, ls, &t, req);
        let got = pose_k_and_rest(&mech, ls, &t, req);
        for (w, g) in want.iter().zip([got.0, got.1]) {
            assert_eq!(k_bits(&g), k_bits(w), "{t:?} {req:?}");
        }
        seen_strict_tie += usize::from(want[0].lo_strict && want[0].lo > 0.0);
        lanes[case % reqs.len()].push((t, want));
    }
    assert!(
        seen_strict_tie > 100,
        "strict lower ends met: {seen_strict_tie}"
    );
    // The block's loop over its lanes: the same numbers.
    let mut block = TermsBlock::default();
    for (req, lanes) in reqs.iter().zip(&lanes) {
        for chunk in lanes.chunks(LANES) {
            let terms: Vec<PoseTerms> = chunk.iter().map(|(t, _)| *t).collect();
            block.fill_from(&terms);
            block.fill_k(&mech, ls, req);
            for (j, (t, want)) in chunk.iter().enumerate() {
                let (k, rest) = block.k(j);
                assert_eq!(k_bits(&k), k_bits(&want[0]), "{t:?} {req:?}");
                assert_eq!(k_bits(&rest), k_bits(&want[1]), "{t:?} {req:?}");
            }
        }
    }
}
