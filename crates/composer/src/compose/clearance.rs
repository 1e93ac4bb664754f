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
//! that touch-down). Measured leave-one-clip-out, it changed two clips:
//! skating of cmu 09_02 0.462 → 0.423 (real 0.419, over the same span
//! 0.429) and 49_04 0.475 → 0.450, nothing else.

use super::smoothstep;
use blend::BlendedStep;
use footskate_ik::ik::corrected_local_rotation;
use footskate_ik::leg::WorldPoses;
use footskate_ik::{JointTransform, Legs, TwoBoneIkJob};
use glam::{DQuat, DVec3};
use mocap_io::{Clip, FootJoints};

/// Seconds over which the lift fades in after lift-off and out before
/// touch-down. Measured leave-one-clip-out (63 clips): 0.05 s against
/// 0.1 s keeps the skating passes (52) and mean skating 0.327 → 0.324,
/// joins ≤ 1.2× p99 46 → 47 of 59 (49_04's largest join 1.53 → 1.01×).
pub const FADE_S: f64 = 0.05;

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
    let poses = WorldPoses::compute(&b.clip);
    let legs = Legs::with_poses(b.clip.skeleton(), feet, &poses).map_err(|e| e.to_string())?;
    let fade = (FADE_S / b.clip.frame_time()).max(1.0);
    let mut clip: Option<Clip> = None;
    let mut most: f64 = 0.0;
    for (side, lo, hi, wanted, fade_in) in swings {
        if hi <= lo + 1 {
            continue;
        }
        let leg = legs.side(side);
        for (f, &want) in wanted.iter().enumerate().take(hi).skip(lo) {
            let ankle = poses.position(f, leg.ankle);
            let sole = ankle.y.min(leg.toe_position(&poses, f).y);
            let deficit = want - sole;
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
            let (_, r) = clip.get_or_insert_with(|| b.clip.clone()).frame_mut(f);
            r[leg.hip] = (r[leg.hip] * solved.start_correction).normalize();
            r[leg.knee] = (r[leg.knee] * solved.mid_correction).normalize();
            r[leg.ankle] = corrected_local_rotation(
                solved.mid_rotation,
                poses.rotation(f, leg.ankle),
                DQuat::IDENTITY,
            );
            most = most.max(solved.end_position.y - ankle.y);
        }
    }
    Ok(clip.map(|c| (c, most)))
}
