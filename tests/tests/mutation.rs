//! Mutation testing of the BVH reader: valid inputs (two small files of the
//! malformed-BVH corpus and one real clip) are damaged with random byte flips,
//! truncation, duplicated or deleted lines and inserted bytes, then read with
//! `mocap_io::bvh::read_bytes`. The reader must never panic; whenever it
//! accepts the input, the clip must be consistent and survive a write → read
//! round trip.
//!
//! The real clip is `cmu-deepmimic/09_02.bvh` in the mocap folder:
//! `$STEPWISE_MOCAP` if set, else `<workspace root>/../shared/mocap`.

use mocap_io::bvh;
use mocap_io::{Clip, Skeleton, WarningKind};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::{Index, select};
use proptest::test_runner::{TestCaseError, TestRunner};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The small corpus files used as seeds (both must load cleanly).
const CORPUS_SEEDS: [&str; 2] = [
    "60-ok-crlf-line-endings.malformed",
    "71-ok-unusual-channel-subset.malformed",
];

/// The real clip used as a seed, relative to the mocap folder.
const REAL_CLIP: &str = "cmu-deepmimic/09_02.bvh";

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn mocap_dir() -> PathBuf {
    match std::env::var_os("STEPWISE_MOCAP") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => workspace_root().join("../shared/mocap"),
    }
}

struct Seed {
    name: String,
    bytes: Vec<u8>,
}

fn seeds() -> &'static [Seed] {
    static SEEDS: OnceLock<Vec<Seed>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/malformed");
        let mut seeds: Vec<Seed> = CORPUS_SEEDS
            .iter()
            .map(|name| {
                let path = corpus.join(name);
                let bytes = std::fs::read(&path)
                    .unwrap_or_else(|e| panic!("cannot read seed {}: {e}", path.display()));
                Seed {
                    name: (*name).to_owned(),
                    bytes,
                }
            })
            .collect();
        let path = mocap_dir().join(REAL_CLIP);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "cannot read the real clip {} ({e}); set STEPWISE_MOCAP to the mocap folder",
                path.display()
            )
        });
        seeds.push(Seed {
            name: REAL_CLIP.to_owned(),
            bytes,
        });
        seeds
    })
}

/// One way of damaging an input.
#[derive(Debug, Clone)]
enum Mutation {
    /// Flip one bit of one byte.
    FlipBit { at: Index, bit: u8 },
    /// Replace one byte.
    SetByte { at: Index, byte: u8 },
    /// Keep only the bytes before a random point.
    Truncate { at: Index },
    /// Repeat one line (terminator included).
    DuplicateLine { line: Index },
    /// Remove one line (terminator included).
    DeleteLine { line: Index },
    /// Insert bytes at a random point (including the very end).
    Insert { at: Index, bytes: Vec<u8> },
    /// Replace one whitespace-separated word with a number, spelled in one
    /// of the many ways a BVH file may spell it. Often keeps the file valid,
    /// so the round-trip checks get exercised.
    ReplaceWord { word: Index, number: String },
}

/// Bytes and snippets that are likely to confuse a BVH parser.
const TOKENS: &[&str] = &[
    " ",
    "\t",
    "\n",
    "\r",
    "\r\n",
    "{",
    "}",
    " {",
    ":",
    "0",
    "-1",
    "9",
    ".",
    "e",
    "1e999",
    "nan",
    "inf",
    "-0",
    "JOINT x",
    "\nJOINT x\n{\nOFFSET 0 1 0\n}\n",
    "End Site",
    "\nEnd Site\n{\nOFFSET 0 0 1\n}\n",
    "OFFSET 0 0 0",
    "CHANNELS 0",
    "CHANNELS 1 Xrotation",
    "Zrotation",
    "Xposition",
    "ROOT r",
    "MOTION",
    "HIERARCHY",
    "Frames: 3",
    "Frames: 0",
    "Frame Time: 0",
    "\u{feff}",
    "\u{e9}",
];

