//! Why a blend job could not run.

use mocap_io::Side;
use step_db::steps::StepLabel;

/// Coordinates beyond this (metres) are rejected as absurd (the footprint
/// file format's limit, `step_db::footprint::MAX_COORDINATE_M`).
pub const MAX_COORDINATE_M: f64 = step_db::footprint::MAX_COORDINATE_M;

/// Everything that makes a blend job invalid. Targets the examples cannot
/// reach are *not* errors: the result says so ([`crate::Selection::enclosed`]
/// and the residuals).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    #[error("target {field} is not a finite number")]
    NonFinite { field: &'static str },
    #[error("target {field} is {value} m from the origin, beyond ±{MAX_COORDINATE_M} m")]
    OutOfRange { field: &'static str, value: f64 },
    #[error("unknown behaviour `{name}`; known behaviours: {known}")]
    UnknownBehaviour { name: String, known: String },
    #[error("the candidate set is empty (no complete step in the database or filter)")]
    EmptyCandidates,
    #[error(
        "no candidate step of behaviour `{behaviour}` (or its family, when allowed) with the {side:?} foot acting; the candidate set has: {available}"
    )]
    NoCandidates {
        behaviour: StepLabel,
        side: Side,
        available: String,
    },
    #[error("candidate step {id} ({clip}): {message}")]
    BadCandidate {
        id: usize,
        clip: String,
        message: String,
    },
    #[error("unknown blend solver `{name}`; known solvers: {known}")]
    UnknownSolver { name: String, known: String },
    #[error("invalid solver or job settings: {0}")]
    BadSettings(String),
    #[error("the solver returned an unusable selection: {0}")]
    BadSelection(String),
    #[error("cannot build the blended clip: {0}")]
    Clip(#[from] mocap_io::ClipError),
}
