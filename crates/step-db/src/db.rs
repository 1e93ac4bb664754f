//! The step database and its two encodings.
//!
//! One database per skeleton set. It holds the skeleton (metres), the feet,
//! the mirror map, the step records with their motion, build metadata
//! (source files with SHA-256 hashes, detector and segmentation settings)
//! and the source clips' 99th percentile of each frame's largest joint
//! acceleration, the yardstick of each step's `join_accel`.
//!
//! - **Binary** (`.stepdb`, anything but `.ron`): the 8-byte magic
//!   `STEPWDB\0`, the format version as a little-endian `u32`, then the
//!   database in [postcard](https://docs.rs/postcard), with the step motions'
//!   arrays as little-endian `f64` byte blobs (the crate-private `blob`
//!   module). Fast to load.
//! - **RON** (`.ron`): the same fields as text, for inspection and diffs.
//!
//! Both are deterministic: the same database gives the same bytes. A file
//! written by another format version is refused with a message that says to
//! rebuild.

use crate::contact::DetectorSettings;
use crate::mirror::MirrorMap;
use crate::steps::{SegmentSettings, StepLabel, StepRecord};
use mocap_io::{FootJoints, LengthUnit, Skeleton};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the database layout; bump on any change to the stored types
/// (3: `StepRecord::join_accel` and `StepDatabase::frame_accel_p99`).
pub const FORMAT_VERSION: u32 = 4;

const MAGIC: &[u8; 8] = b"STEPWDB\0";

/// One source clip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceFile {
    /// Relative to its capture folder, `/`-separated.
    pub path: String,
    /// The capture folder it was read from, as given.
    pub root: String,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
    /// Number of frames.
    pub frames: usize,
    /// Nominal frame rate of the file, frames per second (the database's
    /// motions are at [`BuildInfo::fps`]: a clip at another rate was
    /// resampled).
    pub fps: f64,
    /// The length unit of the file (its lengths were scaled to metres).
    pub unit: LengthUnit,
    /// Steps taken from this clip (before mirroring).
    pub steps: usize,
}

/// A clip that was not used, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedClip {
    /// Relative to the capture folder, `/`-separated.
    pub path: String,
    /// Why it was not used, in words.
    pub reason: String,
}

/// How the database was built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuildInfo {
    /// The crate and version that built it.
    pub tool: String,
    /// The clips used, in path order.
    pub sources: Vec<SourceFile>,
    /// The clips not used, in path order.
    pub skipped: Vec<SkippedClip>,
    /// The capture folders read, in order.
    pub roots: Vec<String>,
    /// The frame rate of every step motion, frames per second.
    pub fps: f64,
    /// How [`BuildInfo::fps`] was chosen, in words.
    pub fps_rule: String,
    /// The contact detector's settings.
    pub detector: DetectorSettings,
    /// The segmentation and labelling settings.
    pub segmentation: SegmentSettings,
}

/// The step database of one skeleton set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepDatabase {
    /// [`FORMAT_VERSION`] of the code that built it.
    pub format_version: u32,
    /// The skeleton set's name (e.g. `cmu-deepmimic`).
    pub set: String,
    /// The skeleton, in metres.
    pub skeleton: Skeleton,
    /// The ankles and toes of the skeleton.
    pub feet: FootJoints,
    /// The skeleton's left/right pairs.
    pub mirror: MirrorMap,
    /// Joints other than the root whose local translation is animated; the
    /// others keep their rest offset. Step motions store translations of
    /// exactly these joints.
    pub translated_joints: Vec<usize>,
    /// How it was built.
    pub build: BuildInfo,
    /// The 99th percentile of each frame's largest joint acceleration over
    /// the source clips (m/s²): the yardstick of each step's
    /// [`StepRecord::join_accel`](crate::steps::StepRecord::join_accel).
    pub frame_accel_p99: f64,
    /// Originals first, then their mirrored twins (`twin` links them).
    pub steps: Vec<StepRecord>,
}

