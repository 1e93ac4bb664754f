//! Bad input is an error that names the footprint: non-finite numbers
//! (footprints built directly, as the file reader refuses them), fewer than
//! two footprints, two feet at the same place, an unknown behaviour hint.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{fp, straight};
use mocap_io::Side;
use patterns::classify::ClassifyError;
use patterns::correct::{CorrectionError, CorrectionMode, correct, validate};
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};

fn patterns() -> &'static Patterns {
    &common::data().patterns["cmu-deepmimic"]
}

fn both_modes(f: &[step_db::footprint::Footprint]) -> [CorrectionError; 2] {
    [CorrectionMode::Correct, CorrectionMode::Strict]
        .map(|m| correct(f, patterns(), m).expect_err("bad input accepted"))
}

#[test]
fn non_finite_coordinates_name_the_footprint() {
    for (axis, bad) in [(0, f64::NAN), (1, f64::INFINITY), (2, f64::NEG_INFINITY)] {
        let mut f = straight(6, 1.2, 0.2);
        f[3].position[axis] = bad;
        for e in both_modes(&f) {
            assert_eq!(
                e,
                CorrectionError::NotFinite {
                    index: 3,
                    what: "position"
                }
            );
            assert_eq!(
                e.to_string(),
                "footprint 3: position is not a finite number"
            );
        }
    }
    let mut f = straight(6, 1.2, 0.2);
    f[5].heading_deg = f64::NAN;
    for e in both_modes(&f) {
        assert_eq!(
            e,
            CorrectionError::NotFinite {
                index: 5,
                what: "heading_deg"
            }
        );
    }
    // The first bad footprint is named.
    let mut f = straight(6, 1.2, 0.2);
    f[4].position[0] = f64::NAN;
    f[2].heading_deg = f64::INFINITY;
    assert_eq!(
        validate(&f),
        Err(CorrectionError::NotFinite {
            index: 2,
            what: "heading_deg"
        })
    );
}

#[test]
fn fewer_than_two_footprints() {
    for n in [0, 1] {
        let f = straight(n, 1.2, 0.2);
        for e in both_modes(&f) {
            assert_eq!(e, CorrectionError::TooFew(n));
            assert_eq!(
                e.to_string(),
                format!("at least two footprints are needed, got {n}")
            );
        }
    }
    assert!(validate(&straight(2, 1.2, 0.2)).is_ok());
}

#[test]
fn two_feet_at_the_same_place() {
    let mut f = straight(6, 1.2, 0.2);
    // Footprint 3 (right) 1 cm from footprint 2 (left), in the plane; a
    // different height does not separate them.
    f[3].position = [f[2].position[0] + 0.01, 0.4, f[2].position[2]];
    for e in both_modes(&f) {
        match e {
            CorrectionError::SamePlace {
                a: 2,
                b: 3,
                distance,
            } => {
                assert!((distance - 0.01).abs() < 1e-12, "{distance}");
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .starts_with("footprints 2 and 3 are at the same place"),
            "{e}"
        );
    }
    // The same foot twice at one place is a hop in place (as in the
    // captures: cmu-deepmimic 49_02) and is classified as one.
    let g = vec![
        fp(Side::Left, 0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.1, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.105, 0.0),
        fp(Side::Left, 0.1, 0.0, 0.3, 0.0),
    ];
    let c = correct(&g, patterns(), CorrectionMode::Correct).unwrap();
    assert!(c.corrections.is_empty());
    let labels = PaperClassifier::default()
        .classify(&c.footprints, patterns())
        .unwrap();
    assert_eq!(
        labels[2].label,
        step_db::steps::StepLabel::Hop,
        "{}",
        labels[2].reason
    );
    // Two feet 2 cm apart or more are two places.
    let mut h = straight(6, 1.2, 0.2);
    h[3].position = [h[2].position[0] + 0.021, 0.0, h[2].position[2]];
    assert!(validate(&h).is_ok());
}

#[test]
fn an_unknown_behaviour_hint_names_the_footprint() {
    let mut f = straight(6, 1.2, 0.2);
    f[1].behaviour = Some("run".into());
    f[4].behaviour = Some("moonwalk".into());
    let e = PaperClassifier::default()
        .classify(&f, patterns())
        .unwrap_err();
    let ClassifyError::UnknownHint { index, hint, known } = &e;
    assert_eq!((*index, hint.as_str()), (4, "moonwalk"));
    assert!(
        known.contains("jump-two-feet") && known.contains("stair-up"),
        "{known}"
    );
    assert!(
        e.to_string()
            .starts_with("footprint 4: unknown behaviour hint `moonwalk`"),
        "{e}"
    );
    // A known hint overrides recognition.
    f[4].behaviour = Some("leap".into());
    let labels = PaperClassifier::default().classify(&f, patterns()).unwrap();
    assert_eq!(labels[1].label, step_db::steps::StepLabel::Run);
    assert_eq!(labels[4].label, step_db::steps::StepLabel::Leap);
    assert_eq!(labels[4].confidence, 1.0);
    // Labels are matched exactly: case and spaces matter.
    f[4].behaviour = Some("Walk".into());
    assert!(PaperClassifier::default().classify(&f, patterns()).is_err());
}
