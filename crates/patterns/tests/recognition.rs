//! Leave-one-clip-out recognition on the shared captures (the issue's
//! acceptance): for every clip, patterns are learned from the database
//! without that clip (and its mirrored twins), the clip's own footprints are
//! classified, and each footprint that ends a complete step of the database
//! is compared with that step's data-derived label. The sets are built from
//! every capture folder (for `cmu-deepmimic`, `../shared/mocap` and
//! `../shared/mocap-extra`), each clip read at its database's frame rate;
//! the footprints are classified timed (their touch-down times, the
//! acceptance) and untimed (positions and headings only, reported).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::data::MocapRoots;
use mocap_io::{Clip, FootJoints};
use patterns::learn::Family;
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};
use std::collections::BTreeMap;
use step_db::build::{BuildOptions, build_database};
use step_db::steps::{Feet, StepLabel, detect_plants};

fn metres(dir: &MocapRoots, rel: &str, fps: f64) -> Clip {
    let mut clip = mocap_io::bvh::read_file(dir.resolve(rel).unwrap())
        .unwrap()
        .clip;
    let s = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(s.metres_per_unit).unwrap();
    step_db::build::at_rate(&clip, fps, None).unwrap()
}

fn family_name(l: StepLabel) -> &'static str {
    match Family::of(l) {
        Some(f) => f.name(),
        None => match l {
            StepLabel::StairUp | StepLabel::StairDown => "stair",
            _ => "stand",
        },
    }
}

