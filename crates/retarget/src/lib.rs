//! Retargeting: a clip of one skeleton played by another (issue 30).
//!
//! - [`roles`]: which joint plays which part of the body ([`Roles::guess`]
//!   for the CMU, Mixamo, Bandai and DeepMimic namings; a RON map for the
//!   rest).
//! - [`Retargeter`]: the stage's trait, one call from a source clip and the
//!   roles of both skeletons to a clip of the target skeleton.
//! - [`BoneDirections`]: the implementation: bone directions aligned, the
//!   hips (midpoint of the upper legs) where the source's are, scaled by
//!   the ratio of leg lengths, the target's bone lengths kept.
//! - [`conformance`]: the checks every retargeter's tests run.
//!
//! Lengths are the clips' own (retarget clips in the same unit, metres in
//! stepwise); Y is up.

pub mod bones;
pub mod conformance;
pub mod roles;

pub use bones::BoneDirections;
pub use roles::{Point, Role, Roles, RolesError};

use mocap_io::{Clip, Skeleton};

/// Why a clip cannot be retargeted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetargetError {
    /// The source skeleton lacks what the retargeter needs.
    #[error("source skeleton: {0}")]
    Source(String),
    /// The target skeleton lacks what the retargeter needs.
    #[error("target skeleton: {0}")]
    Target(String),
}

/// A retargeter: the source clip played by the target skeleton.
pub trait Retargeter {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// `source` on `target` (its rest offsets and hierarchy), matching
    /// joints by their roles; the result has the target's skeleton, the
    /// source's frame count and frame time. Fails (never panics) when a
    /// role it needs is missing, or a role's point is not in its skeleton.
    fn retarget(
        &self,
        source: &Clip,
        source_roles: &Roles,
        target: &Skeleton,
        target_roles: &Roles,
    ) -> Result<Clip, RetargetError>;
}
