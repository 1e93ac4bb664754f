//! `stepwise footprints`, `stepwise build-db` and `stepwise db-info` on the
//! shared captures: one footprint per plant, alternating feet and plausible
//! step lengths in walks and runs, mirror symmetry, and clear errors.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::stepwise;

use mocap_io::{FootJoints, Side};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Output;
use step_db::contact::{ContactDetector, SoleTracks, VelocityHeightDetector};
use step_db::footprint::{Footprint, FootprintFile};
use step_db::manifest::DataManifest;
use step_db::mirror::MirrorMap;

fn mocap() -> PathBuf {
    mocap_io::data::mocap_dir(None).unwrap_or_else(|e| panic!("{e}"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn temp() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("stepwise-footprints-")
        .tempdir()
        .expect("temp dir")
}

/// `path` relative to the capture folder, `/`-separated.
fn relative(dir: &Path, path: &Path) -> String {
    path.strip_prefix(dir)
        .expect("below the capture folder")
        .to_string_lossy()
        .replace('\\', "/")
}

/// Runs `stepwise footprints CLIP --out OUT` and reads the result.
fn run_footprints(clip: &Path, out: &Path) -> FootprintFile {
    let o = stepwise([
        OsStr::new("footprints"),
        clip.as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    assert!(
        o.status.success(),
        "stepwise footprints {} failed: {}",
        clip.display(),
        stderr(&o)
    );
    FootprintFile::read(out).unwrap_or_else(|e| panic!("{e}"))
}

/// The plants the library finds in a clip, as `build.rs` does: read, scale
/// to metres, detect the feet, then the default detector on the sole tracks.
/// Returns `(foot, first contact frame)` of every contact interval of either
/// foot, sorted by frame then foot, and the frame time.
fn library_plants(path: &Path) -> (Vec<(usize, bool)>, f64) {
    let mut clip = mocap_io::bvh::read_file(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .clip;
    let summary = mocap_io::summary::summarize(&clip, &Default::default());
    assert!(summary.feet_error.is_none(), "{}", path.display());
    assert_eq!(summary.up_axis.as_deref(), Some("+Y"), "{}", path.display());
    clip.scale_lengths(summary.metres_per_unit)
        .unwrap_or_else(|e| panic!("{e}"));
    let feet = FootJoints::detect(clip.skeleton()).unwrap_or_else(|e| panic!("{e}"));
    let soles = SoleTracks::from_clip(&clip, &feet);
    let contacts = VelocityHeightDetector::default().detect(&soles);
    let mut out: Vec<(usize, bool)> = [Side::Left, Side::Right]
        .into_iter()
        .flat_map(|side| {
            contacts
                .foot(side)
                .iter()
                .map(move |i| (i.start, side == Side::Right))
        })
        .collect();
    out.sort_unstable();
    (out, clip.frame_time())
}

fn horizontal_distance(a: &Footprint, b: &Footprint) -> f64 {
    let (p, q) = (a.position, b.position);
    (p[0] - q[0]).hypot(p[2] - q[2])
}

/// |a − b| for angles in degrees, wrapped to [0, 180].
fn angle_between_deg(a: f64, b: f64) -> f64 {
    (((a - b).rem_euclid(360.0) + 180.0).rem_euclid(360.0) - 180.0).abs()
}

#[test]
fn every_clip_gets_one_footprint_per_plant() {
    let dir = mocap();
    let files = mocap_io::data::bvh_files(&dir).expect("list mocap");
    for set in ["bandai-namco/", "cmu-deepmimic/", "cmu-hahne/"] {
        assert!(
            files.iter().any(|f| relative(&dir, f).starts_with(set)),
            "no clip of {set} in {}",
            dir.display()
        );
    }
    let tmp = temp();
    let mut problems = Vec::new();
    for path in &files {
        let rel = relative(&dir, path);
        let out = tmp.path().join("footprints.json");
        std::fs::remove_file(&out).ok();
        let o = stepwise([
            OsStr::new("footprints"),
            path.as_os_str(),
            OsStr::new("--out"),
            out.as_os_str(),
        ]);
        if !o.status.success() {
            problems.push(format!("{rel}: stepwise footprints failed: {}", stderr(&o)));
            continue;
        }
        let file = match FootprintFile::read(&out) {
            Ok(f) => f,
            Err(e) => {
                problems.push(format!("{rel}: {e}"));
                continue;
            }
        };
        let (plants, frame_time) = library_plants(path);
        let prints = &file.footprints;
        println!(
            "{rel}: {} footprints, {} plants",
            prints.len(),
            plants.len()
        );
        if prints.len() != plants.len() {
            problems.push(format!(
                "{rel}: {} footprints but the library finds {} plants",
                prints.len(),
                plants.len()
            ));
        }
        let mut last = f64::NEG_INFINITY;
        let mut got = Vec::with_capacity(prints.len());
        for (i, f) in prints.iter().enumerate() {
            let Some(t) = f.time else {
                problems.push(format!("{rel}: footprint {i} has no time"));
                continue;
            };
            if t < last {
                problems.push(format!(
                    "{rel}: footprint {i} at {t} s is earlier than the previous one at {last} s"
                ));
            }
            last = t;
            let frame = (t / frame_time).round();
            if (frame * frame_time - t).abs() > 1e-9 {
                problems.push(format!("{rel}: footprint {i} time {t} s is not on a frame"));
            }
            got.push((frame as usize, f.foot == Side::Right));
        }
        got.sort_unstable();
        // One footprint per plant: the same feet starting at the same frames.
        if got.len() == plants.len() && got != plants {
            problems.push(format!(
                "{rel}: footprints (frame, right?) {got:?} are not the plants {plants:?}"
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn walks_and_runs_alternate_feet_with_plausible_step_lengths() {
    // Every capture folder: the manifest names clips of ../shared/mocap-extra too.
    let roots = mocap_io::data::mocap_roots(&[]).unwrap_or_else(|e| panic!("{e}"));
    let manifest = DataManifest::shared().expect("manifest");
    let tmp = temp();
    let mut problems = Vec::new();
    let mut checked = 0;
    for clip in manifest
        .clips
        .iter()
        .filter(|c| c.behaviour == "walk" || c.behaviour == "run")
    {
        let walk = clip.behaviour == "walk";
        let range = if walk { 0.4..=1.0 } else { 0.8..=2.0 };
        // The manifest declares 08_07 a walk with an exaggerated stride: its
        // steps are longer than a normal walk's, so their lengths are only
        // printed (the feet must still alternate).
        let exempt = clip.file == "cmu-deepmimic/08_07.bvh";
        let out = tmp.path().join("footprints.json");
        let path = roots.resolve(&clip.file).unwrap_or_else(|e| panic!("{e}"));
        let file = run_footprints(&path, &out);
        let prints = &file.footprints;
        if prints.len() < 3 {
            problems.push(format!(
                "{}: only {} footprints in a {}",
                clip.file,
                prints.len(),
                clip.behaviour
            ));
            continue;
        }
        let mut lengths = Vec::new();
        for (i, pair) in prints.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            // A clip whose segments name a start or a stop (the runs of
            // mocap-extra set off from standing and stop, some with a hop)
            // is checked only where it is at its behaviour: the step's
            // touch-down inside a segment of that label.
            let in_behaviour = b.time.is_some_and(|t| {
                let frame = (t * clip.fps).round() as usize;
                clip.segments.is_empty()
                    || clip
                        .segments
                        .iter()
                        .any(|g| g.label == clip.behaviour && (g.start..=g.end).contains(&frame))
            });
            if a.foot == b.foot && in_behaviour {
                problems.push(format!(
                    "{}: footprints {i} and {} are both {:?} (times {:?}, {:?})",
                    clip.file,
                    i + 1,
                    a.foot,
                    a.time,
                    b.time
                ));
            }
            // Two footprints that both start at frame 0 are the initial
            // double support (both feet already down), not a step: only
            // pairs whose later footprint starts after frame 0 are steps.
            if b.time.is_some_and(|t| t > 0.0) && in_behaviour {
                let d = horizontal_distance(a, b);
                lengths.push(d);
                if !exempt && !range.contains(&d) {
                    problems.push(format!(
                        "{}: step {i}→{} ({:?} at {:?} s → {:?} at {:?} s) is {d:.3} m, outside {:?} m for a {}",
                        clip.file,
                        i + 1,
                        a.foot,
                        a.time,
                        b.foot,
                        b.time,
                        range,
                        clip.behaviour
                    ));
                }
            }
        }
        let min = lengths.iter().copied().fold(f64::INFINITY, f64::min);
        let max = lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "{:<48} {:<4} {:>2} footprints, step length {min:.3}–{max:.3} m{}",
            clip.file,
            clip.behaviour,
            prints.len(),
            if exempt {
                format!(
                    " (exaggerated stride, not checked: {})",
                    lengths
                        .iter()
                        .map(|d| format!("{d:.3}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            }
        );
        if lengths.is_empty() {
            problems.push(format!("{}: no step after frame 0", clip.file));
        }
        checked += 1;
    }
    assert!(
        checked >= 20,
        "only {checked} walks and runs in the manifest"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Mirrors a clip into a temporary BVH, runs `stepwise footprints` on both
/// and compares. Returns the number of footprints and the worst position
/// (m) and heading (degrees) differences, or what did not match.
fn mirror_check(dir: &Path, rel: &str, tmp: &Path) -> Result<(usize, f64, f64), Vec<String>> {
    let path = dir.join(rel);
    let clip = mocap_io::bvh::read_file(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .clip;
    let map = MirrorMap::new(clip.skeleton()).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let mirrored = map
        .mirror_clip(&clip)
        .unwrap_or_else(|e| panic!("{rel}: {e}"));
    let mirrored_path = tmp.join("mirrored.bvh");
    mocap_io::bvh::write_file(&mirrored, &mirrored_path).unwrap_or_else(|e| panic!("{e}"));
    let a = run_footprints(&path, &tmp.join("original.json")).footprints;
    let b = run_footprints(&mirrored_path, &tmp.join("mirrored.json")).footprints;
    if a.len() != b.len() {
        return Err(vec![format!(
            "{rel}: {} footprints, mirrored {}",
            a.len(),
            b.len()
        )]);
    }
    // (position difference m, heading difference deg) of a mirrored
    // footprint `m` against the mirror image of original `o`: the mirror is
    // the plane x = 0, so x is negated; forward = (sin h, 0, cos h), so the
    // heading is negated.
    let diff = |o: &Footprint, m: &Footprint| {
        let want = [-o.position[0], o.position[1], o.position[2]];
        let d = (0..3)
            .map(|k| (want[k] - m.position[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        (d, angle_between_deg(-o.heading_deg, m.heading_deg))
    };
    let same_time = |o: &Footprint, m: &Footprint| match (o.time, m.time) {
        (Some(x), Some(y)) => (x - y).abs() < 1e-9,
        _ => false,
    };
    let matches = |o: &Footprint, m: &Footprint| {
        let (d, h) = diff(o, m);
        o.foot.other() == m.foot && same_time(o, m) && d <= 0.01 && h <= 2.0
    };
    let (mut worst_d, mut worst_h) = (0.0_f64, 0.0_f64);
    let mut used = vec![false; a.len()];
    let mut problems = Vec::new();
    for (i, m) in b.iter().enumerate() {
        // The same place in the order, or another footprint with the same
        // time (ties may come in the other order).
        let j = std::iter::once(i)
            .chain((0..a.len()).filter(|&j| j != i && same_time(&a[j], m)))
            .find(|&j| !used[j] && matches(&a[j], m));
        match j {
            Some(j) => {
                used[j] = true;
                let (d, h) = diff(&a[j], m);
                worst_d = worst_d.max(d);
                worst_h = worst_h.max(h);
            }
            None => {
                let (d, h) = diff(&a[i], m);
                problems.push(format!(
                    "{rel}: mirrored footprint {i} {m:?} is not the mirror of {:?} (position off by {d:.4} m, heading by {h:.2}°) nor of another footprint at the same time",
                    a[i]
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok((a.len(), worst_d, worst_h))
    } else {
        Err(problems)
    }
}

#[test]
fn mirrored_clips_give_mirrored_footprints() {
    let dir = mocap();
    let tmp = temp();
    let mut problems = Vec::new();
    for rel in [
        "bandai-namco/dataset-2_walk_normal_001.bvh",
        "cmu-deepmimic/127_06.bvh",
        "cmu-deepmimic/13_11.bvh",
    ] {
        match mirror_check(&dir, rel, tmp.path()) {
            Ok((n, d, h)) => {
                println!("{rel}: {n} footprints; worst mirror difference {d:.2e} m, {h:.2e}°");
            }
            Err(p) => problems.extend(p),
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn footprint_paths_need_a_known_extension() {
    let tmp = temp();
    // Reading: valid JSON under an unknown extension.
    let yaml = tmp.path().join("steps.yaml");
    std::fs::write(
        &yaml,
        r#"{"footprints": [{"foot": "left", "position": [0, 0, 0], "heading_deg": 0}]}"#,
    )
    .expect("write");
    let e = FootprintFile::read(&yaml)
        .expect_err("a .yaml footprint file")
        .to_string();
    assert!(
        e.contains("steps.yaml") && e.contains(".json or .ron"),
        "unclear error: {e}"
    );
    // Writing.
    let txt = tmp.path().join("steps.txt");
    let e = FootprintFile::default()
        .write(&txt)
        .expect_err("a .txt footprint file")
        .to_string();
    assert!(
        e.contains("steps.txt") && e.contains(".json or .ron"),
        "unclear error: {e}"
    );
    assert!(!txt.exists());
    // The command.
    let clip = mocap().join("cmu-deepmimic/07_03.bvh");
    let o = stepwise([
        OsStr::new("footprints"),
        clip.as_os_str(),
        OsStr::new("--out"),
        txt.as_os_str(),
    ]);
    assert!(!o.status.success(), "a .txt output was accepted");
    let e = stderr(&o);
    assert!(
        e.contains("steps.txt") && e.contains(".json or .ron"),
        "unclear error: {e}"
    );
    assert!(!txt.exists());
    // Both known extensions work, in any case.
    for name in ["steps.json", "steps.RON"] {
        let out = tmp.path().join(name);
        let f = run_footprints(&clip, &out);
        assert!(!f.footprints.is_empty(), "{name}");
    }
}

#[test]
fn footprints_of_a_malformed_bvh_name_the_file_and_line() {
    let tmp = temp();
    let cases = [
        // The OFFSET on line 4 has two numbers.
        (
            "bad-hierarchy.bvh",
            "HIERARCHY\nROOT a\n{\n\tOFFSET 0 0\n}\n",
            4,
        ),
        // A word among the numbers of the second frame, on line 15.
        (
            "bad-motion.bvh",
            "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.033333\n0 0 0 0 0 0\n0 0 0 zero 0 0\n",
            15,
        ),
    ];
    for (name, text, line) in cases {
        let bad = tmp.path().join(name);
        std::fs::write(&bad, text).expect("write");
        let out = tmp.path().join("never.json");
        let o = stepwise([
            OsStr::new("footprints"),
            bad.as_os_str(),
            OsStr::new("--out"),
            out.as_os_str(),
        ]);
        assert!(!o.status.success(), "{name} was accepted");
        let e = stderr(&o);
        assert!(e.contains(&format!("{name}: line {line}:")), "{name}: {e}");
        assert!(!out.exists(), "{name} left {}", out.display());
    }
    // Nothing but the inputs is left behind (no temporary output files).
    let mut left: Vec<String> = std::fs::read_dir(tmp.path())
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["bad-hierarchy.bvh", "bad-motion.bvh"]);
}

#[test]
fn db_info_rejects_garbage_and_names_missing_files() {
    let tmp = temp();
    let garbage: Vec<u8> = (0..300u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    for name in ["garbage.stepdb", "garbage", "empty.stepdb"] {
        let path = tmp.path().join(name);
        let bytes: &[u8] = if name.starts_with("empty") {
            &[]
        } else {
            &garbage
        };
        std::fs::write(&path, bytes).expect("write");
        let o = stepwise([OsStr::new("db-info"), path.as_os_str()]);
        assert!(!o.status.success(), "{name} was accepted");
        let e = stderr(&o);
        assert!(
            e.contains(name) && e.contains("not a stepwise step database"),
            "{name}: {e}"
        );
    }
    let missing = tmp.path().join("missing.stepdb");
    let o = stepwise([OsStr::new("db-info"), missing.as_os_str()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("missing.stepdb"), "{e}");
}

#[test]
fn db_info_on_a_garbage_ron_file_says_it_is_not_a_database() {
    let tmp = temp();
    let path = tmp.path().join("garbage.ron");
    std::fs::write(&path, "hello, this is not a database\n").expect("write");
    let o = stepwise([OsStr::new("db-info"), path.as_os_str()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("garbage.ron") && e.contains("not a stepwise"),
        "a garbage .ron file is not reported as not a stepwise database: {e}"
    );
}

/// Rows `label original mirrored [total]` of a table, from the line after
/// the header that starts with `header` to the first line that is not a row.
fn label_rows(text: &str, header: &str) -> Vec<(String, Vec<usize>)> {
    text.lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(1)
        .map_while(|l| {
            let mut cells = l.split_whitespace();
            let name = cells.next()?.to_owned();
            let numbers: Option<Vec<usize>> = cells.map(|c| c.parse().ok()).collect();
            numbers.filter(|n| !n.is_empty()).map(|n| (name, n))
        })
        .collect()
}

#[test]
fn build_db_and_db_info() {
    let dir = mocap();
    let tmp = temp();
    let bin = tmp.path().join("x.stepdb");
    let o = stepwise([
        OsStr::new("build-db"),
        OsStr::new("--mocap"),
        dir.as_os_str(),
        OsStr::new("--set"),
        OsStr::new("cmu-deepmimic"),
        OsStr::new("--out"),
        bin.as_os_str(),
    ]);
    assert!(o.status.success(), "build-db failed: {}", stderr(&o));
    let table = stdout(&o);
    println!("{table}");
    let rows = label_rows(&table, "label (from data)");
    let (all, labels) = rows.split_last().expect("a table with per-label counts");
    assert_eq!(all.0, "all", "{table}");
    assert!(labels.len() >= 3, "few labels:\n{table}");
    for (name, n) in &rows {
        assert!(
            n.len() == 3 && n[0] + n[1] == n[2],
            "row {name} {n:?}:\n{table}"
        );
        assert!(
            step_db::steps::StepLabel::ALL
                .iter()
                .any(|l| l.name() == name)
                || name == "all",
            "unknown label {name}"
        );
    }
    let total: usize = labels.iter().map(|(_, n)| n[2]).sum();
    assert_eq!(all.1[2], total, "{table}");
    assert!(
        table.contains(&format!("({total} steps)")),
        "no `wrote … ({total} steps)` line:\n{table}"
    );
    assert!(bin.is_file());

    let o = stepwise([OsStr::new("db-info"), bin.as_os_str()]);
    assert!(o.status.success(), "db-info failed: {}", stderr(&o));
    let summary = stdout(&o);
    println!("{summary}");
    assert!(summary.contains("cmu-deepmimic"), "{summary}");
    assert!(
        summary.contains(&format!("steps:        {total}")),
        "{summary}"
    );
    // cmu-deepmimic: four captured runs (and their mirrored twins) brake
    // harder at a touch-down than 1.2× the clips' 99th percentile.
    assert!(
        summary.contains("rough joins:  8 steps (4 captured, 4 mirrored)"),
        "{summary}"
    );
    let info_rows = label_rows(&summary, "label ");
    let expected: Vec<(String, Vec<usize>)> = labels
        .iter()
        .map(|(name, n)| (name.clone(), n[..2].to_vec()))
        .collect();
    assert_eq!(
        info_rows, expected,
        "db-info labels differ from the build table"
    );

    // RON: written as text, read back by db-info with the same summary.
    let ron = tmp.path().join("x.ron");
    let o = stepwise([
        OsStr::new("build-db"),
        OsStr::new("--mocap"),
        dir.as_os_str(),
        OsStr::new("--set"),
        OsStr::new("cmu-deepmimic"),
        OsStr::new("--out"),
        ron.as_os_str(),
    ]);
    assert!(
        o.status.success(),
        "build-db --out x.ron failed: {}",
        stderr(&o)
    );
    assert_eq!(stdout(&o).replace("x.ron", "x.stepdb"), table);
    let text = std::fs::read_to_string(&ron).expect("RON is UTF-8 text");
    assert!(
        text.trim_start().starts_with('('),
        "not RON: {}",
        &text[..80.min(text.len())]
    );
    assert!(text.contains("format_version"), "not a RON database");
    let o = stepwise([OsStr::new("db-info"), ron.as_os_str()]);
    assert!(o.status.success(), "db-info x.ron failed: {}", stderr(&o));
    assert_eq!(stdout(&o), summary);

    // An unknown set names the known ones and writes nothing.
    let never = tmp.path().join("n.stepdb");
    let o = stepwise([
        OsStr::new("build-db"),
        OsStr::new("--mocap"),
        dir.as_os_str(),
        OsStr::new("--set"),
        OsStr::new("nonexistent"),
        OsStr::new("--out"),
        never.as_os_str(),
    ]);
    assert!(!o.status.success(), "--set nonexistent succeeded");
    let e = stderr(&o);
    for needle in ["nonexistent", "bandai-namco", "cmu-deepmimic", "cmu-hahne"] {
        assert!(e.contains(needle), "`{needle}` missing from: {e}");
    }
    assert!(!never.exists());
}
