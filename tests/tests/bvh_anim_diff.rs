//! Differential test: our BVH reader against `bvh_anim` 0.4 on every shared clip.
//!
//! For every `.bvh` file under the mocap folder (`$STEPWISE_MOCAP`, else
//! `<workspace>/../shared/mocap`), both readers parse the same bytes and must
//! agree on:
//!
//! - joint names, in file order (modulo bvh_anim's name truncation, below);
//! - the parent of every joint and the index bvh_anim gives it;
//! - every rest offset and every End Site offset;
//! - every joint's channel layout: types, order, and the index of each channel
//!   within a frame;
//! - the frame count, the channel count per frame and the frame time;
//! - every motion value of every frame.
//!
//! # Comparing our f64 with bvh_anim's f32
//!
//! bvh_anim parses every offset and motion value straight from the decimal
//! text to `f32` (with `lexical` 2.2); we parse to `f64` (with `std`, correctly
//! rounded). A value agrees when `ours as f32` has the same bits as bvh_anim's
//! value, or is **within 1 f32 ulp** of it. The ulp of slack is needed and is
//! enough: `decimal → f64 → f32` rounds twice, and the second rounding can
//! land one ulp away from the correctly rounded `decimal → f32` when the f64
//! lies on an f32 halfway point; and `lexical` 2.2 is itself not guaranteed to
//! round correctly in every case. Neither effect can exceed one ulp; anything
//! more is a real disagreement. The test counts bit-exact and 1-ulp matches
//! separately and prints them. `+0.0` against `-0.0` (distance 0, different
//! bits) is reported as a disagreement: the sign of a zero is in the text.
//!
//! Because the f32 comparison only checks our values to f32 precision, the
//! motion values are also checked **bit-exactly in f64** against an
//! independent tokenisation of the MOTION section (`split_ascii_whitespace`
//! and `str::parse::<f64>`), so our reader's low-order bits are covered too.
//!
//! # bvh_anim quirks, handled explicitly
//!
//! - **End Sites** are not joints in either model, but bvh_anim stores at most
//!   one End Site per joint, as `end_site_offset` of the joint whose block
//!   contains it; we keep a list of [`mocap_io::EndSite`]s with their parent
//!   joint. The test compares our `end_sites_of(j)` (0 or 1 of them) with
//!   bvh_anim's `end_site()` of joint j. bvh_anim cannot represent an End
//!   Site of the root (it would overwrite the root's offset), two End Sites on
//!   one joint, or a joint with both children and an End Site; it also only
//!   pushes a leaf joint that has no End Site when it meets the next `JOINT`
//!   (with the wrong depth and parent) or drops it if it is the last one.
//!   Such files are flagged as not well-formed for bvh_anim (see below).
//! - **Names**: bvh_anim keeps only the first field of the `ROOT` / `JOINT`
//!   line after the keyword, split at ASCII whitespace *and* `:`, so
//!   `JOINT Left Arm` becomes `Left` and `JOINT mixamorig:Hips` becomes
//!   `mixamorig`; we keep the whole rest of the line. The test compares
//!   bvh_anim's name with that truncation of ours, and counts how many names
//!   were truncated.
//! - **Channel counts**: bvh_anim ignores the declared count and takes every
//!   token on the `CHANNELS` line; our reader requires them to match (and
//!   errors otherwise), so on files we accept the two agree.
//! - **Frame time**: bvh_anim stores a `Duration` made with
//!   `from_nanos((seconds * 1e9) as u64)`, i.e. truncated to whole
//!   nanoseconds. We compare it with the same truncation of our `f64` and
//!   allow 1 ns, because its `f64` parse (`lexical`) may differ from ours by
//!   an f64 ulp, which can move the truncation across an integer.
//! - **Strictness**: bvh_anim wants keywords in canonical case, braces alone on
//!   their lines, a `MOTION` line alone, `Frame Time:` as two words, LF or CRLF
//!   line ends, no byte-order mark and nothing after the last frame; it also
//!   `panic!`s on some malformed input (so it runs under `catch_unwind`).
//!
//! # Files that are not well-formed for bvh_anim
//!
//! Before comparing, the test checks each file (its text and the skeleton we
//! read) for the constructs above that bvh_anim cannot read or represent. A
//! file with such a construct is **not silently skipped**: it fails the test
//! with the reasons, unless it is listed in [`KNOWN_BVH_ANIM_INCOMPATIBLE`]
//! with a justification, in which case it is reported in the summary. A file
//! that passes that check but that bvh_anim still rejects (or panics on)
//! always fails the test. Our reader must read every shared file.
//!
//! Run with `-- --nocapture` to see the per-file and total summary.

