//! # transitions: velocity-based behaviour transition graphs
//!
//! Section 4.2 of the paper (and its reference \[12\]): a change of behaviour
//! takes several steps, over which the root speed moves from the origin's
//! to the target's. This crate learns, from the step database, how many
//! steps each kind of change takes and the mean root speed at each, and
//! answers the composer's question "from this behaviour at this speed to
//! that one at that speed: which speed at which step?".
//!
//! ## Map
//!
//! - [`behaviour`]: the coarse [`Behaviour`]s of Table 1 and the
//!   characteristic [`Extreme`] of every pair (Table 1, extended).
//! - [`identify`] (4.2.1): each clip's steps with their root speed, cut into
//!   bouts at pauses; each change of behaviour is an [`identify::Recording`].
//! - [`graph`] (4.2.2, 4.2.3): alignment, the window of steps, mean ± sd per
//!   step: [`TransitionGraph`] and its reversal.
//! - [`learned`]: [`TransitionGraphs`], everything learned from one database
//!   (versioned with [`learned::FORMAT_VERSION`]): graphs, fallbacks,
//!   typical speeds, summary.
//! - [`model`]: the [`TransitionModel`] trait and its [`TransitionPlan`],
//!   the baseline [`LinearRamp`], and [`speed_profile`].
//! - [`conformance`]: the properties every [`TransitionModel`] must have,
//!   as functions (`tests/model_properties.rs` runs them).
//! - [`TransitionError`]: why something could not be learned or planned.
//!
//! Where the paper is vague, the module that implements a step states the
//! reading taken. What the shared data gives, and why inverse transitions
//! are learned when the data has them:
//! `docs/decisions/transitions-learned-graphs.md`.
//!
//! Invariants: speeds are m/s, finite and non-negative; step indices in
//! graphs are `0..len` in step order; a graph's `characteristic` is
//! `< len` and its `onset` `≤ len`.

#![warn(missing_docs)]

pub mod behaviour;
pub mod conformance;
pub mod graph;
pub mod identify;
pub mod learned;
pub mod model;

pub use behaviour::{Behaviour, Extreme};
pub use graph::TransitionGraph;
pub use learned::TransitionGraphs;
pub use model::{LinearRamp, TransitionModel, TransitionPlan, speed_profile};

/// Why something could not be learned or planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransitionError {
    /// The database has no original (non-mirrored) steps.
    #[error("the step database of set `{set}` has no original steps to learn transitions from")]
    EmptyDatabase {
        /// The database's skeleton set.
        set: String,
    },
    /// A step's stored root velocity is NaN or infinite.
    #[error(
        "step {id} of {clip} (frames {start}-{end}) has a non-finite root velocity; rebuild the database"
    )]
    BadStepSpeed {
        /// Index of the step in the database.
        id: usize,
        /// Source clip, relative to the capture folder.
        clip: String,
        /// First frame of the step in the clip.
        start: usize,
        /// Last frame of the step in the clip (inclusive).
        end: usize,
    },
    /// The text is neither a behaviour name nor a step label name.
    #[error(
        "unknown behaviour `{0}` (known: stand, walk, run, jump, leap, stairs, or a step label such as walk-turn)"
    )]
    UnknownBehaviour(String),
    /// A speed given or planned is NaN, infinite or negative.
    #[error("{what} speed {value} is not a finite, non-negative number of m/s")]
    BadSpeed {
        /// Which speed (e.g. `origin`, `target`).
        what: &'static str,
        /// The value, m/s.
        value: f64,
    },
    /// The data has no steps of this behaviour, so no typical speed.
    #[error("the data has no {0} steps, so {0} has no typical speed; give its speed explicitly")]
    NoTypicalSpeed(Behaviour),
    /// No graph for the pair or its inverse, and no per-step speed change
    /// measured for a fallback.
    #[error(
        "cannot plan {from} → {to}: no graph for it or its inverse, and the data has no two consecutive steps to measure how much one step changes the speed"
    )]
    NoStepRate {
        /// The origin behaviour.
        from: Behaviour,
        /// The target behaviour.
        to: Behaviour,
    },
    /// The fallback ramp would take more than [`model::MAX_RAMP_STEPS`] steps.
    #[error(
        "cannot plan {from} → {to}: the fallback ramp would take {steps} steps (more than {max}); the speeds are far apart for the data's per-step speed change",
        max = model::MAX_RAMP_STEPS
    )]
    RampTooLong {
        /// The origin behaviour.
        from: Behaviour,
        /// The target behaviour.
        to: Behaviour,
        /// The speed changes the ramp would need.
        steps: f64,
    },
    /// A [`LinearRamp`] of fewer than 2 or more than
    /// [`model::MAX_RAMP_STEPS`] steps (the number asked for).
    #[error(
        "a linear ramp needs at least 2 steps (the origin's speed and the target's) and at most {max}, not {0}",
        max = model::MAX_RAMP_STEPS
    )]
    RampSteps(usize),
    /// Stored graphs of another [`learned::FORMAT_VERSION`]: rebuild them.
    #[error(
        "transition graphs of format version {found}; this stepwise reads version {expected}: rebuild the database"
    )]
    Version {
        /// The version stored.
        found: u32,
        /// The version this code reads.
        expected: u32,
    },
    /// Graphs or recordings that break an invariant (the message says which).
    #[error("inconsistent transition graphs: {0}")]
    Invalid(String),
    /// The encoder failed.
    #[error("cannot encode the transition graphs: {0}")]
    Encode(String),
    /// The text does not decode as transition graphs.
    #[error("cannot decode the transition graphs: {0}")]
    Decode(String),
}
