//! The BVH reader's robustness corpus: every file in `tests/data/malformed/`
//! is read with `mocap_io::bvh::read_bytes` and must give the outcome listed
//! in `EXPECTED.tsv` (an error of a given kind at a given line, one warning of
//! a given kind at a given line, or a clean load) without panicking.
//!
//! `EXPECTED.tsv` has a header row and the tab-separated columns `file`,
//! `outcome` (`error` | `warning` | `ok`), `kind` (`SyntaxError::kind()` or
//! `WarningKind::kind()`, `-` for ok) and `line` (1-based, `-` for ok).
//!
//! All mismatches are collected and reported together.

use mocap_io::bvh::{self, Loaded};
use mocap_io::{BvhError, Channel};
use std::collections::BTreeSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The clip most `ok` files spell in an unusual but valid way.
const BASELINE: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.033333
0 90 0 0 0 0 0 0 0
1 90 0.5 5 0 0 10 0 -2.5
";

/// Files that must load as exactly the [`BASELINE`] clip.
const SAME_AS_BASELINE: &[&str] = &[
    "60-ok-crlf-line-endings.malformed",
    "61-ok-tab-separators.malformed",
    "62-ok-frame-time-without-space.malformed",
    "63-ok-utf8-bom.malformed",
    "64-ok-motion-values-wrapped.malformed",
    "65-ok-lowercase-keywords.malformed",
    "69-ok-brace-on-name-line.malformed",
    "72-ok-lone-cr-line-endings.malformed",
];

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/malformed")
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Error,
    Warning,
    Ok,
}

#[derive(Debug)]
struct Row {
    file: String,
    outcome: Outcome,
    /// `None` for `ok`.
    kind: Option<String>,
    /// `None` for `ok`.
    line: Option<usize>,
}

fn parse_expected(text: &str) -> Result<Vec<Row>, Vec<String>> {
    let mut rows = Vec::new();
    let mut problems = Vec::new();
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, "file\toutcome\tkind\tline")) => {}
        other => problems.push(format!("EXPECTED.tsv: bad header {other:?}")),
    }
    for (i, line) in lines {
        let at = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split('\t').collect();
        let [file, outcome, kind, line_col] = cols[..] else {
            problems.push(format!(
                "EXPECTED.tsv:{at}: expected 4 tab-separated columns, found {}",
                cols.len()
            ));
            continue;
        };
        let outcome = match outcome {
            "error" => Outcome::Error,
            "warning" => Outcome::Warning,
            "ok" => Outcome::Ok,
            other => {
                problems.push(format!("EXPECTED.tsv:{at}: unknown outcome `{other}`"));
                continue;
            }
        };
        let (kind, line_no) = if outcome == Outcome::Ok {
            if kind != "-" || line_col != "-" {
                problems.push(format!(
                    "EXPECTED.tsv:{at}: an `ok` row needs `-` for kind and line"
                ));
            }
            (None, None)
        } else {
            match line_col.parse::<usize>() {
                Ok(n) if n >= 1 && kind != "-" && !kind.is_empty() => {
                    (Some(kind.to_owned()), Some(n))
                }
                _ => {
                    problems.push(format!(
                        "EXPECTED.tsv:{at}: an {outcome:?} row needs a kind and a 1-based line"
                    ));
                    continue;
                }
            }
        };
        rows.push(Row {
            file: file.to_owned(),
            outcome,
            kind,
            line: line_no,
        });
    }
    if problems.is_empty() {
        Ok(rows)
    } else {
        Err(problems)
    }
}

/// True when `message` contains `line N` not followed by another digit.
fn mentions_line(message: &str, n: usize) -> bool {
    let needle = format!("line {n}");
    message.match_indices(&needle).any(|(i, _)| {
        !message[i + needle.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit())
    })
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "<non-string panic payload>".to_owned()
    }
}

fn describe(result: &Result<Loaded, BvhError>) -> String {
    match result {
        Err(e) => format!(
            "error {} at line {}: {e}",
            e.syntax().map_or("<not a syntax error>", |s| s.kind()),
            e.line().map_or("-".to_owned(), |n| n.to_string())
        ),
        Ok(l) if l.warnings.is_empty() => "ok, no warnings".to_owned(),
        Ok(l) => {
            let w: Vec<String> = l
                .warnings
                .iter()
                .map(|w| format!("{} at line {} ({w})", w.kind.kind(), w.line))
                .collect();
            format!("ok with warnings: {}", w.join("; "))
        }
    }
}

