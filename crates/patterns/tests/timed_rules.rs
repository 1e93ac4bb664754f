//! The rules that need footprint times, each on a sequence built for it,
//! with the patterns of cmu-deepmimic: two timed touch-downs of opposite
//! feet within `simultaneous_s` are one two-feet landing whatever the feet's
//! spacing; the same foot twice is a hop only when the gap is no longer than
//! the database's longest hop (`hop_max_s`).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::fp;
use mocap_io::Side;
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};
use step_db::footprint::Footprint;
use step_db::steps::{Feet, StepLabel};

fn patterns() -> &'static Patterns {
    &common::data().patterns["cmu-deepmimic"]
}

fn timed(mut f: Footprint, t: f64) -> Footprint {
    f.time = Some(t);
    f
}

#[test]
fn simultaneous_touch_downs_are_a_two_feet_landing_at_any_spacing() {
    let p = patterns();
    let dt = 0.5 * p.simultaneous_s;
    // Standing side by side, then both feet land 0.7 m ahead, 0.6 m apart
    // (wider than the spatial two-feet pattern's d_max).
    let f = vec![
        timed(fp(Side::Left, 0.1, 0.0, 0.0, 0.0), 0.0),
        timed(fp(Side::Right, -0.1, 0.0, 0.0, 0.0), 0.0),
        timed(fp(Side::Left, 0.3, 0.0, 0.7, 0.0), 1.0),
        timed(fp(Side::Right, -0.3, 0.0, 0.7, 0.0), 1.0 + dt),
    ];
    let c = PaperClassifier::default().classify(&f, p).unwrap();
    assert_eq!(c[2].label, StepLabel::JumpTwoFeet, "{:?}", c[2]);
    assert_eq!(
        (c[2].takeoff, c[2].landing),
        (Some(Feet::Both), Some(Feet::Both))
    );
    assert_eq!(c[3].label, StepLabel::JumpTwoFeet, "{:?}", c[3]);
    // The same layout, the second foot landing well after the first: not a
    // two-feet landing by time.
    let mut late = f.clone();
    late[3].time = Some(1.0 + 4.0 * p.simultaneous_s.max(0.1));
    let c = PaperClassifier::default().classify(&late, p).unwrap();
    assert!(
        !(c[2].landing == Some(Feet::Both) && c[2].reason.contains("touch down within")),
        "{:?}",
        c[2]
    );
}

#[test]
fn the_same_foot_twice_is_a_hop_only_within_the_longest_hop() {
    let p = patterns();
    let max = p.speed.hop_max_s.expect("cmu-deepmimic has timed hops");
    let f = |gap: f64| {
        vec![
            timed(fp(Side::Left, 0.1, 0.0, 0.0, 0.0), 0.0),
            timed(fp(Side::Right, -0.1, 0.0, 0.0, 0.0), 0.0),
            timed(fp(Side::Right, -0.1, 0.0, 0.4, 0.0), 1.0),
            timed(fp(Side::Right, -0.1, 0.0, 0.8, 0.0), 1.0 + gap),
        ]
    };
    let classify = |f: &[Footprint]| PaperClassifier::default().classify(f, p).unwrap();
    assert_eq!(classify(&f(0.5 * max))[3].label, StepLabel::Hop);
    let long = classify(&f(max + 0.5));
    assert_ne!(long[3].label, StepLabel::Hop, "{:?}", long[3]);
    assert!(!long[3].label.is_jump(), "{:?}", long[3]);
    // Without times the same foot twice is always a hop.
    let mut untimed = f(max + 0.5);
    for x in &mut untimed {
        x.time = None;
    }
    assert_eq!(classify(&untimed)[3].label, StepLabel::Hop);
}