use bvh_anim::ChannelType;
use mocap_io::{Channel, Skeleton, WarningKind};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Files (relative to the mocap folder, `/`-separated) that bvh_anim cannot
/// read or represent, with the reason. They are reported, not compared.
/// Currently none: all 64 shared clips are well-formed for bvh_anim.
const KNOWN_BVH_ANIM_INCOMPATIBLE: &[(&str, &str)] = &[];

/// How many disagreements to list per file before summarising.
const MAX_REPORTED_PER_FILE: usize = 20;

fn mocap_dir() -> PathBuf {
    match std::env::var_os("STEPWISE_MOCAP").filter(|v| !v.is_empty()) {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/mocap"),
    }
}

fn bvh_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list mocap folder {}: {e}", dir.display()));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("cannot list mocap folder {}: {e}", dir.display()))
            .path();
        if path.is_dir() {
            bvh_files(&path, out);
        } else if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
        {
            out.push(path);
        }
    }
}

/// Distance in f32 ulps between two finite f32 values (`+0` and `-0` are 0 apart).
fn ulps(a: f32, b: f32) -> u64 {
    fn ordered(x: f32) -> i64 {
        let bits = x.to_bits();
        let magnitude = i64::from(bits & 0x7fff_ffff);
        if bits >> 31 == 1 {
            -magnitude
        } else {
            magnitude
        }
    }
    ordered(a).abs_diff(ordered(b))
}

#[derive(Default, Debug, Clone, Copy)]
struct Counts {
    files: usize,
    joints: usize,
    end_sites: usize,
    frames: usize,
    /// f32 comparisons (offsets and motion values) that matched bit for bit.
    exact: usize,
    /// f32 comparisons that matched within one ulp but not bit for bit.
    one_ulp: usize,
    /// Motion values checked bit-exactly in f64 against the independent tokeniser.
    f64_exact: usize,
    /// Names bvh_anim truncated (whitespace or `:` in the name).
    truncated_names: usize,
}

struct FileCheck {
    label: String,
    counts: Counts,
    problems: Vec<String>,
    /// Number of problems beyond those listed.
    more: usize,
}

impl FileCheck {
    fn problem(&mut self, message: String) {
        if self.problems.len() < MAX_REPORTED_PER_FILE {
            self.problems.push(message);
        } else {
            self.more += 1;
        }
    }

    /// Compares one of our f64 values with bvh_anim's f32 for the same text.
    fn value(&mut self, what: &dyn Fn() -> String, ours: f64, theirs: f32) {
        let o = ours as f32;
        if o.to_bits() == theirs.to_bits() {
            self.counts.exact += 1;
        } else if o.is_finite() && theirs.is_finite() && o != theirs && ulps(o, theirs) <= 1 {
            self.counts.one_ulp += 1;
        } else {
            self.problem(format!(
                "{}: ours {ours:?} (as f32 {o:?}, bits {:#010x}) vs bvh_anim {theirs:?} (bits {:#010x})",
                what(),
                o.to_bits(),
                theirs.to_bits()
            ));
        }
    }
}

fn channel_of(t: ChannelType) -> Channel {
    match t {
        ChannelType::PositionX => Channel::Xposition,
        ChannelType::PositionY => Channel::Yposition,
        ChannelType::PositionZ => Channel::Zposition,
        ChannelType::RotationX => Channel::Xrotation,
        ChannelType::RotationY => Channel::Yrotation,
        ChannelType::RotationZ => Channel::Zrotation,
    }
}

