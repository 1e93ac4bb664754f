//! # composer: the stepwise pipeline as a library
//!
//! - [`compose`]: the whole composition, footprints in, one clip and its
//!   report out ([`compose::Composer`] once per database,
//!   [`compose::ComposeJob`] per path); a caller's own classifier,
//!   transition model, blend solver or footskate cleaner in place of the
//!   composer's ([`compose::Stages`]).
//! - [`database`]: the database bundle that `stepwise build-db` writes (the
//!   step database of step-db with the footprint patterns and transition
//!   graphs learned from it in the same build) and its on-disk cache.
//! - [`eval`]: leave-one-clip-out evaluation of the composition on real
//!   clips (`examples/heldout.rs` prints the table, `tests/heldout.rs`
//!   asserts it); the footprints of a real clip.
//! - [`joins`]: which captured steps are rough where steps are joined (left
//!   out of blending).
//! - [`character`]: composing onto a skeleton of the user's (retargeted,
//!   then cleaned on it).
//! - [`classify`]: the dry run of recognition as rows (what
//!   `stepwise classify` prints and the web editor shows).
//!
//! This crate does no network I/O and parses no arguments: the `stepwise`
//! program, its web editor, the viewer and the plots are the `stepwise`
//! crate (`crates/stepwise`).

#![warn(missing_docs)]

pub mod character;
pub mod classify;
pub mod compose;
pub mod database;
pub mod eval;
pub mod joins;
