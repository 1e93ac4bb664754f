//! The retargeting pairs of issue 30 on the shared skeletons: from
//! `cmu-deepmimic` onto the 31-joint CMU skeleton of `cmu-hahne/01_01.bvh`
//! and onto the 22-joint `bandai-namco` one, and from `bandai-namco` onto
//! `cmu-deepmimic`'s. Skipped (with a message) without the shared data.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::units::{LengthUnit, leg_length};
use mocap_io::{Clip, FootJoints};
use retarget::conformance::{follows_bones, keeps_bone_lengths, scales_the_hips};
use retarget::{BoneDirections, Retargeter, Role, Roles};
use std::path::PathBuf;

fn shared(rel: &str) -> Option<PathBuf> {
    let roots = mocap_io::data::mocap_roots(&[]).ok()?;
    roots.resolve(rel).ok()
}

/// A clip in metres.
fn load(rel: &str) -> Option<Clip> {
    let Some(path) = shared(rel) else {
        eprintln!("skipped: no {rel} (set STEPWISE_MOCAP)");
        return None;
    };
    let mut clip = mocap_io::bvh::read_file(&path).unwrap().clip;
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    let unit = LengthUnit::from_leg_length(leg_length(clip.skeleton(), &feet).unwrap()).unwrap();
    clip.scale_lengths(unit.metres_per_unit()).unwrap();
    Some(clip)
}

