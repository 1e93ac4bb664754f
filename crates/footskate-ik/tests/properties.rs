//! Property tests of the two-bone IK and the footskate cleanup on random
//! legs and random synthetic clips.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{Motion, clip_of, constraint_near, joint, motion, problem};
use footskate_ik::conformance;
use footskate_ik::metrics::{FootTracks, plant_drift};
use footskate_ik::{
    CleanupOptions, FootskateCleaner, JointTransform, KovarCleaner, Legs, PlantConstraint,
    PlantHeight, TwoBoneIkJob, leg::WorldPoses,
};
use glam::{DQuat, DVec3};
use mocap_io::{Clip, EndSite, Foot, FootJoints, Pose, Side, Skeleton, ToePoint};
use proptest::prelude::*;

fn random_rotation() -> impl Strategy<Value = DQuat> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("non-zero", |(x, y, z, w)| {
            x * x + y * y + z * z + w * w > 0.01
        })
        .prop_map(|(x, y, z, w)| DQuat::from_xyzw(x, y, z, w).normalize())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    /// Random leg proportions, random pose, random reachable target: the
    /// ankle lands on it, FK of the corrected local rotations agrees, the
    /// bones keep their lengths and the knee stays on its hinge's side.
    #[test]
    fn ik_reaches_random_reachable_targets(
        thigh in 0.1f64..1.0,
        shank in 0.1f64..1.0,
        hip_rotation in random_rotation(),
        parent_rotation in random_rotation(),
        // Straight, nearly straight (the hinge alone, below a sine of 0.05),
        // slightly bent (the blended bend normal, to 0.26) and bent knees,
        // bent about an axis up to about 60° off the hinge (blended motion
        // has off-hinge knee rotations).
        bend in prop_oneof![Just(0.0), 0.0f64..0.05, 0.05f64..0.27, 0.0f64..2.8],
        off_hinge in -1.0f64..1.0,
        twist in -1.0f64..1.0,
        direction in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
            .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 0.01),
        reach in 0.0f64..1.0,
        soften in 0.8f64..1.0,
    ) {
        // Skeleton: root → hip → knee → ankle, the knee hinge about local X.
        let s = Skeleton::new(
            vec![
                joint("root", None, DVec3::ZERO, true),
                joint("hip", Some(0), DVec3::new(0.1, 0.0, 0.0), false),
                joint("knee", Some(1), DVec3::new(0.0, -thigh, 0.0), false),
                joint("ankle", Some(2), DVec3::new(0.0, -shank, 0.0), false),
            ],
            vec![EndSite { parent: 3, offset: DVec3::new(0.0, -0.05, 0.1) }],
        ).unwrap();
        let translations = vec![DVec3::new(0.3, 1.0, -0.2), s.joints()[1].offset, s.joints()[2].offset, s.joints()[3].offset];
        let mut rotations = vec![
            parent_rotation,
            hip_rotation,
            DQuat::from_axis_angle(DQuat::from_rotation_y(off_hinge) * DVec3::X, bend)
                * DQuat::from_rotation_y(twist),
            DQuat::IDENTITY,
        ];
        let mut pose = Pose::default();
        mocap_io::fk::compute_local(&s, &translations, &rotations, &mut pose);
        let (h, k, a) = (pose.positions[1], pose.positions[2], pose.positions[3]);
        let chain = thigh + shank;
        let shortest = (thigh - shank).abs();
        // Reachable: between the shortest reach (plus a margin) and the
        // softening distance.
        let lo = shortest + 0.01 * chain;
        let hi = soften * chain;
        prop_assume!(hi > lo);
        let d = lo + (hi - lo) * reach;
        let dir = DVec3::new(direction.0, direction.1, direction.2).normalize();
        let target = h + dir * d;
        // The hinge in the knee's frame: twist about Y does not move X's
        // perpendicularity to the shank, and the shank swings about X.
        let hinge = (DQuat::from_rotation_y(twist).inverse() * DVec3::X).normalize();
        let job = TwoBoneIkJob {
            target,
            mid_axis: hinge,
            pole_vector: None,
            soften,
            weight: 1.0,
            start: JointTransform { position: h, rotation: pose.rotations[1] },
            mid: JointTransform { position: k, rotation: pose.rotations[2] },
            end: a,
        };
        let out = job.run().unwrap();
        prop_assert!(out.reached, "{out:?} from {job:?}");
        prop_assert!(out.residual < 1e-9, "residual {}", out.residual);
        rotations[1] *= out.start_correction;
        rotations[2] *= out.mid_correction;
        let mut after = Pose::default();
        mocap_io::fk::compute_local(&s, &translations, &rotations, &mut after);
        let fk_error = (after.positions[3] - target).length();
        prop_assert!(fk_error < 1e-9, "FK after IK misses the target by {fk_error}");
        prop_assert!(((after.positions[2] - after.positions[1]).length() - thigh).abs() < 1e-12);
        prop_assert!(((after.positions[3] - after.positions[2]).length() - shank).abs() < 1e-12);
        // The knee bends to its hinge's side.
        let (u, v) = (after.positions[2] - after.positions[1], after.positions[3] - after.positions[2]);
        prop_assert!(u.cross(v).dot(after.rotations[2] * hinge) >= -1e-12);
    }

    /// Unreachable targets never panic: the chain reaches as far as it can
    /// and reports it.
    #[test]
    fn ik_reports_unreachable_targets(
        thigh in 0.1f64..1.0,
        shank in 0.1f64..1.0,
        factor in 1.01f64..5.0,
        direction in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
            .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 0.01),
    ) {
        let h = DVec3::new(0.0, 1.0, 0.0);
        let k = h + DVec3::new(0.0, -thigh, 0.0);
        let a = k + DQuat::from_rotation_x(0.3) * DVec3::new(0.0, -shank, 0.0);
        let target = h + DVec3::new(direction.0, direction.1, direction.2).normalize() * (thigh + shank) * factor;
        let job = TwoBoneIkJob {
            target,
            mid_axis: DVec3::X,
            soften: 0.95,
            start: JointTransform { position: h, rotation: DQuat::IDENTITY },
            mid: JointTransform { position: k, rotation: DQuat::from_rotation_x(0.3) },
            end: a,
            ..TwoBoneIkJob::default()
        };
        let out = job.run().unwrap();
        prop_assert!(!out.reached);
        prop_assert!(out.residual > 0.0);
        prop_assert!((out.end_position - h).length() <= (thigh + shank) * (1.0 + 1e-12));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random clips and random plants near the feet: after cleanup every
    /// planted ankle sits on its target, does not drift, and no bone changes
    /// length; cleaning the result again changes nothing.
    #[test]
    fn cleanup_holds_random_plants(
        m in motion(),
        starts in (0.0f64..0.4, 0.5f64..0.8),
        lengths in (0.1f64..0.3, 0.05f64..0.2),
        shift in (-0.04f64..0.04, -0.04f64..0.04),
        turn in -10.0f64..10.0,
    ) {
        let (clip, feet, constraints) = problem(&m, starts, lengths, shift, turn);
        let n = clip.frame_count();
        let poses = WorldPoses::compute(&clip);
        let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
        for on_ground in [false, true] {
        let cleaner = KovarCleaner::new(CleanupOptions {
            plant_height: if on_ground { PlantHeight::OnGround } else { PlantHeight::KeepSourceMotion },
            // (Exactly on the ground from each plant's first frame to its last.)
            settle_s: 0.0,
            unsettle_s: 0.0,
            ..CleanupOptions::default()
        });
        let cleaned = cleaner.clean(&clip, &feet, &constraints).unwrap();
        let tracks = FootTracks::from_clip(&cleaned.clip, &feet).unwrap();
        for (c, r) in constraints.iter().zip(&cleaned.residuals) {
            prop_assert_eq!(r.unreached_frames, 0, "{:?}", r);
            prop_assert!(r.max_position_error_m < 1e-4, "{:?}", r);
            prop_assert!(r.max_horizontal_error_m < 1e-4, "{:?}", r);
            prop_assert!(r.max_heading_error_deg < 1e-6, "{:?}", r);
            let drift = plant_drift(tracks.foot(c.foot), c.first_frame, c.last_frame).unwrap();
            prop_assert!(drift.max < 1e-3, "drift {drift:?} mm/frame");
        }
        // Planted feet never go below their ground, and with `OnGround`
        // stand on it (the lowest sole point at the constraint's height at
        // every planted frame); between plants the
        // fading corrections never push a foot lower than the ground or its
        // source sole, whichever is lower.
        let cleaned_poses = WorldPoses::compute(&cleaned.clip);
        // (Settling counts the heel, estimated as the cleanup does.)
        let mut heeled = legs.clone();
        if on_ground {
            heeled.estimate_heels(&poses, |side, f| {
                constraints
                    .iter()
                    .any(|c| c.foot == side && (c.first_frame..=c.last_frame).contains(&f))
            });
        }
        let sole = |p: &WorldPoses, side: Side, f: usize| heeled.side(side).sole_height(p, f);
        for side in [Side::Left, Side::Right] {
            let mine: Vec<&PlantConstraint> = constraints.iter().filter(|c| c.foot == side).collect();
            for f in 0..n {
                let h = sole(&cleaned_poses, side, f);
                match mine.iter().find(|c| (c.first_frame..=c.last_frame).contains(&f)) {
                    Some(c) if on_ground => prop_assert!((h - c.position.y).abs() < 1e-4,
                        "{side:?} sole {h} m at planted frame {f}, ground {} m", c.position.y),
                    Some(c) => prop_assert!(h > c.position.y - 1e-4,
                        "{side:?} sole {h} m at planted frame {f}, below {} m", c.position.y),
                    None => {
                        // The ground of this foot's plant nearest in time
                        // (the earlier one on a tie), as the cleanup takes it.
                        let distance = |c: &&&PlantConstraint| {
                            if f < c.first_frame { c.first_frame - f } else { f - c.last_frame }
                        };
                        let Some(nearest) = mine.iter().min_by_key(distance) else { continue };
                        let ground = nearest.position.y;
                        // (With `OnGround` a source below the ground is lifted.)
                        let floor = if on_ground { ground } else { ground.min(sole(&poses, side, f)) };
                        prop_assert!(h > floor - 1e-4, "{side:?} sole {h} m at frame {f}, below {floor} m");
                    }
                }
            }
        }
        conformance::keeps_bone_lengths(&clip, &cleaned.clip, 1e-6).map_err(TestCaseError::fail)?;
        // Idempotence: the result already satisfies the constraints (on the
        // ground, up to the heels, estimated again from the result's stance:
        // `cleaner_properties.rs`, `ON_GROUND`).
        let again = cleaner.clean(&cleaned.clip, &feet, &constraints).unwrap();
        let change = conformance::max_position_difference(&cleaned.clip, &again.clip);
        let bound = if on_ground { 0.1 } else { 1e-6 };
        prop_assert!(change < bound, "cleaning twice moved a joint by {change} m");
        }
    }

    /// Constraints that already hold (each frame's own foot position and
    /// heading) leave the clip unchanged.
    #[test]
    fn cleanup_keeps_a_clip_whose_constraints_hold(m in motion(), every in 2usize..6) {
        let (clip, feet) = clip_of(&m, false);
        let poses = WorldPoses::compute(&clip);
        let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
        let constraints: Vec<PlantConstraint> = (0..clip.frame_count())
            .step_by(every)
            .flat_map(|f| [Side::Left, Side::Right].map(|side| PlantConstraint::holding(&poses, &legs, side, f, f).unwrap()))
            .collect();
        let cleaned = KovarCleaner::default().clean(&clip, &feet, &constraints).unwrap();
        let change = conformance::max_position_difference(&clip, &cleaned.clip);
        prop_assert!(change < 1e-6, "a joint moved by {change} m");
        for f in 0..clip.frame_count() {
            for (q0, q1) in clip.frame_rotations(f).iter().zip(cleaned.clip.frame_rotations(f)) {
                prop_assert!(q0.dot(*q1).abs() > 1.0 - 1e-12);
            }
        }
    }
}

