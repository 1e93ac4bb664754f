//! # patterns: what the character does at every footprint
//!
//! Sections 4.1, 5 and 6.1 of the paper. Map:
//!
//! - [`learn`]: [`Patterns`], learned from a step database: stride ranges
//!   per family and their overlaps (Figure 4), the local two-feet pattern
//!   of jumps (Figures 5–6), speeds and hop timing, height limits.
//! - [`classify`]: the [`BehaviourClassifier`] trait and the paper's rules
//!   with look-ahead ([`PaperClassifier`]), giving a [`Classification`] per
//!   footprint.
//! - [`conformance`]: the properties every [`BehaviourClassifier`] must
//!   have, as functions (`tests/classifier_properties.rs` runs them).
//! - [`correct`]: repair of footprints the database cannot reach (Eqs. 4–5,
//!   [`correct::correct`]), every change a [`correct::Correction`]; a strict
//!   mode refuses instead.
//!
//! Footprints are `step_db::footprint::Footprint` (metres, Y up, heading
//! forward = (sin h, 0, cos h)); every measure is taken in the support
//! footprint's frame, so results do not depend on where the sequence is.

#![warn(missing_docs)]

pub mod classify;
pub mod conformance;
pub mod correct;
pub mod learn;

pub use classify::{BehaviourClassifier, Classification, PaperClassifier};
pub use learn::Patterns;
