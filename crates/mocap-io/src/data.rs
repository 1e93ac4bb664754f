//! Where the motion-capture data lives.
//!
//! The project never ships capture data. It reads it from one or more
//! roots ([`MocapRoots`]), in order: the explicit folders (`--mocap DIR`,
//! repeatable), else the `STEPWISE_MOCAP` environment variable (folders
//! separated by `:`), else `../shared/mocap` and, when it exists,
//! `../shared/mocap-extra`, relative to the current folder and then to the
//! source checkout this binary was built from. A skeleton set is the folder
//! of its name under every root; clips are named by their path relative to
//! a root (`cmu-deepmimic/02_02.bvh`) and found with [`MocapRoots::resolve`].

use std::path::{Path, PathBuf};

/// The environment variable that points at the capture folders.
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

/// A clip path relative to the roots that no root, or more than one, holds.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResolveError {
    /// No root has the clip.
    #[error("clip {rel} is in none of the capture folders {}", join(roots))]
    Missing {
        /// The relative path.
        rel: String,
        /// The roots searched.
        roots: Vec<PathBuf>,
    },
    /// Two roots have a clip of that relative path.
    #[error("clip {rel} is in more than one capture folder: {}", join(paths))]
    Ambiguous {
        /// The relative path.
        rel: String,
        /// Every file of that relative path.
        paths: Vec<PathBuf>,
    },
}

fn join(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The capture folders a set's clips are read from, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MocapRoots {
    roots: Vec<PathBuf>,
}

/// One clip of a set: the root it is under and its path relative to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SetClip {
    /// Index of its root in [`MocapRoots::roots`].
    pub root: usize,
    /// Relative to the root, `/`-separated (`cmu-deepmimic/02_02.bvh`).
    pub rel: String,
}

impl MocapRoots {
    /// These folders, in order (not checked).
    pub fn new(roots: Vec<PathBuf>) -> MocapRoots {
        MocapRoots { roots }
    }

    /// The folders, in order.
    pub fn roots(&self) -> &[PathBuf] {
        &self.roots
    }

    /// The folders, `:`-separated, for messages.
    pub fn describe(&self) -> String {
        self.roots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(":")
    }

    /// The one file of a relative clip path; an error names the clip when no
    /// root has it or more than one does.
    pub fn resolve(&self, rel: impl AsRef<Path>) -> Result<PathBuf, ResolveError> {
        let rel = rel.as_ref();
        let found: Vec<PathBuf> = self
            .roots
            .iter()
            .map(|r| r.join(rel))
            .filter(|p| p.is_file())
            .collect();
        let name = rel.display().to_string().replace('\\', "/");
        match found.len() {
            1 => Ok(found.into_iter().next().unwrap_or_default()),
            0 => Err(ResolveError::Missing {
                rel: name,
                roots: self.roots.clone(),
            }),
            _ => Err(ResolveError::Ambiguous {
                rel: name,
                paths: found,
            }),
        }
    }

