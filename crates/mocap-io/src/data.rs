//! Where the motion-capture data lives.
//!
//! The project never ships capture data. It reads it from, in order: an
//! explicit folder (`--mocap DIR`), the `STEPWISE_MOCAP` environment
//! variable, `../shared/mocap` relative to the current folder, and
//! `../shared/mocap` relative to the source checkout this binary was built
//! from. The error names every place that was tried.

use std::path::{Path, PathBuf};

/// The environment variable that points at the capture folder.
pub const ENV_VAR: &str = "STEPWISE_MOCAP";

/// The capture folder could not be found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "motion-capture folder not found; tried: {}. Pass --mocap DIR or set {ENV_VAR}. \
     The shared data (CMU via DeepMimic/arpspoof, Bandai Namco, CMU 01_01) is described in the README",
    tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
)]
pub struct MocapDirError {
    /// Every folder tried, in order.
    pub tried: Vec<PathBuf>,
}

/// Finds the capture folder. An explicit folder or `STEPWISE_MOCAP` must
/// exist (it is not silently replaced by the default).
pub fn mocap_dir(explicit: Option<&Path>) -> Result<PathBuf, MocapDirError> {
    if let Some(dir) = explicit {
        return existing(dir.to_path_buf());
    }
    if let Some(dir) = std::env::var_os(ENV_VAR).filter(|v| !v.is_empty()) {
        return existing(PathBuf::from(dir));
    }
    let candidates = [
        PathBuf::from("../shared/mocap"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap"),
    ];
    for c in &candidates {
        if c.is_dir() {
            return Ok(c.clone());
        }
    }
    Err(MocapDirError {
        tried: candidates.to_vec(),
    })
}

fn existing(dir: PathBuf) -> Result<PathBuf, MocapDirError> {
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(MocapDirError { tried: vec![dir] })
    }
}

/// Every `.bvh` file below `dir`, sorted by path.
pub fn bvh_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d)? {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}
