//! The data manifest: which clips exist and what they show.
//!
//! `data/mocap-manifest.ron` (committed) lists the shared clips with their
//! skeleton set, frame rate, frame count, clip behaviour and the verified
//! frame segments (from `../shared/mocap/labels.csv`, imported with
//! `cargo xtask import-labels`). A user with their own captures writes the
//! same file for their folder; segments are optional.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A labelled frame range `start..=end` of a clip.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// First frame (inclusive).
    pub start: usize,
    /// Last frame (inclusive).
    pub end: usize,
    /// The segment's label (labels.csv vocabulary, e.g. `walk`, `hop-one-foot`).
    pub label: String,
}

/// One clip of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestClip {
    /// Path relative to the capture folder, `/`-separated.
    pub file: String,
    /// The skeleton set (one database per set).
    pub set: String,
    /// Frame rate, frames per second.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// Clip-level behaviour.
    pub behaviour: String,
    /// Frame segments covering the clip in order (may be empty).
    #[serde(default)]
    pub segments: Vec<Segment>,
    /// Free text (e.g. take-off and landing feet of each jump).
    #[serde(default)]
    pub notes: String,
    /// Why the clip is not used, when it is left out of the database.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_out: Option<String>,
}

/// The manifest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataManifest {
    /// The clips, in file order.
    pub clips: Vec<ManifestClip>,
}

/// Why a manifest could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The RON text is not a manifest.
    #[error("{path}: {message}")]
    Parse {
        /// The file (or the name given for the text).
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A line of a `labels.csv` cannot be read.
    #[error("{path}, line {line}: {message}")]
    Csv {
        /// The file (or the name given for the text).
        path: String,
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// The manifest committed with the project (the shared data set).
pub(crate) const SHARED_MANIFEST: &str = include_str!("../../../data/mocap-manifest.ron");

impl DataManifest {
    /// The committed manifest of the shared data.
    pub fn shared() -> Result<DataManifest, ManifestError> {
        DataManifest::parse(SHARED_MANIFEST, "data/mocap-manifest.ron")
    }

    /// Parses manifest RON text.
    pub fn parse(text: &str, path: &str) -> Result<DataManifest, ManifestError> {
        ron::from_str(text).map_err(|e| ManifestError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })
    }

    /// Reads a manifest file.
    pub fn read(path: &Path) -> Result<DataManifest, ManifestError> {
        let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Io {
            path: path.display().to_string(),
            source,
        })?;
        DataManifest::parse(&text, &path.display().to_string())
    }

    /// The entry for a clip path relative to the capture folder.
    pub fn clip(&self, file: &str) -> Option<&ManifestClip> {
        self.clips.iter().find(|c| c.file == file)
    }

    /// The distinct sets, in order of first appearance.
    pub fn sets(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for c in &self.clips {
            if !out.contains(&c.set) {
                out.push(c.set.clone());
            }
        }
        out
    }

    /// Converts a `labels.csv` (columns `file,skeleton,fps,frames,behaviour,
    /// segments,flights,notes`, or with `left_out` (empty: used) before
    /// `notes`; segments `start-end:label;…`).
    pub fn from_labels_csv(text: &str, path: &str) -> Result<DataManifest, ManifestError> {
        let mut clips = Vec::new();
        let with_left_out = text.lines().next().is_some_and(|h| {
            h.trim() == "file,skeleton,fps,frames,behaviour,segments,flights,left_out,notes"
        });
        let n = if with_left_out { 9 } else { 8 };
        for (i, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() {
                continue;
            }
            let err = |message: String| ManifestError::Csv {
                path: path.to_owned(),
                line: i + 1,
                message,
            };
            let mut cols: Vec<&str> = line.splitn(n, ',').collect();
            let left_out = if with_left_out && cols.len() == 9 {
                Some(cols.remove(7)).filter(|s| !s.trim().is_empty())
            } else {
                None
            };
            let [file, set, fps, frames, behaviour, segments, _flights, notes] = cols.as_slice()
            else {
                return Err(err(format!("expected {n} columns, found {}", cols.len())));
            };
            let fps: f64 = fps.parse().map_err(|_| err(format!("bad fps `{fps}`")))?;
            let frames: usize = frames
                .parse()
                .map_err(|_| err(format!("bad frame count `{frames}`")))?;
            let mut segs = Vec::new();
            for part in segments.split(';').filter(|p| !p.is_empty()) {
                let (range, label) = part
                    .split_once(':')
                    .ok_or_else(|| err(format!("bad segment `{part}`")))?;
                let (a, b) = range
                    .split_once('-')
                    .ok_or_else(|| err(format!("bad segment range `{range}`")))?;
                let start = a.parse().map_err(|_| err(format!("bad frame `{a}`")))?;
                let end = b.parse().map_err(|_| err(format!("bad frame `{b}`")))?;
                segs.push(Segment {
                    start,
                    end,
                    label: label.to_owned(),
                });
            }
            clips.push(ManifestClip {
                file: file.to_string(),
                set: set.to_string(),
                fps,
                frames,
                behaviour: behaviour.to_string(),
                segments: segs,
                notes: notes.to_string(),
                left_out: left_out.map(str::to_owned),
            });
        }
        Ok(DataManifest { clips })
    }

    /// RON text of the manifest (stable formatting).
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(3)
            .struct_names(false)
            .separate_tuple_members(false);
        ron::ser::to_string_pretty(self, config).unwrap_or_default()
    }
}

impl ManifestClip {
    /// The label of the first segment that contains `frame`.
    pub(crate) fn label_at(&self, frame: usize) -> Option<&str> {
        self.segments
            .iter()
            .find(|s| (s.start..=s.end).contains(&frame))
            .map(|s| s.label.as_str())
    }
}