#[test]
fn leave_one_clip_out_recognition() {
    let dir = mocap_io::data::mocap_roots(&[]).unwrap();
    let (mut untimed_right, mut untimed_extra) = (0usize, (0usize, 0usize));
    let mut timed_extra = 0usize;
    let mut confusion: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    let (mut right, mut total) = (0usize, 0usize);
    let (mut cfg_right, mut cfg_total) = (0usize, 0usize);
    let mut misses = Vec::new();
    let mut per_set: BTreeMap<&str, (usize, usize, usize, usize, usize)> = BTreeMap::new();
    let mut dbs = BTreeMap::new();
    for set in ["cmu-deepmimic", "bandai-namco", "cmu-hahne"] {
        dbs.insert(
            set,
            build_database(&BuildOptions::new(&dir, set).unwrap())
                .unwrap()
                .0,
        );
    }
    for (set, db) in &dbs {
        let clips: Vec<String> = db.build.sources.iter().map(|s| s.path.clone()).collect();
        for rel in &clips {
            // cmu-hahne holds one clip: leaving it out leaves nothing, so its
            // footprints are recognised with the patterns of cmu-deepmimic
            // (another adult CMU subject, 0.83 m legs against 0.84 m).
            let patterns = if clips.len() == 1 {
                Patterns::learn(&dbs["cmu-deepmimic"]).unwrap()
            } else {
                Patterns::learn_from(db, |s| &s.clip != rel).unwrap()
            };
            let clip = metres(&dir, rel, db.build.fps);
            let extra = db.build.sources.iter().any(|s| {
                &s.path == rel
                    && dir
                        .roots()
                        .first()
                        .is_some_and(|r| r.display().to_string() != s.root)
            });
            let feet = FootJoints::detect(clip.skeleton()).unwrap();
            let plants = detect_plants(&clip, feet);
            let footprints: Vec<_> = plants
                .iter()
                .map(|p| p.to_footprint(clip.frame_time()))
                .collect();
            let labels = PaperClassifier::default()
                .classify(&footprints, &patterns)
                .unwrap();
            let untimed: Vec<_> = footprints
                .iter()
                .map(|f| step_db::footprint::Footprint {
                    time: None,
                    ..f.clone()
                })
                .collect();
            let untimed_labels = PaperClassifier::default()
                .classify(&untimed, &patterns)
                .unwrap();
            for (i, plant) in plants.iter().enumerate() {
                let Some(step) = db.steps.iter().find(|s| {
                    !s.mirrored
                        && &s.clip == rel
                        && s.is_complete()
                        && s.p_end.start == plant.frames.start as i64 - s.frames.start as i64
                        && s.action == plant.foot
                }) else {
                    continue;
                };
                let truth = family_name(step.label);
                let got = family_name(labels[i].label);
                *confusion.entry((truth, got)).or_default() += 1;
                total += 1;
                let untimed_ok = family_name(untimed_labels[i].label) == truth;
                untimed_right += usize::from(untimed_ok);
                per_set.entry(*set).or_default().4 += usize::from(untimed_ok);
                if extra {
                    untimed_extra.1 += 1;
                    untimed_extra.0 += usize::from(untimed_ok);
                    timed_extra += usize::from(truth == got);
                }
                let tally = per_set.entry(*set).or_default();
                tally.1 += 1;
                if truth == got {
                    right += 1;
                    tally.0 += 1;
                } else {
                    misses.push(format!(
                        "{rel} footprint {i}: data {} → {} ({})",
                        step.label, labels[i].label, labels[i].reason
                    ));
                }
                if step.label.is_jump() {
                    cfg_total += 1;
                    let ok = labels[i].takeoff.map(|f| matches!(f, Feet::Both))
                        == Some(matches!(step.takeoff, Feet::Both))
                        && labels[i].landing.map(|f| matches!(f, Feet::Both))
                            == Some(matches!(step.landing, Feet::Both));
                    let tally = per_set.entry(*set).or_default();
                    tally.3 += 1;
                    if ok {
                        cfg_right += 1;
                        tally.2 += 1;
                    } else {
                        misses.push(format!(
                            "{rel} footprint {i}: jump feet data {:?}→{:?}, got {:?}→{:?}",
                            step.takeoff, step.landing, labels[i].takeoff, labels[i].landing
                        ));
                    }
                }
            }
        }
    }
    eprintln!("confusion (data → recognised):");
    for ((t, g), n) in &confusion {
        eprintln!("  {t:>6} → {g:<6} {n}");
    }
    let acc = right as f64 / total as f64;
    let cfg = cfg_right as f64 / cfg_total.max(1) as f64;
    eprintln!(
        "accuracy {right}/{total} = {:.1}%; jump feet {cfg_right}/{cfg_total} = {:.1}%",
        100.0 * acc,
        100.0 * cfg
    );
    eprintln!(
        "untimed footprints: {untimed_right}/{total} = {:.1}%; the clips of the other folders (mocap-extra): timed {timed_extra}/{n}, untimed {}/{n}",
        100.0 * untimed_right as f64 / total as f64,
        untimed_extra.0,
        n = untimed_extra.1
    );
    for (set, (r, t, cr, ct, u)) in &per_set {
        eprintln!("  {set}: {r}/{t} steps ({u} untimed), jump feet {cr}/{ct}");
    }
    for m in &misses {
        eprintln!("  {m}");
    }
    assert!(total > 300, "only {total} steps compared");
    // The targets are 95 % (walk / run / jump) and 90 % (jump feet);
    // measured with both capture folders (issue 27): 639/667 = 95.8 % and
    // 43/44 = 97.7 %, untimed 544/667 = 81.6 % (503/667 = 75.4 % while the
    // two-feet pattern learned from mocap-extra's running stops, which the
    // data calls one-foot jumps); on ../shared/mocap alone
    // 346/359 = 96.4 % and 42/42 = 100 %, untimed 311/359 = 86.6 % (345 and
    // 41 before the running reach made cmu 49_04's leap a leap; before the
    // timed two-feet landing, hop-gap and speed rules: 92.5 % and 85.7 %).
    // These floors, slightly below, guard what the rules reach now (and stay
    // above the targets), so a change that makes recognition worse fails
    // here. Untimed, a stride alone cannot tell the mocap-extra runs' slow
    // first steps from walking: reported, with a floor.
    let untimed = untimed_right as f64 / total as f64;
    assert!(acc >= 0.955, "accuracy {acc}");
    assert!(cfg >= 0.95, "jump configuration accuracy {cfg}");
    assert!(untimed >= 0.80, "untimed accuracy {untimed}");
}