/// The name bvh_anim keeps: the first field split at ASCII whitespace and `:`.
fn bvh_anim_name(ours: &str) -> &str {
    ours.split(|c: char| c.is_ascii_whitespace() || c == ':')
        .find(|s| !s.is_empty())
        .unwrap_or("")
}

/// Constructs in the text or in the skeleton that bvh_anim cannot read or
/// represent (see the module docs). Empty means "well-formed for bvh_anim".
fn bvh_anim_obstacles(bytes: &[u8], skeleton: &Skeleton, trailing_text: bool) -> Vec<String> {
    let mut found = Vec::new();
    if bytes.starts_with(b"\xEF\xBB\xBF") {
        found.push("UTF-8 byte-order mark (bvh_anim does not recognise HIERARCHY)".to_owned());
    }
    if bytes
        .iter()
        .enumerate()
        .any(|(i, &b)| b == b'\r' && bytes.get(i + 1) != Some(&b'\n'))
    {
        found.push("lone CR line breaks (bvh_anim splits lines at LF only)".to_owned());
    }
    let text = String::from_utf8_lossy(bytes);
    let mut lines = text.lines().enumerate();
    let mut motion_line = None;
    for (n, line) in lines.by_ref() {
        let line = line.trim();
        let first = line.split_ascii_whitespace().next().unwrap_or("");
        if first.eq_ignore_ascii_case("MOTION") {
            if line != "MOTION" {
                found.push(format!("line {}: `{line}` is not exactly `MOTION`", n + 1));
            }
            motion_line = Some(n);
            break;
        }
        for kw in ["HIERARCHY", "ROOT", "JOINT", "OFFSET", "CHANNELS", "End"] {
            if first.eq_ignore_ascii_case(kw) && first != kw {
                found.push(format!(
                    "line {}: keyword `{first}` is not spelled `{kw}` (bvh_anim is case-sensitive)",
                    n + 1
                ));
            }
        }
        if first == "End" && line.split_ascii_whitespace().nth(1) != Some("Site") {
            found.push(format!("line {}: `End` not followed by `Site`", n + 1));
        }
        if line.contains(['{', '}']) && line != "{" && line != "}" {
            found.push(format!(
                "line {}: brace not alone on its line (bvh_anim only counts a leading one)",
                n + 1
            ));
        }
    }
    if motion_line.is_some() {
        let mut non_empty = lines.filter(|(_, l)| !l.trim().is_empty());
        if let Some((n, l)) = non_empty.next() {
            let first = l
                .split(|c: char| c.is_ascii_whitespace() || c == ':')
                .find(|s| !s.is_empty());
            if first != Some("Frames") {
                found.push(format!("line {}: `{}` is not `Frames: N`", n + 1, l.trim()));
            }
        }
        if let Some((n, l)) = non_empty.next() {
            let mut words = l.split_whitespace();
            if (words.next(), words.next()) != (Some("Frame"), Some("Time:")) {
                found.push(format!(
                    "line {}: `{}` does not start with the words `Frame` `Time:`",
                    n + 1,
                    l.trim()
                ));
            }
        }
    }
    if trailing_text {
        found.push("text after the last frame (bvh_anim parses it as a number)".to_owned());
    }
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let sites = skeleton.end_sites_of(j).count();
        let children = skeleton.children(j).count();
        if j == 0 && sites > 0 {
            found.push("End Site on the root (bvh_anim overwrites the root offset)".to_owned());
        }
        if sites > 1 {
            found.push(format!(
                "joint `{}` has {sites} End Sites (bvh_anim keeps one)",
                joint.name
            ));
        }
        if sites > 0 && children > 0 {
            found.push(format!(
                "joint `{}` has both children and an End Site",
                joint.name
            ));
        }
        if j > 0 && sites == 0 && children == 0 {
            found.push(format!(
                "leaf joint `{}` has no End Site (bvh_anim misplaces or drops it)",
                joint.name
            ));
        }
    }
    found
}

