//! Footprints of known database steps are recognised as the behaviour they
//! came from: the real footprints of the walking and running clips of
//! cmu-deepmimic and bandai-namco, classified with the patterns of their
//! own set, against the data-derived label of the step each footprint ends.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use patterns::learn::Family;
use patterns::{BehaviourClassifier, PaperClassifier};
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;

/// The family of every complete step of a clip, or `None` when a clip mixes
/// families (or has none).
fn clip_family(set: &str, clip: &common::RealClip) -> Option<Family> {
    let db = &common::data().dbs[set];
    let families: Vec<Option<Family>> = (0..clip.plants.len())
        .filter_map(|i| common::step_at(db, clip, i))
        .map(|s| Family::of(s.label))
        .collect();
    let first = *families.first()?;
    families
        .iter()
        .all(|f| *f == first)
        .then_some(first)
        .flatten()
}

struct Tally {
    right: usize,
    total: usize,
    misses: Vec<String>,
}

/// Compares, for every clip of `family`, the recognised family at each
/// footprint that ends a complete database step with the step's label.
fn tally(family: Family, strip_times: bool) -> Tally {
    let d = common::data();
    let mut t = Tally {
        right: 0,
        total: 0,
        misses: Vec::new(),
    };
    for clip in &d.clips {
        if clip_family(clip.set, clip) != Some(family) {
            continue;
        }
        let db = &d.dbs[clip.set];
        let mut f: Vec<Footprint> = clip.footprints.clone();
        if strip_times {
            for x in &mut f {
                x.time = None;
            }
        }
        let labels = PaperClassifier::default()
            .classify(&f, &d.patterns[clip.set])
            .unwrap();
        for (i, label) in labels.iter().enumerate() {
            let Some(step) = common::step_at(db, clip, i) else {
                continue;
            };
            t.total += 1;
            if Family::of(label.label) == Family::of(step.label) {
                t.right += 1;
            } else {
                t.misses.push(format!(
                    "{} footprint {i}: data {} → {} ({})",
                    clip.path, step.label, label.label, label.reason
                ));
            }
        }
    }
    t
}

fn report(name: &str, t: &Tally) -> f64 {
    let acc = t.right as f64 / t.total.max(1) as f64;
    eprintln!("{name}: {}/{} = {:.1}%", t.right, t.total, 100.0 * acc);
    for m in &t.misses {
        eprintln!("  {m}");
    }
    acc
}

#[test]
fn walking_clips_are_recognised_as_walking() {
    let t = tally(Family::Walk, false);
    let acc = report("walking clips, with times", &t);
    assert!(t.total >= 100, "only {} walking steps compared", t.total);
    // Every walking stride of the database is at most the walking maximum,
    // and the patterns come from these very steps: in their own set they
    // must all be recognised as walking (turns, side steps and backward
    // steps included).
    assert!(acc >= 0.98, "walking accuracy {acc}");
}

#[test]
fn running_clips_are_recognised_as_running() {
    let with = tally(Family::Run, false);
    let acc = report("running clips, with times", &with);
    assert!(
        with.total >= 40,
        "only {} running steps compared",
        with.total
    );
    assert!(acc >= 0.9, "running accuracy with times {acc}");
    // Without times only the stride and the look-ahead are left; a clip's
    // first running strides (accelerating, in A_walk ∩ A_run) are then long
    // walking steps unless a following step is in the running-only area.
    let without = tally(Family::Run, true);
    let acc_without = report("running clips, without times", &without);
    assert!(
        acc_without >= 0.78,
        "running accuracy without times {acc_without}"
    );
    assert!(
        acc_without <= acc,
        "times should help: {acc_without} without, {acc} with"
    );
}

#[test]
fn walking_footprints_without_times_stay_walking() {
    // Times only decide inside A_walk ∩ A_run: without them, walking strides
    // (at most the walking maximum) followed by walking strides are long
    // steps, never runs. (Without times, the closing side steps at the end
    // of 06_09 are indistinguishable from a sideways two-feet jump: both
    // pairs stand side by side.)
    let t = tally(Family::Walk, true);
    let acc = report("walking clips, without times", &t);
    assert!(acc >= 0.98, "walking accuracy without times {acc}");
}

#[test]
fn walk_and_side_step_labels_are_exact() {
    // Straight walking steps and side steps of the data get exactly their
    // label (the modifier, not only the family) in the walking clips of
    // cmu-deepmimic.
    let d = common::data();
    let (mut right, mut total) = (0usize, 0usize);
    let mut misses = Vec::new();
    for clip in d.clips.iter().filter(|c| c.set == "cmu-deepmimic") {
        if clip_family(clip.set, clip) != Some(Family::Walk) {
            continue;
        }
        let db = &d.dbs[clip.set];
        let labels = PaperClassifier::default()
            .classify(&clip.footprints, &d.patterns[clip.set])
            .unwrap();
        for (i, label) in labels.iter().enumerate() {
            let Some(step) = common::step_at(db, clip, i) else {
                continue;
            };
            if !matches!(step.label, StepLabel::Walk | StepLabel::SideStep) {
                continue;
            }
            total += 1;
            if label.label == step.label {
                right += 1;
            } else {
                misses.push(format!(
                    "{} footprint {i}: {} → {}",
                    clip.path, step.label, label.label
                ));
            }
        }
    }
    eprintln!("walk / side-step labels: {right}/{total}; {misses:?}");
    assert!(total >= 30, "only {total} steps");
    assert!(right as f64 >= 0.95 * total as f64, "{misses:?}");
}
