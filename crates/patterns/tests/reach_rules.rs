//! The walking and running reaches (`GlobalPatterns::walk_reach`,
//! `run_reach`), with the patterns of cmu-deepmimic: the farthest any
//! walking (running) step of the database lands from its support footprint.
//! A footprint farther than the walking reach from its support is not
//! walked to, whatever its stride, and such a step with a height change is
//! a running step that changes height, not a stair step; one farther than
//! the running reach is a leap when the database has jumps. And a two-feet
//! landing has two feet: the footprint after its second foot is not a
//! third.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::fp;
use mocap_io::Side;
use patterns::learn::Family;
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;

fn patterns() -> &'static Patterns {
    &common::data().patterns["cmu-deepmimic"]
}

fn classify(f: &[Footprint]) -> Vec<patterns::Classification> {
    PaperClassifier::default().classify(f, patterns()).unwrap()
}

/// Standing side by side, a short step of the right foot, then the left
/// foot's stride of `stride` m straight ahead to height `y`, with the right
/// footprint `lateral` m to its side.
fn layout(stride: f64, lateral: f64, y: f64) -> Vec<Footprint> {
    vec![
        fp(Side::Left, 0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1 - lateral, 0.0, 0.5 * stride, 0.0),
        fp(Side::Left, 0.1, y, stride, 0.0),
    ]
}

#[test]
fn the_reaches_are_the_farthest_landings_of_the_database() {
    let db = &common::data().dbs["cmu-deepmimic"];
    let farthest = |family: Family| {
        db.steps
            .iter()
            .filter(|s| Family::of(s.label) == Some(family))
            .map(|s| s.p_end.position.x.hypot(s.p_end.position.z))
            .fold(0.0, f64::max)
    };
    let g = &patterns().global;
    assert_eq!(g.walk_reach_max(), Some(farthest(Family::Walk)));
    assert_eq!(g.run_reach_max(), Some(farthest(Family::Run)));
    assert!(g.walk_reach_max() < g.run_reach_max());
    let reach = g.walk_reach.as_ref().unwrap();
    // Shorter than the longest walking stride: the two measures differ.
    assert!(
        reach.max < patterns().global.walk_max(),
        "{} {}",
        reach.max,
        patterns().global.walk_max()
    );
}

#[test]
fn a_walking_stride_beyond_the_walking_reach_is_run() {
    let p = patterns();
    let reach = p.global.walk_reach_max().unwrap();
    // A stride in the walking-only area (below running's 5th percentile).
    let stride = 0.6;
    assert!(stride < p.global.walk_run_overlap.unwrap().0);
    // Beside the support foot: a walk.
    let near = classify(&layout(stride, 0.1, 0.0));
    assert_eq!(near[3].label, StepLabel::Walk, "{:?}", near[3]);
    // The support footprint far out to the side: the left foot lands
    // farther from it than any walking step.
    let lateral = reach + 0.1;
    let far = layout(stride, lateral, 0.0);
    let d = (far[3].position() - far[2].position()).length();
    assert!(d > reach, "{d} {reach}");
    let c = classify(&far);
    assert_eq!(Family::of(c[3].label), Some(Family::Run), "{:?}", c[3]);
    assert!(
        c[3].reason.contains("farther than any walking step"),
        "{}",
        c[3].reason
    );
}

#[test]
fn a_height_change_on_a_step_that_is_run_is_no_stair_step() {
    let p = patterns();
    let reach = p.global.walk_reach_max().unwrap();
    let up = p.height.stair_threshold + 0.05;
    // Walked: a stair step.
    let c = classify(&layout(0.6, 0.1, up));
    assert_eq!(c[3].label, StepLabel::StairUp, "{:?}", c[3]);
    let c = classify(&layout(0.6, 0.1, -up));
    assert_eq!(c[3].label, StepLabel::StairDown, "{:?}", c[3]);
    // Beyond the walking reach: a running step (the composer adapts it
    // to the height change).
    for y in [up, -up] {
        let c = classify(&layout(0.6, reach + 0.1, y));
        assert_eq!(Family::of(c[3].label), Some(Family::Run), "{y}: {:?}", c[3]);
    }
    // A stride in the running-only area with a height change: running too.
    let run_stride = p.global.walk_max() + 0.1;
    let c = classify(&layout(run_stride, 0.1, up));
    assert_eq!(Family::of(c[3].label), Some(Family::Run), "{:?}", c[3]);
}

#[test]
fn a_step_beyond_the_running_reach_is_a_leap_when_the_data_has_jumps() {
    let p = patterns();
    let run_reach = p.global.run_reach_max().unwrap();
    // A stride in A_walk ∩ A_run, then a step in the running-only area so
    // the look-ahead makes it a run.
    let stride = p.global.walk_max() - 0.05;
    let run = |lateral: f64| {
        let mut f = layout(stride, lateral, 0.0);
        f.push(fp(
            Side::Right,
            -0.1 - lateral,
            0.0,
            0.5 * stride + p.global.walk_max() + 0.2,
            0.0,
        ));
        f
    };
    let c = classify(&run(0.1));
    assert_eq!(Family::of(c[3].label), Some(Family::Run), "{:?}", c[3]);
    // The support footprint so far to the side that the foot lands beyond
    // every running step's landing: a leap.
    let lateral = run_reach;
    let f = run(lateral);
    assert!((f[3].position() - f[2].position()).length() > run_reach);
    let c = classify(&f);
    assert_eq!(c[3].label, StepLabel::Leap, "{:?}", c[3]);
    assert!(
        c[3].reason.contains("farther than any running step"),
        "{}",
        c[3].reason
    );
    // bandai-namco has no jumps: there it stays a run.
    let bandai = &common::data().patterns["bandai-namco"];
    assert!(!bandai.global.has_jumps());
    let far = bandai.global.run_reach_max().unwrap() + 0.3;
    let f = vec![
        fp(Side::Left, 0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1 - far, 0.0, 0.6, 0.0),
        fp(Side::Left, 0.1, 0.0, 1.2, 0.0),
    ];
    let c = PaperClassifier::default().classify(&f, bandai).unwrap();
    assert_eq!(Family::of(c[3].label), Some(Family::Run), "{:?}", c[3]);
}

#[test]
fn a_two_feet_landing_has_two_feet() {
    // Standing side by side, both feet jump 0.8 m ahead and land side by
    // side, then the left foot shuffles 3 cm, beside the right again.
    let f = vec![
        fp(Side::Left, 0.1, 0.0, 0.0, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.0, 0.0),
        fp(Side::Left, 0.1, 0.0, 0.8, 0.0),
        fp(Side::Right, -0.1, 0.0, 0.8, 0.0),
        fp(Side::Left, 0.1, 0.0, 0.83, 0.0),
    ];
    let c = classify(&f);
    assert_eq!(c[2].label, StepLabel::JumpTwoFeet, "{:?}", c[2]);
    assert_eq!(c[3].label, StepLabel::JumpTwoFeet, "{:?}", c[3]);
    assert!(c[3].reason.starts_with("second foot"), "{}", c[3].reason);
    // Not a third foot of that landing.
    assert!(!c[4].reason.starts_with("second foot"), "{:?}", c[4]);
    assert_eq!(c[4].label, StepLabel::Walk, "{:?}", c[4]);
}
