//! Synthetic bipeds and walking clips shared by the property tests.

#![allow(dead_code)] // each test binary uses part of it

use footskate_ik::PlantConstraint;
use footskate_ik::leg::{Legs, WorldPoses};
use glam::{DQuat, DVec3};
use mocap_io::{Channel, Clip, EndSite, Foot, FootJoints, Joint, Side, Skeleton, ToePoint};
use proptest::prelude::*;

pub const ROT: [Channel; 3] = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];

pub fn joint(name: &str, parent: Option<usize>, offset: DVec3, position_channels: bool) -> Joint {
    let mut channels = Vec::new();
    if position_channels {
        channels.extend([Channel::Xposition, Channel::Yposition, Channel::Zposition]);
    }
    channels.extend(ROT);
    Joint {
        name: name.into(),
        parent,
        offset,
        channels,
    }
}

/// A skeleton: hips (root) → spine, and per side hip → knee → ankle → toe
/// (+ End Site). Joint indices: 0 hips, 1 spine, 2–5 left, 6–9 right.
pub fn biped(thigh: f64, shank: f64, all_positions: bool) -> (Skeleton, FootJoints) {
    let mut joints = vec![
        joint("Hips", None, DVec3::ZERO, true),
        joint("Spine", Some(0), DVec3::new(0.0, 0.2, 0.0), all_positions),
    ];
    let mut sites = vec![EndSite {
        parent: 1,
        offset: DVec3::new(0.0, 0.3, 0.0),
    }];
    for (side, x) in [("Left", 0.1), ("Right", -0.1)] {
        let base = joints.len();
        joints.push(joint(
            &format!("{side}UpLeg"),
            Some(0),
            DVec3::new(x, -0.05, 0.0),
            all_positions,
        ));
        joints.push(joint(
            &format!("{side}Leg"),
            Some(base),
            DVec3::new(0.0, -thigh, 0.0),
            all_positions,
        ));
        joints.push(joint(
            &format!("{side}Foot"),
            Some(base + 1),
            DVec3::new(0.0, -shank, 0.0),
            all_positions,
        ));
        joints.push(joint(
            &format!("{side}ToeBase"),
            Some(base + 2),
            DVec3::new(0.0, -0.07, 0.12),
            all_positions,
        ));
        sites.push(EndSite {
            parent: base + 3,
            offset: DVec3::new(0.0, 0.0, 0.05),
        });
    }
    let s = Skeleton::new(joints, sites).unwrap();
    let feet = FootJoints {
        left: Foot {
            ankle: 4,
            toe: ToePoint::Joint(5),
        },
        right: Foot {
            ankle: 8,
            toe: ToePoint::Joint(9),
        },
    };
    (s, feet)
}

/// Random smooth "walking" motion: the root moves forward and bobs, legs
/// swing, knees bend (never straight), feet pitch.
#[derive(Debug, Clone)]
pub struct Motion {
    pub thigh: f64,
    pub shank: f64,
    pub speed: f64,
    pub period: f64,
    pub swing: f64,
    pub knee: f64,
    pub phase: f64,
    pub frames: usize,
    /// Amplitude of the feet's pitch (rad).
    pub foot_pitch: f64,
}

impl Motion {
    /// The fixed walk of the example-based tests (40 frames, 1 s period),
    /// moving forward at `speed` m/s.
    pub fn fixed(speed: f64) -> Motion {
        Motion {
            thigh: 0.45,
            shank: 0.42,
            speed,
            period: 1.0,
            swing: 0.3,
            knee: 0.5,
            phase: 0.0,
            frames: 40,
            foot_pitch: 0.2,
        }
    }
}

pub fn motion() -> impl Strategy<Value = Motion> {
    (
        0.3f64..0.55,
        0.3f64..0.55,
        0.0f64..1.5,
        0.8f64..1.4,
        0.1f64..0.5,
        0.2f64..0.9,
        0.0f64..std::f64::consts::TAU,
        30usize..70,
    )
        .prop_map(
            |(thigh, shank, speed, period, swing, knee, phase, frames)| Motion {
                thigh,
                shank,
                speed,
                period,
                swing,
                knee,
                phase,
                frames,
                foot_pitch: 0.2,
            },
        )
}