/// The MOTION values of a well-formed file, tokenised independently of our
/// reader: everything after the `Frame Time` line, split at ASCII whitespace.
fn independent_motion_values(bytes: &[u8]) -> Result<Vec<f64>, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8: {e}"))?;
    let motion = text
        .find("\nMOTION")
        .ok_or_else(|| "no MOTION line".to_owned())?;
    let after = &text[motion..];
    let ft = after
        .find("Frame Time")
        .ok_or_else(|| "no Frame Time line".to_owned())?;
    let after = &after[ft..];
    let eol = after.find('\n').unwrap_or(after.len());
    after[eol..]
        .split_ascii_whitespace()
        .map(|w| {
            w.parse::<f64>()
                .map_err(|e| format!("`{w}` is not a number: {e}"))
        })
        .collect()
}

fn check_file(root: &Path, path: &Path) -> Result<FileCheck, String> {
    let label = path
        .strip_prefix(root)
        .unwrap_or(path)
        .to_string_lossy()
        .replace('\\', "/");
    let mut check = FileCheck {
        label: label.clone(),
        counts: Counts::default(),
        problems: Vec::new(),
        more: 0,
    };

    let loaded = mocap_io::bvh::read_file(path)
        .map_err(|e| format!("{label}: our reader rejected a shared clip: {e}"))?;
    let clip = &loaded.clip;
    let skeleton = clip.skeleton();
    let trailing = loaded
        .warnings
        .iter()
        .any(|w| matches!(w.kind, WarningKind::TrailingText { .. }));
    for w in &loaded.warnings {
        println!("{label}: warning from our reader: {w}");
    }

    let bytes =
        std::fs::read(path).map_err(|e| format!("{label}: cannot read {}: {e}", path.display()))?;
    let obstacles = bvh_anim_obstacles(&bytes, skeleton, trailing);
    if !obstacles.is_empty() {
        return match KNOWN_BVH_ANIM_INCOMPATIBLE
            .iter()
            .find(|(f, _)| *f == label)
        {
            Some((_, why)) => {
                println!(
                    "{label}: NOT COMPARED, not well-formed for bvh_anim (known: {why}): {}",
                    obstacles.join("; ")
                );
                Ok(check)
            }
            None => Err(format!(
                "{label}: not well-formed for bvh_anim, so it cannot be compared: {}. \
                 Add it to KNOWN_BVH_ANIM_INCOMPATIBLE with a reason if that is expected.",
                obstacles.join("; ")
            )),
        };
    }

    let theirs = match catch_unwind(AssertUnwindSafe(|| bvh_anim::from_bytes(&bytes))) {
        Ok(Ok(bvh)) => bvh,
        Ok(Err(e)) => {
            return Err(format!(
                "{label}: bvh_anim rejected a file that passed the well-formedness check: {e}"
            ));
        }
        Err(_) => {
            return Err(format!(
                "{label}: bvh_anim panicked on a file that passed the well-formedness check"
            ));
        }
    };
    check.counts.files = 1;

    // Joints: count, names, parents, offsets, End Sites, channels.
    let their_joints: Vec<_> = theirs.joints().collect();
    if their_joints.len() != skeleton.joint_count() {
        check.problem(format!(
            "joint count: ours {} vs bvh_anim {}",
            skeleton.joint_count(),
            their_joints.len()
        ));
    }
    if theirs.num_channels() != skeleton.channel_count() {
        check.problem(format!(
            "channels per frame: ours {} vs bvh_anim {}",
            skeleton.channel_count(),
            theirs.num_channels()
        ));
    }
    for (j, (ours, tj)) in skeleton.joints().iter().zip(&their_joints).enumerate() {
        let data = tj.data();
        check.counts.joints += 1;

        let their_name = String::from_utf8_lossy(data.name().as_bytes());
        let expected_name = bvh_anim_name(&ours.name);
        if expected_name != ours.name {
            check.counts.truncated_names += 1;
        }
        if their_name != expected_name {
            check.problem(format!(
                "joint {j}: name ours `{}` (bvh_anim would keep `{expected_name}`) vs bvh_anim `{their_name}`",
                ours.name
            ));
        }
        let name = &ours.name;

        if data.index() != j {
            check.problem(format!(
                "joint {j} `{name}`: bvh_anim index {}",
                data.index()
            ));
        }
        if data.parent_index() != ours.parent {
            check.problem(format!(
                "joint {j} `{name}`: parent ours {:?} vs bvh_anim {:?}",
                ours.parent,
                data.parent_index()
            ));
        }

        let o = data.offset();
        for (axis, a, b) in [
            ("x", ours.offset.x, o.x),
            ("y", ours.offset.y, o.y),
            ("z", ours.offset.z, o.z),
        ] {
            check.value(&|| format!("joint {j} `{name}` offset {axis}"), a, b);
        }

        let our_sites: Vec<usize> = skeleton.end_sites_of(j).collect();
        match (our_sites.as_slice(), data.end_site()) {
            ([], None) => {}
            (&[s], Some(e)) => {
                check.counts.end_sites += 1;
                let site = skeleton.end_sites()[s].offset;
                for (axis, a, b) in [("x", site.x, e.x), ("y", site.y, e.y), ("z", site.z, e.z)] {
                    check.value(&|| format!("End Site of `{name}` offset {axis}"), a, b);
                }
            }
            (sites, e) => check.problem(format!(
                "joint {j} `{name}`: ours has {} End Site(s), bvh_anim {}",
                sites.len(),
                if e.is_some() { "one" } else { "none" }
            )),
        }

        let their_channels: Vec<(Channel, usize)> = data
            .channels()
            .iter()
            .map(|c| (channel_of(c.channel_type()), c.motion_index()))
            .collect();
        let start = skeleton.channel_start(j);
        let our_channels: Vec<(Channel, usize)> = ours
            .channels
            .iter()
            .enumerate()
            .map(|(k, &c)| (c, start + k))
            .collect();
        if their_channels != our_channels {
            check.problem(format!(
                "joint {j} `{name}`: channels (type, index in frame) ours {our_channels:?} vs bvh_anim {their_channels:?}"
            ));
        }
    }

    // Motion: frame count, frame time, every value.
    let frames = clip.frame_count();
    check.counts.frames = frames;
    if theirs.num_frames() != frames || theirs.frames().len() != frames {
        check.problem(format!(
            "frame count: ours {frames} vs bvh_anim {} ({} frames iterable)",
            theirs.num_frames(),
            theirs.frames().len()
        ));
    }
    let ours_ft = Duration::from_nanos((clip.frame_time() * 1e9) as u64);
    let theirs_ft = *theirs.frame_time();
    if ours_ft.abs_diff(theirs_ft) > Duration::from_nanos(1) {
        check.problem(format!(
            "frame time: ours {} s ({ours_ft:?} truncated) vs bvh_anim {theirs_ft:?}",
            clip.frame_time()
        ));
    }

    let per_frame = skeleton.channel_count();
    let Some(values) = clip.source_channels() else {
        return Err(format!(
            "{label}: our freshly read clip has no source channel values"
        ));
    };
    if values.len() != frames * per_frame {
        check.problem(format!(
            "our source values: {} for {frames} frames × {per_frame} channels",
            values.len()
        ));
    }
    let channel_names: Vec<(usize, Channel)> = skeleton
        .joints()
        .iter()
        .enumerate()
        .flat_map(|(j, joint)| joint.channels.iter().map(move |&c| (j, c)))
        .collect();
    if per_frame > 0 {
        for (f, (row, their_frame)) in values.chunks(per_frame).zip(theirs.frames()).enumerate() {
            let their_row = their_frame.as_slice();
            if their_row.len() != row.len() {
                check.problem(format!(
                    "frame {f}: ours {} values vs bvh_anim {}",
                    row.len(),
                    their_row.len()
                ));
                continue;
            }
            for (k, (&a, &b)) in row.iter().zip(their_row).enumerate() {
                check.value(
                    &|| {
                        let (j, c) = channel_names[k];
                        format!(
                            "frame {f} value {k} (joint `{}` {c})",
                            skeleton.joints()[j].name
                        )
                    },
                    a,
                    b,
                );
            }
        }
    }

    // Supplementary: our f64 motion values, bit for bit, against std's parse of
    // an independent tokenisation (bvh_anim only checks them to f32 precision).
    match independent_motion_values(&bytes) {
        Ok(reference) => {
            if reference.len() != values.len() {
                check.problem(format!(
                    "independent tokeniser found {} motion values, ours {}",
                    reference.len(),
                    values.len()
                ));
            }
            for (i, (&a, &b)) in values.iter().zip(&reference).enumerate() {
                if a.to_bits() == b.to_bits() {
                    check.counts.f64_exact += 1;
                } else {
                    check.problem(format!(
                        "motion value {i} (frame {}): ours {a:?} vs std parse {b:?} (f64 bits differ)",
                        i / per_frame.max(1)
                    ));
                }
            }
        }
        Err(e) => check.problem(format!("independent tokeniser: {e}")),
    }

    Ok(check)
}