#[test]
fn bad_constraints_are_errors_not_panics() {
    let m = Motion::fixed(1.0);
    let (clip, feet) = clip_of(&m, false);
    let ok = PlantConstraint {
        foot: Side::Left,
        first_frame: 3,
        last_frame: 10,
        position: DVec3::new(0.1, 0.0, 0.2),
        heading_deg: 0.0,
        toe_from: None,
    };
    let cleaner = KovarCleaner::default();
    let out_of_range = PlantConstraint {
        last_frame: 40,
        ..ok
    };
    let e = cleaner
        .clean(&clip, &feet, &[ok, out_of_range])
        .unwrap_err();
    assert!(e.to_string().contains("constraint 1"), "{e}");
    let nan = PlantConstraint {
        position: DVec3::new(f64::NAN, 0.0, 0.0),
        ..ok
    };
    assert!(
        cleaner
            .clean(&clip, &feet, &[nan])
            .unwrap_err()
            .to_string()
            .contains("not finite")
    );
    let reversed = PlantConstraint {
        first_frame: 10,
        last_frame: 3,
        ..ok
    };
    assert!(cleaner.clean(&clip, &feet, &[reversed]).is_err());
    let overlap = PlantConstraint {
        first_frame: 8,
        last_frame: 12,
        ..ok
    };
    let e = cleaner.clean(&clip, &feet, &[ok, overlap]).unwrap_err();
    assert!(e.to_string().contains("overlapping"), "{e}");
    // A toe-off pivot must start after the plant's first frame and within
    // it; `ankle_last` treats one outside as none.
    for t in [0, 3, 11] {
        let pivot = PlantConstraint {
            toe_from: Some(t),
            ..ok
        };
        let e = cleaner.clean(&clip, &feet, &[pivot]).unwrap_err();
        assert!(e.to_string().contains("toe_from"), "{e}");
        assert_eq!(pivot.ankle_last(), 10);
    }
    let pivot = PlantConstraint {
        toe_from: Some(7),
        ..ok
    };
    assert_eq!(pivot.ankle_last(), 6);
    assert!(cleaner.clean(&clip, &feet, &[pivot]).is_ok());
    let bad_feet = FootJoints {
        left: Foot {
            ankle: 99,
            toe: ToePoint::Joint(5),
        },
        ..feet
    };
    let e = cleaner.clean(&clip, &bad_feet, &[ok]).unwrap_err();
    assert!(e.to_string().contains("99"), "{e}");
    let bad_option = KovarCleaner::new(CleanupOptions {
        soften: 1.5,
        ..CleanupOptions::default()
    });
    assert!(bad_option.clean(&clip, &feet, &[ok]).is_err());
    // An unreachable target (5 m away) is a residual, not an error.
    let far = PlantConstraint {
        position: DVec3::new(5.0, 0.0, 5.0),
        ..ok
    };
    let (clip_no_root_motion, _) = {
        // A root without position channels cannot be moved.
        let s = clip.skeleton();
        let mut joints = s.joints().to_vec();
        joints[0].channels.retain(|c| c.is_rotation());
        let s = Skeleton::new(joints, s.end_sites().to_vec()).unwrap();
        let n = clip.frame_count();
        let mut translations = Vec::new();
        let mut rotations = Vec::new();
        for f in 0..n {
            let mut t = clip.frame_translations(f).to_vec();
            t[0] = s.joints()[0].offset;
            translations.extend(t);
            rotations.extend_from_slice(clip.frame_rotations(f));
        }
        (
            Clip::from_poses(s, clip.frame_time(), n, translations, rotations).unwrap(),
            (),
        )
    };
    let cleaned = cleaner.clean(&clip_no_root_motion, &feet, &[far]).unwrap();
    assert_eq!(cleaned.residuals[0].unreached_frames, 8);
    assert!(cleaned.residuals[0].max_horizontal_error_m > 4.0);
    assert_eq!(cleaned.residuals[0].max_root_offset_m, 0.0);
}

