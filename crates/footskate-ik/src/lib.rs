//! # footskate-ik: two-bone leg IK and footskate cleanup
//!
//! The last stage of Section 3.3 of the paper: planted feet that do not
//! slide, after Kovar, Schreiner and Gleicher (2002), *Footskate cleanup for
//! motion capture editing*. Depends on mocap-io only; callers convert their
//! footprints or plants into [`PlantConstraint`]s. Map of the crate:
//!
//! - [`ik`]: [`TwoBoneIkJob`], analytic hip–knee–ankle IK in the shape of
//!   ozz-animation's `IKTwoBoneJob` (inputs, `validate()`, `run()` →
//!   local corrections, world results, reached flag, residual): exact when
//!   reachable, the knee kept in the input pose's bend plane (or on an
//!   explicit pole's side), exponential softening near full extension.
//!   [`ik::foot_correction`] and [`ik::corrected_local_rotation`] turn and
//!   pitch the foot about the ankle. Usable on its own.
//! - [`leg`]: [`LegChain`]/[`Legs`] (hip = the knee's parent, knee = the
//!   ankle's parent, toe and sole points, the knee's hinge axis estimated
//!   from the clip) and [`leg::WorldPoses`] (world positions and rotations
//!   of a clip, of all joints or a chosen few).
//! - [`constraint`]: [`PlantConstraint`] (foot, frames, ground point under
//!   the ankle, heading) and its validation; [`PlantConstraint::holding`]
//!   builds the constraint that keeps a foot where a clip has it.
//! - [`cleanup`]: the [`FootskateCleaner`] trait and [`KovarCleaner`]
//!   (targets, toe-off pacing, minimal smoothed root offset, IK per leg,
//!   smooth blending into neighbouring frames, optional small bone stretch),
//!   with a [`ConstraintResidual`] per constraint; [`PlantHeight`] chooses
//!   how a planted foot's height is set. Its module documentation lists the
//!   steps.
//! - [`conformance`]: the properties every [`FootskateCleaner`] must have
//!   (plants held, clip shape kept, bones kept, idempotence, invalid
//!   constraints refused), as functions any cleaner's tests can call;
//!   `tests/cleaner_properties.rs` runs them against this crate's.
//! - [`metrics`]: per-plant drift, distance to target and heading error, the
//!   foot-skating ratio, and the joint jumps a cleanup introduces (at plant
//!   boundaries and anywhere); `stepwise cleanup`'s report uses them.
//!
//! ## Choices where Kovar et al. or the issue leave room
//!
//! - **What is pinned.** The ankle, horizontally, for every planted frame
//!   (the acceptance measure is ankle drift). Its height keeps the source's
//!   motion relative to the plant's ground, moved to the constraint's
//!   ground height, except for the toe-off pacing below
//!   ([`PlantHeight::KeepSourceMotion`], the default, for captured motion);
//!   or ([`PlantHeight::OnGround`], for synthesised motion whose feet sink
//!   through their stance) the foot's lowest sole point is on the ground at
//!   every planted frame after a short settling, and a swinging foot the
//!   source carries below the ground is lifted onto it. The foot keeps its
//!   source world orientation turned about the vertical to the constraint's
//!   heading, so the toe is on the ground exactly when the source has it
//!   there. Kovar et al. also pin the toe; a rigid foot cannot keep both
//!   pinned while the heel lifts, so here the toe may slide toward the ankle
//!   during toe-off, at most at `toe_slide_m_s`, and the heel lift is paced
//!   to keep it so (the rest is released after the plant).
//! - **Root.** Kovar et al. place the root where every constrained leg can
//!   reach; here it is the smallest 3-D offset into the intersection of one
//!   reach ball per planted foot, spread with a raised-cosine kernel and
//!   iterated until every planted frame is feasible, then projected exactly.
//!   A root without position channels is never moved (a BVH could not store
//!   the offset); its constraints may then stay unreached and say so.
//! - **Reach and softening.** Exact up to `soften` (0.97) of thigh + shank,
//!   or up to the source's own hip–ankle distance when that is larger, so a
//!   pose whose constraints already hold is returned unchanged; beyond, the
//!   distance is softened with `da + ds(1 − e^{−(d − da)/ds})`, C¹ at `da`.
//! - **Knee.** Always bent to the side of the knee's hinge axis, estimated
//!   per leg from the clip as the mean bend normal in the knee's frame (the
//!   shared captures never hyperextend: the most negative signed bend
//!   measured is −0.00°); near full extension the hinge gives the bend
//!   plane, so a straight knee does not flip.
//! - **Blending.** Kovar et al. interpolate the adjustments between
//!   constraints. Here the ankle's world offset and the foot's rotation are
//!   interpolated with smoothstep (zero velocity at both ends) across gaps
//!   shorter than `2 · blend_s` (0.25 s) and faded to zero over `blend_s`
//!   otherwise; legs out of every window keep the source's world ankle path
//!   even when the root moves.
//! - **Bone lengths** never change unless `max_length_change > 0` (Kovar's
//!   small stretch), which scales thigh and shank of an unreachable plant by
//!   at most that fraction and needs position channels on knee and ankle.
//! - **Metrics** are defined in [`metrics`]: drift and distance to target
//!   are horizontal; the skating ratio takes the ankle and the toe point of
//!   each foot, each against its own 10th-percentile height.
//!
//! Everything is metres, Y up, `f64` glam, like the rest of stepwise.

pub mod cleanup;
pub mod conformance;
pub mod constraint;
pub mod ik;
pub mod leg;
pub mod metrics;

pub use cleanup::{
    Cleaned, CleanupError, CleanupOptions, ConstraintResidual, FootskateCleaner, KovarCleaner,
    PlantHeight,
};
pub use constraint::{ConstraintError, PlantConstraint};
pub use ik::{IkError, JointTransform, TwoBoneIkJob, TwoBoneIkOutput};
pub use leg::{LegChain, LegError, Legs};