#[test]
fn our_reader_agrees_with_bvh_anim_on_every_shared_clip() {
    let root = mocap_dir();
    assert!(
        root.is_dir(),
        "mocap folder {} is missing: set STEPWISE_MOCAP to the folder holding the shared .bvh clips \
         (default: <workspace>/../shared/mocap)",
        root.display()
    );
    let mut files = Vec::new();
    bvh_files(&root, &mut files);
    files.sort();
    assert!(
        !files.is_empty(),
        "no .bvh files under the mocap folder {}",
        root.display()
    );

    let mut total = Counts::default();
    let mut failures: Vec<String> = Vec::new();
    let mut not_compared = 0;
    for path in &files {
        match check_file(&root, path) {
            Ok(check) => {
                let c = check.counts;
                if c.files == 0 {
                    not_compared += 1;
                    continue;
                }
                println!(
                    "{}: {} joints, {} End Sites, {} frames: {} f32 values bit-exact, {} within 1 ulp, \
                     {} f64 values bit-exact, {} names truncated by bvh_anim, {} disagreements",
                    check.label,
                    c.joints,
                    c.end_sites,
                    c.frames,
                    c.exact,
                    c.one_ulp,
                    c.f64_exact,
                    c.truncated_names,
                    check.problems.len() + check.more
                );
                total.files += c.files;
                total.joints += c.joints;
                total.end_sites += c.end_sites;
                total.frames += c.frames;
                total.exact += c.exact;
                total.one_ulp += c.one_ulp;
                total.f64_exact += c.f64_exact;
                total.truncated_names += c.truncated_names;
                if !check.problems.is_empty() {
                    let mut s = format!("{}:\n    {}", check.label, check.problems.join("\n    "));
                    if check.more > 0 {
                        s.push_str(&format!("\n    … and {} more", check.more));
                    }
                    failures.push(s);
                }
            }
            Err(e) => failures.push(e),
        }
    }
    println!(
        "TOTAL: {} of {} files compared ({} known bvh_anim-incompatible, not compared), {} joints, \
         {} End Sites, {} frames; {} f32 values bit-exact, {} within 1 ulp; {} f64 motion values \
         bit-exact; {} names truncated by bvh_anim; {} files with disagreements",
        total.files,
        files.len(),
        not_compared,
        total.joints,
        total.end_sites,
        total.frames,
        total.exact,
        total.one_ulp,
        total.f64_exact,
        total.truncated_names,
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "our reader and bvh_anim disagree on {} of {} files:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
    assert!(total.files > 0, "no file could be compared");
}