#[test]
fn length_change_is_off_by_default_and_bounded_when_on() {
    let m = Motion::fixed(1.0);
    // Two feet planted 2.2 m apart: more than two legs can span.
    let (clip, feet) = clip_of(&m, true);
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let left = constraint_near(&poses, &legs, Side::Left, 10, 20, (0.0, 0.9), 0.0);
    let right = constraint_near(&poses, &legs, Side::Right, 10, 20, (0.0, -0.9), 0.0);
    let plain = KovarCleaner::default()
        .clean(&clip, &feet, &[left, right])
        .unwrap();
    assert!(
        plain
            .residuals
            .iter()
            .all(|r| r.unreached_frames > 0 && r.max_length_change == 0.0)
    );
    conformance::keeps_bone_lengths(&clip, &plain.clip, 1e-12).unwrap();
    let stretch = KovarCleaner::new(CleanupOptions {
        max_length_change: 0.1,
        ..CleanupOptions::default()
    })
    .clean(&clip, &feet, &[left, right])
    .unwrap();
    for r in &stretch.residuals {
        assert!(
            r.max_length_change > 0.0 && r.max_length_change <= 0.1 + 1e-12,
            "{r:?}"
        );
        assert!(r.max_horizontal_error_m < plain.residuals[0].max_horizontal_error_m);
    }
    // Without position channels on the knees a per-frame length cannot be stored.
    let (rigid, _) = clip_of(&m, false);
    let e = KovarCleaner::new(CleanupOptions {
        max_length_change: 0.1,
        ..CleanupOptions::default()
    })
    .clean(&rigid, &feet, &[left])
    .unwrap_err();
    assert!(e.to_string().contains("position channels"), "{e}");
}

