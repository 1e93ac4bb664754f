//! The BVH reader: our own, panic-free, with line-numbered errors.
//!
//! Accepted beyond the strict format: keywords in any case; CRLF, lone CR and
//! tab separators; a UTF-8 byte-order mark; `Frame Time:0.03` (no space) and
//! `Frames:10`; motion values wrapped across lines in any way (only the total
//! count matters); any subset and order of the six channels per joint; a root
//! with zero channels; a leaf JOINT without an End Site; End Sites under any
//! joint; `{` at the end of a ROOT / JOINT / End Site line. Joint names keep
//! every character up to the end of their line (surrounding whitespace
//! trimmed). Duplicate joint names, text after the last frame and non-UTF-8
//! names are warnings, not errors.
//!
//! Memory: the reader allocates at most the values the input can hold
//! (every value needs at least two bytes of input), plus the clip's poses,
//! whose size is bounded by the reader's limits (at most 1024 joints, 256
//! levels of nesting, 10 000 000 frames and 2 GiB of input).

use crate::bvh::Loaded;
use crate::clip::Clip;
use crate::error::{BvhError, SyntaxError, Warning, WarningKind};
use crate::skeleton::{Channel, EndSite, Joint, Skeleton, SkeletonError};
use glam::DVec3;
use std::path::Path;

/// Limits that protect the machine from hostile or broken input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest input accepted, in bytes.
    pub max_bytes: u64,
    /// Most joints in one skeleton.
    pub max_joints: usize,
    /// Most frames in one clip.
    pub max_frames: u64,
    /// Deepest nesting of the hierarchy.
    pub max_depth: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: 2 << 30,
            max_joints: 1024,
            max_frames: 10_000_000,
            max_depth: 256,
        }
    }
}

/// Reads a BVH file from disk.
pub fn read_file(path: impl AsRef<Path>) -> Result<Loaded, BvhError> {
    read_file_with(path, &Limits::default())
}

