//! The correction rules of Section 6.1 on sequences built to break each
//! one, with the patterns of cmu-deepmimic: a footprint too high (Eq. 4,
//! iterated backwards), a stride too long (Eq. 5, spread over the earlier
//! footprints), saturation (footprints inserted), strict mode, and — for
//! random sequences — that a corrected sequence validates, needs no further
//! correction and is reachable everywhere.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{fp, straight};
use mocap_io::Side;
use patterns::classify::stride;
use patterns::correct::{Corrected, CorrectionError, CorrectionMode, Rule, correct, validate};
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};
use proptest::prelude::*;
use step_db::footprint::Footprint;

fn patterns() -> &'static Patterns {
    &common::data().patterns["cmu-deepmimic"]
}

fn fix(f: &[Footprint]) -> Corrected {
    correct(f, patterns(), CorrectionMode::Correct).unwrap()
}

/// What every corrected sequence must satisfy.
fn assert_settled(input: &[Footprint], c: &Corrected) {
    let p = patterns();
    validate(&c.footprints).unwrap();
    let again = correct(&c.footprints, p, CorrectionMode::Correct).unwrap();
    assert!(
        again.corrections.is_empty(),
        "corrected twice: {:?}",
        again.corrections
    );
    correct(&c.footprints, p, CorrectionMode::Strict).unwrap();
    let labels = PaperClassifier::default()
        .classify(&c.footprints, p)
        .unwrap();
    for (i, l) in labels.iter().enumerate() {
        assert!(
            !l.unreachable,
            "footprint {i} still unreachable: {}",
            l.reason
        );
    }
    // The input's footprints are all there, in order, and only the reported
    // ones moved; the first never moves.
    assert_eq!(c.origin.len(), c.footprints.len());
    let kept: Vec<usize> = c.origin.iter().flatten().copied().collect();
    assert_eq!(kept, (0..input.len()).collect::<Vec<_>>());
    assert_eq!(c.footprints[0].position, input[0].position);
    for (j, o) in c.origin.iter().enumerate() {
        match o {
            Some(o) => {
                assert_eq!(c.footprints[j].foot, input[*o].foot);
                if c.footprints[j].position != input[*o].position {
                    assert!(
                        c.corrections
                            .iter()
                            .any(|k| k.original_index == Some(*o) && k.rule != Rule::Inserted),
                        "footprint {o} moved without a correction"
                    );
                }
            }
            None => assert!(
                c.corrections
                    .iter()
                    .any(|k| k.index == j && k.rule == Rule::Inserted),
                "footprint {j} inserted without a correction"
            ),
        }
    }
    // The corrections are a log: per footprint, the first starts where the
    // input had it and the last ends where it is now.
    for j in 0..c.footprints.len() {
        let log: Vec<_> = c.corrections.iter().filter(|k| k.index == j).collect();
        if let Some(last) = log.last() {
            assert_eq!(c.footprints[j].position, last.to, "footprint {j}: {log:?}");
        }
        if let (Some(first), Some(o)) = (log.first(), c.origin[j]) {
            assert_eq!(
                first.from,
                Some(input[o].position),
                "footprint {j}: {log:?}"
            );
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn too_high_raises_the_earlier_footprints_backwards() {
    let p = patterns();
    let l = p.height.up_limit;
    // Flat ground, then a platform 2.5 limits up from footprint 6 on.
    let mut f = straight(10, 1.2, 0.2);
    for x in f.iter_mut().skip(6) {
        x.position[1] = 2.5 * l;
    }
    let c = fix(&f);
    assert_settled(&f, &c);
    assert_eq!(c.footprints.len(), f.len());
    // f5 = f6 − l, f4 = f5 − l, f3 stays (0.5 l below f4).
    let y: Vec<f64> = c.footprints.iter().map(|x| x.position[1]).collect();
    assert!(close(y[5], 1.5 * l) && close(y[4], 0.5 * l), "{y:?}");
    assert!(
        y[..4].iter().all(|&v| v == 0.0) && y[6..].iter().all(|&v| close(v, 2.5 * l)),
        "{y:?}"
    );
    let moved: Vec<(usize, Rule)> = c.corrections.iter().map(|k| (k.index, k.rule)).collect();
    assert_eq!(moved, vec![(5, Rule::Height), (4, Rule::Height)]);
    // Height only: nothing moves in the plane.
    for (a, b) in f.iter().zip(&c.footprints) {
        assert_eq!(
            (a.position[0], a.position[2]),
            (b.position[0], b.position[2])
        );
    }
}

#[test]
fn too_low_lowers_the_earlier_footprints_backwards() {
    let p = patterns();
    let l = p.height.down_limit;
    let mut f = straight(10, 1.2, 0.2);
    for x in f.iter_mut().skip(7) {
        x.position[1] = -3.2 * l;
    }
    let c = fix(&f);
    assert_settled(&f, &c);
    let y: Vec<f64> = c.footprints.iter().map(|x| x.position[1]).collect();
    assert!(
        close(y[6], -2.2 * l) && close(y[5], -1.2 * l) && close(y[4], -0.2 * l),
        "{y:?}"
    );
    assert!(y[..4].iter().all(|&v| v == 0.0), "{y:?}");
    assert_eq!(c.corrections.len(), 3);
    assert!(c.corrections.iter().all(|k| k.rule == Rule::Height));
}

#[test]
fn a_rise_at_the_first_footprint_is_saturated_and_filled_in() {
    let p = patterns();
    let l = p.height.up_limit;
    for rise in [1.5 * l, 2.9 * l, 5.0 * l] {
        let mut f = straight(6, 1.2, 0.2);
        for x in f.iter_mut().skip(1) {
            x.position[1] = rise;
        }
        let c = fix(&f);
        assert_settled(&f, &c);
        let inserted: Vec<usize> = c
            .corrections
            .iter()
            .filter(|k| k.rule == Rule::Inserted)
            .map(|k| k.index)
            .collect();
        assert!(
            !inserted.is_empty() && inserted.len().is_multiple_of(2),
            "{:?}",
            c.corrections
        );
        // The inserted footprints climb from the first to the second.
        let y: Vec<f64> = c.footprints.iter().map(|x| x.position[1]).collect();
        assert!(y.windows(2).all(|w| w[1] - w[0] <= l + 1e-9), "{y:?}");
        // Feet still alternate.
        assert!(c.footprints.windows(2).all(|w| w[0].foot != w[1].foot));
    }
}

#[test]
fn too_far_spreads_the_excess_over_the_earlier_footprints() {
    let p = patterns();
    let jump = p.global.jump_max();
    let mut f = straight(8, 1.2, 0.2);
    let excess = 0.5;
    f[7].position[2] = f[5].position[2] + jump + excess;
    let before: Vec<f64> = (2..7).map(|i| stride(&f, i).unwrap()).collect();
    let c = fix(&f);
    assert_settled(&f, &c);
    assert_eq!(c.footprints.len(), f.len());
    // Footprint k < 7 moves e · min(k / 5, 1) along +Z (5 = the step's
    // start); the first and the target stay.
    for (k, (after, before)) in c.footprints.iter().zip(&f).enumerate() {
        let share = if k == 7 {
            0.0
        } else {
            (k as f64 / 5.0).min(1.0)
        };
        let dz = after.position[2] - before.position[2];
        assert!(close(dz, excess * share), "footprint {k}: moved {dz}");
        assert_eq!(after.position[0], before.position[0]);
    }
    assert!(close(stride(&c.footprints, 7).unwrap(), jump));
    // Every earlier stride grew by its share.
    for (i, b) in (2..7).zip(before) {
        assert!(stride(&c.footprints, i).unwrap() > b - 1e-12);
    }
    assert!(c.corrections.iter().all(|k| k.rule == Rule::Distance));
    assert_eq!(c.corrections.len(), 6);
}

#[test]
fn too_far_with_nothing_to_move_inserts_footprints() {
    let p = patterns();
    let jump = p.global.jump_max();
    // Three footprints: the step's start is the first footprint, which
    // never moves, so the gap is filled in.
    let f = vec![
        fp(Side::Left, 0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.6, 0.0),
        fp(Side::Left, 0.1, 0.0, jump + 1.5, 0.0),
    ];
    let c = fix(&f);
    assert_settled(&f, &c);
    assert!(c.footprints.len() >= 5, "{:?}", c.footprints);
    assert!(c.corrections.iter().any(|k| k.rule == Rule::Inserted));
    // The target stays where it was.
    assert_eq!(c.footprints.last().unwrap().position, f[2].position);
}

#[test]
fn too_far_where_spreading_overloads_an_earlier_stride_inserts_footprints() {
    let p = patterns();
    let jump = p.global.jump_max();
    // Every stride already at 99% of the limit: any share of the excess
    // pushes one of them beyond it.
    let mut f = straight(8, 0.99 * jump, 0.2);
    f[7].position[2] = f[5].position[2] + jump + 1.0;
    let c = fix(&f);
    assert_settled(&f, &c);
    assert!(
        c.corrections.iter().any(|k| k.rule == Rule::Inserted),
        "{:?}",
        c.corrections
    );
}

#[test]
fn strict_mode_names_the_first_unreachable_footprint() {
    let p = patterns();
    let mut f = straight(12, 1.2, 0.2);
    f[9].position[2] = f[7].position[2] + p.global.jump_max() + 0.3;
    for x in f.iter_mut().skip(4) {
        x.position[1] += p.height.up_limit + 0.1;
    }
    match correct(&f, p, CorrectionMode::Strict) {
        Err(e @ CorrectionError::Unreachable { index: 4, .. }) => {
            assert!(e.to_string().contains("footprint 4"), "{e}");
            assert!(e.to_string().contains("height"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // Without the step, the long stride is the first.
    let mut g = straight(12, 1.2, 0.2);
    g[9].position[2] = g[7].position[2] + p.global.jump_max() + 0.3;
    match correct(&g, p, CorrectionMode::Strict) {
        Err(e @ CorrectionError::Unreachable { index: 9, .. }) => {
            assert!(e.to_string().contains("footprint 9"), "{e}");
            assert!(e.to_string().contains("stride"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // A reachable sequence passes unchanged.
    let h = straight(12, 1.2, 0.2);
    let c = correct(&h, p, CorrectionMode::Strict).unwrap();
    assert_eq!(c.footprints, h);
    assert!(c.corrections.is_empty());
    // Correct mode fixes what strict mode refuses.
    assert_settled(&f, &fix(&f));
    assert_settled(&g, &fix(&g));
}

/// A random footprint sequence: mostly alternating feet, steps of random
/// length and direction (some far beyond the database), random height
/// changes (some beyond the limits).
fn sequence() -> impl Strategy<Value = Vec<Footprint>> {
    prop::collection::vec(
        (
            prop_oneof![6 => 0.1..2.6f64, 1 => 2.6..8.0f64],
            -40.0..40.0f64,
            prop_oneof![
                12 => Just(0.0),
                4 => -0.25..0.25f64,
                1 => prop::sample::select(vec![0.45, -0.45, 1.0, -1.2]),
            ],
            prop::bool::weighted(0.1),
        ),
        1..24,
    )
    .prop_map(|steps| {
        let mut out = vec![fp(Side::Left, 0.0, 0.0, 0.0, 0.0)];
        let mut heading: f64 = 0.0;
        for (len, turn, dy, same_foot) in steps {
            let last = out.last().unwrap().clone();
            heading += turn;
            let foot = if same_foot {
                last.foot
            } else {
                last.foot.other()
            };
            // Half a stride forward from the last footprint, plus the
            // lateral offset between the feet.
            let (s, c) = heading.to_radians().sin_cos();
            let lateral = if foot == last.foot {
                0.0
            } else if foot == Side::Left {
                0.2
            } else {
                -0.2
            };
            let x = last.position[0] + s * len / 2.0 + c * lateral;
            let z = last.position[2] + c * len / 2.0 - s * lateral;
            out.push(fp(foot, x, last.position[1] + dy, z, heading));
        }
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn corrected_sequences_are_settled(f in sequence()) {
        prop_assume!(validate(&f).is_ok());
        match correct(&f, patterns(), CorrectionMode::Correct) {
            Ok(c) => assert_settled(&f, &c),
            // A climb steeper than any stair right at the start (the first
            // footprint never moves) has no valid correction.
            Err(CorrectionError::CannotCorrect { .. }) => {}
            Err(e) => prop_assert!(false, "{}", e),
        }
    }

    #[test]
    fn strict_mode_refuses_exactly_what_correction_changes(f in sequence()) {
        prop_assume!(validate(&f).is_ok());
        let p = patterns();
        let strict = correct(&f, p, CorrectionMode::Strict);
        let fixed = correct(&f, p, CorrectionMode::Correct);
        match strict {
            Ok(s) => {
                prop_assert!(fixed.is_ok_and(|c| c.corrections.is_empty()));
                prop_assert_eq!(s.footprints, f);
            }
            Err(CorrectionError::Unreachable { index, .. }) => {
                let refused = matches!(fixed, Err(CorrectionError::CannotCorrect { .. }));
                let changed = fixed.is_ok_and(|c| !c.corrections.is_empty());
                prop_assert!(refused || changed);
                // Everything before the named footprint is reachable.
                let prefix = &f[..index];
                if prefix.len() >= 2 {
                    prop_assert!(correct(prefix, p, CorrectionMode::Strict).is_ok());
                }
                prop_assert!(correct(&f[..=index], p, CorrectionMode::Strict).is_err());
            }
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}

#[test]
fn the_random_sequences_exercise_every_rule() {
    // The property tests above are only as good as their sequences: most
    // must need corrections, of every kind, and few be beyond correction.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = sequence();
    let (mut height, mut distance, mut inserted, mut refused, mut clean, mut total) =
        (0, 0, 0, 0, 0, 0);
    for _ in 0..2000 {
        let f = strategy.new_tree(&mut runner).unwrap().current();
        if validate(&f).is_err() {
            continue;
        }
        total += 1;
        match correct(&f, patterns(), CorrectionMode::Correct) {
            Ok(c) => {
                clean += usize::from(c.corrections.is_empty());
                height += usize::from(c.corrections.iter().any(|k| k.rule == Rule::Height));
                distance += usize::from(c.corrections.iter().any(|k| k.rule == Rule::Distance));
                inserted += usize::from(c.corrections.iter().any(|k| k.rule == Rule::Inserted));
            }
            Err(CorrectionError::CannotCorrect { .. }) => refused += 1,
            Err(e) => panic!("{e}"),
        }
    }
    eprintln!(
        "{total} sequences: height {height}, distance {distance}, inserted {inserted}, \
         refused {refused}, untouched {clean}"
    );
    assert!(total >= 1800, "{total}");
    for (name, n) in [
        ("height", height),
        ("distance", distance),
        ("inserted", inserted),
        ("no", clean),
    ] {
        assert!(
            n * 10 >= total,
            "only {n} of {total} sequences used the {name} rule"
        );
    }
    assert!(refused * 20 <= total, "{refused} of {total} refused");
}

#[test]
fn a_climb_too_steep_to_fill_in_is_refused() {
    let p = patterns();
    // 1 m up within 3 cm of the first footprint, which cannot move.
    let f = vec![
        fp(Side::Left, 0.0, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.03, 1.0, 0.0, 0.0),
        fp(Side::Left, 0.0, 1.0, 0.6, 0.0),
    ];
    match correct(&f, p, CorrectionMode::Correct) {
        Err(e @ CorrectionError::CannotCorrect { index: 1, .. }) => {
            assert!(
                e.to_string().starts_with("footprint 1 cannot be corrected"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
}
