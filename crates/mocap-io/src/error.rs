//! Errors and warnings of the BVH reader and writer.

use std::fmt;
use std::path::PathBuf;

/// What is wrong at one line of a BVH file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SyntaxError {
    /// The input has no words at all.
    #[error("the file is empty")]
    Empty,
    /// The first word is not `HIERARCHY`.
    #[error("expected `HIERARCHY`, found `{found}`")]
    MissingHierarchy {
        /// The first word of the input.
        found: String,
    },
    /// A word that is not a keyword allowed at this place.
    #[error("unknown keyword `{found}` (expected {expected})")]
    UnknownKeyword {
        /// The word found.
        found: String,
        /// What is allowed here, in words.
        expected: &'static str,
    },
    /// A statement other than the one required here.
    #[error("expected {expected}, found `{found}`")]
    Expected {
        /// What is allowed here, in words.
        expected: &'static str,
        /// What the file has instead.
        found: String,
    },
    /// The input ends inside the hierarchy or the MOTION header.
    #[error("the file ends inside {inside}")]
    UnexpectedEnd {
        /// The part left unfinished, in words.
        inside: &'static str,
    },
    /// A second `ROOT` after the first root's block.
    #[error("a second ROOT `{name}`: a BVH file holds one skeleton")]
    MultipleRoots {
        /// The second root's name.
        name: String,
    },
    /// A joint name that a BVH reader takes for an opening brace (`{`, or
    /// ending in ` {`).
    #[error("joint name `{name}` ends in ` {{`, which a BVH reader takes for the opening brace")]
    BadName {
        /// The name as read.
        name: String,
    },
    /// The hierarchy parsed but [`Skeleton::new`](crate::Skeleton::new)
    /// rejected it.
    #[error("invalid skeleton: {message}")]
    InvalidSkeleton {
        /// The [`SkeletonError`](crate::skeleton::SkeletonError) message.
        message: String,
    },
    /// A `ROOT` or `JOINT` line without a name.
    #[error("{keyword} has no name")]
    MissingName {
        /// `"ROOT"` or `"JOINT"`.
        keyword: &'static str,
    },
    /// A joint or End Site block that closes without an `OFFSET`.
    #[error("joint `{joint}` has no OFFSET")]
    MissingOffset {
        /// The joint's name, or `End Site of <joint>`.
        joint: String,
    },
    /// An `OFFSET` line without exactly three values.
    #[error("OFFSET needs 3 numbers, found {found}")]
    OffsetArity {
        /// How many values the line has.
        found: usize,
    },
    /// A second `CHANNELS` line in one joint.
    #[error("joint `{joint}` has more than one CHANNELS line")]
    RepeatedChannels {
        /// The joint's name.
        joint: String,
    },
    /// A `CHANNELS` line whose count does not match the names after it.
    #[error("CHANNELS declares {declared} channels but names {found}")]
    ChannelCount {
        /// The count the line declares.
        declared: usize,
        /// How many channel names follow it.
        found: usize,
    },
    /// A `CHANNELS` count that is not a whole number from 0 to 6.
    #[error("CHANNELS count `{found}` is not a number from 0 to 6")]
    BadChannelCount {
        /// The count as written.
        found: String,
    },
    /// A channel name other than the six BVH channels.
    #[error("unknown channel `{found}` (expected Xposition … Zrotation)")]
    UnknownChannel {
        /// The name as written.
        found: String,
    },
    /// One joint's `CHANNELS` line names a channel twice.
    #[error("channel {channel} is listed twice")]
    DuplicateChannel {
        /// The channel's BVH name (`Xrotation`, …).
        channel: String,
    },
    /// An offset or motion value that does not parse as a number.
    #[error("`{text}` is not a number")]
    NotANumber {
        /// The value as written.
        text: String,
    },
    /// An offset or motion value that parses to NaN or ±infinity.
    #[error("`{text}` is not a finite number (NaN, infinity or out of range)")]
    NonFinite {
        /// The value as written.
        text: String,
    },
    /// The input ends after the hierarchy.
    #[error("no MOTION section")]
    MissingMotion,
    /// A `Frames:` value that is not a whole number.
    #[error("`{text}` is not a valid frame count (a whole number ≥ 0)")]
    BadFrameCount {
        /// The value as written.
        text: String,
    },
    /// A frame count over the reader's limit or far more than the input's
    /// size can hold.
    #[error("{frames} frames cannot be right: {reason}")]
    AbsurdFrameCount {
        /// The declared count (`u64::MAX` when it overflows 64 bits).
        frames: u64,
        /// Which bound it breaks, in words.
        reason: String,
    },
    /// A `Frame Time:` value that is not a positive finite number.
    #[error("frame time `{text}` must be a positive finite number of seconds")]
    BadFrameTime {
        /// The value as written.
        text: String,
    },
    /// The input ends before `frames × per_frame` motion values.
    #[error(
        "too few motion values: {frames} frames × {per_frame} channels need {expected}, the file has {found}"
    )]
    TooFewValues {
        /// The declared frame count.
        frames: usize,
        /// Channels per frame.
        per_frame: usize,
        /// `frames × per_frame`.
        expected: usize,
        /// How many values the file has.
        found: usize,
    },
    /// A number after the last frame's values.
    #[error(
        "too many motion values: {frames} frames × {per_frame} channels need {expected}, the file has at least {found}"
    )]
    TooManyValues {
        /// The declared frame count.
        frames: usize,
        /// Channels per frame.
        per_frame: usize,
        /// `frames × per_frame`.
        expected: usize,
        /// A lower bound: the reader stops at the first extra value.
        found: usize,
    },
    /// More joints than the reader's limit (1024 by default).
    #[error("more than {limit} joints")]
    TooManyJoints {
        /// The limit.
        limit: usize,
    },
    /// Joints nested deeper than the reader's limit (256 by default).
    #[error("hierarchy nested deeper than {limit} levels")]
    TooDeep {
        /// The limit.
        limit: usize,
    },
    /// An input larger than the reader's limit (2 GiB by default).
    #[error("the input is {size} bytes, more than the limit of {limit}")]
    TooLarge {
        /// The input's size in bytes.
        size: u64,
        /// The limit in bytes.
        limit: u64,
    },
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
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The input is not a BVH file the reader accepts.
    #[error("{}line {line}: {error}", Location(path))]
    Syntax {
        /// The file, `None` when reading text or bytes.
        path: Option<PathBuf>,
        /// 1-based line of the error.
        line: usize,
        /// What is wrong.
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
    /// What was found.
    pub kind: WarningKind,
}

/// The kinds of non-fatal oddity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WarningKind {
    /// A `JOINT` reuses an earlier joint's name (both are kept).
    #[error("joint name `{name}` is used more than once (first at line {first_line})")]
    DuplicateJointName {
        /// The repeated name.
        name: String,
        /// 1-based line of the first joint with it.
        first_line: usize,
    },
    /// A word that is not a number after the last frame's values.
    #[error("text after the last frame is ignored: `{text}`")]
    TrailingText {
        /// The first such word.
        text: String,
    },
    /// A joint name with invalid UTF-8, kept with U+FFFD in place of the bad
    /// bytes.
    #[error("the name is not valid UTF-8; invalid bytes were replaced with U+FFFD")]
    NonUtf8Name,
    /// Text after a statement on its line (after `End Site`).
    #[error("text after `{statement}` on the same line is ignored: `{text}`")]
    TrailingOnLine {
        /// The statement (`"End Site"`).
        statement: &'static str,
        /// The ignored text.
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