/// Reads a BVH file from disk with explicit limits.
pub fn read_file_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Loaded, BvhError> {
    let path = path.as_ref();
    let io = |source| BvhError::Io {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > limits.max_bytes {
        return Err(BvhError::Syntax {
            path: Some(path.to_path_buf()),
            line: 1,
            error: SyntaxError::TooLarge {
                size,
                limit: limits.max_bytes,
            },
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    read_bytes_with(&bytes, limits).map_err(|e| e.with_path(path))
}

/// Reads BVH text.
pub fn read_str(text: &str) -> Result<Loaded, BvhError> {
    read_bytes_with(text.as_bytes(), &Limits::default())
}

/// Reads BVH bytes.
pub fn read_bytes(bytes: &[u8]) -> Result<Loaded, BvhError> {
    read_bytes_with(bytes, &Limits::default())
}

/// Reads BVH bytes with explicit limits.
pub fn read_bytes_with(bytes: &[u8], limits: &Limits) -> Result<Loaded, BvhError> {
    if bytes.len() as u64 > limits.max_bytes {
        return Err(err(
            1,
            SyntaxError::TooLarge {
                size: bytes.len() as u64,
                limit: limits.max_bytes,
            },
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut p = Parser {
        cur: Cursor {
            bytes,
            pos: 0,
            line: 1,
            last_line: 1,
        },
        limits,
        warnings: Vec::new(),
        pending_brace: false,
    };
    p.parse()
}

fn err(line: usize, error: SyntaxError) -> BvhError {
    BvhError::Syntax {
        path: None,
        line,
        error,
    }
}

struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    /// Line of the last word or line content returned (for errors at the end
    /// of the input, which name the last line that has content).
    last_line: usize,
}

#[inline]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | b'\x0b' | b'\x0c')
}

impl<'a> Cursor<'a> {
    /// Skips whitespace, counting line breaks (LF, CRLF and lone CR).
    #[inline]
    fn skip_space(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b'\n' => self.line += 1,
                b'\r' => {
                    if self.bytes.get(self.pos + 1) != Some(&b'\n') {
                        self.line += 1;
                    }
                }
                b' ' | b'\t' | b'\x0b' | b'\x0c' => {}
                _ => return,
            }
            self.pos += 1;
        }
    }

    /// The next whitespace-separated word and its line.
    #[inline]
    fn word(&mut self) -> Option<(&'a [u8], usize)> {
        self.skip_space();
        let start = self.pos;
        while let Some(&b) = self.bytes.get(self.pos) {
            if is_space(b) {
                break;
            }
            self.pos += 1;
        }
        if start == self.pos {
            None
        } else {
            self.last_line = self.line;
            Some((&self.bytes[start..self.pos], self.line))
        }
    }

    /// The rest of the current line, trimmed; the cursor stops at the line break.
    fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos;
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'\n' || b == b'\r' {
                break;
            }
            self.pos += 1;
        }
        let content = trim(&self.bytes[start..self.pos]);
        if !content.is_empty() {
            self.last_line = self.line;
        }
        content
    }

    fn at_end(&mut self) -> bool {
        self.skip_space();
        self.pos >= self.bytes.len()
    }
}

fn trim(mut s: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = s {
        if is_space(*first) {
            s = rest;
        } else {
            break;
        }
    }
    while let [rest @ .., last] = s {
        if is_space(*last) {
            s = rest;
        } else {
            break;
        }
    }
    s
}

fn text(word: &[u8]) -> String {
    const MAX: usize = 60;
    let s = String::from_utf8_lossy(word);
    if s.chars().count() > MAX {
        let cut: String = s.chars().take(MAX).collect();
        format!("{cut}…")
    } else {
        s.into_owned()
    }
}

fn keyword(word: &[u8], kw: &str) -> bool {
    word.eq_ignore_ascii_case(kw.as_bytes())
}

/// Powers of ten that are exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Fast path for plain decimals (`-12.345`): with a mantissa below 2^53 and
/// at most 22 decimals, `mantissa / 10^decimals` is one correctly rounded
/// IEEE division of two exact numbers, so it equals the correctly rounded
/// value std's parser gives (Clinger's fast path). Anything else: `None`.
#[inline]
fn fast_decimal(word: &[u8]) -> Option<f64> {
    let (negative, digits) = match word.first()? {
        b'-' => (true, &word[1..]),
        b'+' => (false, &word[1..]),
        _ => (false, word),
    };
    let mut mantissa: u64 = 0;
    let mut decimals = 0usize;
    let mut seen_dot = false;
    let mut any_digit = false;
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                if mantissa >= (1 << 53) / 10 {
                    return None;
                }
                mantissa = mantissa * 10 + u64::from(b - b'0');
                any_digit = true;
                if seen_dot {
                    decimals += 1;
                }
            }
            b'.' if !seen_dot => seen_dot = true,
            _ => return None,
        }
    }
    if !any_digit || decimals >= POW10.len() {
        return None;
    }
    let v = mantissa as f64 / POW10[decimals];
    Some(if negative { -v } else { v })
}

/// Parses one number; errors name the offending text.
#[inline]
fn number(word: &[u8]) -> Result<f64, SyntaxError> {
    if let Some(v) = fast_decimal(word) {
        return Ok(v);
    }
    let s = std::str::from_utf8(word).map_err(|_| SyntaxError::NotANumber { text: text(word) })?;
    // Rust accepts "inf", "NaN" and "infinity"; they are reported as
    // non-finite, like numbers that overflow.
    let v: f64 = s
        .parse()
        .map_err(|_| SyntaxError::NotANumber { text: text(word) })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SyntaxError::NonFinite { text: text(word) })
    }
}

enum Open {
    Joint {
        index: usize,
        line: usize,
        offset_seen: bool,
        channels_seen: bool,
    },
    EndSite {
        parent: usize,
        line: usize,
        offset: Option<DVec3>,
    },
}

struct Parser<'a, 'l> {
    cur: Cursor<'a>,
    limits: &'l Limits,
    warnings: Vec<Warning>,
    /// A `{` found at the end of a name line, not yet consumed.
    pending_brace: bool,
}

const BODY_KEYWORDS: &str = "OFFSET, CHANNELS, JOINT, End Site or `}`";

