//! BVH (Biovision Hierarchy) files: [`read`] and [`write`](mod@write).

pub mod read;
pub mod write;

use crate::clip::Clip;
use crate::error::Warning;

pub use read::{read_bytes, read_file, read_str};
pub use write::{to_string, write_file};

/// A clip read from a BVH file, with the non-fatal oddities found on the way.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The clip, in the file's units and axes.
    pub clip: Clip,
    /// The oddities, in the order they were found.
    pub warnings: Vec<Warning>,
}
