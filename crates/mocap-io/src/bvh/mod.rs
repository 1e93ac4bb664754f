//! BVH (Biovision Hierarchy) files: [`read`] and [`write`](mod@write).

pub mod read;
pub mod write;

use crate::clip::Clip;
use crate::error::Warning;

pub use read::{Limits, read_bytes, read_bytes_with, read_file, read_file_with, read_str};
pub use write::{to_string, write_file, write_to};

/// A clip read from a BVH file, with the non-fatal oddities found on the way.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The clip, in the file's units and axes.
    pub clip: Clip,
    /// The oddities, in the order they were found.
    pub warnings: Vec<Warning>,
}
