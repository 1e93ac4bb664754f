#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test
//! The README's main job on the default data: every capture folder of the
//! `cmu-deepmimic` set (`../shared/mocap` and `../shared/mocap-extra`), not
//! the first one alone as the other tests' shared database.

mod common;

use common::shared::example;
use composer::compose::{ComposeJob, Composer};
use composer::database::Database;
use step_db::build::{BuildOptions, build_database};

/// `examples/mixed.json` (walking, a curve, a run, a one-foot jump, a stair
/// rise, walking again) is recognised as what it is on the database of
/// both folders, and every footprint is stood on. With the running stops of
/// `mocap-extra` learned as jumps with a two-feet landing (their feet land
/// staggered, |θ| 79°), every walking pair of it became a two-feet jump.
#[test]
fn the_main_job_on_the_default_data_walks_runs_jumps_and_climbs() {
    let Ok(roots) = mocap_io::data::mocap_roots(&[]) else {
        eprintln!("skipped: no capture folder (set STEPWISE_MOCAP)");
        return;
    };
    if roots.roots().len() < 2 {
        eprintln!("skipped: only one capture folder ({})", roots.describe());
        return;
    }
    let (steps, _) = build_database(&BuildOptions::new(&roots, "cmu-deepmimic").unwrap()).unwrap();
    let composer = Composer::new(Database::from_steps(steps).unwrap()).unwrap();
    let file = example("mixed.json");
    let c = ComposeJob::new(&file.footprints, &composer).run().unwrap();
    let labels: Vec<&str> = c
        .report
        .footprints
        .iter()
        .map(|f| f.behaviour.as_str())
        .collect();
    let count = |l: &str| labels.iter().filter(|x| **x == l).count();
    let expected = [
        "stand",
        "walk",
        "walk-turn",
        "run",
        "run-turn",
        "jump-one-foot",
        "stair-up",
    ];
    assert!(
        labels.iter().all(|l| expected.contains(l)),
        "behaviours {labels:?}"
    );
    assert_eq!(count("jump-one-foot"), 2, "{labels:?}");
    assert_eq!(count("stair-up"), 5, "{labels:?}");
    assert!(count("run") + count("run-turn") >= 5, "{labels:?}");
    for f in &c.report.footprints {
        assert!(
            f.planted_frames.is_some(),
            "footprint {} never stood on",
            f.index
        );
        assert!(
            f.max_placement_error_m.is_some_and(|e| e < 1e-3),
            "footprint {}: {:?}",
            f.index,
            f.max_placement_error_m
        );
    }
}
