//! The footprint file format, used by every command.
//!
//! JSON, or RON with the same fields:
//!
//! ```json
//! {"footprints": [{"foot": "left", "position": [0.0, 0.0, 0.0], "heading_deg": 0.0}]}
//! ```
//!
//! Metres, Y up. `position` is the point on the ground directly under the
//! ankle while the foot is planted; its `y` is the ground height there.
//! `heading_deg` is the yaw of the foot (ankle → toe), forward =
//! `(sin h, 0, cos h)`. Optional per footprint: `behaviour` (a hint that
//! overrides recognition) and `time` (seconds). Unknown fields are an error.

use glam::DVec3;
use mocap_io::Side;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// The foot that stands here.
    pub foot: Side,
    /// The ground point under the ankle, metres, Y up (`y` is the ground
    /// height).
    pub position: [f64; 3],
    /// Yaw of the foot (ankle → toe), degrees; forward = `(sin h, 0, cos h)`.
    pub heading_deg: f64,
    /// A behaviour name that overrides recognition (a step label such as
    /// `walk` or `jump-two-feet`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub behaviour: Option<String>,
    /// Touch-down time, seconds (≥ 0, non-decreasing along the file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
}

impl Footprint {
    /// The position as a vector.
    pub fn position(&self) -> DVec3 {
        DVec3::from_array(self.position)
    }

    /// The unit forward direction `(sin h, 0, cos h)`.
    pub fn forward(&self) -> DVec3 {
        mocap_io::geometry::heading_dir(self.heading_deg)
    }
}

/// A list of footprints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootprintFile {
    /// The footprints, in walking order.
    pub footprints: Vec<Footprint>,
}

/// Coordinates beyond this (metres) are rejected as absurd.
pub const MAX_COORDINATE_M: f64 = 10_000.0;

/// Limits that protect the machine from hostile or broken footprint files.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest file accepted, in bytes.
    pub max_bytes: u64,
    /// Most footprints in one file.
    pub max_footprints: usize,
}

impl Default for Limits {
    /// 64 MiB and 100,000 footprints (a 46-footprint path is 5 kB).
    fn default() -> Self {
        Limits {
            max_bytes: 64 << 20,
            max_footprints: 100_000,
        }
    }
}

/// Why a footprint file is not usable.
#[derive(Debug, thiserror::Error)]
pub enum FootprintError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not a footprint file, or is larger than the limits.
    #[error("{path}: {message}")]
    Parse {
        /// The file (or the name given for the text).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// One footprint has an unusable value.
    #[error("{path}: footprint {index}: {message}")]
    Invalid {
        /// The file (or the name given for the text).
        path: String,
        /// Index of the footprint in the file.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// The file name ends neither in `.json` nor in `.ron`.
    #[error("{path}: the file extension must be .json or .ron")]
    Extension {
        /// The file.
        path: String,
    },
}

/// The encoding of a footprint file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// JSON (`.json`).
    Json,
    /// RON (`.ron`).
    Ron,
}

impl Encoding {
    /// From a path's extension (`.json` or `.ron`, any case); `None` for
    /// any other.
    pub(crate) fn of(path: &Path) -> Option<Encoding> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "json" => Some(Encoding::Json),
            "ron" => Some(Encoding::Ron),
            _ => None,
        }
    }
}

impl FootprintFile {
    /// Parses and validates text (at most 64 MiB); errors name `path`.
    pub fn parse(
        text: &str,
        encoding: Encoding,
        path: &str,
    ) -> Result<FootprintFile, FootprintError> {
        FootprintFile::parse_with(text, encoding, path, &Limits::default())
    }

    /// Parses text with explicit limits; errors name `path`.
    pub fn parse_with(
        text: &str,
        encoding: Encoding,
        path: &str,
        limits: &Limits,
    ) -> Result<FootprintFile, FootprintError> {
        if text.len() as u64 > limits.max_bytes {
            return Err(too_large(path, text.len() as u64, limits));
        }
        let parsed: FootprintFile = match encoding {
            Encoding::Json => serde_json::from_str(text).map_err(|e| FootprintError::Parse {
                path: path.to_owned(),
                message: e.to_string(),
            })?,
            Encoding::Ron => ron::from_str(text).map_err(|e| FootprintError::Parse {
                path: path.to_owned(),
                message: e.to_string(),
            })?,
        };
        parsed.validate_with(path, limits)?;
        Ok(parsed)
    }

    /// Reads and validates a `.json` or `.ron` file (at most 64 MiB).
    pub fn read(path: &Path) -> Result<FootprintFile, FootprintError> {
        FootprintFile::read_with(path, &Limits::default())
    }