/// `pivot_tolerance_deg`: a plant whose footprint is turned 50° from the
/// foot is held at the footprint's heading exactly by default and with a
/// 60° tolerance, and follows the foot to within 30° with a 30° one; the
/// ankle stays on its target in every case.
#[test]
fn pivot_tolerance_holds_small_turns_and_follows_large_ones() {
    let m = Motion::fixed(0.0);
    let (clip, feet) = clip_of(&m, false);
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let held = constraint_near(&poses, &legs, Side::Left, 10, 25, (0.0, 0.0), 0.0);
    let turned = constraint_near(&poses, &legs, Side::Left, 10, 25, (0.0, 0.0), 50.0);
    let heading_error = |tolerance: Option<f64>| {
        let r = KovarCleaner::new(CleanupOptions {
            pivot_tolerance_deg: tolerance,
            ..CleanupOptions::default()
        })
        .clean(&clip, &feet, &[turned])
        .unwrap()
        .residuals[0];
        assert!(r.max_horizontal_error_m < 1e-9, "{r:?}");
        r.max_heading_error_deg
    };
    assert!(heading_error(None) < 1e-6);
    assert!(heading_error(Some(60.0)) < 1e-6);
    // The source foot's own heading wanders a little over the plant (the
    // synthetic root sways), so the followed part is 20° ± that wander.
    let toe = |f: usize| legs.left.toe_position(&poses, f) - poses.position(f, legs.left.ankle);
    let wander = (10..=25)
        .filter_map(|f| mocap_io::geometry::horizontal_yaw_deg(toe(f)))
        .map(|y| mocap_io::geometry::wrap_deg(y - held.heading_deg).abs())
        .fold(0.0, f64::max);
    assert!(wander < 10.0, "the synthetic foot turns {wander}°");
    let followed = heading_error(Some(30.0));
    assert!(
        (followed - 20.0).abs() <= wander + 1e-6,
        "followed {followed}° (wander {wander}°)"
    );
    let bad = KovarCleaner::new(CleanupOptions {
        pivot_tolerance_deg: Some(-1.0),
        ..CleanupOptions::default()
    })
    .clean(&clip, &feet, &[held])
    .unwrap_err();
    assert!(bad.to_string().contains("pivot_tolerance_deg"), "{bad}");
}

