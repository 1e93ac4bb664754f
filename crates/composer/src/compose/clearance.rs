//! Swing clearance of blended steps.
//!
//! Blending joint rotations lowers the swinging foot wherever the examples'
//! hip and knee bends are out of phase (the average of two bent legs is a
//! straighter one), so a blend of clean steps can skim the ground through
//! its swing. The blend reports, per frame, the clearance a blend of the
//! examples' *foot positions* would have
//! ([`blend::BlendedStep::action_sole_height`]: the weighted mean height of
//! the action foot's lowest point, ankle or toe). Where the blended foot is
//! lower than that during the swing, [`lift_swing`] raises its ankle by the
//! difference with two-bone IK (foot orientation kept), faded in and out
//! over [`FADE_S`] at lift-off and touch-down so the plants on both sides
//! are untouched. Feet are only ever raised, never lowered.
//!
//! A step that starts in the flight (running steps do) also swings its
//! support foot down to its touch-down; that swing is compared with the
//! examples' support foot ([`blend::BlendedStep::support_sole_height`]) in
//! the same way, faded out before the touch-down. The composer plays it
//! only at the start of a path that begins in motion (later steps start at
//! that touch-down).
//!
//! **After the joins** (`keep_swing_heights`). Inertialization adds each
//! join's pose difference to the next step as *local joint rotations*
//! that decay over a few tenths of a second. For a swinging leg that
//! difference (say a straight standing leg against a bent swinging one)
//! straightens the leg while it decays, and the foot swings lower than its
//! own step carries it, down to the floor. So after stitching, wherever a foot is not
//! planted, its lowest point is raised back towards its own step's height at
//! that frame (the step's clip before the offsets, which already has the
//! examples' clearance), by the same leg IK, faded in over [`FADE_S`]
//! after a plant and out before one, and out over `JOIN_FADE_S` before
//! every join (the next step starts from the unlifted pose). A foot that
//! is in the air at a join is raised to its own step's height less the
//! join's difference in that height, decayed on the inertialization's
//! critically damped spring (same rate, and the difference of the two
//! heights' rates as its initial velocity): the lift is zero at the join
//! and leaves it at rest, so the foot follows its step's rise from the
//! join's height and speed. Where the joined foot was the higher one at
//! the join, that target is above the step's own height until the
//! difference has decayed. A swing that starts after a join (after a plant
//! that follows it) fades in over `JOIN_FADE_S` from the join: the output
//! there is still mostly the previous step's pose, which the
//! inertialization keeps. The result restores the steps' own swings; it
//! does not make new ones.
//!
//! Why (with what was measured, and the fades):
//! docs/decisions/compose-swing-clearance.md.

use super::stitch::{Segment, Stitched, decay};
use blend::BlendedStep;
use footskate_ik::ik::corrected_local_rotation;
use footskate_ik::leg::{LegChain, WorldPoses};
use footskate_ik::metrics::nearest_plant;
use footskate_ik::{JointTransform, Legs, TwoBoneIkJob};
use glam::{DQuat, DVec3};
use mocap_io::geometry::smoothstep;
use mocap_io::{Clip, FootJoints, Side};

/// Seconds over which the lift fades in after lift-off and out before
/// touch-down. Why: docs/decisions/compose-swing-clearance.md.
pub const FADE_S: f64 = 0.05;

/// Seconds over which the lift of [`keep_swing_heights`] fades out before
/// each join's frame (the next step starts from the unlifted pose), and in
/// after it for a swing that starts after the join (there the output is
/// still mostly the previous step's pose, which the inertialization
/// keeps). A swing that a join falls in does not fade in: it carries the
/// join's height difference instead.
pub(crate) const JOIN_FADE_S: f64 = 0.2;