impl Parser<'_, '_> {
    fn parse(&mut self) -> Result<Loaded, BvhError> {
        let (first, line) = self.cur.word().ok_or_else(|| err(1, SyntaxError::Empty))?;
        if !keyword(first, "HIERARCHY") {
            return Err(err(
                line,
                SyntaxError::MissingHierarchy { found: text(first) },
            ));
        }
        let (root_kw, line) = self.cur.word().ok_or_else(|| {
            err(
                self.cur.last_line,
                SyntaxError::UnexpectedEnd {
                    inside: "the hierarchy (no ROOT)",
                },
            )
        })?;
        if !keyword(root_kw, "ROOT") {
            return Err(err(
                line,
                SyntaxError::Expected {
                    expected: "`ROOT`",
                    found: text(root_kw),
                },
            ));
        }
        let (joints, end_sites, joint_lines) = self.hierarchy(line)?;
        // After the root's closing brace: MOTION.
        let (kw, line) = self
            .cur
            .word()
            .ok_or_else(|| err(self.cur.last_line, SyntaxError::MissingMotion))?;
        if keyword(kw, "ROOT") {
            let name = self.cur.rest_of_line();
            return Err(err(line, SyntaxError::MultipleRoots { name: text(name) }));
        }
        if !keyword(kw, "MOTION") {
            return Err(err(
                line,
                SyntaxError::UnknownKeyword {
                    found: text(kw),
                    expected: "MOTION after the hierarchy",
                },
            ));
        }
        let skeleton = Skeleton::new(joints, end_sites).map_err(|e| {
            // The parser checks names, channels and numbers itself; this maps
            // whatever else the skeleton rejects to the joint's line.
            let name = match &e {
                SkeletonError::DuplicateChannel { name, .. }
                | SkeletonError::NonFiniteOffset { name }
                | SkeletonError::NotDepthFirst { name, .. }
                | SkeletonError::SecondRoot { name, .. }
                | SkeletonError::BadParent { name, .. }
                | SkeletonError::BadName(name)
                | SkeletonError::RootHasParent(name) => Some(name.clone()),
                _ => None,
            };
            let line = name
                .and_then(|n| joint_lines.iter().find(|(j, _)| *j == n).map(|&(_, l)| l))
                .unwrap_or(line);
            err(
                line,
                SyntaxError::InvalidSkeleton {
                    message: e.to_string(),
                },
            )
        })?;
        self.motion(skeleton)
    }

    fn name(&mut self, keyword: &'static str, line: usize) -> Result<String, BvhError> {
        let mut raw = self.cur.rest_of_line();
        if let [rest @ .., b'{'] = raw
            && (rest.is_empty() || rest.last().is_some_and(|&b| is_space(b)))
        {
            raw = trim(rest);
            self.pending_brace = true;
        }
        if raw.is_empty() {
            return Err(err(line, SyntaxError::MissingName { keyword }));
        }
        if raw == b"{"
            || (raw.ends_with(b"{") && raw[..raw.len() - 1].ends_with(b" "))
            || raw.ends_with(b"\t{")
        {
            return Err(err(line, SyntaxError::BadName { name: text(raw) }));
        }
        let name = match std::str::from_utf8(raw) {
            Ok(s) => s.to_owned(),
            Err(_) => {
                self.warnings.push(Warning {
                    line,
                    kind: WarningKind::NonUtf8Name,
                });
                String::from_utf8_lossy(raw).into_owned()
            }
        };
        if !crate::skeleton::is_writable_name(&name) {
            return Err(err(line, SyntaxError::BadName { name }));
        }
        Ok(name)
    }

    fn open_brace(&mut self, inside: &'static str) -> Result<(), BvhError> {
        if std::mem::take(&mut self.pending_brace) {
            return Ok(());
        }
        match self.cur.word() {
            Some((b"{", _)) => Ok(()),
            Some((w, line)) => Err(err(
                line,
                SyntaxError::Expected {
                    expected: "`{`",
                    found: text(w),
                },
            )),
            None => Err(err(
                self.cur.last_line,
                SyntaxError::UnexpectedEnd { inside },
            )),
        }
    }

    fn offset(&mut self, line: usize) -> Result<DVec3, BvhError> {
        let rest = self.cur.rest_of_line();
        let words: Vec<&[u8]> = rest
            .split(|&b| is_space(b))
            .filter(|w| !w.is_empty())
            .collect();
        if words.len() != 3 {
            return Err(err(line, SyntaxError::OffsetArity { found: words.len() }));
        }
        let mut v = [0.0; 3];
        for (slot, w) in v.iter_mut().zip(&words) {
            *slot = number(w).map_err(|e| err(line, e))?;
        }
        Ok(DVec3::from_array(v))
    }