/// A foot whose heel rises faster than its toe may slide is held back
/// during the plant (the toe-off lag lowers the ankle so that the toe
/// keeps its height); released after the plant, that lag must not carry
/// the foot below the ground. Plants of the left foot ending at every
/// phase of a fast-pitching stationary foot (0.9 rad): the lowest sole
/// point in the frames after each plant stays on or above the plant's
/// ground (measured before the lag's release was counted in the swing's
/// lift: 0.91 mm below here, with lags of up to 44 mm; 11.4 mm on held-out
/// cmu 127_03).
#[test]
fn a_foot_leaving_its_plant_does_not_dip_below_the_ground() {
    let m = Motion {
        foot_pitch: 0.9,
        ..Motion::fixed(0.0)
    };
    let (clip, feet) = clip_of(&m, false);
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    // (A toe allowed to slide at 0.1 m/s, not 0.4: a longer lag.)
    let cleaner = KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        toe_slide_m_s: Some(0.1),
        ..CleanupOptions::default()
    });
    let free = KovarCleaner::new(CleanupOptions {
        toe_slide_m_s: None,
        ..cleaner.options
    });
    let mut worst: f64 = 0.0;
    let mut lagged = 0;
    for first in 2..26 {
        let last = first + 6;
        let c = constraint_near(&poses, &legs, Side::Left, first, last, (0.0, 0.0), 0.0);
        let cleaned = cleaner.clean(&clip, &feet, &[c]).unwrap();
        let out = WorldPoses::compute(&cleaned.clip);
        let leg = legs.side(Side::Left);
        // The lag is at work when, without it, the ankle at the plant's
        // end would be higher.
        let unlagged = WorldPoses::compute(&free.clean(&clip, &feet, &[c]).unwrap().clip);
        if out.position(last, leg.ankle).y < unlagged.position(last, leg.ankle).y - 0.005 {
            lagged += 1;
        }
        for f in last + 1..(last + 6).min(clip.frame_count()) {
            worst = worst.max(c.position.y - leg.sole_height(&out, f));
        }
    }
    println!(
        "plants with a toe-off lag of 5 mm or more: {lagged}; deepest sole after a plant {:.2} mm",
        worst * 1000.0
    );
    assert!(lagged > 0, "no plant exercised the toe-off lag");
    assert!(
        worst < 1e-4,
        "a sole went {:.2} mm below the ground",
        worst * 1000.0
    );
}

