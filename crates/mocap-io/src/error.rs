//! Errors and warnings of the BVH reader and writer.

use std::fmt;
use std::path::PathBuf;

/// What is wrong at one line of a BVH file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SyntaxError {
    #[error("the file is empty")]
    Empty,
    #[error("expected `HIERARCHY`, found `{found}`")]
    MissingHierarchy { found: String },
    #[error("unknown keyword `{found}` (expected {expected})")]
    UnknownKeyword {
        found: String,
        expected: &'static str,
    },
    #[error("expected {expected}, found `{found}`")]
    Expected {
        expected: &'static str,
        found: String,
    },
    #[error("the file ends inside {inside}")]
    UnexpectedEnd { inside: &'static str },
    #[error("a second ROOT `{name}`: a BVH file holds one skeleton")]
    MultipleRoots { name: String },
    #[error("joint name `{name}` ends in ` {{`, which a BVH reader takes for the opening brace")]
    BadName { name: String },
    #[error("invalid skeleton: {message}")]
    InvalidSkeleton { message: String },
    #[error("{keyword} has no name")]
    MissingName { keyword: &'static str },
    #[error("joint `{joint}` has no OFFSET")]
    MissingOffset { joint: String },
    #[error("OFFSET needs 3 numbers, found {found}")]
    OffsetArity { found: usize },
    #[error("joint `{joint}` has more than one CHANNELS line")]
    RepeatedChannels { joint: String },
    #[error("CHANNELS declares {declared} channels but names {found}")]
    ChannelCount { declared: usize, found: usize },
    #[error("CHANNELS count `{found}` is not a number from 0 to 6")]
    BadChannelCount { found: String },
    #[error("unknown channel `{found}` (expected Xposition … Zrotation)")]
    UnknownChannel { found: String },
    #[error("channel {channel} is listed twice")]
    DuplicateChannel { channel: String },
    #[error("`{text}` is not a number")]
    NotANumber { text: String },
    #[error("`{text}` is not a finite number (NaN, infinity or out of range)")]
    NonFinite { text: String },
    #[error("no MOTION section")]
    MissingMotion,
    #[error("`{text}` is not a valid frame count (a whole number ≥ 0)")]
    BadFrameCount { text: String },
    #[error("{frames} frames cannot be right: {reason}")]
    AbsurdFrameCount { frames: u64, reason: String },
    #[error("frame time `{text}` must be a positive finite number of seconds")]
    BadFrameTime { text: String },
    #[error(
        "too few motion values: {frames} frames × {per_frame} channels need {expected}, the file has {found}"
    )]
    TooFewValues {
        frames: usize,
        per_frame: usize,
        expected: usize,
        found: usize,
    },
    #[error(
        "too many motion values: {frames} frames × {per_frame} channels need {expected}, the file has at least {found}"
    )]
    TooManyValues {
        frames: usize,
        per_frame: usize,
        expected: usize,
        found: usize,
    },
    #[error("more than {limit} joints")]
    TooManyJoints { limit: usize },
    #[error("hierarchy nested deeper than {limit} levels")]
    TooDeep { limit: usize },
    #[error("the input is {size} bytes, more than the limit of {limit}")]
    TooLarge { size: u64, limit: u64 },
}

impl SyntaxError {
    /// The variant's name (`"TooFewValues"`, …), stable for tests and tools.
    pub fn kind(&self) -> &'static str {
        match self {
            SyntaxError::Empty => "Empty",
            SyntaxError::MissingHierarchy { .. } => "MissingHierarchy",
            SyntaxError::UnknownKeyword { .. } => "UnknownKeyword",
            SyntaxError::Expected { .. } => "Expected",
            SyntaxError::UnexpectedEnd { .. } => "UnexpectedEnd",
            SyntaxError::MultipleRoots { .. } => "MultipleRoots",
            SyntaxError::MissingName { .. } => "MissingName",
            SyntaxError::BadName { .. } => "BadName",
            SyntaxError::InvalidSkeleton { .. } => "InvalidSkeleton",
            SyntaxError::MissingOffset { .. } => "MissingOffset",
            SyntaxError::OffsetArity { .. } => "OffsetArity",
            SyntaxError::RepeatedChannels { .. } => "RepeatedChannels",
            SyntaxError::ChannelCount { .. } => "ChannelCount",
            SyntaxError::BadChannelCount { .. } => "BadChannelCount",
            SyntaxError::UnknownChannel { .. } => "UnknownChannel",
            SyntaxError::DuplicateChannel { .. } => "DuplicateChannel",
            SyntaxError::NotANumber { .. } => "NotANumber",
            SyntaxError::NonFinite { .. } => "NonFinite",
            SyntaxError::MissingMotion => "MissingMotion",
            SyntaxError::BadFrameCount { .. } => "BadFrameCount",
            SyntaxError::AbsurdFrameCount { .. } => "AbsurdFrameCount",
            SyntaxError::BadFrameTime { .. } => "BadFrameTime",
            SyntaxError::TooFewValues { .. } => "TooFewValues",
            SyntaxError::TooManyValues { .. } => "TooManyValues",
            SyntaxError::TooManyJoints { .. } => "TooManyJoints",
            SyntaxError::TooDeep { .. } => "TooDeep",
            SyntaxError::TooLarge { .. } => "TooLarge",
        }
    }
}

/// An error of the BVH reader or writer. Its message names the file (when
/// there is one) and the 1-based line.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}line {line}: {error}", Location(path))]
    Syntax {
        path: Option<PathBuf>,
        line: usize,
        error: SyntaxError,
    },
}

impl BvhError {
    /// The line the error refers to, when it refers to one.
    pub fn line(&self) -> Option<usize> {
        match self {
            BvhError::Syntax { line, .. } => Some(*line),
            BvhError::Io { .. } => None,
        }
    }

    /// The syntax error, when this is one.
    pub fn syntax(&self) -> Option<&SyntaxError> {
        match self {
            BvhError::Syntax { error, .. } => Some(error),
            BvhError::Io { .. } => None,
        }
    }

    pub(crate) fn with_path(self, p: &std::path::Path) -> BvhError {
        match self {
            BvhError::Syntax { line, error, .. } => BvhError::Syntax {
                path: Some(p.to_path_buf()),
                line,
                error,
            },
            other => other,
        }
    }
}

struct Location<'a>(&'a Option<PathBuf>);

impl fmt::Display for Location<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(p) => write!(f, "{}: ", p.display()),
            None => Ok(()),
        }
    }
}

/// A non-fatal oddity found while reading: the clip is still returned.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// 1-based line.
    pub line: usize,
    pub kind: WarningKind,
}

/// The kinds of non-fatal oddity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WarningKind {
    #[error("joint name `{name}` is used more than once (first at line {first_line})")]
    DuplicateJointName { name: String, first_line: usize },
    #[error("text after the last frame is ignored: `{text}`")]
    TrailingText { text: String },
    #[error("the name is not valid UTF-8; invalid bytes were replaced with U+FFFD")]
    NonUtf8Name,
    #[error("text after `{statement}` on the same line is ignored: `{text}`")]
    TrailingOnLine {
        statement: &'static str,
        text: String,
    },
}

impl WarningKind {
    /// The variant's name, stable for tests and tools.
    pub fn kind(&self) -> &'static str {
        match self {
            WarningKind::DuplicateJointName { .. } => "DuplicateJointName",
            WarningKind::TrailingText { .. } => "TrailingText",
            WarningKind::NonUtf8Name => "NonUtf8Name",
            WarningKind::TrailingOnLine { .. } => "TrailingOnLine",
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.kind)
    }
}