fn inserted_bytes() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        vec(any::<u8>(), 1..8),
        vec(select(b" \t\r\n{}0123456789.-+eE:".to_vec()), 1..8),
        select(TOKENS).prop_map(|s| s.as_bytes().to_vec()),
        Just(vec![0xff]),
    ]
}

/// Numbers in the spellings found in the wild and at the edges of `f64`.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v}")),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-1000.0..1000.0f64).prop_map(|v| format!("{v:.6}")),
        (-1000i32..1000).prop_map(|v| v.to_string()),
        select(vec![
            "-0",
            "0",
            "0.000000",
            ".5",
            "5.",
            "+1",
            "-.25",
            "1E5",
            "000123",
            "1e-320",
            "4.9e-324",
            "1.7976931348623157e308",
            "2.2250738585072014e-308",
            "1e308",
            "123456789012345678901234567890",
        ])
        .prop_map(str::to_owned),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 0..8u8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(at, byte)| Mutation::SetByte { at, byte }),
        1 => any::<Index>().prop_map(|at| Mutation::Truncate { at }),
        2 => any::<Index>().prop_map(|line| Mutation::DuplicateLine { line }),
        2 => any::<Index>().prop_map(|line| Mutation::DeleteLine { line }),
        3 => (any::<Index>(), inserted_bytes()).prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        3 => (any::<Index>(), number_text()).prop_map(|(word, number)| Mutation::ReplaceWord { word, number }),
    ]
}

/// Byte ranges of the lines of `bytes`, each with its `\n` if it has one.
fn line_ranges(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut ranges = Vec::new();
    let mut start = 0;
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        ranges.push(start..start + line.len());
        start += line.len();
    }
    ranges
}

/// Byte ranges of the whitespace-separated words of `bytes`.
fn word_ranges(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut ranges = Vec::new();
    let mut start = None;
    for (i, b) in bytes.iter().enumerate() {
        match (b.is_ascii_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                ranges.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        ranges.push(s..bytes.len());
    }
    ranges
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let len = bytes.len();
    match m {
        Mutation::FlipBit { at, bit } => {
            if len > 0 {
                bytes[at.index(len)] ^= 1 << bit;
            }
        }
        Mutation::SetByte { at, byte } => {
            if len > 0 {
                bytes[at.index(len)] = *byte;
            }
        }
        Mutation::Truncate { at } => bytes.truncate(at.index(len + 1)),
        Mutation::DuplicateLine { line } => {
            let lines = line_ranges(bytes);
            if !lines.is_empty() {
                let r = lines[line.index(lines.len())].clone();
                let mut copy = bytes[r.clone()].to_vec();
                // A last line without terminator is repeated on its own line.
                if copy.last() != Some(&b'\n') {
                    copy.insert(0, b'\n');
                    bytes.extend_from_slice(&copy);
                } else {
                    bytes.splice(r.end..r.end, copy);
                }
            }
        }
        Mutation::DeleteLine { line } => {
            let lines = line_ranges(bytes);
            if !lines.is_empty() {
                let r = lines[line.index(lines.len())].clone();
                bytes.drain(r);
            }
        }
        Mutation::Insert { at, bytes: new } => {
            let at = at.index(len + 1);
            bytes.splice(at..at, new.iter().copied());
        }
        Mutation::ReplaceWord { word, number } => {
            let words = word_ranges(bytes);
            if !words.is_empty() {
                let r = words[word.index(words.len())].clone();
                bytes.splice(r, number.bytes());
            }
        }
    }
}

/// The input for a failure message (long inputs are cut).
fn show(bytes: &[u8]) -> String {
    const MAX: usize = 3000;
    let text = String::from_utf8_lossy(&bytes[..bytes.len().min(MAX)]).into_owned();
    if bytes.len() > MAX {
        format!("{text}… ({} bytes in all)", bytes.len())
    } else {
        text
    }
}

fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        TestCaseError::fail(format!("{what} panicked: {msg}"))
    })
}

