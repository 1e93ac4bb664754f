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
/// examples' clearance (see the module docs); `None` when nothing needs to
/// change. Returns the largest lift (m) with it.
pub fn lift_swing(b: &BlendedStep, feet: &FootJoints) -> Result<Option<(Clip, f64)>, String> {
    let (lo, hi) = (b.liftoff, b.touchdown.min(b.clip.frame_count()));
    if hi <= lo + 1 || b.action_sole_height.len() != b.clip.frame_count() {
        return Ok(None);
    }
    let poses = WorldPoses::compute(&b.clip);
    let legs = Legs::with_poses(b.clip.skeleton(), feet, &poses).map_err(|e| e.to_string())?;
    let leg = legs.side(b.action);
    let fade = (FADE_S / b.clip.frame_time()).max(1.0);
    let lifts: Vec<(usize, f64)> = (lo..hi)
        .filter_map(|f| {
            let ankle = poses.position(f, leg.ankle);
            let sole = ankle.y.min(leg.toe_position(&poses, f).y);
            let deficit = b.action_sole_height[f] - sole;
            // Distance in frames from the nearer plant (lift-off frame and
            // touch-down frame are 0).
            let from_plant = (f - lo).min(hi - f) as f64;
            let lift = deficit * smoothstep(from_plant / fade);
            (lift.is_finite() && lift > 1e-6).then_some((f, lift))
        })
        .collect();
    if lifts.is_empty() {
        return Ok(None);
    }
    let mut clip = b.clip.clone();
    let mut most: f64 = 0.0;
    for &(f, lift) in &lifts {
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
        most = most.max(solved.end_position.y - ankle.y);
    }
    Ok(Some((clip, most)))
}
