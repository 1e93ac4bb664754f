//! The checks of `retarget::conformance`, run against every retargeter of
//! this crate through one macro (a new one gets them by adding a line),
//! on synthetic humanoids: a source whose rest pose has the arms down and
//! the feet pointing forward, retargeted onto a target of other
//! proportions in a T-pose with other joint names (and a clavicle and toe
//! joints the source lacks), over random poses. A retargeter that copies
//! local rotations fails them (`copying_local_rotations_fails`).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use glam::{DQuat, DVec3};
use mocap_io::skeleton::Joint;
use mocap_io::{Channel, Clip, EndSite, Skeleton};
use proptest::prelude::*;
use retarget::conformance::{follows_bones, keeps_bone_lengths, scales_the_hips};
use retarget::{BoneDirections, RetargetError, Retargeter, Roles};

fn joint(name: &str, parent: Option<usize>, offset: DVec3) -> Joint {
    let mut channels = vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    if parent.is_none() {
        channels.splice(
            0..0,
            [Channel::Xposition, Channel::Yposition, Channel::Zposition],
        );
    }
    Joint {
        name: name.into(),
        parent,
        offset,
        channels,
    }
}

/// A DeepMimic-like source: no clavicles, no toe joints (End Sites), arms
/// hanging down at rest.
fn source() -> Skeleton {
    let v = DVec3::new;
    let mut j = vec![
        joint("root", None, v(0.0, 0.0, 0.0)),
        joint("chest", Some(0), v(0.0, 0.25, 0.0)),
        joint("neck", Some(1), v(0.0, 0.22, 0.0)),
    ];
    let mut sites = vec![EndSite {
        parent: 2,
        offset: v(0.0, 0.2, 0.0),
    }];
    for (side, x) in [("right", -1.0), ("left", 1.0)] {
        let s = j.len();
        j.push(joint(
            &format!("{side}_shoulder"),
            Some(1),
            v(0.18 * x, 0.2, 0.0),
        ));
        j.push(joint(&format!("{side}_elbow"), Some(s), v(0.0, -0.27, 0.0)));
        sites.push(EndSite {
            parent: s + 1,
            offset: v(0.0, -0.26, 0.0),
        });
    }
    for (side, x) in [("right", -1.0), ("left", 1.0)] {
        let h = j.len();
        j.push(joint(
            &format!("{side}_hip"),
            Some(0),
            v(0.085 * x, 0.0, 0.0),
        ));
        j.push(joint(&format!("{side}_knee"), Some(h), v(0.0, -0.42, 0.0)));
        j.push(joint(
            &format!("{side}_ankle"),
            Some(h + 1),
            v(0.0, -0.41, 0.0),
        ));
        sites.push(EndSite {
            parent: h + 2,
            offset: v(0.0, -0.05, 0.13),
        });
    }
    Skeleton::new(j, sites).unwrap()
}

/// A Mixamo-like target: clavicles and toe joints, a T-pose, longer legs.
fn target() -> Skeleton {
    let v = DVec3::new;
    let mut j = vec![
        joint("mixamorig:Hips", None, v(0.0, 0.0, 0.0)),
        joint("mixamorig:Spine", Some(0), v(0.0, 0.1, 0.0)),
        joint("mixamorig:Spine1", Some(1), v(0.0, 0.12, 0.0)),
        joint("mixamorig:Spine2", Some(2), v(0.0, 0.12, 0.0)),
        joint("mixamorig:Neck", Some(3), v(0.0, 0.2, 0.0)),
        joint("mixamorig:Head", Some(4), v(0.0, 0.1, 0.0)),
    ];
    let mut sites = vec![EndSite {
        parent: 5,
        offset: v(0.0, 0.18, 0.0),
    }];
    for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
        let s = j.len();
        j.push(joint(
            &format!("mixamorig:{side}Shoulder"),
            Some(3),
            v(0.06 * x, 0.17, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}Arm"),
            Some(s),
            v(0.12 * x, 0.0, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}ForeArm"),
            Some(s + 1),
            v(0.3 * x, 0.0, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}Hand"),
            Some(s + 2),
            v(0.28 * x, 0.0, 0.0),
        ));
        sites.push(EndSite {
            parent: s + 3,
            offset: v(0.1 * x, 0.0, 0.0),
        });
    }
    for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
        let h = j.len();
        j.push(joint(
            &format!("mixamorig:{side}UpLeg"),
            Some(0),
            v(0.1 * x, -0.05, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}Leg"),
            Some(h),
            v(0.0, -0.46, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}Foot"),
            Some(h + 1),
            v(0.0, -0.45, 0.0),
        ));
        j.push(joint(
            &format!("mixamorig:{side}ToeBase"),
            Some(h + 2),
            v(0.0, -0.07, 0.12),
        ));
        sites.push(EndSite {
            parent: h + 3,
            offset: v(0.0, 0.0, 0.07),
        });
    }
    Skeleton::new(j, sites).unwrap()
}