/// Why a database could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DbError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Neither the binary header nor RON with a `format_version`.
    #[error(
        "{path}: not a stepwise step database (neither the binary header nor RON with a `format_version`)"
    )]
    NotADatabase {
        /// The source.
        path: String,
    },
    /// Written by another [`FORMAT_VERSION`]: rebuild it.
    #[error(
        "{path}: written by database format version {found}; this stepwise reads version {expected}. Rebuild it with `stepwise build-db` (or `cargo xtask build-db`)"
    )]
    Version {
        /// The source.
        path: String,
        /// The version in the file.
        found: u32,
        /// The version this code reads.
        expected: u32,
    },
    /// The right version, but the content does not decode.
    #[error("{path}: cannot decode: {message}")]
    Decode {
        /// The source.
        path: String,
        /// The decoder's message.
        message: String,
    },
    /// Decoded, but inconsistent: skeleton, sizes, indices or links.
    #[error("{path}: inconsistent database: {message}")]
    Invalid {
        /// The source.
        path: String,
        /// What does not fit.
        message: String,
    },
    /// The encoder failed.
    #[error("cannot encode the database: {0}")]
    Encode(String),
}

/// Just the version field of a RON database.
#[derive(Deserialize)]
struct VersionOnly {
    format_version: u32,
}