/// Compares the outcome of one file with its row.
fn check_outcome(row: &Row, result: &Result<Loaded, BvhError>) -> Vec<String> {
    let mut out = Vec::new();
    let want = match row.outcome {
        Outcome::Ok => "ok, no warnings".to_owned(),
        o => format!(
            "{o:?} {} at line {}",
            row.kind.as_deref().unwrap_or("?"),
            row.line.unwrap_or(0)
        ),
    };
    let got = describe(result);
    let mut mismatch =
        |why: &str| out.push(format!("{}: {why}: expected {want}; got {got}", row.file));
    match (row.outcome, result) {
        (Outcome::Error, Err(e)) => {
            let kind = e.syntax().map(|s| s.kind());
            if kind != row.kind.as_deref() {
                mismatch("wrong error kind");
            }
            if e.line() != row.line {
                mismatch("wrong error line");
            }
            let message = e.to_string();
            match e.line() {
                Some(n) if mentions_line(&message, n) => {}
                _ => mismatch("the error message does not name its line"),
            }
        }
        (Outcome::Error, Ok(_)) => mismatch("loaded, but must be rejected"),
        (Outcome::Warning, Ok(loaded)) => match &loaded.warnings[..] {
            [w] => {
                if Some(w.kind.kind()) != row.kind.as_deref() {
                    mismatch("wrong warning kind");
                }
                if Some(w.line) != row.line {
                    mismatch("wrong warning line");
                }
                if !mentions_line(&w.to_string(), w.line) {
                    mismatch("the warning message does not name its line");
                }
            }
            _ => mismatch("expected exactly one warning"),
        },
        (Outcome::Ok, Ok(loaded)) => {
            if !loaded.warnings.is_empty() {
                mismatch("unexpected warnings");
            }
        }
        (Outcome::Warning | Outcome::Ok, Err(_)) => mismatch("rejected, but must load"),
    }
    if let Ok(loaded) = result {
        let clip = &loaded.clip;
        let expected = clip.frame_count() * clip.skeleton().channel_count();
        let stored = clip.source_channels().map(<[f64]>::len);
        if stored != Some(expected) {
            out.push(format!(
                "{}: stores {stored:?} channel values, expected {expected}",
                row.file
            ));
        }
    }
    out
}

fn names(loaded: &Loaded) -> Vec<&str> {
    loaded
        .clip
        .skeleton()
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect()
}

/// File-specific checks that a loaded clip was understood correctly, not just
/// accepted. Returns mismatches.
fn check_content(file: &str, loaded: &Loaded, baseline: &Loaded) -> Vec<String> {
    let clip = &loaded.clip;
    let skeleton = clip.skeleton();
    let mut out = Vec::new();
    let mut expect = |ok: bool, what: &str| {
        if !ok {
            out.push(format!("{file}: {what}"));
        }
    };
    if SAME_AS_BASELINE.contains(&file) {
        expect(
            *clip == baseline.clip,
            "must load as exactly the same clip as the baseline file",
        );
        return out;
    }
    match file {
        "50-warn-duplicate-joint-names.malformed" => {
            expect(
                names(loaded) == ["Hips", "Leg", "Leg"],
                "joints must be Hips, Leg, Leg",
            );
        }
        "52-warn-non-utf8-joint-name.malformed" => {
            expect(
                names(loaded) == ["Hips", "Spin\u{FFFD}"],
                "the invalid byte must become U+FFFD",
            );
        }
        "66-ok-root-with-zero-channels.malformed" => {
            expect(
                skeleton.joints()[0].channels.is_empty(),
                "root has no channels",
            );
            expect(skeleton.channel_count() == 3, "3 channels per frame");
            expect(
                clip.source_channels() == Some(&[0.0, 0.0, 0.0, 10.0, 0.0, -2.5][..]),
                "motion values",
            );
        }
        "67-ok-leaf-joint-without-end-site.malformed" => {
            expect(skeleton.joint_count() == 2, "2 joints");
            expect(skeleton.end_sites().is_empty(), "no end site");
        }
        "68-ok-end-site-under-non-leaf-joint.malformed" => {
            expect(
                names(loaded) == ["Hips", "Spine", "Head"],
                "joints Hips, Spine, Head",
            );
            let parents: Vec<usize> = skeleton.end_sites().iter().map(|s| s.parent).collect();
            expect(parents == [1, 2], "end sites under Spine and Head");
            expect(skeleton.channel_count() == 10, "10 channels per frame");
        }
        "70-ok-names-with-spaces-and-colons.malformed" => {
            expect(
                names(loaded) == ["mixamorig:Hips", "mixamorig:Left Foot"],
                "names are kept whole",
            );
        }
        "71-ok-unusual-channel-subset.malformed" => {
            expect(
                skeleton.joints()[1].channels == [Channel::Yrotation, Channel::Xposition],
                "Spine channels are Yrotation Xposition, in that order",
            );
            expect(skeleton.channel_count() == 8, "8 channels per frame");
        }
        "73-ok-zero-frames.malformed" => {
            expect(clip.frame_count() == 0, "0 frames");
            expect(skeleton.joint_count() == 2, "2 joints");
        }
        _ => {}
    }
    out
}