    /// Reads and validates a `.json` or `.ron` file with explicit limits.
    pub fn read_with(path: &Path, limits: &Limits) -> Result<FootprintFile, FootprintError> {
        let shown = path.display().to_string();
        let encoding = Encoding::of(path).ok_or_else(|| FootprintError::Extension {
            path: shown.clone(),
        })?;
        let io = |source| FootprintError::Io {
            path: shown.clone(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > limits.max_bytes {
            return Err(too_large(&shown, size, limits));
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        FootprintFile::parse_with(&text, encoding, &shown, limits)
    }

    /// Checks every value: finite, within ±[`MAX_COORDINATE_M`], times
    /// finite, ≥ 0 and non-decreasing, at most [`Limits::default`]'s footprints.
    pub fn validate(&self, path: &str) -> Result<(), FootprintError> {
        self.validate_with(path, &Limits::default())
    }

    /// [`FootprintFile::validate`] with explicit limits.
    pub fn validate_with(&self, path: &str, limits: &Limits) -> Result<(), FootprintError> {
        if self.footprints.len() > limits.max_footprints {
            return Err(FootprintError::Parse {
                path: path.to_owned(),
                message: format!(
                    "{} footprints, more than the limit of {}",
                    self.footprints.len(),
                    limits.max_footprints
                ),
            });
        }
        let invalid = |index: usize, message: String| FootprintError::Invalid {
            path: path.to_owned(),
            index,
            message,
        };
        let mut last_time = f64::NEG_INFINITY;
        for (i, f) in self.footprints.iter().enumerate() {
            for (axis, v) in ["x", "y", "z"].iter().zip(f.position) {
                if !v.is_finite() {
                    return Err(invalid(
                        i,
                        format!("position {axis} is not a finite number"),
                    ));
                }
                if v.abs() > MAX_COORDINATE_M {
                    return Err(invalid(
                        i,
                        format!("position {axis} = {v} m is outside ±{MAX_COORDINATE_M} m"),
                    ));
                }
            }
            if !f.heading_deg.is_finite() {
                return Err(invalid(i, "heading_deg is not a finite number".into()));
            }
            if let Some(t) = f.time {
                if !t.is_finite() || t < 0.0 {
                    return Err(invalid(i, format!("time {t} must be a finite number ≥ 0")));
                }
                if t < last_time {
                    return Err(invalid(
                        i,
                        format!(
                            "time {t} s is earlier than the previous footprint's {last_time} s"
                        ),
                    ));
                }
                last_time = t;
            }
        }
        Ok(())
    }

    /// Text in `encoding`.
    pub fn to_text(&self, encoding: Encoding) -> String {
        match encoding {
            Encoding::Json => serde_json::to_string_pretty(self).unwrap_or_default(),
            Encoding::Ron => {
                ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::new().depth_limit(2))
                    .unwrap_or_default()
            }
        }
    }

    /// Writes atomically, in the encoding the extension names.
    pub fn write(&self, path: &Path) -> Result<(), FootprintError> {
        let shown = path.display().to_string();
        let encoding = Encoding::of(path).ok_or_else(|| FootprintError::Extension {
            path: shown.clone(),
        })?;
        let mut text = self.to_text(encoding);
        text.push('\n');
        mocap_io::atomic::write_atomic(path, text.as_bytes()).map_err(|source| FootprintError::Io {
            path: shown,
            source,
        })
    }
}

fn too_large(path: &str, size: u64, limits: &Limits) -> FootprintError {
    FootprintError::Parse {
        path: path.to_owned(),
        message: format!(
            "the file is {size} bytes, more than the limit of {} bytes",
            limits.max_bytes
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_fields_and_bad_values_are_errors() {
        let ok = r#"{"footprints": [{"foot": "left", "position": [0, 0, 0], "heading_deg": 90, "time": 0.5}]}"#;
        let f = FootprintFile::parse(ok, Encoding::Json, "a.json").unwrap();
        assert_eq!(f.footprints[0].foot, Side::Left);
        assert!((f.footprints[0].forward() - DVec3::X).length() < 1e-12);
        let unknown = r#"{"footprints": [{"foot": "left", "position": [0, 0, 0], "heading_deg": 0, "colour": 1}]}"#;
        let e = FootprintFile::parse(unknown, Encoding::Json, "a.json").unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
        let far = r#"{"footprints": [{"foot": "right", "position": [0, 0, 0], "heading_deg": 0}, {"foot": "left", "position": [20000, 0, 0], "heading_deg": 0}]}"#;
        let e = FootprintFile::parse(far, Encoding::Json, "a.json").unwrap_err();
        assert!(e.to_string().contains("footprint 1"), "{e}");
        let ron = "(footprints: [(foot: right, position: (1.0, 0.0, 2.0), heading_deg: 10.0, behaviour: Some(\"walk\"))])";
        let f = FootprintFile::parse(ron, Encoding::Ron, "a.ron").unwrap();
        assert_eq!(f.footprints[0].behaviour.as_deref(), Some("walk"));
        let back = FootprintFile::parse(&f.to_text(Encoding::Ron), Encoding::Ron, "b.ron").unwrap();
        assert_eq!(back, f);
        let back =
            FootprintFile::parse(&f.to_text(Encoding::Json), Encoding::Json, "b.json").unwrap();
        assert_eq!(back, f);
    }

    #[test]
    fn footprint_count_and_size_limits_are_clear_errors() {
        let one = r#"{"foot": "left", "position": [0, 0, 0], "heading_deg": 0}"#;
        let text = format!("{{\"footprints\": [{one}, {one}, {one}]}}");
        let limits = Limits {
            max_footprints: 2,
            ..Limits::default()
        };
        let e = FootprintFile::parse_with(&text, Encoding::Json, "a.json", &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.json: 3 footprints, more than the limit of 2"
        );
        let limits = Limits {
            max_bytes: 10,
            ..Limits::default()
        };
        let e = FootprintFile::parse_with(&text, Encoding::Json, "a.json", &limits).unwrap_err();
        assert!(
            e.to_string().contains("more than the limit of 10 bytes"),
            "{e}"
        );
        assert!(FootprintFile::parse(&text, Encoding::Json, "a.json").is_ok());
    }
}