impl StepDatabase {
    /// The binary encoding.
    pub fn to_binary(&self) -> Result<Vec<u8>, DbError> {
        let mut out = Vec::with_capacity(1 << 20);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&self.format_version.to_le_bytes());
        let body = postcard::to_stdvec(self).map_err(|e| DbError::Encode(e.to_string()))?;
        out.extend_from_slice(&body);
        Ok(out)
    }

    /// Decodes the binary encoding; `path` names the source in errors.
    pub fn from_binary(bytes: &[u8], path: &str) -> Result<StepDatabase, DbError> {
        let rest = bytes
            .strip_prefix(MAGIC.as_slice())
            .ok_or_else(|| DbError::NotADatabase { path: path.into() })?;
        let (version, body) = rest.split_at_checked(4).ok_or_else(|| DbError::Decode {
            path: path.into(),
            message: "the file ends inside its header".into(),
        })?;
        let found = u32::from_le_bytes([version[0], version[1], version[2], version[3]]);
        if found != FORMAT_VERSION {
            return Err(DbError::Version {
                path: path.into(),
                found,
                expected: FORMAT_VERSION,
            });
        }
        let (db, tail): (StepDatabase, &[u8]) =
            postcard::take_from_bytes(body).map_err(|e| DbError::Decode {
                path: path.into(),
                message: e.to_string(),
            })?;
        if !tail.is_empty() {
            return Err(DbError::Decode {
                path: path.into(),
                message: format!("{} bytes after the end of the database", tail.len()),
            });
        }
        db.finish_load(path)
    }

    /// The RON encoding (one step's scalar fields per line; motion arrays
    /// on single lines).
    pub fn to_ron(&self) -> Result<String, DbError> {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(4)
            .struct_names(false)
            .separate_tuple_members(false);
        ron::ser::to_string_pretty(self, config).map_err(|e| DbError::Encode(e.to_string()))
    }

    /// Decodes the RON encoding.
    pub fn from_ron(text: &str, path: &str) -> Result<StepDatabase, DbError> {
        // Anything without a `format_version` is not one of ours; a damaged
        // database gets the parser's position.
        let version: VersionOnly = ron::from_str(text).map_err(|e| {
            if text.contains("format_version") {
                DbError::Decode {
                    path: path.into(),
                    message: e.to_string(),
                }
            } else {
                DbError::NotADatabase { path: path.into() }
            }
        })?;
        if version.format_version != FORMAT_VERSION {
            return Err(DbError::Version {
                path: path.into(),
                found: version.format_version,
                expected: FORMAT_VERSION,
            });
        }
        let db: StepDatabase = ron::from_str(text).map_err(|e| DbError::Decode {
            path: path.into(),
            message: e.to_string(),
        })?;
        db.finish_load(path)
    }

    /// Rebuilds derived data and checks the invariants a decoder cannot;
    /// call it on a database decoded by other means (e.g. inside a bundle).
    pub fn finish_load(mut self, path: &str) -> Result<StepDatabase, DbError> {
        let invalid = |message: String| DbError::Invalid {
            path: path.into(),
            message,
        };
        self.skeleton = self
            .skeleton
            .revalidate()
            .map_err(|e| invalid(e.to_string()))?;
        let joints = self.skeleton.joint_count();
        for &j in &self.translated_joints {
            if j == 0 || j >= joints {
                return Err(invalid(format!("translated joint {j} out of range")));
            }
        }
        if self.mirror.partner.len() != joints || self.mirror.partner.iter().any(|&p| p >= joints) {
            return Err(invalid("mirror map does not fit the skeleton".into()));
        }
        for (i, s) in self.steps.iter().enumerate() {
            let m = &s.motion;
            let ok = s.id == i
                && s.twin < self.steps.len()
                && m.frames > 0
                && m.root_translation.len() == m.frames
                && m.root_rotation.len() == m.frames
                && m.rotations.len() == m.frames * (joints - 1)
                && m.translations.len() == m.frames * self.translated_joints.len()
                && m.frame_time.is_finite()
                && m.frame_time > 0.0;
            if !ok {
                return Err(invalid(format!("step {i} has inconsistent sizes or links")));
            }
        }
        Ok(self)
    }

    /// Saves atomically: RON for a `.ron` path, binary otherwise.
    pub fn save(&self, path: &Path) -> Result<(), DbError> {
        let bytes = if is_ron(path) {
            let mut t = self.to_ron()?;
            t.push('\n');
            t.into_bytes()
        } else {
            self.to_binary()?
        };
        mocap_io::atomic::write_atomic(path, &bytes).map_err(|source| DbError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Loads a database written by [`StepDatabase::save`]. A binary database
    /// is recognised by its header whatever the file is called.
    pub fn load(path: &Path) -> Result<StepDatabase, DbError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| DbError::Io {
            path: shown.clone(),
            source,
        })?;
        StepDatabase::from_bytes(&bytes, &shown, is_ron(path))
    }

    /// Decodes the bytes of a database file without touching the disk:
    /// RON when `ron` (the file is called `*.ron`) and the bytes do not
    /// start with the binary header, binary otherwise. `path` names the
    /// source in errors.
    pub fn from_bytes(bytes: &[u8], path: &str, ron: bool) -> Result<StepDatabase, DbError> {
        if ron && !bytes.starts_with(MAGIC) {
            let text = std::str::from_utf8(bytes).map_err(|_| DbError::Decode {
                path: path.into(),
                message: "not UTF-8 text".into(),
            })?;
            StepDatabase::from_ron(text, path)
        } else {
            StepDatabase::from_binary(bytes, path)
        }
    }

    /// Number of steps per label: (originals, mirrored).
    pub fn label_counts(&self) -> std::collections::BTreeMap<StepLabel, (usize, usize)> {
        let mut out = std::collections::BTreeMap::new();
        for s in &self.steps {
            let e = out.entry(s.label).or_insert((0, 0));
            if s.mirrored {
                e.1 += 1;
            } else {
                e.0 += 1;
            }
        }
        out
    }

    /// A human-readable summary: sets, sources, steps per label.
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(o, "set:          {}", self.set);
        let _ = writeln!(o, "format:       version {}", self.format_version);
        let _ = writeln!(o, "built by:     {}", self.build.tool);
        let _ = writeln!(
            o,
            "skeleton:     {} joints ({} with animated translation besides the root)",
            self.skeleton.joint_count(),
            self.translated_joints.len()
        );
        let _ = writeln!(
            o,
            "sources:      {} clips used, {} left out; every motion at {} fps ({})",
            self.build.sources.len(),
            self.build.skipped.len(),
            self.build.fps,
            self.build.fps_rule
        );
        for root in &self.build.roots {
            let used: Vec<&SourceFile> = self
                .build
                .sources
                .iter()
                .filter(|s| &s.root == root)
                .collect();
            let _ = writeln!(o, "  {root}: {} clips used", used.len());
            for s in used {
                let rate = if s.fps == self.build.fps {
                    String::new()
                } else {
                    format!(", resampled from {} fps", s.fps)
                };
                let _ = writeln!(
                    o,
                    "    {} ({} frames{rate}, {} steps)",
                    s.path, s.frames, s.steps
                );
            }
        }
        for s in &self.build.skipped {
            let _ = writeln!(o, "  left out {}: {}", s.path, s.reason);
        }
        let _ = writeln!(o, "steps:        {}", self.steps.len());
        let _ = writeln!(o, "{:<20} {:>9} {:>9}", "label", "original", "mirrored");
        for (label, (a, b)) in self.label_counts() {
            let _ = writeln!(o, "{:<20} {:>9} {:>9}", label.name(), a, b);
        }
        o
    }
}

fn is_ron(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}
