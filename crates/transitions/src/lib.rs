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
//! - [`behaviour`]: the coarse [`Behaviour`]s of Table 1 (stand, walk, run,
//!   jump, leap, stairs) with the mapping from the database's
//!   [`step_db::steps::StepLabel`]s, and the characteristic extreme
//!   ([`Extreme`], max or min) of every pair ([`behaviour::characteristic`]).
//! - [`identify`] (4.2.1): each clip's original steps in frame order with
//!   their root speed, cut into bouts at pauses; every change of behaviour
//!   within a bout is one [`identify::Recording`].
//! - [`graph`] (4.2.2, 4.2.3): alignment at the characteristic step,
//!   the window of steps that take part, the mean ± sd (count) per step:
//!   [`TransitionGraph`]; its reversal.
//! - [`learned`]: [`TransitionGraphs`], all of it for one database
//!   (`learn(&StepDatabase)`, deterministic, serde, versioned with
//!   [`learned::FORMAT_VERSION`]), the fallbacks for pairs without data,
//!   typical speeds, and the summary text.
//! - [`model`]: the [`TransitionModel`] trait (the default model is
//!   [`TransitionGraphs`], the baseline [`LinearRamp`]) and
//!   [`speed_profile`], per-step target speeds for a labelled footprint
//!   sequence.
//! - [`conformance`]: the properties every [`TransitionModel`] must have
//!   (well-formed plans that run from the origin speed to the target speed,
//!   bad speeds refused), as functions any model's tests can call;
//!   `tests/model_properties.rs` runs them against this crate's.
//!
//! ## Choices where the paper is vague
//!
//! - **Speed of a step**: the horizontal magnitude of the step's mean root
//!   velocity (`root_velocity`, hips displacement over the step's frames).
//!   Open steps count; steps that enclose other steps (a foot planted
//!   through a series of hops) are left out and listed.
//! - **Which steps form one recording**: the database's steps are the
//!   paper's footsteps. A pause (a frame no step covers: the action foot
//!   stayed down longer than the database's pre-roll after the previous
//!   touch-down) ends a bout; a recording is the origin segment and the
//!   target segment around one change of behaviour within a bout, so
//!   run → jump → run gives two recordings that share the jump.
//! - **Table 1 beyond its five pairs** ([`behaviour::characteristic`]):
//!   forward pairs (from a gait to a faster gait or to jump, leap, stairs)
//!   take Table 1's target column (max, stairs min); inverse pairs take the
//!   opposite extreme, so that a measured run → walk is aligned where its
//!   own target is reached (the speed's minimum), as walk → run is where
//!   its target is reached (the maximum); leap takes jump's column.
//! - **Ties** for the extreme: the first such step.
//! - **"The mean average of the number of steps before and after"**: the
//!   means of the per-recording counts, rounded half away from zero; the
//!   window is that many steps either side of the characteristic step. A
//!   step of the window that only some recordings have is averaged over
//!   those (the count is kept beside each mean), so short recordings weigh
//!   in near the characteristic step only.
//! - **Spread**: sample standard deviation (none for a single value).
//! - **Where the target behaviour starts** in a graph (the composer needs
//!   it to place the window): the mean offset of the first target step from
//!   the characteristic step, rounded like the window.
//! - **Inverse transitions**: learned from the data when the data has them
//!   (the rule), else the reversed graph (the paper's); the summary
//!   shows both when both directions are learned.
//! - **Pairs without data**: the paper says behaviours with related speeds
//!   transit directly; "related" is measured: one step may change the speed
//!   by as much as the largest step-to-step change of a learned mean graph.
//!   A larger difference is a linear ramp, one step per such change (see
//!   [`learned`]); a ramp longer than [`learned::MAX_RAMP_STEPS`] (a guard
//!   against degenerate data) is an error.
//! - **Using a graph at other speeds**: its shape is kept and its ends are
//!   moved onto the given speeds ([`model::fit`]).
//! - **Typical speed** of a behaviour: the median of its steps' speeds.
//!
//! ## What the shared data gives (cmu-deepmimic, measured)
//!
//! `stepwise graphs out/cmu-deepmimic.stepdb` (typical speeds: walk 1.15,
//! run 3.19 m/s):
//!
//! - **walk → run: 3 steps**, mean 1.26, 1.76, 2.99 m/s (recordings per step
//!   2/4/4), run from step 2; from 127_04 (walk to run), 49_04 (walk, run,
//!   leap), 127_17 (a start from standing into a run) and 127_27 (the walk
//!   step after landing a jump, into a run). The paper's Figure 8(c) has four
//!   steps; 127_04 alone gives four (0.27, 1.02, 2.28, 3.43 m/s: its first
//!   step is the start from standing), and the two short recordings (one
//!   walk step before the run) bring the mean before the peak from 3 to 2.
//! - **run → jump: 2 steps**, 2.86, 2.66 m/s (3/2), from the three run-jump
//!   clips 127_25, 127_27, 127_28: the run-up step is the fastest, the jump
//!   slightly slower. The clips start one step before the jump, so the
//!   data cannot show a longer run-up.
//! - **run → walk is in the data** (127_16 run-turn into walk-turn; the
//!   last steps of the run → stop clips 127_17, 127_21, 127_22 before they
//!   pause): measured 3 steps, 2.89, 2.52, 1.07 m/s, aligned at the
//!   minimum; the reversed walk → run graph would be 2.99, 1.76, 1.26 m/s.
//!   Step to step, the measured deceleration changes by −0.37 then −1.45
//!   m/s (it holds near running speed, then drops at the walking step);
//!   the reversed walk → run by −1.23 then −0.50 (it drops first, then
//!   eases). The measured graph is used.
//! - Also learned: run → leap, leap → run, jump → run, jump → walk; walk →
//!   jump is the reversed jump → walk. Nothing involves stand or stairs
//!   steps (the data has none): those pairs fall back from the speeds given.
//!   127_05 (run to quick stop) pauses after its last run step, so its
//!   deceleration is a run → stand the data cannot name.
//!
//! Invariants: speeds are m/s, finite and non-negative; step indices in
//! graphs are `0..len` in step order; a graph's `characteristic` is
//! `< len` and its `onset` `≤ len`.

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

