//! Acceptance tests of the step database on the shared captures: the three
//! sets build without skipped clips, the step counts per label agree with the
//! verified counts of `MANIFEST.md` (table (b)), every step has a correct
//! mirrored twin, and the encodings are deterministic, round-trip and refuse
//! other format versions with a message that says to rebuild.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::Side;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;
use step_db::build::{BuildOptions, BuildReport, build_database};
use step_db::db::{DbError, FORMAT_VERSION, StepDatabase};
use step_db::steps::StepLabel;

const SETS: [&str; 3] = ["cmu-deepmimic", "bandai-namco", "cmu-hahne"];

/// Gait labels of the manifest: compared with "foot-contact onsets".
const GAIT_LABELS: [&str; 8] = [
    "walk",
    "walk-turn",
    "walk-back",
    "run",
    "run-turn",
    "sidestep",
    "start",
    "stop",
];

/// Jump labels of the manifest: compared with "airborne phases" (a jump
/// segment *is* one airborne phase, i.e. one jump step).
const JUMP_LABELS: [&str; 4] = ["jump-two-feet", "jump-one-foot", "hop-one-foot", "leap"];

/// Data labels compared with a manifest label and a column of table (b).
const DATA_LABELS: [(StepLabel, &str, Column); 7] = [
    (StepLabel::Walk, "walk", Column::Onsets),
    (StepLabel::Run, "run", Column::Onsets),
    (StepLabel::SideStep, "sidestep", Column::Onsets),
    (StepLabel::JumpTwoFeet, "jump-two-feet", Column::Airborne),
    (StepLabel::JumpOneFoot, "jump-one-foot", Column::Airborne),
    (StepLabel::Hop, "hop-one-foot", Column::Airborne),
    (StepLabel::Leap, "leap", Column::Airborne),
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Column {
    Onsets,
    Airborne,
}

/// One row of MANIFEST.md table (b).
#[derive(Debug, Clone, Copy)]
struct ManifestRow {
    onsets: usize,
    airborne: usize,
}

impl ManifestRow {
    fn get(&self, c: Column) -> usize {
        match c {
            Column::Onsets => self.onsets,
            Column::Airborne => self.airborne,
        }
    }
}

fn mocap_dir() -> PathBuf {
    mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)")
}

/// Parses table "(b) Frame segments by label" of MANIFEST.md: segment label →
/// (foot-contact onsets, airborne phases). Columns are found by their header.
fn manifest_table_b() -> BTreeMap<String, ManifestRow> {
    let path = mocap_dir().join("MANIFEST.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text
        .lines()
        .skip_while(|l| !l.contains("(b) Frame segments by label"))
        .skip_while(|l| !l.trim_start().starts_with('|'));
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_owned())
            .collect()
    };
    let header = cells(lines.next().expect("table (b) header in MANIFEST.md"));
    let col = |prefix: &str| {
        header
            .iter()
            .position(|h| h.starts_with(prefix))
            .unwrap_or_else(|| panic!("no column `{prefix}` in table (b): {header:?}"))
    };
    let (label_col, onsets_col, airborne_col) = (
        col("segment label"),
        col("foot-contact onsets"),
        col("airborne phases"),
    );
    let mut out = BTreeMap::new();
    for line in lines.take_while(|l| l.trim_start().starts_with('|')) {
        let row = cells(line);
        if row
            .iter()
            .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
        {
            continue; // the |---| separator
        }
        let label = &row[label_col];
        if label.starts_with("**") {
            continue; // the total
        }
        let num = |c: usize| -> usize {
            row[c]
                .parse()
                .unwrap_or_else(|_| panic!("table (b), row `{label}`: bad number `{}`", row[c]))
        };
        out.insert(
            label.clone(),
            ManifestRow {
                onsets: num(onsets_col),
                airborne: num(airborne_col),
            },
        );
    }
    assert!(
        out.len() >= GAIT_LABELS.len() + JUMP_LABELS.len(),
        "table (b) of {} parsed to only {} rows: {out:?}",
        path.display(),
        out.len()
    );
    out
}

struct Built {
    set: &'static str,
    db: StepDatabase,
    report: BuildReport,
}

fn build(set: &str) -> (StepDatabase, BuildReport) {
    let opts = BuildOptions::new(mocap_dir(), set).unwrap();
    build_database(&opts).unwrap_or_else(|e| panic!("building {set}: {e}"))
}