fn names(c: &Clip, r: &Roles) -> String {
    r.iter()
        .map(|(role, p)| {
            let n = match p {
                retarget::Point::Joint(j) => c.skeleton().joints()[j].name.clone(),
                retarget::Point::EndSite(e) => format!(
                    "{} (End Site)",
                    c.skeleton().joints()[c.skeleton().end_sites()[e].parent].name
                ),
            };
            format!("{}={n}", role.name())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The clip `from` retargeted onto the skeleton of `onto`, both in metres,
/// with the roles guessed: (source, its roles, target, its roles, result).
/// `None` (with a message) without the shared data.
fn retargeted(from: &str, onto: &str) -> Option<(Clip, Roles, Clip, Roles, Clip)> {
    let (source, target) = (load(from)?, load(onto)?);
    let sr = Roles::guess(source.skeleton()).unwrap();
    let tr = Roles::guess(target.skeleton()).unwrap();
    let out = BoneDirections
        .retarget(&source, &sr, target.skeleton(), &tr)
        .unwrap();
    Some((source, sr, target, tr, out))
}

/// The issue's three pairs: (source clip, target skeleton).
const PAIRS: [(&str, &str); 3] = [
    ("cmu-deepmimic/02_02.bvh", "cmu-hahne/01_01.bvh"),
    (
        "cmu-deepmimic/02_02.bvh",
        "bandai-namco/dataset-2_walk_normal_001.bvh",
    ),
    (
        "bandai-namco/dataset-2_walk_normal_001.bvh",
        "cmu-deepmimic/02_02.bvh",
    ),
];

#[test]
fn the_three_pairs_keep_bone_lengths_and_follow_the_source() {
    for (from, onto) in PAIRS {
        let Some((source, sr, target, tr, out)) = retargeted(from, onto) else {
            return;
        };
        eprintln!("{from}: {}", names(&source, &sr));
        eprintln!("{onto}: {}", names(&target, &tr));
        assert_eq!(out.frame_count(), source.frame_count());
        keeps_bone_lengths(&out, 1e-6).unwrap();
        let worst = follows_bones(&source, &sr, &out, &tr, 1e-3).unwrap();
        let scale = retarget::bones::leg_length(target.skeleton(), &tr)
            / retarget::bones::leg_length(source.skeleton(), &sr);
        scales_the_hips(&source, &sr, &out, &tr, scale, 1e-9).unwrap();
        eprintln!("{from} → {onto}: legs × {scale:.3}, worst bone {worst:.2e}°");
        for role in [Role::Pelvis, Role::Chest, Role::Foot(mocap_io::Side::Left)] {
            assert!(tr.get(role).is_some(), "{onto}: no {}", role.name());
        }
    }
}

/// A → B → A: the largest joint distance (m) between a clip and its round
/// trip through another skeleton, over every frame and every joint of the
/// body (the pelvis and below it: a root above the pelvis, as Bandai's
/// `joint_Root`, is a ground marker the two clips may keep apart).
fn round_trip(from: &str, via: &str) -> Option<(f64, String)> {
    let (a, b) = (load(from)?, load(via)?);
    let (ra, rb) = (
        Roles::guess(a.skeleton()).unwrap(),
        Roles::guess(b.skeleton()).unwrap(),
    );
    let there = BoneDirections.retarget(&a, &ra, b.skeleton(), &rb).unwrap();
    let back = BoneDirections
        .retarget(&there, &rb, a.skeleton(), &ra)
        .unwrap();
    let (p, q) = (
        mocap_io::fk::ClipPositions::compute(&a),
        mocap_io::fk::ClipPositions::compute(&back),
    );
    let pelvis = ra
        .get(Role::Pelvis)
        .and_then(retarget::Point::joint)
        .unwrap();
    let mut worst = (0.0, String::new());
    for f in 0..a.frame_count() {
        for (j, joint) in a.skeleton().joints().iter().enumerate() {
            if !a.skeleton().is_ancestor(pelvis, j) {
                continue;
            }
            let d = (p.joint(f, j) - q.joint(f, j)).length();
            if d > worst.0 {
                worst = (d, format!("{} at frame {f}", joint.name));
            }
        }
    }
    Some(worst)
}

/// Measured: 37 mm from the humanoid3d through cmu 01_01 and back (76 mm
/// while 01_01's chest stayed at its rest orientation, its neck bone having
/// no length), 77 mm from Bandai through the humanoid3d and back (the
/// humanoid3d has no clavicles, so the clavicle stays at its rest pose on
/// the chest and the arm below it is offset), 0.0 mm from the humanoid3d
/// through Bandai and back.
#[test]
fn a_round_trip_keeps_the_joints_within_a_measured_bound() {
    for (from, via, bound_m) in [
        ("cmu-deepmimic/02_02.bvh", "cmu-hahne/01_01.bvh", 0.05),
        (
            "cmu-deepmimic/02_02.bvh",
            "bandai-namco/dataset-2_walk_normal_001.bvh",
            0.001,
        ),
        (
            "bandai-namco/dataset-2_walk_normal_001.bvh",
            "cmu-deepmimic/02_02.bvh",
            0.1,
        ),
    ] {
        let Some((d, at)) = round_trip(from, via) else {
            return;
        };
        eprintln!(
            "{from} → {via} → back: largest joint distance {:.1} mm ({at})",
            d * 1e3
        );
        assert!(d <= bound_m, "{from} via {via}: {d} m ({at})");
    }
}

/// A skeleton whose foot joints no name search finds (cmu-hahne/01_01 with
/// `LeftFoot`, `RightFoot` and the toes renamed) has no guess, and a map
/// that names them gives every role the original's guess gives.
#[test]
fn a_map_that_names_the_feet_is_enough_for_the_guess() {
    let Some(original) = load("cmu-hahne/01_01.bvh") else {
        return;
    };
    let mut text = mocap_io::bvh::to_string(&original.frames_in(0..1).unwrap());
    for (from, to) in [
        ("JOINT LeftFoot", "JOINT lf"),
        ("JOINT RightFoot", "JOINT rf"),
        ("JOINT LeftToeBase", "JOINT lt"),
        ("JOINT RightToeBase", "JOINT rt"),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let renamed = mocap_io::bvh::read_str(&text).unwrap().clip;
    let s = renamed.skeleton();
    let e = Roles::guess(s).unwrap_err().to_string();
    assert!(e.contains("ankle"), "{e}");
    let map = r#"{"LeftFoot": "lf", "RightFoot": "rf", "LeftToe": "lt", "RightToe": "rt"}"#;
    let guessed = Roles::guess_with(s, Some(map)).unwrap();
    let expected = Roles::guess(original.skeleton()).unwrap();
    for role in Role::ALL {
        assert_eq!(guessed.get(role), expected.get(role), "{}", role.name());
    }
    // Without the toes the feet end at the ankles' only children.
    let feet_only = Roles::guess_with(s, Some(r#"{"LeftFoot": "lf", "RightFoot": "rf"}"#)).unwrap();
    assert_eq!(
        feet_only.get(Role::Toe(mocap_io::Side::Left)),
        expected.get(Role::Toe(mocap_io::Side::Left))
    );
    // A map naming a joint the skeleton lacks is an error naming it.
    let e = Roles::guess_with(s, Some(r#"{"LeftFoot": "nope", "RightFoot": "rf"}"#))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope"), "{e}");
}

/// The legs hang where the source's do: a walk played by each pair's target
/// keeps its lowest ankle at the source's lowest, times the leg ratio, to
/// within the feet's own difference of build. (Placing the root instead,
/// a cmu-hahne walk from the humanoid3d had its ankles 11 cm below the
/// floor: the CMU root sits 10 cm above its hip joints.)
#[test]
fn a_retargeted_walk_keeps_its_feet_at_the_sources_height() {
    for (from, onto) in PAIRS {
        let (Some(source), Some(target)) = (load(from), load(onto)) else {
            return;
        };
        let (sr, tr) = (
            Roles::guess(source.skeleton()).unwrap(),
            Roles::guess(target.skeleton()).unwrap(),
        );
        let out = BoneDirections
            .retarget(&source, &sr, target.skeleton(), &tr)
            .unwrap();
        let scale = retarget::bones::leg_length(target.skeleton(), &tr)
            / retarget::bones::leg_length(source.skeleton(), &sr);
        let lowest = |clip: &Clip, roles: &Roles| {
            let p = mocap_io::fk::ClipPositions::compute(clip);
            let ankles = [mocap_io::Side::Left, mocap_io::Side::Right].map(|s| {
                roles
                    .get(Role::Foot(s))
                    .and_then(retarget::Point::joint)
                    .unwrap()
            });
            (0..clip.frame_count())
                .flat_map(|f| ankles.map(|a| p.joint(f, a).y))
                .fold(f64::INFINITY, f64::min)
        };
        let (a, b) = (lowest(&source, &sr) * scale, lowest(&out, &tr));
        eprintln!(
            "{from} → {onto}: lowest ankle {:.3} m, source's × legs {a:.3} m",
            b
        );
        assert!(
            (a - b).abs() <= 0.03,
            "{from} → {onto}: {b:.3} against {a:.3} m"
        );
    }
}

/// The chest turns with the source's even where the target's neck bone
/// has no length: cmu 01_01's `Neck` sits on `Spine1` (its chest), so the
/// chest → neck direction the chest is aligned by does not exist at rest,
/// and the chest aims at the first point above it instead (`Neck1`).
/// The line from the right to the left upper arm, seen from above, keeps
/// within 0.7° of the source's over 02_02 and within 2.1° over 127_09 (a
/// walk that turns 47°). With the chest left at its rest orientation, as it
/// was, it was 96° off over 02_02.
#[test]
fn the_chest_turns_with_the_source_where_the_neck_has_no_length() {
    for from in ["cmu-deepmimic/02_02.bvh", "cmu-deepmimic/127_09.bvh"] {
        let Some((source, sr, _, tr, out)) = retargeted(from, "cmu-hahne/01_01.bvh") else {
            return;
        };
        let (ps, pt) = (
            mocap_io::fk::ClipPositions::compute(&source),
            mocap_io::fk::ClipPositions::compute(&out),
        );
        let line = |p: &mocap_io::fk::ClipPositions, r: &Roles, f: usize| {
            let at = |side| match r.get(Role::UpperArm(side)).unwrap() {
                retarget::Point::Joint(j) => p.joint(f, j),
                retarget::Point::EndSite(e) => p.end_site(f, e),
            };
            mocap_io::geometry::yaw_deg(at(mocap_io::Side::Left) - at(mocap_io::Side::Right))
        };
        use mocap_io::geometry::wrap_deg;
        let (mut worst, mut turn) = (0.0f64, 0.0f64);
        let first = line(&ps, &sr, 0);
        for f in 0..source.frame_count() {
            let s = line(&ps, &sr, f);
            worst = worst.max(wrap_deg(line(&pt, &tr, f) - s).abs());
            turn = turn.max(wrap_deg(s - first).abs());
        }
        eprintln!(
            "{from} onto 01_01: shoulder line within {worst:.2}° of the source's (the source turns up to {turn:.1}°)"
        );
        assert!(worst < 3.0, "{from}: {worst:.2}°");
        if from.contains("127_09") {
            assert!(turn > 30.0, "{from} turns only {turn:.1}°");
        }
    }
}
