//! Recognition (correction + classification) of real footprint sequences is
//! invariant to moving, turning and mirroring the whole sequence, and a
//! footprint added at the end only changes the labels within the look-ahead.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{Rigid, rigid};
use mocap_io::Side;
use patterns::conformance;
use patterns::correct::{CorrectionMode, correct};
use patterns::{BehaviourClassifier, Classification, PaperClassifier, Patterns};
use proptest::prelude::*;
use step_db::footprint::Footprint;

/// Every real sequence with its patterns, plus variants the database cannot
/// reach (strides stretched by 1.8, every fifth footprint raised 0.45 m), so
/// that the corrections are exercised too.
fn sequences() -> &'static Vec<(&'static Patterns, String, Vec<Footprint>)> {
    static SEQ: std::sync::OnceLock<Vec<(&'static Patterns, String, Vec<Footprint>)>> =
        std::sync::OnceLock::new();
    SEQ.get_or_init(|| {
        let d = common::data();
        let mut out = Vec::new();
        for c in &d.clips {
            if c.footprints.len() < 2 {
                continue;
            }
            let p = &d.patterns[c.set];
            out.push((p, c.path.clone(), c.footprints.clone()));
            let stretched: Vec<Footprint> = c
                .footprints
                .iter()
                .map(|f| {
                    let mut g = f.clone();
                    g.position[0] *= 1.8;
                    g.position[2] *= 1.8;
                    g
                })
                .collect();
            out.push((p, format!("{} stretched", c.path), stretched));
            let raised: Vec<Footprint> = c
                .footprints
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let mut g = f.clone();
                    if i % 5 == 4 {
                        g.position[1] += 0.45;
                    }
                    g
                })
                .collect();
            out.push((p, format!("{} raised", c.path), raised));
        }
        out
    })
}

fn recognise(f: &[Footprint], p: &Patterns) -> (Vec<Footprint>, usize, Vec<Classification>) {
    let c = correct(f, p, CorrectionMode::Correct).unwrap();
    let labels = PaperClassifier::default()
        .classify(&c.footprints, p)
        .unwrap();
    (c.footprints, c.corrections.len(), labels)
}

/// Checks one transform on every sequence; returns the first difference.
fn check(t: Rigid) -> Result<(), String> {
    let mut exercised = 0usize;
    for (p, name, f) in sequences() {
        let (base_f, base_n, base) = recognise(f, p);
        let moved: Vec<Footprint> = f.iter().map(|x| t.apply(x)).collect();
        let (got_f, got_n, got) = recognise(&moved, p);
        if got_n != base_n {
            return Err(format!("{name}: {base_n} corrections, {got_n} after {t:?}"));
        }
        exercised += usize::from(base_n > 0);
        if got_f.len() != base_f.len() {
            return Err(format!(
                "{name}: {} footprints after correction, {} after {t:?}",
                base_f.len(),
                got_f.len()
            ));
        }
        for (i, (a, b)) in base_f.iter().zip(&got_f).enumerate() {
            let want = t.apply(a);
            let err = (want.position() - b.position()).length();
            if err > 1e-6 || want.foot != b.foot {
                return Err(format!(
                    "{name}: corrected footprint {i} {:?} moved to {:?}, got {:?} ({err} m)",
                    a.position, want.position, b.position
                ));
            }
        }
        conformance::same_after(t, &base, &got, 1e-12).map_err(|e| format!("{name}: {e}"))?;
    }
    if exercised == 0 {
        return Err("no sequence needed a correction".into());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn invariant_to_rigid_motions_and_mirroring(t in rigid()) {
        if let Err(e) = check(t) {
            prop_assert!(false, "{}", e);
        }
    }

    /// A footprint far beyond the database's reach added at the end changes
    /// at most the last `max(lookahead, 1)` labels: the look-ahead reads the
    /// following `lookahead` strides, the two-feet landing rule the next
    /// footprint.
    #[test]
    fn a_far_footprint_changes_at_most_the_lookahead(
        which in any::<prop::sample::Index>(),
        angle in 0.0..std::f64::consts::TAU,
        extra in 1.0..100.0f64,
        left in any::<bool>(),
        timed in any::<bool>(),
        lookahead in prop::sample::select(vec![0usize, 1, 2, 4, 4, 4, 6]),
    ) {
        let seqs = sequences();
        let (p, name, f) = &seqs[which.index(seqs.len())];
        let classifier = PaperClassifier { lookahead };
        let before = classifier.classify(f, p).unwrap();
        let last = f.last().unwrap();
        let d = p.global.jump_max() + extra;
        let mut far = last.clone();
        far.foot = if left { Side::Left } else { Side::Right };
        far.position[0] += d * angle.cos();
        far.position[2] += d * angle.sin();
        far.behaviour = None;
        far.time = if timed { last.time.map(|t| t + 0.5) } else { None };
        let mut longer = f.clone();
        longer.push(far);
        let after = classifier.classify(&longer, p).unwrap();
        prop_assert_eq!(after.len(), before.len() + 1);
        let keep = before.len().saturating_sub(lookahead.max(1));
        for i in 0..keep {
            prop_assert_eq!(&before[i], &after[i], "{} footprint {} of {}", name, i, before.len());
        }
    }
}

#[test]
fn identity_transform_changes_nothing() {
    check(Rigid {
        mirror: false,
        angle_deg: 0.0,
        translation: [0.0; 3],
    })
    .unwrap();
}

#[test]
fn the_lookahead_bound_is_reached() {
    // Long walking steps in A_walk ∩ A_run: alone, the look-ahead keeps them
    // walking; one footprint beyond every limit at the end turns exactly the
    // four before it into running (and the new one is unreachable).
    let d = common::data();
    let p = &d.patterns["cmu-deepmimic"];
    let (lo, hi) = p.global.walk_run_overlap.unwrap();
    let stride = (lo + hi) / 2.0;
    let f = common::straight(14, stride, 0.2);
    let before = PaperClassifier::default().classify(&f, p).unwrap();
    assert!(
        before[2..]
            .iter()
            .all(|c| c.label == step_db::steps::StepLabel::Walk),
        "{before:?}"
    );
    let mut longer = f.clone();
    let mut far = f[f.len() - 2].clone();
    far.position[2] += p.global.jump_max() + 1.0;
    longer.push(far);
    let after = PaperClassifier::default().classify(&longer, p).unwrap();
    let n = f.len();
    assert_eq!(&after[..n - 4], &before[..n - 4]);
    for (i, a) in after.iter().enumerate().take(n).skip(n - 4) {
        assert_eq!(
            a.label,
            step_db::steps::StepLabel::Run,
            "footprint {i}: {}",
            a.reason
        );
    }
    assert!(after[n].unreachable, "{:?}", after[n]);
}
