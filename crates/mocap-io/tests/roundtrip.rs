//! Property tests: random skeletons and motions survive write → read exactly.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use glam::{DQuat, DVec3};
use mocap_io::bvh::{read_str, to_string};
use mocap_io::{Channel, Clip, EndSite, Joint, Skeleton};
use proptest::prelude::*;

const ALL: [Channel; 6] = [
    Channel::Xposition,
    Channel::Yposition,
    Channel::Zposition,
    Channel::Xrotation,
    Channel::Yrotation,
    Channel::Zrotation,
];

/// Any finite f64, with the awkward ones well represented.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1000.0f64..1000.0,
        1 => prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        1 => Just(-0.0),
        1 => (-1_000_000i64..1_000_000).prop_map(|i| i as f64 / 1000.0),
    ]
}

fn name() -> impl Strategy<Value = String> {
    // Names keep every character to the end of the line, including spaces,
    // colons and non-ASCII; they are trimmed and never end in " {".
    "[A-Za-z0-9_:.é|-][A-Za-z0-9_:. é|-]{0,12}[A-Za-z0-9_:é|-]|[A-Za-z]"
}

fn channels() -> impl Strategy<Value = Vec<Channel>> {
    Just(ALL.to_vec())
        .prop_shuffle()
        .prop_flat_map(|all| (Just(all), 0usize..=6))
        .prop_map(|(all, n)| all[..n].to_vec())
}

#[derive(Debug, Clone)]
struct Raw {
    joints: Vec<(String, usize, [f64; 3], Vec<Channel>)>,
    sites: Vec<(usize, [f64; 3])>,
}

fn skeleton() -> impl Strategy<Value = Skeleton> {
    let joint = (
        name(),
        any::<usize>(),
        [value(), value(), value()],
        channels(),
    );
    (
        prop::collection::vec(joint, 1..10),
        prop::collection::vec((any::<usize>(), [value(), value(), value()]), 0..4),
    )
        .prop_map(|(joints, sites)| Raw { joints, sites })
        .prop_map(|raw| {
            let mut joints: Vec<Joint> = Vec::new();
            for (i, (name, pick, offset, channels)) in raw.joints.into_iter().enumerate() {
                // Depth-first order: the parent is the previous joint or one of its ancestors.
                let parent = if i == 0 {
                    None
                } else {
                    let mut chain = vec![i - 1];
                    while let Some(p) = joints[*chain.last().unwrap()].parent {
                        chain.push(p);
                    }
                    Some(chain[pick % chain.len()])
                };
                joints.push(Joint {
                    name,
                    parent,
                    offset: DVec3::from_array(offset),
                    channels,
                });
            }
            let n = joints.len();
            let mut sites: Vec<EndSite> = raw
                .sites
                .into_iter()
                .map(|(p, o)| EndSite {
                    parent: p % n,
                    offset: DVec3::from_array(o),
                })
                .collect();
            sites.sort_by_key(|s| s.parent);
            Skeleton::new(joints, sites).unwrap()
        })
}

fn clip() -> impl Strategy<Value = Clip> {
    (skeleton(), 0usize..5, 1e-4f64..1.0).prop_flat_map(|(s, frames, dt)| {
        let n = s.channel_count() * frames;
        (
            Just(s),
            Just(frames),
            Just(dt),
            prop::collection::vec(value(), n),
        )
            .prop_map(|(s, frames, dt, values)| Clip::from_channels(s, dt, frames, values).unwrap())
    })
}

/// End sites are written after a joint's children, so their order in the
/// file is by parent in depth-first order; compare them as sets per parent.
fn same_skeleton(a: &Skeleton, b: &Skeleton) -> bool {
    let key = |s: &Skeleton| {
        let mut v: Vec<(usize, [u64; 3])> = s
            .end_sites()
            .iter()
            .map(|e| (e.parent, e.offset.to_array().map(f64::to_bits)))
            .collect();
        v.sort();
        v
    };
    let bits = |s: &Skeleton| {
        s.joints()
            .iter()
            .map(|j| {
                (
                    j.name.clone(),
                    j.parent,
                    j.offset.to_array().map(f64::to_bits),
                    j.channels.clone(),
                )
            })
            .collect::<Vec<_>>()
    };
    bits(a) == bits(b) && key(a) == key(b)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, .. ProptestConfig::default() })]

    #[test]
    fn write_read_reproduces_every_value_bit_for_bit(clip in clip()) {
        let text = to_string(&clip);
        let back = read_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        prop_assert!(back.warnings.iter().all(|w| w.kind.kind() == "DuplicateJointName"));
        let back = back.clip;
        let layout = clip.skeleton().writer_layout();
        prop_assert!(same_skeleton(back.skeleton(), &layout), "{text}");
        prop_assert_eq!(back.frame_time().to_bits(), clip.frame_time().to_bits());
        prop_assert_eq!(back.frame_count(), clip.frame_count());
        let mut expected = Vec::new();
        let got = back.source_channels().unwrap();
        let per = layout.channel_count();
        for f in 0..clip.frame_count() {
            clip.frame_channels(f, &layout, &mut expected);
            let row = &got[f * per..(f + 1) * per];
            prop_assert!(
                expected.iter().zip(row).all(|(a, b)| a.to_bits() == b.to_bits()),
                "frame {}: {:?} vs {:?}", f, expected, row
            );
        }
        // The poses are the same too (added rotation channels are zero).
        for f in 0..clip.frame_count() {
            for (a, b) in clip.frame_rotations(f).iter().zip(back.frame_rotations(f)) {
                prop_assert!(a.dot(*b).abs() > 1.0 - 1e-12);
            }
            prop_assert_eq!(clip.frame_translations(f), back.frame_translations(f));
        }
        // Writing again gives the same bytes.
        prop_assert_eq!(to_string(&back), text);
    }

    #[test]
    fn edited_clips_round_trip_their_poses(
        s in skeleton(),
        frames in 1usize..4,
        seed in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.05f64..1.0, -500.0f64..500.0), 40),
    ) {
        let n = s.joint_count();
        let mut translations = Vec::new();
        let mut rotations = Vec::new();
        for f in 0..frames {
            for (j, joint) in s.joints().iter().enumerate() {
                let (x, y, z, w, t) = seed[(f * n + j) % seed.len()];
                // Position channels animate; other components keep the offset.
                let mut tr = joint.offset;
                for c in &joint.channels {
                    if !c.is_rotation() {
                        tr[c.axis().index()] = t + j as f64;
                    }
                }
                translations.push(tr);
                let q = if joint.rotation_order().count() > 0 {
                    DQuat::from_xyzw(x, y, z, w).normalize()
                } else {
                    DQuat::IDENTITY
                };
                rotations.push(q);
            }
        }
        let clip = Clip::from_poses(s, 1.0 / 30.0, frames, translations, rotations).unwrap();
        let back = read_str(&to_string(&clip)).unwrap().clip;
        for f in 0..frames {
            for (a, b) in clip.frame_rotations(f).iter().zip(back.frame_rotations(f)) {
                prop_assert!(a.dot(*b).abs() > 1.0 - 1e-12, "{:?} vs {:?}", a, b);
            }
            for (a, b) in clip.frame_translations(f).iter().zip(back.frame_translations(f)) {
                prop_assert_eq!(a, b);
            }
        }
    }
}