#[test]
fn a_heel_strike_settles_on_the_heel_not_the_ankle() {
    let (mut clip, feet) = clip_of(&Motion::fixed(0.0), false);
    // The left foot flat in the world over frames 10–20, except at frame 10,
    // its touch-down, where its toe is pitched up by 25°.
    let (ankle, first, last) = (4, 10, 20);
    let strike = 25f64.to_radians();
    let poses = WorldPoses::compute(&clip);
    for f in first..=last {
        let pitch = if f == first { -strike } else { 0.0 };
        let knee = poses.rotation(f, 3);
        clip.frame_mut(f).1[ankle] = (knee.inverse() * DQuat::from_rotation_x(pitch)).normalize();
    }
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let c = constraint_near(&poses, &legs, Side::Left, first, last, (0.0, 0.0), 0.0);
    let cleaner = KovarCleaner::new(CleanupOptions {
        plant_height: PlantHeight::OnGround,
        settle_s: 0.0,
        unsettle_s: 0.0,
        ..CleanupOptions::default()
    });
    let out = WorldPoses::compute(&cleaner.clean(&clip, &feet, &[c]).unwrap().clip);
    let above = |f: usize| out.position(f, ankle).y - c.position.y;
    // Flat, the ankle stands 7 cm above the toe joint (the skeleton's foot);
    // pitched up, above the heel, 7 cm · cos 25° = 6.3 cm. Measured from
    // the ankle and toe alone, the toe would be the lowest point and the
    // ankle 1.3 cm above the ground.
    assert!(
        (above(15) - 0.07).abs() < 1e-3,
        "flat: ankle {:.4} m up",
        above(15)
    );
    assert!(
        (above(first) - 0.07 * strike.cos()).abs() < 1e-3,
        "heel strike: ankle {:.4} m up",
        above(first)
    );
}