/// What differs between two skeletons, for failure messages.
fn skeleton_differences(before: &Skeleton, after: &Skeleton) -> String {
    let mut out = Vec::new();
    if before.joints() != after.joints() {
        out.push(format!(
            "joints differ (before {:?}, after {:?})",
            before.joints(),
            after.joints()
        ));
    }
    if before.end_sites() != after.end_sites() {
        out.push(format!(
            "end sites differ (before {:?}, after {:?})",
            before.end_sites(),
            after.end_sites()
        ));
    }
    out.join("; ")
}

/// What differs between two clips, for failure messages.
fn differences(before: &Clip, after: &Clip) -> String {
    let mut out = Vec::new();
    let skeleton = skeleton_differences(before.skeleton(), after.skeleton());
    if !skeleton.is_empty() {
        out.push(skeleton);
    }
    if before.frame_time() != after.frame_time() {
        out.push(format!(
            "frame time {} became {}",
            before.frame_time(),
            after.frame_time()
        ));
    }
    if before.frame_count() != after.frame_count() {
        out.push(format!(
            "frame count {} became {}",
            before.frame_count(),
            after.frame_count()
        ));
    }
    if before.source_channels() != after.source_channels() {
        out.push("channel values differ".to_owned());
    }
    if out.is_empty() {
        out.push("poses differ".to_owned());
    }
    out.join("; ")
}

/// A clip the reader accepted must be consistent and survive write → read.
fn check_accepted(clip: &Clip) -> Result<(), TestCaseError> {
    let per_frame = clip.skeleton().channel_count();
    let stored = clip.source_channels().map(<[f64]>::len);
    prop_assert_eq!(
        Some(clip.frame_count() * per_frame),
        stored,
        "frame_count × channel_count must equal the stored channel values"
    );

    let text = no_panic("bvh::to_string", || bvh::to_string(clip))?;
    let again = match no_panic("re-reading the written clip", || bvh::read_str(&text))? {
        Ok(loaded) => loaded,
        Err(e) => {
            return Err(TestCaseError::fail(format!(
                "the writer's output does not read back: {e}\n--- written ---\n{}",
                show(text.as_bytes())
            )));
        }
    };
    for w in &again.warnings {
        prop_assert!(
            matches!(w.kind, WarningKind::DuplicateJointName { .. }),
            "unexpected warning reading the writer's output: {}",
            w
        );
    }
    let layout = clip.skeleton().writer_layout();
    if layout == *clip.skeleton() {
        prop_assert!(
            again.clip == *clip,
            "write → read changed the clip: {}\n--- written ---\n{}",
            differences(clip, &again.clip),
            show(text.as_bytes())
        );
    } else {
        // The writer completes partial rotation sets (Blender needs all three
        // axes), so the layout changes; the motion itself must not.
        prop_assert!(
            again.clip.skeleton() == &layout,
            "re-read skeleton is not the writer layout: {}\n--- written ---\n{}",
            skeleton_differences(&layout, again.clip.skeleton()),
            show(text.as_bytes())
        );
        prop_assert_eq!(again.clip.frame_count(), clip.frame_count());
        prop_assert_eq!(again.clip.frame_time(), clip.frame_time());
        for f in 0..clip.frame_count() {
            prop_assert!(
                again.clip.frame_translations(f) == clip.frame_translations(f)
                    && again.clip.frame_rotations(f) == clip.frame_rotations(f),
                "write → read changed frame {}",
                f
            );
        }
        let third = bvh::read_str(&bvh::to_string(&again.clip))
            .map_err(|e| TestCaseError::fail(format!("second round trip failed: {e}")))?;
        prop_assert!(
            third.clip == again.clip,
            "the writer layout is not a fixed point"
        );
    }
    Ok(())
}

