//! # composer: the stepwise pipeline (library part)
//!
//! - [`compose`]: the whole composition, footprints in, one clip and its
//!   report out ([`compose::Composer`] once per database,
//!   [`compose::ComposeJob`] per path): recognition, speeds, blending (of
//!   the steps that are not rough at their joins) with
//!   swing clearance and the landing warp, stitching by inertialization,
//!   standing start and end, adapted stairs, footskate cleanup; a
//!   caller's own classifier, transition model, blend solver or footskate
//!   cleaner in place of the composer's ([`compose::Stages`]).
//! - [`eval`]: leave-one-clip-out evaluation of the composition on real
//!   clips (`examples/heldout.rs` prints the table, `tests/heldout.rs`
//!   asserts it); the footprints of a real clip.
//! - [`database`]: the database file that `stepwise build-db` writes: the
//!   step database of step-db together with the footprint patterns and the
//!   transition graphs learned from it in the same build.
//! - [`view`]: the offline HTML viewer (`stepwise view`): the clip in 3D
//!   with its footprints, one self-contained page; [`plots`]: the footprint
//!   plan, root speed with transition windows and placement errors as SVG/PNG.
//!
//! - [`classify`]: the dry run of recognition as rows (`stepwise classify`);
//!   [`serve`]: the local web editor (`stepwise serve`): an HTTP server
//!   with a JSON API over one composer and the page that places footprints.
//!
//! The `stepwise` program (`src/main.rs`, subcommands in `src/cli/`) is the
//! other part of this crate.

pub mod classify;
pub mod compose;
pub mod database;
pub mod eval;
pub mod plots;
pub mod serve;
pub mod view;