/// The step's clip with the action foot raised, during its swing, to the
/// examples' clearance (see the module docs), and the support foot before
/// its touch-down when the step starts with it in the air; `None` when
/// nothing needs to change. Returns the largest lift (m) with it.
pub fn lift_swing(b: &BlendedStep, feet: &FootJoints) -> Result<Option<(Clip, f64)>, String> {
    let frames = b.clip.frame_count();
    let mut swings = Vec::with_capacity(2);
    if b.action_sole_height.len() == frames {
        // Faded in after lift-off and out before touch-down.
        swings.push((
            b.action,
            b.liftoff,
            b.touchdown.min(frames),
            &b.action_sole_height,
            true,
        ));
    }
    let support_down = (0..frames).find(|&f| b.contacts.in_contact(b.support, f));
    if let Some(td) = support_down.filter(|_| b.support != b.action)
        && b.support_sole_height.len() == frames
    {
        // In the air from the step's first frame: faded out before its
        // touch-down only.
        swings.push((b.support, 0, td, &b.support_sole_height, false));
    }
    let (legs, poses) = Legs::with_leg_poses(&b.clip, feet).map_err(|e| e.to_string())?;
    let fade = (FADE_S / b.clip.frame_time()).max(1.0);
    let mut clip: Option<Clip> = None;
    let mut most: f64 = 0.0;
    for (side, lo, hi, wanted, fade_in) in swings {
        if hi <= lo + 1 {
            continue;
        }
        let leg = legs.side(side);
        for (f, &want) in wanted.iter().enumerate().take(hi).skip(lo) {
            let deficit = want - lowest(leg, &poses, f);
            // Distance in frames from the nearer plant (lift-off frame and
            // touch-down frame are 0).
            let from_plant = if fade_in {
                (f - lo).min(hi - f)
            } else {
                hi - f
            } as f64;
            let lift = deficit * smoothstep(from_plant / fade);
            if !(lift.is_finite() && lift > 1e-6) {
                continue;
            }
            let out = clip.get_or_insert_with(|| b.clip.clone());
            most = most.max(raise(out, &poses, leg, f, lift)?);
        }
    }
    Ok(clip.map(|c| (c, most)))
}

/// Height of the lowest of `leg`'s ankle and toe point at frame `f`: the
/// foot's clearance, as the blend's sole heights measure it.
fn lowest(leg: &LegChain, poses: &WorldPoses, f: usize) -> f64 {
    poses
        .position(f, leg.ankle)
        .y
        .min(leg.toe_position(poses, f).y)
}

/// Raises the ankle of `leg` at frame `f` of `clip` (world poses `poses`
/// of the unchanged clip) by `lift` metres with two-bone IK, the foot's
/// world orientation kept; returns the rise reached.
fn raise(
    clip: &mut Clip,
    poses: &WorldPoses,
    leg: &LegChain,
    f: usize,
    lift: f64,
) -> Result<f64, String> {
    let ankle = poses.position(f, leg.ankle);
    let job = TwoBoneIkJob {
        target: ankle + DVec3::new(0.0, lift, 0.0),
        mid_axis: leg.hinge_axis,
        pole_vector: None,
        soften: 1.0,
        weight: 1.0,
        start: JointTransform {
            position: poses.position(f, leg.hip),
            rotation: poses.rotation(f, leg.hip),
        },
        mid: JointTransform {
            position: poses.position(f, leg.knee),
            rotation: poses.rotation(f, leg.knee),
        },
        end: ankle,
    };
    let solved = job
        .run()
        .map_err(|e| format!("swing clearance, frame {f}: {e}"))?;
    let (_, r) = clip.frame_mut(f);
    r[leg.hip] = (r[leg.hip] * solved.start_correction).normalize();
    r[leg.knee] = (r[leg.knee] * solved.mid_correction).normalize();
    r[leg.ankle] = corrected_local_rotation(
        solved.mid_rotation,
        poses.rotation(f, leg.ankle),
        DQuat::IDENTITY,
    );
    Ok(solved.end_position.y - ankle.y)
}