#[test]
fn malformed_corpus() {
    let dir = corpus_dir();
    let tsv = std::fs::read_to_string(dir.join("EXPECTED.tsv"))
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.join("EXPECTED.tsv").display()));
    let rows = match parse_expected(&tsv) {
        Ok(rows) => rows,
        Err(problems) => panic!("EXPECTED.tsv is malformed:\n{}", problems.join("\n")),
    };
    let baseline = bvh::read_str(BASELINE).expect("the baseline clip loads");
    assert!(baseline.warnings.is_empty(), "the baseline loads cleanly");

    let mut mismatches = Vec::new();

    // The folder and the table must agree.
    let mut listed = BTreeSet::new();
    for row in &rows {
        if !listed.insert(row.file.as_str()) {
            mismatches.push(format!("{}: listed twice in EXPECTED.tsv", row.file));
        }
    }
    let mut on_disk = BTreeSet::new();
    for entry in std::fs::read_dir(&dir).expect("the corpus folder is readable") {
        let name = entry.expect("a directory entry").file_name();
        let name = name.to_string_lossy().into_owned();
        if name != "EXPECTED.tsv" {
            on_disk.insert(name);
        }
    }
    for name in &on_disk {
        if !listed.contains(name.as_str()) {
            mismatches.push(format!("{name}: in the folder but not in EXPECTED.tsv"));
        }
    }
    for name in &listed {
        if !on_disk.contains(*name) {
            mismatches.push(format!("{name}: in EXPECTED.tsv but not in the folder"));
        }
    }
    for name in SAME_AS_BASELINE {
        if !listed.contains(name) {
            mismatches.push(format!("{name}: named by the test but not in EXPECTED.tsv"));
        }
    }
    let bad = rows.iter().filter(|r| r.outcome != Outcome::Ok).count();
    if bad < 30 {
        mismatches.push(format!(
            "the corpus has {bad} error/warning files, at least 30 are required"
        ));
    }

    for row in &rows {
        let Ok(bytes) = std::fs::read(dir.join(&row.file)) else {
            continue; // reported above as missing
        };
        let result = match catch_unwind(AssertUnwindSafe(|| bvh::read_bytes(&bytes))) {
            Ok(result) => result,
            Err(payload) => {
                mismatches.push(format!(
                    "{}: the reader panicked: {}",
                    row.file,
                    panic_message(payload.as_ref())
                ));
                continue;
            }
        };
        mismatches.extend(check_outcome(row, &result));
        if let Ok(loaded) = &result {
            mismatches.extend(check_content(&row.file, loaded, &baseline));
        }
    }

    assert!(
        mismatches.is_empty(),
        "{} mismatch(es) in the malformed-BVH corpus:\n  {}",
        mismatches.len(),
        mismatches.join("\n  ")
    );
}

#[test]
fn mentions_line_is_exact() {
    assert!(mentions_line("line 15: oops", 15));
    assert!(!mentions_line("line 15: oops", 1));
    assert!(mentions_line("a.bvh: line 1", 1));
    assert!(!mentions_line("no line number", 1));
}