/// `frames` random poses of the source: every joint turned up to `turn`
/// radians about a random axis, the root moving.
fn clip(s: &Skeleton, seeds: &[(f64, f64, f64)], turn: f64) -> Clip {
    let (mut t, mut q) = (Vec::new(), Vec::new());
    for (f, &(a, b, c)) in seeds.iter().enumerate() {
        for (i, jt) in s.joints().iter().enumerate() {
            let k = (i as f64 + 1.0) * 1.37;
            let axis = DVec3::new((a * k).sin(), (b * k).cos(), (c * k).sin() + 0.1).normalize();
            q.push(DQuat::from_axis_angle(axis, turn * (a + b * k).sin()));
            t.push(if i == 0 {
                DVec3::new(0.1 * f as f64, 0.9 + 0.05 * c, 0.2 * b)
            } else {
                jt.offset
            });
        }
    }
    Clip::from_poses(s.clone(), 1.0 / 30.0, seeds.len(), t, q).unwrap()
}

/// Copies local rotations joint by joint (by role), as a naive retargeter
/// does: right only when both rest poses agree.
struct CopiesLocalRotations;

impl Retargeter for CopiesLocalRotations {
    fn name(&self) -> &str {
        "copies-local-rotations"
    }
    fn retarget(
        &self,
        source: &Clip,
        source_roles: &Roles,
        target: &Skeleton,
        target_roles: &Roles,
    ) -> Result<Clip, RetargetError> {
        let (mut t, mut q) = (Vec::new(), Vec::new());
        for f in 0..source.frame_count() {
            for (j, jt) in target.joints().iter().enumerate() {
                let from = target_roles
                    .role_of(j)
                    .and_then(|r| source_roles.get(r))
                    .and_then(retarget::Point::joint);
                q.push(from.map_or(DQuat::IDENTITY, |s| source.frame_rotations(f)[s]));
                t.push(if j == 0 {
                    source.frame_translations(f)[0]
                } else {
                    jt.offset
                });
            }
        }
        Clip::from_poses(
            target.clone(),
            source.frame_time(),
            source.frame_count(),
            t,
            q,
        )
        .map_err(|e| RetargetError::Target(e.to_string()))
    }
}

fn check(r: &dyn Retargeter, seeds: &[(f64, f64, f64)]) -> Result<(), String> {
    let (s, t) = (source(), target());
    let (sr, tr) = (Roles::guess(&s).unwrap(), Roles::guess(&t).unwrap());
    let src = clip(&s, seeds, 0.6);
    let out = r.retarget(&src, &sr, &t, &tr).map_err(|e| e.to_string())?;
    keeps_bone_lengths(&out, 1e-9)?;
    follows_bones(&src, &sr, &out, &tr, 1e-3)?;
    let scale = retarget::bones::leg_length(&t, &tr) / retarget::bones::leg_length(&s, &sr);
    scales_the_hips(&src, &sr, &out, &tr, scale, 1e-9)
}

macro_rules! retargeter_properties {
    ($($name:ident => $r:expr;)+) => {$(
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]
                #[test]
                fn conforms(seeds in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0), 1..6)) {
                    check(&$r, &seeds).map_err(TestCaseError::fail)?;
                }
            }
        }
    )+};
}

retargeter_properties! {
    bone_directions => BoneDirections;
}

