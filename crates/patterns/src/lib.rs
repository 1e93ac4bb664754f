//! # patterns: what the character does at every footprint
//!
//! Sections 4.1, 5 and 6.1 of the paper. Map:
//!
//! - [`learn`]: [`Patterns`] learned from a step database: global stride
//!   ranges per behaviour family and their overlaps (Figure 4), the local
//!   two-feet pattern of jumps (Figures 5–6), walk/run speeds and hop
//!   timing, height limits.
//! - [`classify`]: the [`BehaviourClassifier`] trait and the paper's rules
//!   ([`PaperClassifier`]) with look-ahead continuity (Section 5); with
//!   footprint times also speed and simultaneous two-feet landings.
//! - [`conformance`]: the properties every [`BehaviourClassifier`] must
//!   have (a label per footprint, determinism, invariance to moving,
//!   turning and mirroring the sequence, hints followed), as functions any
//!   classifier's tests can call; `tests/classifier_properties.rs` runs them
//!   against this crate's.
//! - [`correct`]: repair of footprints the database cannot reach (Section
//!   6.1, Eqs. 4–5), every change reported; a strict mode refuses instead.
//!
//! Footprints are `step_db::footprint::Footprint` (metres, Y up, heading
//! forward = (sin h, 0, cos h)); every measure is taken in the support
//! footprint's frame, so results do not depend on where the sequence is.

pub mod classify;
pub mod conformance;
pub mod correct;
pub mod learn;

pub use classify::{BehaviourClassifier, Classification, PaperClassifier};
pub use learn::Patterns;