/// A landing whose sole comes down farther than `settle_s` covers at
/// `settle_speed_m_s` settles over more frames. The left foot here lands
/// flat at frame 10 and sinks 6 cm through its plant (to frame 25), so on
/// the ground (`PlantHeight::OnGround`) it must come down 6 cm as it
/// lands: over `settle_s` (0.07 s, 2 frames at 30 fps) it drops 3.1 cm in
/// one frame; at 0.5 m/s it takes 4 frames, at most 1.9 cm in one.
#[test]
fn a_high_landing_settles_over_more_frames_at_settle_speed() {
    let (mut clip, feet) = clip_of(&Motion::fixed(0.0), false);
    let (ankle, first, last, sink) = (4, 10, 25, 0.06);
    let poses = WorldPoses::compute(&clip);
    for f in first..clip.frame_count() {
        let knee = poses.rotation(f, 3);
        let (tr, rot) = clip.frame_mut(f);
        // Flat in the world, and the body sunk by up to `sink`.
        rot[ankle] = knee.inverse().normalize();
        tr[0].y -= sink * ((f - first) as f64 / (last - first) as f64).min(1.0);
    }
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let c = constraint_near(&poses, &legs, Side::Left, first, last, (0.0, 0.0), 0.0);
    let settled = |speed: Option<f64>| {
        let cleaner = KovarCleaner::new(CleanupOptions {
            plant_height: PlantHeight::OnGround,
            settle_speed_m_s: speed,
            ..CleanupOptions::default()
        });
        let out = WorldPoses::compute(&cleaner.clean(&clip, &feet, &[c]).unwrap().clip);
        // The ankle's height above where it stands once settled (the flat
        // foot's ankle is 7 cm above the ground).
        let above: Vec<f64> = (first..=last)
            .map(|f| out.position(f, ankle).y - c.position.y - 0.07)
            .collect();
        let fastest = above.windows(2).map(|w| w[0] - w[1]).fold(0.0, f64::max);
        (above, fastest)
    };
    let (at_once, fastest_at_once) = settled(None);
    let (capped, fastest_capped) = settled(Some(0.5));
    println!("settle_s alone: {at_once:.4?}, fastest {fastest_at_once:.4} m/frame");
    println!("0.5 m/s: {capped:.4?}, fastest {fastest_capped:.4} m/frame");
    assert!(at_once[0] > 0.04, "lands {:.4} m high", at_once[0]);
    // (Measured: 2.9 mm up at +2 over `settle_s` alone; 23 mm at +2 and
    // 1 mm at +4 at 0.5 m/s; the fastest drop 31 and 19 mm in a frame.)
    assert!(
        at_once[2] < 0.005,
        "settle_s alone: {:.4} m up at +2",
        at_once[2]
    );
    assert!(capped[2] > 0.015, "0.5 m/s: {:.4} m up at +2", capped[2]);
    assert!(capped[4] < 0.002, "0.5 m/s: {:.4} m up at +4", capped[4]);
    assert!(
        fastest_capped < 0.7 * fastest_at_once,
        "fastest drop {fastest_capped:.4} against {fastest_at_once:.4} m/frame"
    );
    // On average no faster than 0.5 m/s: from landing to within 2 mm of
    // the ground (measured: 59.6 mm over 4 frames, against 16.7 mm a frame).
    let frames = capped.iter().position(|&h| h < 0.002).unwrap();
    let mean = capped[0] / frames as f64;
    assert!(
        mean <= 0.5 / 30.0,
        "{:.4} m over {frames} frames: {mean:.4} m/frame",
        capped[0]
    );
}

#[test]
fn settle_speed_must_be_a_positive_speed() {
    for (speed, ok) in [
        (None, true),
        (Some(0.5), true),
        (Some(0.0), false),
        (Some(-1.0), false),
        (Some(f64::NAN), false),
        (Some(f64::INFINITY), false),
    ] {
        let options = CleanupOptions {
            settle_speed_m_s: speed,
            ..CleanupOptions::default()
        };
        match options.validate() {
            Ok(()) => assert!(ok, "{speed:?} accepted"),
            Err(e) => {
                assert!(!ok, "{speed:?} refused: {e}");
                assert!(e.to_string().contains("settle_speed_m_s"), "{e}");
            }
        }
    }
}

