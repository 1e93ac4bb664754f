//! # footskate-ik: two-bone leg IK and footskate cleanup
//!
//! The last stage of Section 3.3 of the paper: planted feet that do not
//! slide, after Kovar, Schreiner and Gleicher (2002), *Footskate cleanup for
//! motion capture editing*. Depends on mocap-io only; callers convert their
//! footprints or plants into [`PlantConstraint`]s. Map of the crate:
//!
//! - [`ik`]: [`TwoBoneIkJob`] (inputs, `validate()`, `run()` →
//!   [`TwoBoneIkOutput`]), analytic hip–knee–ankle IK, exact when reachable;
//!   [`ik::corrected_local_rotation`] turns a joint by a world-space
//!   correction (the foot's orientation). Usable on its own.
//! - [`leg`]: [`LegChain`]/[`Legs`] (hip, knee, ankle, toe and sole points,
//!   the knee's hinge axis from the clip) and [`leg::WorldPoses`] (world
//!   transforms of a clip's joints).
//! - [`constraint`]: [`PlantConstraint`] (foot, frames, ground point under
//!   the ankle, heading, the frame a toe-off pivot holds the toe from), its
//!   validation, and [`PlantConstraint::holding`].
//! - [`cleanup`]: the [`FootskateCleaner`] trait and [`KovarCleaner`] with
//!   [`CleanupOptions`] and [`PlantHeight`], returning [`Cleaned`] with a
//!   [`ConstraintResidual`] per constraint; its module docs list the steps.
//! - [`conformance`]: the properties every [`FootskateCleaner`] must have,
//!   as functions (`tests/cleaner_properties.rs` runs them).
//! - [`metrics`]: per-plant drift, distance to target, heading error, the
//!   foot-skating ratio (against each point's own ground, and the standard
//!   one against the floor) and the joint jumps a cleanup introduces.
//!
//! Everything is metres, Y up, `f64` glam, like the rest of stepwise.
//! Where the cleanup departs from Kovar et al.:
//! `docs/decisions/footskate-ik-kovar-deviations.md`.

#![warn(missing_docs)]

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