#[test]
fn the_synthetic_skeletons_get_every_role() {
    for (s, n) in [(source(), 18), (target(), 20)] {
        let roles = Roles::guess(&s).unwrap();
        assert_eq!(
            roles.iter().count(),
            n,
            "{:?}",
            roles.iter().map(|(r, _)| r.name()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn copying_local_rotations_fails() {
    let e = check(&CopiesLocalRotations, &[(0.3, -1.0, 2.0), (1.0, 0.5, -0.5)]).unwrap_err();
    assert!(e.contains("bone is"), "{e}");
}

#[test]
fn roles_of_another_skeleton_are_an_error_not_a_panic() {
    let (s, t) = (source(), target());
    let (sr, tr) = (Roles::guess(&s).unwrap(), Roles::guess(&t).unwrap());
    let src = clip(&s, &[(0.1, 0.2, 0.3)], 0.3);
    // The target's roles (20 joints) for the 13-joint source, and back.
    let e = BoneDirections.retarget(&src, &tr, &t, &tr).unwrap_err();
    assert!(matches!(e, RetargetError::Source(_)), "{e}");
    assert!(e.to_string().contains("not in this skeleton"), "{e}");
    let small = Skeleton::new(s.joints()[..1].to_vec(), Vec::new()).unwrap();
    let e = BoneDirections.retarget(&src, &sr, &small, &tr).unwrap_err();
    assert!(matches!(e, RetargetError::Target(_)), "{e}");
}

/// The target of `target()` with its neck moved onto its chest (offset 0),
/// as CMU's `Neck` sits on `Spine1` (and with `head_site`, no head joint:
/// the head is the neck's End Site), and the angle (degrees) between its
/// upper arms' line and the source's over random poses. Both skeletons'
/// arm lines are square to their chest → neck bones at rest, so they stay
/// parallel when the chest turns as the source's does.
fn arm_line_gap_with_the_neck_on_the_chest(seeds: &[(f64, f64, f64)], head_site: bool) -> f64 {
    let t = target();
    let neck = t.find("mixamorig:Neck").unwrap();
    let head = t.find("mixamorig:Head").unwrap();
    let mut joints = t.joints().to_vec();
    let mut sites = t.end_sites().to_vec();
    joints[neck].offset = DVec3::ZERO;
    if head_site {
        // The head joint dropped; its End Site hangs from the neck, at the
        // same place.
        let head_offset = joints[head].offset;
        joints.remove(head);
        let shift = |j: usize| if j > head { j - 1 } else { j };
        for jt in &mut joints {
            jt.parent = jt.parent.map(shift);
        }
        for site in &mut sites {
            if site.parent == head {
                site.parent = neck;
                site.offset += head_offset;
            } else {
                site.parent = shift(site.parent);
            }
        }
    }
    let t = Skeleton::new(joints, sites).unwrap();
    let s = source();
    let (sr, tr) = (Roles::guess(&s).unwrap(), Roles::guess(&t).unwrap());
    assert_eq!(
        tr.get(retarget::Role::Neck),
        Some(retarget::Point::Joint(neck))
    );
    let src = clip(&s, seeds, 0.6);
    let out = BoneDirections.retarget(&src, &sr, &t, &tr).unwrap();
    let (ps, pt) = (
        mocap_io::fk::ClipPositions::compute(&src),
        mocap_io::fk::ClipPositions::compute(&out),
    );
    let line = |p: &mocap_io::fk::ClipPositions, r: &Roles, f: usize| {
        let at = |side| {
            let j = r
                .get(retarget::Role::UpperArm(side))
                .unwrap()
                .joint()
                .unwrap();
            p.joint(f, j)
        };
        at(mocap_io::Side::Left) - at(mocap_io::Side::Right)
    };
    (0..src.frame_count())
        .map(|f| {
            line(&ps, &sr, f)
                .angle_between(line(&pt, &tr, f))
                .to_degrees()
        })
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn a_chest_whose_neck_sits_on_it_turns_as_the_source_chest_does(
        seeds in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0), 1..6)
    ) {
        // (Measured: at most 1.2e-6°; 47.5° with the chest left at its rest
        // orientation, as it was.)
        for head_site in [false, true] {
            let gap = arm_line_gap_with_the_neck_on_the_chest(&seeds, head_site);
            prop_assert!(gap < 1e-4, "head site {head_site}: the arm lines are {gap}° apart");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The target's spine joints between its pelvis and its chest
    /// (`mixamorig:Spine`, `Spine1` below the chest `Spine2`) bend by equal
    /// shares of the chest's turn from the pelvis: 1/3 and 2/3 of its angle,
    /// about the same axis.
    #[test]
    fn the_spine_bends_by_equal_shares_of_the_chest_turn(
        seeds in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0), 1..6)
    ) {
        let (s, t) = (source(), target());
        let (sr, tr) = (Roles::guess(&s).unwrap(), Roles::guess(&t).unwrap());
        let out = BoneDirections.retarget(&clip(&s, &seeds, 0.6), &sr, &t, &tr).unwrap();
        let j = |name: &str| t.find(name).unwrap();
        let (hips, spine, spine1, chest) = (
            j("mixamorig:Hips"),
            j("mixamorig:Spine"),
            j("mixamorig:Spine1"),
            j("mixamorig:Spine2"),
        );
        let mut pose = mocap_io::Pose::for_skeleton(&t);
        for f in 0..out.frame_count() {
            pose.compute(&out, f);
            let from_pelvis = |k: usize| (pose.rotations[hips].inverse() * pose.rotations[k]).normalize();
            let whole = from_pelvis(chest);
            for (k, share) in [(spine, 1.0 / 3.0), (spine1, 2.0 / 3.0)] {
                let want = DQuat::IDENTITY.slerp(whole, share);
                let gap = from_pelvis(k).angle_between(want).to_degrees();
                prop_assert!(gap < 1e-4, "frame {f}: {} is {gap}° off its share", t.joints()[k].name);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// A source whose spine bends between its pelvis and its chest (the
    /// Mixamo-like skeleton, every joint turned at random) retargeted onto
    /// itself: the pelvis turns as the source's pelvis does, whatever its
    /// spine does. The pelvis is aimed at where the source's chest would be
    /// without the bend; aimed at the chest itself, it tilted with it.
    #[test]
    fn the_pelvis_turns_with_the_source_pelvis_not_its_spine(
        seeds in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0), 1..6)
    ) {
        let t = target();
        let r = Roles::guess(&t).unwrap();
        let src = clip(&t, &seeds, 0.6);
        let out = BoneDirections.retarget(&src, &r, &t, &r).unwrap();
        let hips = t.find("mixamorig:Hips").unwrap();
        let (mut a, mut b) = (mocap_io::Pose::for_skeleton(&t), mocap_io::Pose::for_skeleton(&t));
        for f in 0..src.frame_count() {
            a.compute(&src, f);
            b.compute(&out, f);
            let gap = a.rotations[hips].angle_between(b.rotations[hips]).to_degrees();
            prop_assert!(gap < 1e-4, "frame {f}: the pelvis is {gap}° off the source's");
        }
    }
}
