//! # blend: example extraction and blending for exact foot placement
//!
//! Sections 3.2–3.3 of Mousas et al. (2014): for one target step (support
//! footprint, start and end footprint of the action foot, behaviour), pick
//! example steps of the database and blend them so that the action foot
//! lands on the end footprint with its heading. This is the stage
//! researchers replace, so it is a trait, [`BlendSolver`], over plain data.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use blend::{BlendJob, CandidateSet, MousasSolver, TargetStep};
//! let dir = mocap_io::data::mocap_dir(None)?;
//! let (db, _) = step_db::build::build_database(&step_db::build::BuildOptions::new(dir, "cmu-deepmimic")?)?;
//! let candidates = CandidateSet::from_database(&db)?; // once per database
//! # let target = TargetStep::from_record(&db.steps[1]).ok_or("open step")?;
//! let job = BlendJob::new(target, &candidates);       // one per footprint
//! job.validate()?;
//! let result = job.run(&MousasSolver::default())?;
//! let clip = result.step.to_world(&target.support);   // or keep the support frame
//! println!("landed {:.3} m off, enclosed: {}", result.residual.ankle_m, result.selection.enclosed);
//! # let _ = clip; Ok(()) }
//! ```
//!
//! ## Map
//!
//! - [`target`]: [`Footprint`], [`TargetStep`] (world), [`LocalTarget`]
//!   (support frame, what solvers see), [`parse_behaviour`], families.
//! - [`candidates`]: [`CandidateSet`] (the database's complete steps with
//!   landing features and time-warp keys, grouped by behaviour and action
//!   foot), [`Pool`] (what one target may use), [`Rig`] (canonical poses).
//! - `kdtree`: the static k-d tree the candidate groups are indexed by.
//! - [`convention`]: mirrored twins in the originals' local-rotation
//!   convention.
//! - [`solver`]: the [`BlendSolver`] trait, [`BlendJob`] (fill,
//!   `validate()`, `run()`), [`Selection`], [`BlendResult`], [`Residual`].
//! - [`paper`]: [`MousasSolver`], the paper's extraction and blending; the
//!   default ([`MousasSolver::convex`]: its completion never
//!   extrapolates, the composer's).
//! - [`idw`]: [`StepSpaceIdw`], k nearest neighbours in step space with
//!   corrected inverse-distance weights.
//! - [`synth`]: [`BlendedStep`], the blended clip and contacts;
//!   [`measure_landing`]; [`synth::skipped_example`], the examples a
//!   blend's key times would skip through (left out of a selection, see
//!   [`BlendOptions::drop_skipped`]).
//! - `geometry`: enclosure tests, mean value coordinates, closest points
//!   on hulls.
//! - [`conformance`]: the properties every solver must have, as functions
//!   (`tests/solver_properties.rs` runs them).
//! - [`eval`]: leave-one-clip-out evaluation on real steps.
//! - [`error`]: [`BlendError`], why a job could not run.
//!
//! ## Conventions
//!
//! Metres, Y up, headings in degrees with forward = `(sin h, 0, cos h)`.
//! Everything a solver sees is in the **support frame** (origin at the
//! support footprint, +Z along its heading), where the database already
//! stores every step. The blended clip is in the support frame too;
//! [`BlendedStep::to_world`] places it. Where the paper is vague, the
//! module that implements a step states the reading taken; the reasons
//! are in `docs/decisions/blend-*.md`.

#![warn(missing_docs)]

pub mod candidates;
pub mod conformance;
pub mod convention;
pub mod error;
pub mod eval;
mod geometry;
pub mod idw;
mod kdtree;
pub mod paper;
pub mod solver;
pub mod synth;
pub mod target;

pub use candidates::{
    Candidate, CandidateOptions, CandidateSet, IndexKind, LabelMatch, Landing, Pool, Rig,
};
pub use error::BlendError;
pub use idw::StepSpaceIdw;
pub use paper::MousasSolver;
pub use solver::{
    BlendJob, BlendOptions, BlendResult, BlendSolver, ExampleWeight, Polygon, PolygonJoint,
    Residual, SOLVER_NAMES, Selection, Tolerance, solver_by_name,
};
pub use synth::{BlendedStep, measure_landing};
pub use target::{Footprint, LocalTarget, TargetStep, parse_behaviour};