/// The three databases, built once for all tests of this file.
fn built() -> &'static [Built] {
    static BUILT: OnceLock<Vec<Built>> = OnceLock::new();
    BUILT.get_or_init(|| {
        std::thread::scope(|scope| {
            let handles: Vec<_> = SETS
                .iter()
                .map(|&set| scope.spawn(move || (set, build(set))))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    let (set, (db, report)) = h.join().unwrap();
                    Built { set, db, report }
                })
                .collect()
        })
    })
}

fn within_10_percent(ours: usize, theirs: usize) -> bool {
    (ours as f64 - theirs as f64).abs() <= 0.10 * theirs as f64
}

#[test]
fn every_set_builds_without_skipped_clips() {
    for b in built() {
        assert_eq!(b.db.set, b.set);
        assert_eq!(b.db.format_version, FORMAT_VERSION);
        assert!(
            b.db.build.skipped.is_empty(),
            "{}: skipped clips: {:?}",
            b.set,
            b.db.build.skipped
        );
        assert!(!b.db.build.sources.is_empty(), "{}: no sources", b.set);
        assert!(!b.db.steps.is_empty(), "{}: no steps", b.set);
        // Every clip of the set's folder is used.
        let files = mocap_io::data::bvh_files(&mocap_dir().join(b.set)).unwrap();
        assert_eq!(
            b.db.build.sources.len(),
            files.len(),
            "{}: {} sources for {} .bvh files",
            b.set,
            b.db.build.sources.len(),
            files.len()
        );
        let per_source: usize = b.db.build.sources.iter().map(|s| s.steps).sum();
        assert_eq!(per_source * 2, b.db.steps.len(), "{}", b.set);
        eprintln!(
            "{}: {} clips, {} steps ({} originals, {} open), {} touch-downs that are no step",
            b.set,
            b.db.build.sources.len(),
            b.db.steps.len(),
            per_source,
            b.report.open_steps,
            b.report.partial_steps
        );
    }
}

/// Original steps per manifest label and per data label, summed over the sets.
fn counts() -> (BTreeMap<String, usize>, BTreeMap<StepLabel, usize>) {
    let mut by_manifest: BTreeMap<String, usize> = BTreeMap::new();
    let mut by_data: BTreeMap<StepLabel, usize> = BTreeMap::new();
    for b in built() {
        for s in b.db.steps.iter().filter(|s| !s.mirrored) {
            let m = s.manifest_label.clone().unwrap_or_else(|| "(none)".into());
            *by_manifest.entry(m).or_default() += 1;
            *by_data.entry(s.label).or_default() += 1;
        }
    }
    (by_manifest, by_data)
}

#[test]
fn steps_per_manifest_label_match_the_verified_counts() {
    // `stand` is left out on purpose: the verified labels count the two
    // touch-downs of every two-feet jump landing, and weight shifts in place,
    // as onsets of `stand` segments, while our segmentation makes a two-feet
    // landing (both touch-downs within `simultaneous_s`) a single jump step
    // whose manifest label is the jump segment it contains.
    let table = manifest_table_b();
    let (by_manifest, _) = counts();
    let mut failures = Vec::new();
    eprintln!(
        "{:<16} {:>6} {:>9} {:>10}",
        "manifest label", "ours", "MANIFEST", "column"
    );
    for (labels, column, name) in [
        (&GAIT_LABELS[..], Column::Onsets, "onsets"),
        (&JUMP_LABELS[..], Column::Airborne, "airborne"),
    ] {
        for &label in labels {
            let row = table
                .get(label)
                .unwrap_or_else(|| panic!("no row `{label}` in MANIFEST.md table (b)"));
            let theirs = row.get(column);
            let ours = by_manifest.get(label).copied().unwrap_or(0);
            eprintln!("{label:<16} {ours:>6} {theirs:>9} {name:>10}");
            if !within_10_percent(ours, theirs) {
                failures.push(format!("{label}: ours {ours}, MANIFEST {name} {theirs}"));
            }
        }
    }
    for (label, n) in &by_manifest {
        if !GAIT_LABELS.contains(&label.as_str()) && !JUMP_LABELS.contains(&label.as_str()) {
            eprintln!("{label:<16} {n:>6} {:>9} {:>10}", "-", "(excluded)");
        }
    }
    assert!(
        failures.is_empty(),
        "manifest-label counts off by more than 10%: {failures:?}"
    );
}

