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
//! - [`target`]: [`Footprint`], [`TargetStep`] (world) and [`LocalTarget`]
//!   (support frame, what solvers see); [`parse_behaviour`]; behaviour
//!   families.
//! - [`candidates`]: [`CandidateSet`], the database's complete steps with
//!   their landing features and time-warp keys, grouped by (behaviour,
//!   action foot), each group with a k-d tree ([`kdtree`]) over landing
//!   ankles and one over landing toes; [`Pool`], the candidates one target
//!   may use; [`Rig`], the skeleton and the canonical form of poses.
//! - [`convention`]: mirrored twins re-expressed in the originals'
//!   local-rotation convention.
//! - [`solver`]: the [`BlendSolver`] trait, [`BlendJob`] (ozz-style: fill,
//!   `validate()`, `run()`), [`Selection`], [`BlendResult`], [`Residual`],
//!   and the shared pipeline (selection → synthesis → residual feedback).
//! - [`paper`]: [`MousasSolver`], the paper's extraction (two blend polygons,
//!   Figure 2) and blending (mean value coordinates, Eq. (1)–(3) by SVD
//!   pseudo-inverse). The default.
//! - [`idw`]: [`StepSpaceIdw`], k nearest neighbours in step space with
//!   inverse-distance weights (van Basten et al. 2010), corrected to
//!   reproduce ankle and toe.
//! - [`synth`]: [`BlendedStep`] (a [`mocap_io::Clip`] plus contacts): time
//!   normalisation by contact events, sign-consistent quaternion blending,
//!   contacts by weighted vote; [`measure_landing`].
//! - [`geometry`]: enclosure tests, mean value coordinates, closest points
//!   on hulls.
//! - [`conformance`]: the properties every solver must have, as functions;
//!   `tests/solver_properties.rs` runs them on every solver through one
//!   macro.
//! - [`eval`]: leave-one-clip-out evaluation on real steps
//!   (`examples/heldout.rs` prints the table, `tests/heldout.rs` asserts it).
//!
//! ## Conventions
//!
//! Metres, Y up, headings in degrees with forward = `(sin h, 0, cos h)`.
//! Everything a solver sees is in the **support frame** (origin at the
//! support footprint, +Z along its heading), where the database already
//! stores every step: aligning each candidate's support foot to the target
//! support footprint is the change of frame of the target. The blended clip
//! is in the support frame too; [`BlendedStep::to_world`] places it.
//!
//! ## Choices where the paper is vague (and why)
//!
//! - **What an example's `p_end` is.** The database's `p_end` is the
//!   mid-stance plant, most of whose contact lies after the step's last
//!   frame (a step ends at the touch-down); a real step's own touch-down
//!   ankle is 1.7–2.2 cm (mean) from it. The paper's `p_end` is "the
//!   position of the foot joint" of the reference motion, so each example
//!   is described by where its own motion lands the ankle and toe (forward
//!   kinematics over its landing frames), and the blended step puts *that*
//!   on the footprint: the foot lands on it.
//! - **Toe target.** A footprint has a position and a heading; the toe
//!   point is the footprint plus the weighted examples' foot length along
//!   the heading.
//! - **Enclosure.** "Encloses" = inside the convex hull of the four
//!   vertices; the orientation criterion = two vertices with heading ≤ the
//!   target's and two with ≥. Cost of a polygon: the paper's sum of
//!   distances plus 1 cm per degree of heading difference (the paper sorts
//!   candidates by orientation first; measured on the held-out evaluation,
//!   see [`MousasSolver`]).
//! - **Interpolation in a polygon.** Mean value coordinates on the vertices
//!   in angular order (positive, exact, smooth; barycentric coordinates on a
//!   triangulation would drop the fourth example and jump at the diagonal).
//! - **Eq. (1)–(3).** `v_1, v_2` mix the ankle blend and the toe blend by
//!   least squares (SVD pseudo-inverse) with `Σ v = 1` exact and `v` in
//!   [0, 1]. With one free parameter they cannot meet the four coordinates
//!   of ankle and toe, so by default ([`MousasSolver::exact_heading`]) the
//!   weights of the up to eight examples are then changed as little as
//!   possible to meet both (a bounded, strictly convex least-squares
//!   problem). On held-out bandai-namco steps this halves the mean heading
//!   error (6.1° → 3.0°); `exact_heading: false` is the paper as printed.
//! - **Behaviour.** ξ is matched by family (walking, running, each jump):
//!   the paper's granularity; walk-turn, side-step, walk-back and stand are
//!   finer labels of step-db. [`LabelMatch`] chooses.
//! - **Mirrored twins** are blended with originals only after
//!   [`convention`] re-expresses their rotations (step-db's mirror leaves
//!   per-joint twists of up to 180°; blending them as stored lands 12–28 cm
//!   off).
//! - **Residual feedback.** The synthesised landing (forward kinematics of
//!   blended rotations) differs from the weights' linear prediction; the
//!   job runs the solver again with the target moved by that difference
//!   (two rounds, best kept). The paper leaves the rest to IK.
//! - **Unreachable targets** are not errors: the best blend comes back with
//!   `enclosed: false` and its residual, for the IK stage.

pub mod candidates;
pub mod conformance;
pub mod convention;
pub mod error;
pub mod eval;
pub mod geometry;
pub mod idw;
pub mod kdtree;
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