    /// Every `.bvh` file of the folder `set` under each root, sorted by
    /// relative path; a relative path under two roots is an error naming it.
    pub fn set_clips(&self, set: &str) -> Result<Vec<SetClip>, String> {
        let mut out: Vec<SetClip> = Vec::new();
        for (i, root) in self.roots.iter().enumerate() {
            let dir = root.join(set);
            if !dir.is_dir() {
                continue;
            }
            let files = bvh_files(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            for f in files {
                let rel = f
                    .strip_prefix(root)
                    .unwrap_or(&f)
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push(SetClip { root: i, rel });
            }
        }
        out.sort_by(|a, b| a.rel.cmp(&b.rel).then(a.root.cmp(&b.root)));
        for w in out.windows(2) {
            if w[0].rel == w[1].rel {
                return Err(ResolveError::Ambiguous {
                    rel: w[0].rel.clone(),
                    paths: vec![
                        self.roots[w[0].root].join(&w[0].rel),
                        self.roots[w[1].root].join(&w[1].rel),
                    ],
                }
                .to_string());
            }
        }
        Ok(out)
    }
}

impl From<PathBuf> for MocapRoots {
    fn from(dir: PathBuf) -> MocapRoots {
        MocapRoots { roots: vec![dir] }
    }
}

impl From<&Path> for MocapRoots {
    fn from(dir: &Path) -> MocapRoots {
        MocapRoots::from(dir.to_path_buf())
    }
}

impl From<&PathBuf> for MocapRoots {
    fn from(dir: &PathBuf) -> MocapRoots {
        MocapRoots::from(dir.clone())
    }
}

impl From<&MocapRoots> for MocapRoots {
    fn from(roots: &MocapRoots) -> MocapRoots {
        roots.clone()
    }
}

/// Finds the capture folders (see the module doc). Explicit folders and
/// those of `STEPWISE_MOCAP` must exist (they are not silently replaced by
/// the default).
pub fn mocap_roots(explicit: &[PathBuf]) -> Result<MocapRoots, MocapDirError> {
    if !explicit.is_empty() {
        return existing(explicit.to_vec());
    }
    if let Some(var) = std::env::var_os(ENV_VAR).filter(|v| !v.is_empty()) {
        let dirs: Vec<PathBuf> = std::env::split_paths(&var)
            .filter(|p| !p.as_os_str().is_empty())
            .collect();
        return existing(dirs);
    }
    let bases = [
        PathBuf::from("../shared"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    ];
    for base in &bases {
        let main = base.join("mocap");
        if main.is_dir() {
            let mut roots = vec![main];
            let extra = base.join("mocap-extra");
            if extra.is_dir() {
                roots.push(extra);
            }
            return Ok(MocapRoots { roots });
        }
    }
    Err(MocapDirError {
        tried: bases.iter().map(|b| b.join("mocap")).collect(),
    })
}

/// The first capture folder of [`mocap_roots`] (with one explicit folder):
/// where `MANIFEST.md` and `labels.csv` of the shared data are.
pub fn mocap_dir(explicit: Option<&Path>) -> Result<PathBuf, MocapDirError> {
    let explicit: Vec<PathBuf> = explicit.map(Path::to_path_buf).into_iter().collect();
    let roots = mocap_roots(&explicit)?;
    Ok(roots.roots.into_iter().next().unwrap_or_default())
}

fn existing(dirs: Vec<PathBuf>) -> Result<MocapRoots, MocapDirError> {
    let missing: Vec<PathBuf> = dirs.iter().filter(|d| !d.is_dir()).cloned().collect();
    if missing.is_empty() && !dirs.is_empty() {
        Ok(MocapRoots { roots: dirs })
    } else {
        Err(MocapDirError { tried: missing })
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

#[cfg(test)]
#[allow(clippy::unwrap_used)] // test code
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mocap-roots-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_clip_resolves_against_exactly_one_root() {
        let base = scratch("resolve");
        let (a, b) = (base.join("a"), base.join("b"));
        for (root, file) in [
            (&a, "s/one.bvh"),
            (&b, "s/two.bvh"),
            (&a, "s/both.bvh"),
            (&b, "s/both.bvh"),
        ] {
            std::fs::create_dir_all(root.join("s")).unwrap();
            std::fs::write(root.join(file), b"x").unwrap();
        }
        let roots = MocapRoots::new(vec![a.clone(), b.clone()]);
        assert_eq!(roots.resolve("s/one.bvh").unwrap(), a.join("s/one.bvh"));
        assert_eq!(roots.resolve("s/two.bvh").unwrap(), b.join("s/two.bvh"));
        let amb = roots.resolve("s/both.bvh").unwrap_err().to_string();
        assert!(
            amb.contains("s/both.bvh") && amb.contains("more than one"),
            "{amb}"
        );
        let none = roots.resolve("s/none.bvh").unwrap_err().to_string();
        assert!(
            none.contains("s/none.bvh") && none.contains("none of"),
            "{none}"
        );
        let err = roots.set_clips("s").unwrap_err();
        assert!(err.contains("s/both.bvh"), "{err}");
        std::fs::remove_file(b.join("s/both.bvh")).unwrap();
        let clips = roots.set_clips("s").unwrap();
        let got: Vec<(usize, &str)> = clips.iter().map(|c| (c.root, c.rel.as_str())).collect();
        assert_eq!(got, [(0, "s/both.bvh"), (0, "s/one.bvh"), (1, "s/two.bvh")]);
        let missing = mocap_roots(&[a.clone(), base.join("nope")]).unwrap_err();
        assert_eq!(missing.tried, [base.join("nope")]);
        let _ = std::fs::remove_dir_all(&base);
    }
}