#[test]
fn steps_per_data_label_match_the_verified_counts() {
    let table = manifest_table_b();
    let (_, by_data) = counts();
    eprintln!("{:<20} {:>6}", "data label", "ours");
    for label in StepLabel::ALL {
        eprintln!(
            "{:<20} {:>6}",
            label.name(),
            by_data.get(&label).copied().unwrap_or(0)
        );
    }
    let mut failures = Vec::new();
    eprintln!(
        "{:<16} {:>6} {:>16} {:>9}",
        "data label", "ours", "MANIFEST label", "MANIFEST"
    );
    for (label, manifest, column) in DATA_LABELS {
        let theirs = table
            .get(manifest)
            .unwrap_or_else(|| panic!("no row `{manifest}` in MANIFEST.md table (b)"))
            .get(column);
        let ours = by_data.get(&label).copied().unwrap_or(0);
        eprintln!("{:<16} {ours:>6} {manifest:>16} {theirs:>9}", label.name());
        if !within_10_percent(ours, theirs) {
            failures.push(format!(
                "{}: ours {ours}, MANIFEST {manifest} {theirs}",
                label.name()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "data-label counts off by more than 10%: {failures:?}"
    );
}

/// Each step's `join_accel` is the largest joint acceleration of its
/// source clip (mirrored for a mirrored step) at the frames played next to
/// its joins; twins agree where the skeleton is symmetric (a reflection
/// keeps lengths), and the database's `frame_accel_p99` is that of every
/// frame of the clips it read.
#[test]
fn join_accelerations_are_measured_on_the_source_clips() {
    type Positions = mocap_io::fk::ClipPositions;
    for b in built() {
        let db = &b.db;
        let p99 = db.frame_accel_p99;
        assert!(p99.is_finite() && p99 > 0.0, "{}: p99 {p99}", b.set);
        let mut peaks = Vec::new();
        let mut clips: BTreeMap<&str, (f64, [Positions; 2])> = BTreeMap::new();
        for src in &db.build.sources {
            let path = mocap_dir().join(&src.path);
            let mut clip = mocap_io::bvh::read_file(path).unwrap().clip;
            clip.scale_lengths(src.unit.metres_per_unit()).unwrap();
            let p = Positions::compute(&clip);
            let mirrored = Positions::compute(&db.mirror.mirror_clip(&clip).unwrap());
            let per_s2 = 1.0 / (clip.frame_time() * clip.frame_time());
            peaks.extend((1..p.frames() - 1).map(|f| p.peak_acceleration(f).unwrap().0 * per_s2));
            clips.insert(src.path.as_str(), (per_s2, [p, mirrored]));
        }
        let whole = mocap_io::summary::percentile(&peaks, 0.99);
        assert!(
            (whole - p99).abs() < 1e-9 * p99,
            "{}: {p99} against {whole}",
            b.set
        );
        let symmetric = db.mirror.asymmetry(&db.skeleton) < 1e-9;
        let mut over = 0;
        for s in &db.steps {
            let (per_s2, p) = &clips[s.clip.as_str()];
            let p = &p[usize::from(s.mirrored)];
            let touchdown = (s.p_end.start.max(0) as usize).min(s.frames.len());
            let first = (0..touchdown)
                .find(|&f| s.contacts.in_contact(s.support, f))
                .unwrap_or(0);
            let frames: Vec<usize> = step_db::steps::join_frames(first, touchdown).collect();
            assert!(frames.len() <= 5 && frames.iter().all(|&f| f >= first && f < touchdown));
            let want = frames
                .iter()
                .filter_map(|&f| p.peak_acceleration(s.frames.start + f))
                .map(|(a, _)| a * per_s2)
                .fold(0.0, f64::max);
            let what = format!("{}: step {} ({} {:?})", b.set, s.id, s.clip, s.frames);
            assert!(
                (s.join_accel - want).abs() < 1e-9 * want.max(1.0),
                "{what}: {} against {want}",
                s.join_accel
            );
            let twin = db.steps[s.twin].join_accel;
            assert!(
                !symmetric || (s.join_accel - twin).abs() <= 1e-6 * want.max(1.0),
                "{what}: {} against its twin's {twin}",
                s.join_accel
            );
            over += usize::from(!s.mirrored && s.join_accel > 1.2 * p99);
        }
        println!(
            "{}: p99 {p99:.1} m/s², {over} steps over 1.2× at their joins (symmetric: {symmetric})",
            b.set
        );
    }
}

#[test]
fn join_frames_are_three_after_the_join_in_and_two_before_the_join_out() {
    use step_db::steps::join_frames;
    assert_eq!(join_frames(0, 10).collect::<Vec<_>>(), [0, 1, 2, 8, 9]);
    assert_eq!(join_frames(4, 10).collect::<Vec<_>>(), [4, 5, 6, 8, 9]);
    assert_eq!(join_frames(0, 4).collect::<Vec<_>>(), [0, 1, 2, 3]);
    assert_eq!(join_frames(3, 5).collect::<Vec<_>>(), [3, 4]);
    assert_eq!(join_frames(0, 0).count(), 0);
}

#[test]
fn every_step_has_a_mirrored_twin() {
    // All violations of all sets are collected, then reported together.
    let mut bad: Vec<String> = Vec::new();
    for b in built() {
        let db = &b.db;
        let steps = &db.steps;
        let originals = steps.iter().filter(|s| !s.mirrored).count();
        assert_eq!(originals * 2, steps.len(), "{}", b.set);
        let joints = db.skeleton.joint_count();
        let mut worst_lateral: f64 = 0.0;
        let mut worst_other: f64 = 0.0;
        let mut bad_twins = 0;
        for (i, s) in steps.iter().enumerate() {
            assert_eq!(s.id, i, "{}: step ids are indices", b.set);
            assert!(
                s.twin < steps.len(),
                "{}: step {i} twin out of range",
                b.set
            );
            assert_ne!(s.twin, i, "{}: step {i} is its own twin", b.set);
            let t = &steps[s.twin];
            let what = format!(
                "{}: step {i} ({} frames {}..={}, {}) / twin {}",
                b.set, s.clip, s.frames.start, s.frames.end, s.label, t.id
            );
            // Links, clip and frames.
            assert_eq!(t.twin, i, "{what}: twin link is not mutual");
            assert_eq!(t.clip, s.clip, "{what}");
            assert_eq!(t.frames, s.frames, "{what}");
            assert_ne!(t.mirrored, s.mirrored, "{what}");
            assert_eq!(t.p_sup.foot, t.support, "{what}");
            // Sides, label and foot configurations (reported, not fatal here,
            // so that every wrong twin shows up).
            let mut wrong = Vec::new();
            if t.support != s.support.other() {
                wrong.push(format!("support {:?} / twin {:?}", s.support, t.support));
            }
            if t.action != s.action.other() {
                wrong.push(format!("action {:?} / twin {:?}", s.action, t.action));
            }
            if t.label != s.label {
                wrong.push(format!("label {} / twin {}", s.label, t.label));
            }
            if t.takeoff != s.takeoff.mirrored() || t.landing != s.landing.mirrored() {
                wrong.push(format!(
                    "take-off/landing {:?}/{:?} / twin {:?}/{:?}",
                    s.takeoff, s.landing, t.takeoff, t.landing
                ));
            }
            if (t.p_end.start, t.p_end.end) != (s.p_end.start, s.p_end.end) {
                wrong.push(format!(
                    "p_end frames {}..={} / twin {}..={}",
                    s.p_end.start, s.p_end.end, t.p_end.start, t.p_end.end
                ));
            }
            if t.p_start.is_some() != s.p_start.is_some() {
                wrong.push("p_start present in one of the two".into());
            }
            // The support frame is +Z along the support heading, +Y up: the
            // lateral axis is local X, which the reflection negates. Exact up
            // to rounding for symmetric skeletons; where partner bones differ
            // in length (the CMU subject of cmu-hahne, 1.6 cm), the twin keeps
            // the skeleton's own bones, so its feet land up to a few times
            // that difference away from the exact reflection.
            let tol = 1e-6 + 3.0 * b.report.mirror_asymmetry_m;
            let (a, m) = (s.p_end.position, t.p_end.position);
            let lateral = (a.x + m.x).abs();
            // Worst errors over the twins whose sides are right (a twin with
            // the wrong support foot has a different support frame).
            let sides_ok = wrong.is_empty();
            if sides_ok {
                worst_lateral = worst_lateral.max(lateral);
            }
            if lateral >= tol {
                wrong.push(format!(
                    "p_end lateral {:.6} / twin {:.6} (|sum| {lateral:.3e} m)",
                    a.x, m.x
                ));
            }
            // Height and forward coordinate are kept (an exact reflection).
            let other = (a.y - m.y).abs().max((a.z - m.z).abs());
            if sides_ok {
                worst_other = worst_other.max(other);
            }
            if other >= tol {
                wrong.push(format!(
                    "p_end height/forward ({:.6}, {:.6}) / twin ({:.6}, {:.6})",
                    a.y, a.z, m.y, m.z
                ));
            }
            if !wrong.is_empty() && !s.mirrored {
                bad_twins += 1;
                bad.push(format!("{what}: {}", wrong.join("; ")));
            }
            // Sizes of the motion.
            let mo = &s.motion;
            assert_eq!(mo.frames, s.frames.len(), "{what}: motion frames");
            assert_eq!(mo.root_translation.len(), mo.frames, "{what}");
            assert_eq!(mo.root_rotation.len(), mo.frames, "{what}");
            assert_eq!(mo.rotations.len(), mo.frames * (joints - 1), "{what}");
            assert_eq!(
                mo.translations.len(),
                mo.frames * db.translated_joints.len(),
                "{what}"
            );
            assert_eq!(s.contacts.frames, mo.frames, "{what}: contact frames");
            assert!(mo.frame_time.is_finite() && mo.frame_time > 0.0, "{what}");
            let source = db
                .build
                .sources
                .iter()
                .find(|src| src.path == s.clip)
                .unwrap_or_else(|| panic!("{what}: clip not among the sources"));
            assert!(
                s.frames.end < source.frames,
                "{what}: frames beyond the clip"
            );
            assert!(
                (1.0 / mo.frame_time - source.fps).abs() < 1e-3 * source.fps,
                "{what}: frame time {} for a {} fps clip",
                mo.frame_time,
                source.fps
            );
            for side in [Side::Left, Side::Right] {
                for iv in s.contacts.foot(side) {
                    assert!(iv.start <= iv.end && iv.end < mo.frames, "{what}");
                }
            }
        }
        eprintln!(
            "{}: {bad_twins} of {originals} twins wrong; worst p_end mirror error of the others: lateral \
             {worst_lateral:.3e} m, height/forward {worst_other:.3e} m (skeleton asymmetry {:.4} m)",
            b.set, b.report.mirror_asymmetry_m
        );
    }
    assert!(
        bad.is_empty(),
        "{} steps have a wrong twin:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn building_twice_gives_identical_bytes() {
    let first = built().iter().find(|b| b.set == "cmu-deepmimic").unwrap();
    let (again, _) = build("cmu-deepmimic");
    let (a, b) = (first.db.to_binary().unwrap(), again.to_binary().unwrap());
    assert!(
        a == b,
        "binary encodings differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
    let (a, b) = (first.db.to_ron().unwrap(), again.to_ron().unwrap());
    assert!(
        a == b,
        "RON encodings differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
}

#[test]
fn ron_and_binary_round_trip() {
    for b in built() {
        let db = &b.db;
        let bin = db.to_binary().unwrap();
        let back = StepDatabase::from_binary(&bin, "mem.stepdb").unwrap();
        assert!(
            back == *db,
            "{}: binary round trip changed the database",
            b.set
        );
        assert!(
            back.to_binary().unwrap() == bin,
            "{}: binary re-encoding",
            b.set
        );

        let ron = db.to_ron().unwrap();
        let back = StepDatabase::from_ron(&ron, "mem.ron").unwrap();
        assert!(
            back == *db,
            "{}: RON round trip changed the database",
            b.set
        );
        assert!(back.to_ron().unwrap() == ron, "{}: RON re-encoding", b.set);
        eprintln!(
            "{}: binary {} bytes, RON {} bytes",
            b.set,
            bin.len(),
            ron.len()
        );
    }
}

#[test]
fn save_and_load_through_files() {
    let db = &built().iter().find(|b| b.set == "cmu-hahne").unwrap().db;
    let dir = tempfile::tempdir().unwrap();
    for name in ["db.stepdb", "db.ron", "DB.RON"] {
        let path = dir.path().join(name);
        db.save(&path).unwrap();
        let back = StepDatabase::load(&path).unwrap();
        assert!(back == *db, "{name}: load(save(db)) != db");
    }
    let text = std::fs::read(dir.path().join("db.ron")).unwrap();
    assert!(text.starts_with(b"("), "a .ron path gets the RON encoding");
    let bin = std::fs::read(dir.path().join("db.stepdb")).unwrap();
    assert!(
        bin.starts_with(b"STEPWDB\0"),
        "other paths get the binary encoding"
    );
    // A binary database is recognised whatever the file is called.
    let misnamed = dir.path().join("binary.ron");
    std::fs::write(&misnamed, &bin).unwrap();
    assert!(StepDatabase::load(&misnamed).unwrap() == *db);
    // Garbage files are not databases.
    for name in ["garbage.ron", "garbage.stepdb"] {
        let path = dir.path().join(name);
        std::fs::write(&path, b"hello, world").unwrap();
        match StepDatabase::load(&path) {
            Err(DbError::NotADatabase { .. }) => {}
            other => panic!("{name}: expected NotADatabase, got {:?}", other.err()),
        }
    }
    match StepDatabase::load(&dir.path().join("missing.stepdb")) {
        Err(DbError::Io { .. }) => {}
        other => panic!("missing file: expected Io, got {:?}", other.err()),
    }
}

fn assert_version_error(r: Result<StepDatabase, DbError>, found: u32, what: &str) {
    let e = match r {
        Err(e) => e,
        Ok(_) => panic!("{what}: a database of version {found} was accepted"),
    };
    let DbError::Version {
        found: f, expected, ..
    } = &e
    else {
        panic!("{what}: expected DbError::Version, got {e:?}");
    };
    assert_eq!(*f, found, "{what}");
    assert_eq!(*expected, FORMAT_VERSION, "{what}");
    let msg = e.to_string();
    assert!(
        msg.contains("build-db") && msg.to_lowercase().contains("rebuild"),
        "{what}: the message must say to rebuild with build-db: {msg}"
    );
    assert!(msg.contains(&found.to_string()), "{what}: {msg}");
}

#[test]
fn other_format_versions_are_refused_with_a_rebuild_message() {
    let db = &built()
        .iter()
        .find(|b| b.set == "cmu-deepmimic")
        .unwrap()
        .db;
    let bin = db.to_binary().unwrap();
    assert_eq!(&bin[8..12], &FORMAT_VERSION.to_le_bytes());
    for v in [
        FORMAT_VERSION + 1,
        FORMAT_VERSION.wrapping_sub(1),
        0,
        u32::MAX,
    ] {
        if v == FORMAT_VERSION {
            continue;
        }
        let mut patched = bin.clone();
        patched[8..12].copy_from_slice(&v.to_le_bytes());
        assert_version_error(
            StepDatabase::from_binary(&patched, "old.stepdb"),
            v,
            &format!("binary version {v}"),
        );
    }
    let ron = db.to_ron().unwrap();
    let field = format!("format_version: {FORMAT_VERSION},");
    assert!(ron.contains(&field), "RON has no `{field}`");
    let v = FORMAT_VERSION + 1;
    let patched = ron.replacen(&field, &format!("format_version: {v},"), 1);
    assert_version_error(
        StepDatabase::from_ron(&patched, "old.ron"),
        v,
        "RON version",
    );
    // A version mismatch is reported even when the rest no longer decodes
    // (a future layout): the version is checked first.
    let mut future = bin[..12].to_vec();
    future[8..12].copy_from_slice(&v.to_le_bytes());
    future.extend_from_slice(&[0xff; 7]);
    assert_version_error(
        StepDatabase::from_binary(&future, "new.stepdb"),
        v,
        "binary of a future layout",
    );
}

#[test]
fn garbage_and_truncated_input_are_errors() {
    let db = &built().iter().find(|b| b.set == "cmu-hahne").unwrap().db;
    let bin = db.to_binary().unwrap();
    for garbage in [
        &b""[..],
        b"STEPWDB",
        b"not a database at all",
        b"\x89PNG\r\n\x1a\n0000",
        &bin[1..],
    ] {
        match StepDatabase::from_binary(garbage, "x.stepdb") {
            Err(DbError::NotADatabase { .. }) => {}
            other => panic!("{garbage:?}: expected NotADatabase, got {:?}", other.err()),
        }
    }
    // Truncated anywhere: an error, never a panic.
    let n = bin.len();
    let mut cuts: Vec<usize> = vec![8, 9, 11, 12, 13, 20, 100, 1000, n / 3, n / 2, n - 2, n - 1];
    cuts.extend((1..64).map(|k| k * n / 64));
    for cut in cuts.into_iter().filter(|&c| c < n) {
        let r = std::panic::catch_unwind(|| StepDatabase::from_binary(&bin[..cut], "cut.stepdb"));
        match r {
            Ok(Err(_)) => {}
            Ok(Ok(_)) => panic!("a binary cut at {cut} of {n} bytes was accepted"),
            Err(_) => panic!("a binary cut at {cut} of {n} bytes panicked"),
        }
    }
    // Trailing bytes are an error too.
    let mut longer = bin.clone();
    longer.push(0);
    assert!(StepDatabase::from_binary(&longer, "long.stepdb").is_err());
    // RON: text without a top-level `format_version` is not a database;
    // a truncated RON database is an error.
    let ron = db.to_ron().unwrap();
    for text in ["", "garbage", "(a: 1)"] {
        match StepDatabase::from_ron(text, "x.ron") {
            Err(DbError::NotADatabase { .. }) => {}
            other => panic!("RON `{text}`: expected NotADatabase, got {:?}", other.err()),
        }
    }
    for cut in [ron.len() / 2, ron.len() - 3] {
        let r = StepDatabase::from_ron(&ron[..cut], "cut.ron");
        let e = r
            .err()
            .unwrap_or_else(|| panic!("RON cut at {cut} accepted"));
        eprintln!("RON cut at {cut} of {} bytes: {e}", ron.len());
    }
}

#[test]
fn the_build_report_table_shows_the_label_counts() {
    for b in built() {
        let table = b.report.table(&b.db);
        assert_eq!(b.report.per_label, b.db.label_counts(), "{}", b.set);
        let mut expected: BTreeMap<StepLabel, (usize, usize)> = BTreeMap::new();
        for s in &b.db.steps {
            let e = expected.entry(s.label).or_default();
            if s.mirrored {
                e.1 += 1;
            } else {
                e.0 += 1;
            }
        }
        assert_eq!(b.report.per_label, expected, "{}", b.set);
        let rows: Vec<Vec<&str>> = table
            .lines()
            .map(|l| l.split_whitespace().collect())
            .collect();
        let has_row = |cells: &[String]| {
            rows.iter()
                .any(|r| r.len() == cells.len() && r.iter().zip(cells).all(|(a, b)| a == b))
        };
        let (mut all_a, mut all_b) = (0, 0);
        for (label, &(a, m)) in &b.report.per_label {
            let cells = [
                label.name().to_owned(),
                a.to_string(),
                m.to_string(),
                (a + m).to_string(),
            ];
            assert!(has_row(&cells), "{}: no row {cells:?} in\n{table}", b.set);
            all_a += a;
            all_b += m;
        }
        let cells = [
            "all".to_owned(),
            all_a.to_string(),
            all_b.to_string(),
            (all_a + all_b).to_string(),
        ];
        assert!(
            has_row(&cells),
            "{}: no total row {cells:?} in\n{table}",
            b.set
        );
        for (label, n) in &b.report.per_manifest_label {
            let cells = [label.clone(), n.to_string()];
            assert!(
                has_row(&cells),
                "{}: no manifest row {cells:?} in\n{table}",
                b.set
            );
        }
        // The manifest-label counts of the report are those of the records.
        let mut per_manifest: BTreeMap<String, usize> = BTreeMap::new();
        for s in b.db.steps.iter().filter(|s| !s.mirrored) {
            if let Some(l) = &s.manifest_label {
                *per_manifest.entry(l.clone()).or_default() += 1;
            }
        }
        assert_eq!(b.report.per_manifest_label, per_manifest, "{}", b.set);
        eprintln!("== {} ==\n{table}", b.set);
    }
}
