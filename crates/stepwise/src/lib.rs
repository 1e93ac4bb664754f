//! # stepwise: the program over the composer library
//!
//! The `stepwise` binary (`src/main.rs`, one module per subcommand in
//! `src/cli/`) and what only a program needs:
//!
//! - [`serve`]: the local web editor (`stepwise serve`): an HTTP server
//!   with a JSON API over one composer and the page that places footprints.
//! - [`view`]: the offline HTML viewer (`stepwise view`): the clip in 3D
//!   with its footprints, one self-contained page.
//! - [`plots`]: the footprint plan, root speed with transition windows and
//!   placement errors as SVG/PNG.
//!
//! The composition itself is the `composer` crate; this crate only reads
//! arguments, files and HTTP requests, calls it, and writes what it returns.

pub mod plots;
pub mod serve;
pub mod view;