/// A leg that must reach farther than its source to land on its plant
/// (`root_for_landing`). The clip stands still on a straight right leg;
/// the left is held forward (hip 1.1 rad, knee 1.0 rad: the ankle 0.88 of
/// the leg's length from the hip) up to frame 40, then planted below the
/// hip (knee 0.8 rad: 0.92) to frame 50, the plant moved 13 cm forward.
/// Moved so, the plant's own frames still need no more than the 0.92 the
/// source has there, but the correction fading in before the plant
/// carries the forward foot 13 cm farther too. Without the option the root
/// answers only to planted frames, and the landing leg straightens in the
/// frames before its plant. With it, the root comes down first and keeps
/// the leg within `extension_slack`'s reach (the source's hip–ankle
/// distance, or 0.9 of the leg's length where that is more). With the
/// right foot in the air too (a flight) the output is the same either way.
/// (Measured: 0.066 of the leg's length beyond without the option, 0 with
/// it, the root 4.4 cm lower three frames before.)
#[test]
fn a_leg_about_to_land_lowers_the_root_while_the_other_foot_stands() {
    let (mut clip, feet) = clip_of(
        &Motion {
            frames: 60,
            ..Motion::fixed(0.0)
        },
        false,
    );
    let (hip, knee, ankle, first) = (2, 3, 4, 40);
    let shift = 0.13;
    for f in 0..clip.frame_count() {
        let (tr, rot) = clip.frame_mut(f);
        tr[0] = DVec3::new(0.0, 0.86, 0.0);
        rot[0] = DQuat::IDENTITY;
        rot[1] = DQuat::IDENTITY;
        let (flex, bend) = if f < first { (-1.1, 1.0) } else { (-0.3, 0.8) };
        rot[hip] = DQuat::from_rotation_x(flex);
        rot[knee] = DQuat::from_rotation_x(bend);
        rot[ankle] = DQuat::from_rotation_x(-flex - bend);
        rot[6] = DQuat::from_rotation_x(-0.1);
        rot[7] = DQuat::from_rotation_x(0.2);
        rot[8] = DQuat::from_rotation_x(-0.1);
    }
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let landing = constraint_near(&poses, &legs, Side::Left, first, 50, (0.0, shift), 0.0);
    let standing = constraint_near(&poses, &legs, Side::Right, 0, 59, (0.0, 0.0), 0.0);
    let chain = 0.45 + 0.42;
    // (Largest extension over the frames before the plant, beyond the
    // larger of the source's and 0.9; root height at frame `first` - 3;
    // the output.)
    let run = |on: bool, constraints: &[PlantConstraint]| {
        let cleaner = KovarCleaner::new(CleanupOptions {
            plant_height: PlantHeight::OnGround,
            extension_slack: Some(0.0),
            root_for_landing: on,
            ..CleanupOptions::default()
        });
        let cleaned = cleaner.clean(&clip, &feet, constraints).unwrap().clip;
        let out = WorldPoses::compute(&cleaned);
        let ext =
            |p: &WorldPoses, f: usize| (p.position(f, ankle) - p.position(f, hip)).length() / chain;
        let beyond = (first - 7..first)
            .map(|f| ext(&out, f) - ext(&poses, f).max(0.9))
            .fold(f64::NEG_INFINITY, f64::max);
        let root = out.position(first - 3, 0).y - poses.position(first - 3, 0).y;
        (beyond, root, cleaned)
    };
    let both = [landing, standing];
    let (off, on) = (run(false, &both), run(true, &both));
    println!(
        "standing foot: extension beyond {:.4} off, {:.4} on; root {:.4} off, {:.4} on",
        off.0, on.0, off.1, on.1
    );
    assert!(off.0 > 0.01, "off: the landing leg is {:.4} beyond", off.0);
    assert!(on.0 < 1e-3, "on: the landing leg is {:.4} beyond", on.0);
    assert!(
        on.1 < off.1 - 0.005,
        "root {:.4} against {:.4} m",
        on.1,
        off.1
    );
    // A flight: the right foot stands only up to frame 15.
    let mut short = standing;
    short.last_frame = 15;
    let flight = [landing, short];
    let (off, on) = (run(false, &flight), run(true, &flight));
    assert!(
        off.0 > 0.01,
        "flight: the landing leg is {:.4} beyond",
        off.0
    );
    assert!(
        off.2 == on.2,
        "in a flight the option changed the output (root {:.4} against {:.4} m)",
        on.1,
        off.1
    );
}