    fn channels(&mut self, line: usize) -> Result<Vec<Channel>, BvhError> {
        let rest = self.cur.rest_of_line();
        let mut words = rest.split(|&b| is_space(b)).filter(|w| !w.is_empty());
        let count_word = words.next().unwrap_or(b"");
        let declared = std::str::from_utf8(count_word)
            .ok()
            .and_then(|s| s.parse::<usize>().ok())
            .filter(|&n| n <= 6)
            .ok_or_else(|| {
                err(
                    line,
                    SyntaxError::BadChannelCount {
                        found: text(count_word),
                    },
                )
            })?;
        let names: Vec<&[u8]> = words.collect();
        if names.len() != declared {
            return Err(err(
                line,
                SyntaxError::ChannelCount {
                    declared,
                    found: names.len(),
                },
            ));
        }
        let mut channels = Vec::with_capacity(declared);
        for w in names {
            let c = std::str::from_utf8(w)
                .ok()
                .and_then(Channel::parse)
                .ok_or_else(|| err(line, SyntaxError::UnknownChannel { found: text(w) }))?;
            if channels.contains(&c) {
                return Err(err(
                    line,
                    SyntaxError::DuplicateChannel {
                        channel: c.name().to_owned(),
                    },
                ));
            }
            channels.push(c);
        }
        Ok(channels)
    }

    #[allow(clippy::type_complexity)]
    fn hierarchy(
        &mut self,
        root_line: usize,
    ) -> Result<(Vec<Joint>, Vec<EndSite>, Vec<(String, usize)>), BvhError> {
        let mut joints: Vec<Joint> = Vec::new();
        let mut end_sites = Vec::new();
        let mut joint_lines: Vec<(String, usize)> = Vec::new();
        let root_name = self.name("ROOT", root_line)?;
        self.open_brace("the ROOT block")?;
        joints.push(Joint {
            name: root_name.clone(),
            parent: None,
            offset: DVec3::ZERO,
            channels: Vec::new(),
        });
        joint_lines.push((root_name, root_line));
        let mut stack = vec![Open::Joint {
            index: 0,
            line: root_line,
            offset_seen: false,
            channels_seen: false,
        }];
        while let Some(top) = stack.last_mut() {
            let (word, line) = self.cur.word().ok_or_else(|| {
                err(
                    self.cur.last_line,
                    SyntaxError::UnexpectedEnd {
                        inside: "the hierarchy (a block is not closed)",
                    },
                )
            })?;
            match top {
                Open::Joint {
                    index,
                    line: joint_line,
                    offset_seen,
                    channels_seen,
                } => {
                    let index = *index;
                    if keyword(word, "OFFSET") {
                        if *offset_seen {
                            return Err(err(
                                line,
                                SyntaxError::Expected {
                                    expected: "one OFFSET per joint",
                                    found: "a second OFFSET".into(),
                                },
                            ));
                        }
                        *offset_seen = true;
                        joints[index].offset = self.offset(line)?;
                    } else if keyword(word, "CHANNELS") {
                        if *channels_seen {
                            return Err(err(
                                line,
                                SyntaxError::RepeatedChannels {
                                    joint: joints[index].name.clone(),
                                },
                            ));
                        }
                        *channels_seen = true;
                        joints[index].channels = self.channels(line)?;
                    } else if keyword(word, "JOINT") {
                        if joints.len() >= self.limits.max_joints {
                            return Err(err(
                                line,
                                SyntaxError::TooManyJoints {
                                    limit: self.limits.max_joints,
                                },
                            ));
                        }
                        if stack.len() >= self.limits.max_depth {
                            return Err(err(
                                line,
                                SyntaxError::TooDeep {
                                    limit: self.limits.max_depth,
                                },
                            ));
                        }
                        let name = self.name("JOINT", line)?;
                        self.open_brace("a JOINT block")?;
                        if let Some((_, first_line)) = joint_lines.iter().find(|(n, _)| *n == name)
                        {
                            self.warnings.push(Warning {
                                line,
                                kind: WarningKind::DuplicateJointName {
                                    name: name.clone(),
                                    first_line: *first_line,
                                },
                            });
                        }
                        joint_lines.push((name.clone(), line));
                        joints.push(Joint {
                            name,
                            parent: Some(index),
                            offset: DVec3::ZERO,
                            channels: Vec::new(),
                        });
                        stack.push(Open::Joint {
                            index: joints.len() - 1,
                            line,
                            offset_seen: false,
                            channels_seen: false,
                        });
                    } else if keyword(word, "End") {
                        let rest = self.cur.rest_of_line();
                        let site = rest.get(..4).is_some_and(|s| keyword(s, "Site"));
                        if !site {
                            return Err(err(
                                line,
                                SyntaxError::Expected {
                                    expected: "`End Site`",
                                    found: format!("End {}", text(rest)),
                                },
                            ));
                        }
                        let after = trim(rest.get(4..).unwrap_or(b""));
                        if after == b"{" {
                            self.pending_brace = true;
                        } else if !after.is_empty() {
                            self.warnings.push(Warning {
                                line,
                                kind: WarningKind::TrailingOnLine {
                                    statement: "End Site",
                                    text: text(after),
                                },
                            });
                        }
                        self.open_brace("an End Site block")?;
                        stack.push(Open::EndSite {
                            parent: index,
                            line,
                            offset: None,
                        });
                    } else if word == b"}" {
                        if !*offset_seen {
                            return Err(err(
                                *joint_line,
                                SyntaxError::MissingOffset {
                                    joint: joints[index].name.clone(),
                                },
                            ));
                        }
                        stack.pop();
                    } else if keyword(word, "MOTION") {
                        return Err(err(
                            line,
                            SyntaxError::Expected {
                                expected: "`}` (a block is still open)",
                                found: text(word),
                            },
                        ));
                    } else {
                        return Err(err(
                            line,
                            SyntaxError::UnknownKeyword {
                                found: text(word),
                                expected: BODY_KEYWORDS,
                            },
                        ));
                    }
                }
                Open::EndSite {
                    parent,
                    line: site_line,
                    offset,
                } => {
                    if keyword(word, "OFFSET") {
                        if offset.is_some() {
                            return Err(err(
                                line,
                                SyntaxError::Expected {
                                    expected: "one OFFSET per End Site",
                                    found: "a second OFFSET".into(),
                                },
                            ));
                        }
                        *offset = Some(self.offset(line)?);
                    } else if word == b"}" {
                        let Some(o) = *offset else {
                            return Err(err(
                                *site_line,
                                SyntaxError::MissingOffset {
                                    joint: format!("End Site of {}", joints[*parent].name),
                                },
                            ));
                        };
                        end_sites.push(EndSite {
                            parent: *parent,
                            offset: o,
                        });
                        stack.pop();
                    } else {
                        return Err(err(
                            line,
                            SyntaxError::UnknownKeyword {
                                found: text(word),
                                expected: "OFFSET or `}` inside an End Site",
                            },
                        ));
                    }
                }
            }
        }
        Ok((joints, end_sites, joint_lines))
    }

