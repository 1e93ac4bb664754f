//! Why a blend job could not run.

use mocap_io::Side;
use step_db::steps::StepLabel;

/// Coordinates beyond this (metres) are rejected as absurd (the footprint
/// file format's limit, `step_db::footprint::MAX_COORDINATE_M`).
pub(crate) const MAX_COORDINATE_M: f64 = step_db::footprint::MAX_COORDINATE_M;

/// Everything that makes a blend job invalid. Targets the examples cannot
/// reach are *not* errors: the result says so ([`crate::Selection::enclosed`]
/// and the residuals).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    /// A target coordinate or heading (`field`) is NaN or infinite.
    #[error("target {field} is not a finite number")]
    NonFinite {
        /// Which value, e.g. `"end position"`.
        field: &'static str,
    },
    /// A target position (`field`) has a coordinate beyond ±10 km.
    #[error("target {field} is {value} m from the origin, beyond ±{MAX_COORDINATE_M} m")]
    OutOfRange {
        /// Which position, e.g. `"end position"`.
        field: &'static str,
        /// Its largest absolute coordinate, metres.
        value: f64,
    },
    /// [`crate::parse_behaviour`] was given a name that is no behaviour (`known` lists them).
    #[error("unknown behaviour `{name}`; known behaviours: {known}")]
    UnknownBehaviour {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// The candidate set has no candidate.
    #[error("the candidate set is empty (no complete step in the database or filter)")]
    EmptyCandidates,
    /// No candidate of the target's behaviour (or its family, when the
    /// label match allows it) with its action foot; `available` lists what there is.
    #[error(
        "no candidate step of behaviour `{behaviour}` (or its family, when allowed) with the {side:?} foot acting; the candidate set has: {available}"
    )]
    NoCandidates {
        /// The target's behaviour.
        behaviour: StepLabel,
        /// The target's action foot.
        side: Side,
        /// The set's (behaviour, foot, count) groups, comma-separated.
        available: String,
    },
    /// A database step (id `id` of `clip`) cannot be a candidate: its
    /// motion does not fit the rig, or its frame time or values are not
    /// finite and positive.
    #[error("candidate step {id} ({clip}): {message}")]
    BadCandidate {
        /// The step's id in its database.
        id: usize,
        /// The clip it comes from.
        clip: String,
        /// What is wrong with it.
        message: String,
    },
    /// [`crate::solver_by_name`] was given a name that is no solver (`known` lists them).
    #[error("unknown blend solver `{name}`; known solvers: {known}")]
    UnknownSolver {
        /// The name given.
        name: String,
        /// [`crate::SOLVER_NAMES`], comma-separated.
        known: String,
    },
    /// A setting of the solver or the job is out of its range.
    #[error("invalid solver or job settings: {0}")]
    BadSettings(String),
    /// The solver's selection breaks its contract (no example, weights not
    /// finite or not summing to 1, examples repeated or outside the pool).
    #[error("the solver returned an unusable selection: {0}")]
    BadSelection(String),
    /// The blended frames do not make a valid clip.
    #[error("cannot build the blended clip: {0}")]
    Clip(#[from] mocap_io::ClipError),
}
