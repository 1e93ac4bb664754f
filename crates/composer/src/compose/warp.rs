//! Landing warp: the body carries the blend's miss.
//!
//! A blend that cannot reach its footprint — a target outside its examples,
//! such as a hop blended from one-foot jumps when the database has no hop,
//! or a stride longer than any it holds — lands the action foot beside the
//! footprint. The footskate stage moves that foot onto it, but the body
//! stays where the blend put it, while the next step, placed by that same
//! footprint, starts with the body where *its* examples have it. The join
//! then has to move the whole body by the miss, and inertialization spreads
//! that over the next stance, where the cleanup holds the planted foot and
//! the leg takes it up.
//!
//! [`carry_miss`] warps the step's root (motion warping, Witkin and
//! Popović 1995): the carrier's translation gets a horizontal displacement
//! of a share of the miss, eased in by smoothstep from the action foot's
//! lift-off to its touch-down and held after it, so the body travels the
//! missing distance during the swing and lands with the foot where the
//! next step expects them. The support foot, planted during a walking
//! step's swing (and, in a running step, from its landing in mid-swing),
//! moves with the body and is held on its footprint by the cleanup. The
//! miss is not capped: a far miss stretches that leg. Time scaling
//! measures the step's speed after the warp, so the distance carried
//! counts. The share is [`super::BlendingOptions::landing_warp`].
//! Why: docs/decisions/compose-landing-warp.md.

use blend::BlendResult;
use glam::DVec3;
use mocap_io::geometry::smoothstep;

/// Moves the blended step's body (support frame) by `share` of the
/// horizontal distance from where its action foot lands (the blend's own
/// forward kinematics over the landing frames, [`BlendResult::landing`]) to
/// its target's end footprint, eased in over the swing (see the module
/// docs). Swing clearance, which may run before, changes only frames
/// before the touch-down, so that landing still holds. Returns the
/// displacement applied at the touch-down (support frame; zero when
/// nothing moved).
pub fn carry_miss(result: &mut BlendResult, share: f64) -> DVec3 {
    let step = &mut result.step;
    let frames = step.clip.frame_count();
    // No landing frame, no landing to measure.
    if share <= 0.0 || step.touchdown >= frames {
        return DVec3::ZERO;
    }
    let miss = (result.target.end - result.landing.ankle).with_y(0.0) * share;
    if !(miss.is_finite() && miss.length() > 1e-9) {
        return DVec3::ZERO;
    }
    let (a, z) = (step.liftoff, step.touchdown.max(step.liftoff + 1));
    let (carrier, _) = step.carrier;
    for f in 0..frames {
        let u = ((f as f64 - a as f64) / (z - a) as f64).clamp(0.0, 1.0);
        let (t, _) = step.clip.frame_mut(f);
        t[carrier] += miss * smoothstep(u);
    }
    miss
}