#[test]
fn seeds_load_cleanly_and_round_trip() {
    for seed in seeds() {
        let loaded = bvh::read_bytes(&seed.bytes)
            .unwrap_or_else(|e| panic!("seed {} does not load: {e}", seed.name));
        assert!(
            loaded.warnings.is_empty(),
            "seed {} has warnings: {:?}",
            seed.name,
            loaded.warnings
        );
        assert!(
            loaded.clip.frame_count() > 0,
            "seed {} has no frames",
            seed.name
        );
        if let Err(e) = check_accepted(&loaded.clip) {
            panic!("seed {}: {e}", seed.name);
        }
    }
}

/// Every corpus file the reader accepts (the `ok` and `warning` rows of
/// `EXPECTED.tsv`) must pass the same checks as an accepted mutant.
#[test]
fn accepted_corpus_files_round_trip() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/malformed");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .expect("the corpus folder is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "malformed"))
        .collect();
    entries.sort();
    let mut failures = Vec::new();
    let mut accepted = 0;
    for path in &entries {
        let bytes = std::fs::read(path).expect("a corpus file is readable");
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        match catch_unwind(AssertUnwindSafe(|| bvh::read_bytes(&bytes))) {
            Err(_) => failures.push(format!("{name}: the reader panicked")),
            Ok(Err(_)) => {}
            Ok(Ok(loaded)) => {
                accepted += 1;
                if let Err(e) = check_accepted(&loaded.clip) {
                    failures.push(format!("{name}: {e}"));
                }
            }
        }
    }
    assert!(accepted >= 14, "only {accepted} corpus files load");
    assert!(
        failures.is_empty(),
        "{} accepted corpus file(s) fail the round trip:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// How many mutants were tried and accepted, per seed.
#[derive(Debug, Default)]
struct Stats {
    tried: Vec<usize>,
    accepted: Vec<usize>,
}

#[test]
fn mutated_bvh_never_panics() {
    let config = ProptestConfig {
        cases: 10_000,
        // Do not write proptest-regressions files into the repository.
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let cases = config.cases as usize;
    let seeds = seeds();
    let stats = std::cell::RefCell::new(Stats {
        tried: vec![0; seeds.len()],
        accepted: vec![0; seeds.len()],
    });
    let mut runner = TestRunner::new(config);
    // Mostly single mutations (they keep the file valid more often, which
    // exercises the round trip), sometimes two or three.
    let mutations = prop_oneof![3 => vec(mutation(), 1..=1), 2 => vec(mutation(), 2..=3)];
    let strategy = (0..seeds.len(), mutations);
    let result = runner.run(&strategy, |(index, mutations)| {
        let seed = &seeds[index];
        let mut bytes = seed.bytes.clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        let fail = |e: TestCaseError| {
            TestCaseError::fail(format!(
                "{e}\n--- input (from {}) ---\n{}",
                seed.name,
                show(&bytes)
            ))
        };
        stats.borrow_mut().tried[index] += 1;
        let result = no_panic("bvh::read_bytes", || bvh::read_bytes(&bytes)).map_err(fail)?;
        if let Ok(loaded) = result {
            stats.borrow_mut().accepted[index] += 1;
            check_accepted(&loaded.clip).map_err(fail)?;
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let stats = stats.into_inner();
    eprintln!(
        "mutants tried per seed {:?}, accepted {:?}",
        stats.tried, stats.accepted
    );
    assert_eq!(
        stats.tried.iter().sum::<usize>(),
        cases,
        "every case must run"
    );
    for (i, seed) in seeds.iter().enumerate() {
        assert!(
            stats.accepted[i] > 0 && stats.accepted[i] < stats.tried[i],
            "seed {}: {} of {} mutants accepted; the mix of mutations is off",
            seed.name,
            stats.accepted[i],
            stats.tried[i]
        );
    }
}
