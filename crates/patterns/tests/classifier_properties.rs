//! One set of property tests, run against every classifier through one
//! macro (`classifier_properties!`): the checks are
//! `patterns::conformance`'s, the problems the real footprint sequences of
//! the shared captures (cmu-deepmimic and bandai-namco, each with its own
//! patterns), moved, turned and mirrored at random.
//!
//! To check a new classifier, add one line to the `classifier_properties!`
//! call.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::rigid;
use patterns::conformance::{self, RigidMotion};
use patterns::{BehaviourClassifier, Classification, PaperClassifier, Patterns};
use proptest::prelude::*;
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;

/// Every real sequence of three or more footprints, with its patterns.
fn sequences() -> Vec<(&'static Patterns, &'static str, &'static [Footprint])> {
    let d = common::data();
    d.clips
        .iter()
        .filter(|c| c.footprints.len() >= 3)
        .map(|c| (&d.patterns[c.set], c.path.as_str(), c.footprints.as_slice()))
        .collect()
}

/// Runs every `conformance` check on `c` for one sequence.
fn check_all(
    c: &dyn BehaviourClassifier,
    (p, name, f): (&Patterns, &str, &[Footprint]),
    t: RigidMotion,
    hint: StepLabel,
    every: usize,
) -> Result<(), String> {
    let at = |e: String| format!("{name}: {e}");
    let labels: Vec<Classification> = conformance::labels_every_footprint(c, f, p).map_err(at)?;
    debug_assert_eq!(labels.len(), f.len());
    conformance::is_deterministic(c, f, p).map_err(at)?;
    conformance::invariant_under_rigid_motion(c, f, p, t).map_err(at)?;
    conformance::follows_hints(c, f, p, hint, every).map_err(at)
}

macro_rules! classifier_properties {
    ($($name:ident => $classifier:expr),+ $(,)?) => {$(
        mod $name {
            use super::*;

            fn classifier() -> impl BehaviourClassifier {
                $classifier
            }

            proptest! {
                #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

                #[test]
                fn conforms(
                    which in any::<prop::sample::Index>(),
                    t in rigid(),
                    hint in prop::sample::select(StepLabel::ALL.to_vec()),
                    every in 1usize..4,
                ) {
                    let seqs = sequences();
                    let s = seqs[which.index(seqs.len())];
                    check_all(&classifier(), s, t, hint, every).map_err(TestCaseError::fail)?;
                }
            }

            /// Every sequence once, unmoved but mirrored.
            #[test]
            fn conforms_on_every_sequence() {
                let t = RigidMotion {
                    mirror: true,
                    angle_deg: 0.0,
                    translation: [0.0; 3],
                };
                for s in sequences() {
                    check_all(&classifier(), s, t, StepLabel::Run, 2).unwrap();
                }
            }
        }
    )+};
}

classifier_properties! {
    paper => PaperClassifier::default(),
    paper_without_lookahead => PaperClassifier { lookahead: 0 },
    paper_lookahead_1 => PaperClassifier { lookahead: 1 },
    paper_lookahead_6 => PaperClassifier { lookahead: 6 },
}

/// A classifier that ignores its footprints' hints and labels everything
/// a walk, or (`.0`) a run east of x = 0: the checks must catch it.
struct AlwaysWalk(bool);

impl BehaviourClassifier for AlwaysWalk {
    fn classify(
        &self,
        footprints: &[Footprint],
        _patterns: &Patterns,
    ) -> Result<Vec<Classification>, patterns::classify::ClassifyError> {
        Ok(footprints
            .iter()
            .map(|f| Classification {
                label: if self.0 && f.position[0] > 0.0 {
                    StepLabel::Run
                } else {
                    StepLabel::Walk
                },
                confidence: 1.0,
                reason: "always".into(),
                takeoff: None,
                landing: None,
                unreachable: false,
            })
            .collect())
    }
}

#[test]
fn a_classifier_that_ignores_hints_fails_the_checks() {
    let s = sequences()[0];
    let t = RigidMotion {
        mirror: true,
        angle_deg: 30.0,
        translation: [1.0, 0.0, 2.0],
    };
    let e = check_all(&AlwaysWalk(false), s, t, StepLabel::Run, 2).unwrap_err();
    assert!(e.contains("hint `run` gave walk"), "{e}");
    // The other checks it passes: it is deterministic and moves with the
    // sequence.
    conformance::invariant_under_rigid_motion(&AlwaysWalk(false), s.2, s.0, t).unwrap();
    conformance::is_deterministic(&AlwaysWalk(false), s.2, s.0).unwrap();
    // Unless it reads where the footprints are.
    let far = RigidMotion {
        mirror: false,
        angle_deg: 0.0,
        translation: [1000.0, 0.0, 0.0],
    };
    let e =
        conformance::invariant_under_rigid_motion(&AlwaysWalk(true), s.2, s.0, far).unwrap_err();
    assert!(e.contains("became run"), "{e}");
}