    /// One `Label: value` header line of the MOTION section.
    fn header(
        &mut self,
        label: &'static str,
        display: &'static str,
    ) -> Result<(String, usize), BvhError> {
        let at_end = self.cur.at_end();
        let line = if at_end {
            self.cur.last_line
        } else {
            self.cur.line
        };
        if at_end {
            return Err(err(
                line,
                SyntaxError::UnexpectedEnd {
                    inside: "the MOTION header",
                },
            ));
        }
        let raw = self.cur.rest_of_line();
        let (name, value) = match raw.iter().position(|&b| b == b':') {
            Some(i) => (&raw[..i], trim(&raw[i + 1..])),
            None => (raw, &b""[..]),
        };
        let squashed: Vec<u8> = name
            .iter()
            .filter(|b| !is_space(**b))
            .map(|b| b.to_ascii_lowercase())
            .collect();
        if squashed != label.as_bytes() {
            return Err(err(
                line,
                SyntaxError::Expected {
                    expected: display,
                    found: text(raw),
                },
            ));
        }
        Ok((String::from_utf8_lossy(value).into_owned(), line))
    }

    fn motion(&mut self, skeleton: Skeleton) -> Result<Loaded, BvhError> {
        let (frames_text, frames_line) = self.header("frames", "`Frames: N`")?;
        let all_digits = !frames_text.is_empty() && frames_text.bytes().all(|b| b.is_ascii_digit());
        let frames: u64 = match frames_text.parse() {
            Ok(n) => n,
            // A whole number too large for 64 bits is absurd, not malformed.
            Err(_) if all_digits => u64::MAX,
            Err(_) => {
                return Err(err(
                    frames_line,
                    SyntaxError::BadFrameCount {
                        text: frames_text.clone(),
                    },
                ));
            }
        };
        if frames > self.limits.max_frames {
            return Err(err(
                frames_line,
                SyntaxError::AbsurdFrameCount {
                    frames,
                    reason: format!("the limit is {} frames", self.limits.max_frames),
                },
            ));
        }
        let joints = skeleton.joint_count() as u64;
        let budget = 16 * self.cur.bytes.len() as u64 + 1_000_000;
        if frames.saturating_mul(joints) > budget {
            return Err(err(
                frames_line,
                SyntaxError::AbsurdFrameCount {
                    frames,
                    reason: format!(
                        "{frames} frames × {joints} joints is far more than a {}-byte file can describe",
                        self.cur.bytes.len()
                    ),
                },
            ));
        }
        let (time_text, time_line) = self.header("frametime", "`Frame Time: seconds`")?;
        let frame_time = time_text
            .parse::<f64>()
            .ok()
            .filter(|t| t.is_finite() && *t > 0.0)
            .ok_or_else(|| {
                err(
                    time_line,
                    SyntaxError::BadFrameTime {
                        text: time_text.clone(),
                    },
                )
            })?;

        let frames = frames as usize;
        let per_frame = skeleton.channel_count();
        let expected = frames.saturating_mul(per_frame);
        let remaining = self.cur.bytes.len().saturating_sub(self.cur.pos);
        let mut values = Vec::with_capacity(expected.min(remaining / 2 + 1));
        while values.len() < expected {
            match self.cur.word() {
                Some((w, line)) => values.push(number(w).map_err(|e| err(line, e))?),
                None => {
                    return Err(err(
                        self.cur.last_line,
                        SyntaxError::TooFewValues {
                            frames,
                            per_frame,
                            expected,
                            found: values.len(),
                        },
                    ));
                }
            }
        }
        if let Some((w, line)) = self.cur.word() {
            if number(w).is_ok() {
                return Err(err(
                    line,
                    SyntaxError::TooManyValues {
                        frames,
                        per_frame,
                        expected,
                        found: expected + 1,
                    },
                ));
            }
            self.warnings.push(Warning {
                line,
                kind: WarningKind::TrailingText { text: text(w) },
            });
        }
        let clip = Clip::from_channels(skeleton, frame_time, frames, values).map_err(|e| {
            err(
                time_line,
                SyntaxError::BadFrameTime {
                    text: e.to_string(),
                },
            )
        })?;
        Ok(Loaded {
            clip,
            warnings: std::mem::take(&mut self.warnings),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn fast_path_edge_cases_match_std() {
        for w in [
            "0",
            "-0",
            "-0.00000",
            "1.",
            ".5",
            "+3.25",
            "176.38841",
            "9007199254740991",
            "0.0083333",
            "1e5",
            "-.0",
            "12345678901234567890",
        ] {
            let ours = number(w.as_bytes()).unwrap();
            let std: f64 = w.parse().unwrap();
            assert_eq!(ours.to_bits(), std.to_bits(), "{w}");
        }
        for bad in [".", "-", "+", "1.2.3", "--1", "abc", ""] {
            assert!(number(bad.as_bytes()).is_err(), "{bad}");
        }
        assert!(matches!(number(b"nan"), Err(SyntaxError::NonFinite { .. })));
        assert!(matches!(
            number(b"1e999"),
            Err(SyntaxError::NonFinite { .. })
        ));
    }

    proptest! {
        #[test]
        fn fast_decimal_agrees_with_std(int in 0u64..10_000_000_000, frac in 0u64..1_000_000_000_000, width in 0usize..13, neg in any::<bool>()) {
            let text = if width == 0 {
                format!("{}{int}", if neg { "-" } else { "" })
            } else {
                let f = format!("{frac:0>13}");
                format!("{}{int}.{}", if neg { "-" } else { "" }, &f[..width])
            };
            let ours = number(text.as_bytes()).unwrap();
            let std: f64 = text.parse().unwrap();
            prop_assert_eq!(ours.to_bits(), std.to_bits(), "{}", text);
        }
    }
}