pub fn clip_of(m: &Motion, all_positions: bool) -> (Clip, FootJoints) {
    let (s, feet) = biped(m.thigh, m.shank, all_positions);
    let dt = 1.0 / 30.0;
    let n = s.joint_count();
    let mut translations = Vec::new();
    let mut rotations = Vec::new();
    let leg = m.thigh + m.shank;
    for f in 0..m.frames {
        let t = f as f64 * dt;
        let w = std::f64::consts::TAU * t / m.period + m.phase;
        for (j, jt) in s.joints().iter().enumerate() {
            let mut tr = jt.offset;
            let q;
            match j {
                0 => {
                    tr = DVec3::new(
                        0.02 * w.sin(),
                        0.05 + 0.88 * leg + 0.02 * (2.0 * w).cos(),
                        m.speed * t,
                    );
                    q = DQuat::from_rotation_y(0.1 * w.sin());
                }
                1 => q = DQuat::from_rotation_x(0.05 * w.cos()),
                2 | 6 => {
                    let sgn = if j == 2 { 1.0 } else { -1.0 };
                    q = DQuat::from_rotation_x(-m.swing * (w.sin() * sgn) - 0.15)
                        * DQuat::from_rotation_z(0.03 * sgn);
                }
                3 | 7 => {
                    let sgn = if j == 3 { 1.0 } else { -1.0 };
                    // Knees bend backwards (+X rotation swings the shank back).
                    q = DQuat::from_rotation_x(0.1 + m.knee * (0.5 + 0.5 * (w * sgn + 1.0).sin()));
                }
                4 | 8 => {
                    q = DQuat::from_rotation_x(-m.foot_pitch * w.cos())
                        * DQuat::from_rotation_y(0.05)
                }
                _ => q = DQuat::from_rotation_x(0.1 * w.sin()),
            }
            translations.push(tr);
            rotations.push(q);
        }
    }
    let clip = Clip::from_poses(s, dt, m.frames, translations, rotations).unwrap();
    assert_eq!(clip.skeleton().joint_count(), n);
    (clip, feet)
}

/// The constraint that holds `foot` where the clip has it over
/// `first..=last`, moved by `shift` (x, z) and turned by `turn` degrees.
pub fn constraint_near(
    poses: &WorldPoses,
    legs: &Legs,
    foot: Side,
    first: usize,
    last: usize,
    shift: (f64, f64),
    turn: f64,
) -> PlantConstraint {
    let mut c = PlantConstraint::holding(poses, legs, foot, first, last).unwrap();
    c.position += DVec3::new(shift.0, 0.0, shift.1);
    c.heading_deg += turn;
    c
}

/// A clip and three plants near its feet (two of the left foot, one of the
/// right overlapping the first in time), moved up to 4 cm and turned up to
/// 10° from where the clip has the feet: reachable.
pub fn problem(
    m: &Motion,
    starts: (f64, f64),
    lengths: (f64, f64),
    shift: (f64, f64),
    turn: f64,
) -> (Clip, FootJoints, Vec<PlantConstraint>) {
    let (clip, feet) = clip_of(m, false);
    let n = clip.frame_count();
    let poses = WorldPoses::compute(&clip);
    let legs = Legs::with_poses(clip.skeleton(), &feet, &poses).unwrap();
    let span = |s: f64, l: f64| {
        let first = (s * n as f64) as usize;
        (first, (first + (l * n as f64) as usize).min(n - 1))
    };
    let (a0, a1) = span(starts.0, lengths.0);
    let (b0, b1) = span(starts.1, lengths.1);
    let constraints = vec![
        constraint_near(&poses, &legs, Side::Left, a0, a1, shift, turn),
        constraint_near(
            &poses,
            &legs,
            Side::Right,
            (a0 + a1) / 2,
            (a1 + 3).min(n - 1),
            (shift.1, shift.0),
            -turn,
        ),
        constraint_near(
            &poses,
            &legs,
            Side::Left,
            b0.max(a1 + 2),
            b1.max(a1 + 2),
            (0.0, 0.0),
            0.0,
        ),
    ];
    (clip, feet, constraints)
}