/// The joined clip with every swinging foot kept at least as high as its
/// own step swings it or, in a swing that a join falls in, as its step's
/// height less the join's decaying difference (see the module docs);
/// `None` when nothing needs to change. Returns the largest lift (m) with
/// it.
pub(crate) fn keep_swing_heights(
    stitched: &Stitched,
    segments: &[Segment],
    feet: &FootJoints,
) -> Result<Option<(Clip, f64)>, String> {
    let clip = &stitched.clip;
    let frames = clip.frame_count();
    if stitched.starts.len() != segments.len()
        || stitched.decay_rates.len() != segments.len()
        || stitched.planted.len() != frames
    {
        return Err(format!(
            "{} segments joined into {} starts, {} decay rates and {} contact rows of {frames} frames",
            segments.len(),
            stitched.starts.len(),
            stitched.decay_rates.len(),
            stitched.planted.len()
        ));
    }
    let (legs, poses) = Legs::with_leg_poses(clip, feet).map_err(|e| e.to_string())?;
    let dt = clip.frame_time();
    // Per output frame and foot (left, right): the height of the foot's
    // lowest point in the step played there, before the join's offsets.
    let mut own: Vec<[f64; 2]> = vec![[0.0; 2]; frames];
    // Per segment and foot: the rate of that height at its first frame
    // (forward difference, as the stitching takes the step's velocity).
    let mut own_rate: Vec<[f64; 2]> = vec![[0.0; 2]; segments.len()];
    let (joints, sites) = (legs.joints_used(), legs.sites_used());
    for (si, seg) in segments.iter().enumerate() {
        let count = seg.clip.frame_count();
        if count == 0 {
            return Err(format!("segment {si} has no frames"));
        }
        let seg_poses = WorldPoses::compute_for(&seg.clip, &joints, &sites);
        for (o, f) in stitched.frames_of(si).zip(seg.first..) {
            if f >= count {
                return Err(format!("segment {si} has no frame {f}"));
            }
            for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
                own[o][k] = lowest(legs.side(side), &seg_poses, f);
            }
        }
        let (first, next) = (seg.first.min(count - 1), (seg.first + 1).min(count - 1));
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let leg = legs.side(side);
            own_rate[si][k] = (lowest(leg, &seg_poses, next) - lowest(leg, &seg_poses, first)) / dt;
        }
    }
    let plant_fade = (FADE_S / dt).max(1.0);
    let join_fade = (JOIN_FADE_S / dt).max(1.0);
    let mut out: Option<Clip> = None;
    let mut most: f64 = 0.0;
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let leg = legs.side(side);
        let height = |f: usize| lowest(leg, &poses, f);
        let planted: Vec<Option<usize>> = stitched.planted.iter().map(|p| p[k]).collect();
        let near = nearest_plant(&planted);
        for (si, own_rate) in own_rate.iter().enumerate() {
            let range = stitched.frames_of(si);
            if range.is_empty() {
                continue;
            }
            let j = range.start;
            // A foot in the air at the join: the join's difference between
            // its step's height and the joined one, and between their rates
            // (the joined clip's backward difference into the join, as the
            // stitching takes the previous step's velocity), decay on the
            // inertialization's spring. A plant after the join ends that
            // swing; the next one starts from the plant.
            let mut join = (si > 0 && j > 0 && planted[j].is_none()).then(|| {
                let out_rate = (height(j) - height(j - 1)) / dt;
                (
                    own[j][k] - height(j),
                    own_rate[k] - out_rate,
                    stitched.decay_rates[si],
                )
            });
            let next_join = (si + 1 < segments.len()).then_some(range.end);
            for f in range {
                if planted[f].is_some() {
                    join = None;
                    continue;
                }
                let carried = join.map_or(0.0, |(x0, v0, y)| decay(x0, v0, y, (f - j) as f64 * dt));
                let from_plant = near[f].map_or(f64::INFINITY, |(d, _)| d as f64);
                let to_join = next_join.map_or(f64::INFINITY, |n| (n - f) as f64);
                // A swing that starts after the join fades in from it.
                let since_join = if join.is_some() || si == 0 {
                    f64::INFINITY
                } else {
                    (f - j) as f64
                };
                let lift = (own[f][k] - height(f) - carried)
                    * smoothstep(from_plant / plant_fade)
                    * smoothstep(since_join.min(to_join) / join_fade);
                if lift.is_finite() && lift > 1e-6 {
                    let c = out.get_or_insert_with(|| clip.clone());
                    most = most.max(raise(c, &poses, leg, f, lift)?);
                }
            }
        }
    }
    Ok(out.map(|c| (c, most)))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use crate::compose::stitch::stitch;
    use mocap_io::ToePoint;

    const DT: f64 = 1.0 / 30.0;

    /// Hips, and per side a thigh, shank and foot with a toe End Site.
    fn legs_skeleton() -> mocap_io::Skeleton {
        let leg = |side: &str, x: f64| {
            format!(
                "  JOINT {side}UpLeg\n  {{\n    OFFSET {x} 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT {side}Leg\n    {{\n      OFFSET 0 -0.45 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n      JOINT {side}Foot\n      {{\n        OFFSET 0 -0.45 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n        End Site\n        {{\n          OFFSET 0 -0.05 0.15\n        }}\n      }}\n    }}\n  }}\n"
            )
        };
        let bvh = format!(
            "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n{}{}}}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n{}\n",
            leg("Left", 0.1),
            leg("Right", -0.1),
            vec!["0"; 6 + 18].join(" ")
        );
        mocap_io::bvh::read_str(&bvh)
            .expect("test BVH")
            .clip
            .skeleton()
            .clone()
    }

    /// A still body, the right hip and knee bent by `hip`, `knee` degrees
    /// at frame 0 and turning by `.1` degrees a frame (the right foot off
    /// the ground when bent).
    fn segment(
        frames: usize,
        emit: usize,
        hip: (f64, f64),
        knee: (f64, f64),
        right_planted: bool,
    ) -> Segment {
        let skeleton = legs_skeleton();
        let n = skeleton.joint_count();
        let index = |name: &str| {
            skeleton
                .joints()
                .iter()
                .position(|j| j.name == name)
                .unwrap()
        };
        let (rh, rk) = (index("RightUpLeg"), index("RightLeg"));
        let mut t = Vec::with_capacity(frames * n);
        let mut r = Vec::with_capacity(frames * n);
        for f in 0..frames {
            let at = |(a, rate): (f64, f64)| (a + rate * f as f64).to_radians();
            for (j, joint) in skeleton.joints().iter().enumerate() {
                t.push(if j == 0 {
                    DVec3::new(0.0, 0.95, 0.0)
                } else {
                    joint.offset
                });
                r.push(if j == rh {
                    DQuat::from_rotation_x(-at(hip))
                } else if j == rk {
                    DQuat::from_rotation_x(at(knee))
                } else {
                    DQuat::IDENTITY
                });
            }
        }
        Segment {
            clip: Clip::from_poses(skeleton, DT, frames, t, r).unwrap(),
            first: 0,
            emit,
            half_life_s: 0.1,
            planted: vec![[Some(0), right_planted.then_some(1)]; frames],
        }
    }

    fn right_sole(clip: &Clip, f: usize) -> f64 {
        let feet = FootJoints::detect(clip.skeleton()).unwrap();
        let mut pose = mocap_io::Pose::for_skeleton(clip.skeleton());
        pose.compute(clip, f);
        let foot = feet.side(Side::Right);
        let ToePoint::EndSite(e) = foot.toe else {
            panic!("toe End Site")
        };
        pose.positions[foot.ankle].y.min(pose.end_sites[e].y)
    }

    #[test]
    fn a_join_does_not_lower_a_swinging_foot_below_its_own_step() {
        // Standing on both feet, then a step whose right leg swings bent,
        // held still or still bending: the join's rotation offsets
        // straighten that leg for a while, which lowers the foot below
        // where its step carries it.
        for (hip, knee) in [((40.0, 0.0), (80.0, 0.0)), ((30.0, 1.0), (60.0, 1.5))] {
            let a = segment(10, 9, (0.0, 0.0), (0.0, 0.0), true);
            let b = segment(30, 30, hip, knee, false);
            let segments = [a, b.clone()];
            let stitched = stitch(&segments).unwrap();
            let feet = FootJoints::detect(stitched.clip.skeleton()).unwrap();
            let (lifted, most) = keep_swing_heights(&stitched, &segments, &feet)
                .unwrap()
                .expect("a lift");
            assert!(most > 0.01, "largest lift {most} m");
            let join = stitched.starts[1];
            let joined = |f: usize| right_sole(&stitched.clip, f);
            let own = |f: usize| right_sole(&b.clip, f - join);
            // The join's differences in the foot's height and its rate
            // (the step's forward, the joined clip's backward difference),
            // decaying on the stitching's spring (half-life 0.1 s).
            let (x0, v0) = (
                own(join) - joined(join),
                (own(join + 1) - own(join) - (joined(join) - joined(join - 1))) / DT,
            );
            let y = 2.0 * std::f64::consts::LN_2 / 0.1;
            let (mut lowered, mut dipped) = (0, false);
            for f in 0..lifted.frame_count() {
                let (before, after) = (joined(f), right_sole(&lifted, f));
                if f <= join {
                    // The standing frames and the join's own pose are kept.
                    assert!((after - before).abs() < 1e-12, "frame {f} moved");
                    continue;
                }
                // Raised to its step's height less the decaying
                // difference, wherever the joined foot is lower than that.
                let t = (f - join) as f64 * DT;
                let wanted = own(f) - (x0 + (v0 + y * x0) * t) * (-y * t).exp();
                assert!(
                    (after - before.max(wanted)).abs() < 1e-4,
                    "frame {f}: sole {after} m, joined {before} m, wanted {wanted} m"
                );
                // So it rises from the join without first dipping, where
                // the joined clip dips.
                let prev = right_sole(&lifted, f - 1);
                assert!(after >= prev - 1e-9, "frame {f}: {after} m after {prev} m");
                dipped |= before < joined(join) - 1e-3;
                lowered += usize::from(before < own(f) - 1e-3);
            }
            assert!(lowered > 0, "the join never lowered the swinging foot");
            assert!(
                dipped || hip.1 != 0.0,
                "the joined clip never dipped after the join"
            );
        }
    }
}
