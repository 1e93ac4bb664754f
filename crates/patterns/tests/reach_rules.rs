//! The walking reach (`GlobalPatterns::walk_reach`), with the patterns of
//! cmu-deepmimic: it is the farthest any walking step of the database lands
//! from its support footprint, and a footprint farther than that from its
//! support is not walked to, whatever its stride; such a step with a height
//! change is a running step that changes height, not a stair step.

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
fn the_walking_reach_is_the_farthest_walking_landing_of_the_database() {
    let db = &common::data().dbs["cmu-deepmimic"];
    let farthest = db
        .steps
        .iter()
        .filter(|s| Family::of(s.label) == Some(Family::Walk))
        .map(|s| s.p_end.position.x.hypot(s.p_end.position.z))
        .fold(0.0, f64::max);
    let reach = patterns().global.walk_reach.as_ref().unwrap();
    assert_eq!(reach.max, farthest);
    assert_eq!(patterns().global.walk_reach_max(), Some(farthest));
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