/// Why something could not be learned, planned or drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransitionError {
    #[error("the step database of set `{set}` has no original steps to learn transitions from")]
    EmptyDatabase { set: String },
    #[error(
        "step {id} of {clip} (frames {start}-{end}) has a non-finite root velocity; rebuild the database"
    )]
    BadStepSpeed {
        id: usize,
        clip: String,
        start: usize,
        end: usize,
    },
    #[error(
        "unknown behaviour `{0}` (known: stand, walk, run, jump, leap, stairs, or a step label such as walk-turn)"
    )]
    UnknownBehaviour(String),
    #[error("{what} speed {value} is not a finite, non-negative number of m/s")]
    BadSpeed { what: &'static str, value: f64 },
    #[error("the data has no {0} steps, so {0} has no typical speed; give its speed explicitly")]
    NoTypicalSpeed(Behaviour),
    #[error(
        "cannot plan {from} → {to}: no graph for it or its inverse, and the data has no two consecutive steps to measure how much one step changes the speed"
    )]
    NoStepRate { from: Behaviour, to: Behaviour },
    #[error(
        "cannot plan {from} → {to}: the fallback ramp would take {steps} steps (more than {max}); the speeds are far apart for the data's per-step speed change",
        max = learned::MAX_RAMP_STEPS
    )]
    RampTooLong {
        from: Behaviour,
        to: Behaviour,
        steps: f64,
    },
    #[error(
        "a linear ramp needs at least 2 steps (the origin's speed and the target's) and at most {max}, not {0}",
        max = learned::MAX_RAMP_STEPS
    )]
    RampSteps(usize),
    #[error(
        "transition graphs of format version {found}; this stepwise reads version {expected}: rebuild the database"
    )]
    Version { found: u32, expected: u32 },
    #[error("inconsistent transition graphs: {0}")]
    Invalid(String),
    #[error("cannot encode the transition graphs: {0}")]
    Encode(String),
    #[error("cannot decode the transition graphs: {0}")]
    Decode(String),
}
