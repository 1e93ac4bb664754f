//! # step-db: foot contacts, steps, mirroring and the step database
//!
//! Section 3.1 of the paper and the preprocessing of Sections 4–6. Map:
//!
//! - [`contact`]: the [`contact::ContactDetector`] trait and the default
//!   [`contact::VelocityHeightDetector`].
//! - [`steps`]: plants, step segmentation, data-derived labels
//!   ([`steps::StepLabel`]) and the [`steps::StepRecord`]
//!   `m = {p_sup, p_start, p_end, v_root, ξ}` with the step's motion.
//! - [`mirror`]: the left/right reflection of a clip ([`mirror::MirrorMap`]).
//! - [`manifest`]: the committed data manifest (clip behaviours and frame
//!   segments).
//! - [`footprint`]: the footprint file format (JSON/RON) every command uses.
//! - [`db`]: [`db::StepDatabase`], its RON and binary encodings, versioning.
//! - [`build`]: [`build::build_database`], behind `stepwise build-db` and
//!   `cargo xtask build-db`.
//!
//! Invariants: everything is in metres, Y up, seconds; frames are indices of
//! the source clip; a step record's `p_start`/`p_end` and its motion's root
//! are in the support foot's frame (origin at `p_sup`, +Z along its heading).

#![warn(missing_docs)]

mod blob;
pub mod build;
pub mod contact;
pub mod db;
pub mod footprint;
pub mod manifest;
pub mod mirror;
pub mod steps;
