#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test
//! Composing onto a character (`ComposeJob::character`, issue 30): the
//! bundled mixed path onto the 31-joint CMU skeleton of `cmu-hahne/01_01`
//! stands on every footprint exactly, with the character's joint names and
//! bone lengths; and a character of another height (the database's own
//! skeleton scaled by 0.8 to 1.25, `Character::scaled`, what `stepwise
//! compose --leg-length` composes for) with its footprints scaled alike
//! gets the same behaviours and the same exact placement; a leg length of
//! 0 is an error.

mod common;

use common::shared::{example, shared, shared_clips};
use composer::character::Character;
use composer::compose::{ComposeJob, Composition};
use mocap_io::fk::ClipPositions;
use step_db::footprint::Footprint;

fn onto(f: &[Footprint], s: &common::shared::Shared, ch: &Character) -> Composition {
    let mut job = ComposeJob::new(f, &s.composer);
    job.character = Some(ch);
    job.run().unwrap()
}

/// Every footprint of the input stood on within 1 mm, its heading within
/// 2° and its drift under 1 mm per frame; every bone its rest length.
fn exact(c: &Composition, what: &str) {
    for fp in c
        .report
        .footprints
        .iter()
        .filter(|f| f.original_index.is_some())
    {
        assert!(
            fp.planted_frames.is_some(),
            "{what}: footprint {} never stood on",
            fp.index
        );
        let e = fp.max_placement_error_m.unwrap();
        assert!(e <= 1e-3, "{what}: footprint {} {e} m off", fp.index);
        assert!(
            fp.heading_error_deg.unwrap() <= 2.0,
            "{what}: footprint {}",
            fp.index
        );
        assert!(
            fp.drift_mm_per_frame.unwrap().max <= 1.0,
            "{what}: footprint {}",
            fp.index
        );
    }
    let p = ClipPositions::compute(&c.clip);
    for f in 0..c.clip.frame_count() {
        for (j, joint) in c.clip.skeleton().joints().iter().enumerate() {
            if let Some(parent) = joint.parent {
                let d = (p.joint(f, j) - p.joint(f, parent)).length();
                assert!(
                    (d - joint.offset.length()).abs() < 1e-6,
                    "{what}: {} at {f}",
                    joint.name
                );
            }
        }
    }
}

#[test]
fn the_mixed_path_onto_the_cmu_skeleton_stands_on_every_footprint() {
    let Some(s) = shared() else { return };
    let Some([path]) = shared_clips(["cmu-hahne/01_01.bvh"]) else {
        return;
    };
    let ch = Character::from_file(&path, None).unwrap();
    let file = example("mixed.json");
    let c = onto(&file.footprints, s, &ch);
    assert_eq!(c.clip.skeleton().joint_count(), 31);
    assert!(c.clip.skeleton().find("LeftToeBase").is_some());
    assert!(
        c.report.notes.iter().any(|n| n.contains("played by")),
        "{:?}",
        c.report.notes
    );
    exact(&c, "onto cmu 01_01");
}

#[test]
fn a_character_of_other_proportions_gets_the_same_behaviours() {
    let Some(s) = shared() else { return };
    let file = example("mixed.json");
    let base = ComposeJob::new(&file.footprints, &s.composer)
        .run()
        .unwrap();
    let labels = |c: &Composition| -> Vec<String> {
        c.report
            .footprints
            .iter()
            .map(|f| f.behaviour.clone())
            .collect()
    };
    let rig = &s.composer.candidates().rig().skeleton;
    let legs = retarget::bones::leg_length(rig, &retarget::Roles::guess(rig).unwrap());
    for k in [0.8, 0.9, 1.1, 1.25] {
        // The database's skeleton, k times as large.
        let ch = Character::scaled(rig, k * legs).unwrap();
        assert!((ch.leg_length_m() - k * legs).abs() < 1e-9);
        let scaled: Vec<Footprint> = file
            .footprints
            .iter()
            .map(|f| Footprint {
                position: f.position.map(|x| x * k),
                ..f.clone()
            })
            .collect();
        let c = onto(&scaled, s, &ch);
        assert_eq!(labels(&c), labels(&base), "×{k}");
        exact(&c, &format!("×{k}"));
    }
    let e = Character::scaled(rig, 0.0).unwrap_err();
    assert!(e.contains("leg length"), "{e}");
}

/// A character whose foot joints no name search finds (the cmu-hahne
/// skeleton with its feet and toes renamed) cannot be guessed, and can with
/// a map naming them: its feet are the ones the map names, and a
/// composition onto it stands on every footprint.
#[test]
fn a_character_map_can_name_the_feet() {
    let Some(s) = shared() else { return };
    let Some([path]) = shared_clips(["cmu-hahne/01_01.bvh"]) else {
        return;
    };
    let clip = mocap_io::bvh::read_file(&path).unwrap().clip;
    let mut text = mocap_io::bvh::to_string(&clip.frames_in(0..1).unwrap());
    for (from, to) in [
        ("JOINT LeftFoot", "JOINT lf"),
        ("JOINT RightFoot", "JOINT rf"),
        ("JOINT LeftToeBase", "JOINT lt"),
        ("JOINT RightToeBase", "JOINT rt"),
    ] {
        text = text.replace(from, to);
    }
    let renamed = mocap_io::bvh::read_str(&text).unwrap().clip;
    assert!(Character::from_clip("renamed", &renamed, None).is_err());
    let map = r#"{"LeftFoot": "lf", "RightFoot": "rf", "LeftToe": "lt", "RightToe": "rt"}"#;
    let ch = Character::from_clip("renamed", &renamed, Some(map)).unwrap();
    let sk = &ch.skeleton;
    assert_eq!(sk.joints()[ch.feet.left.ankle].name, "lf");
    assert_eq!(sk.joints()[ch.feet.right.ankle].name, "rf");
    assert_eq!(
        ch.feet.left.toe,
        mocap_io::ToePoint::Joint(sk.find("lt").unwrap())
    );
    let file = example("straight-walk.json");
    exact(
        &onto(&file.footprints, s, &ch),
        "onto the renamed cmu skeleton",
    );
}
