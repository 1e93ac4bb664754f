//! `stepwise classify` and `stepwise patterns` on the shared captures: the
//! JSON report of recognition and correction, the same answer from a saved
//! database as from the one built in memory, one-line errors naming the
//! footprint (exit code 1), and the pattern pictures.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

mod common;

use common::{stepwise, text};

use serde_json::Value;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};

fn mocap() -> PathBuf {
    mocap_io::data::mocap_dir(None).unwrap_or_else(|e| panic!("{e}"))
}

fn temp() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("stepwise-classify-")
        .tempdir()
        .expect("temp dir")
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

/// A straight walk, `n` footprints, 0.6 m apart along +Z.
fn walk_json(n: usize, edit: impl Fn(usize, &mut Value)) -> String {
    let fps: Vec<Value> = (0..n)
        .map(|i| {
            let left = i % 2 == 0;
            let mut v = serde_json::json!({
                "foot": if left { "left" } else { "right" },
                "position": [if left { 0.1 } else { -0.1 }, 0.0, 0.6 * i as f64],
                "heading_deg": 0.0,
            });
            edit(i, &mut v);
            v
        })
        .collect();
    serde_json::json!({ "footprints": fps }).to_string()
}

fn classify_json(args: &[&OsStr]) -> Value {
    let mut all = vec![OsStr::new("classify")];
    all.extend_from_slice(args);
    all.push(OsStr::new("--json"));
    let o = stepwise(&all);
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn classify_reports_every_footprint_of_a_real_clip() {
    let dir = temp();
    let clip = mocap().join("cmu-deepmimic/127_04.bvh");
    let f = dir.path().join("127_04.json");
    let o = stepwise([
        OsStr::new("footprints"),
        clip.as_os_str(),
        OsStr::new("--out"),
        f.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let input: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    let input = input["footprints"].as_array().unwrap().clone();
    let v = classify_json(&[f.as_os_str()]);
    let rows = v["footprints"].as_array().unwrap();
    assert_eq!(rows.len(), input.len());
    assert_eq!(v["inserted"], Value::Array(vec![]));
    let labels: Vec<&str> = step_db::steps::StepLabel::ALL
        .iter()
        .map(|l| l.name())
        .collect();
    for (i, (row, fp)) in rows.iter().zip(&input).enumerate() {
        let keys: Vec<&str> = row
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        for k in [
            "index",
            "behaviour",
            "confidence",
            "reason",
            "corrected_from",
            "position",
        ] {
            assert!(keys.contains(&k), "row {i} has no `{k}`: {row}");
        }
        assert_eq!(row["index"], i);
        assert!(
            labels.contains(&row["behaviour"].as_str().unwrap()),
            "{row}"
        );
        let c = row["confidence"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&c), "{row}");
        assert!(!row["reason"].as_str().unwrap().is_empty());
        assert_eq!(row["corrected_from"], Value::Null);
        assert_eq!(row["position"], fp["position"]);
    }
    // The first footprint of each foot is the initial stance; the walk that
    // follows is walking (the clip's data labels: walk walk run run-turn).
    assert_eq!(rows[0]["behaviour"], "stand");
    assert_eq!(rows[1]["behaviour"], "stand");
    assert_eq!(rows[2]["behaviour"], "walk");

    // The text report: one line per footprint after the header.
    let o = stepwise([OsStr::new("classify"), f.as_os_str()]);
    assert!(o.status.success());
    let out = text(&o.stdout);
    assert_eq!(out.lines().count(), input.len() + 1, "{out}");
    assert!(
        out.lines()
            .next()
            .unwrap()
            .contains("patterns of `cmu-deepmimic`"),
        "{out}"
    );
}

#[test]
fn classify_with_a_saved_database_matches_the_default() {
    let dir = temp();
    let db = dir.path().join("cmu.stepdb");
    let o = stepwise([OsStr::new("build-db"), OsStr::new("--out"), db.as_os_str()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let f = write(dir.path(), "walk.json", &walk_json(12, |_, _| {}));
    let default = classify_json(&[f.as_os_str()]);
    let saved = classify_json(&[f.as_os_str(), OsStr::new("--db"), db.as_os_str()]);
    assert_eq!(default, saved);
    // Every default capture folder, each given with `--mocap`.
    let roots = mocap_io::data::mocap_roots(&[]).unwrap();
    let mut args = vec![f.as_os_str()];
    for r in roots.roots() {
        args.extend([OsStr::new("--mocap"), r.as_os_str()]);
    }
    args.extend([OsStr::new("--set"), OsStr::new("cmu-deepmimic")]);
    let explicit = classify_json(&args);
    assert_eq!(default, explicit);
    // Another set has other patterns (bandai-namco has no jumps).
    let other = classify_json(&[
        f.as_os_str(),
        OsStr::new("--set"),
        OsStr::new("bandai-namco"),
    ]);
    assert_eq!(other["footprints"].as_array().unwrap().len(), 12);
}

/// `--leg-length`: the patterns scale by the character's legs ÷ the
/// database's. examples/walk-run-walk.json with every position × 0.8 is,
/// for a character with legs 0.8 × the database's, the same walk, run and
/// walk as the example is for the database, at the character's positions;
/// for the database's legs it is another path (its run is too short to be
/// a run). `--character` with a skeleton of the database's proportions
/// classifies as without.
#[test]
fn classify_for_a_character_scales_the_patterns_by_its_legs() {
    let dir = temp();
    let example = common::shared::examples_dir().join("walk-run-walk.json");
    let labels = common::behaviours;
    let database = classify_json(&[example.as_os_str()]);
    // The scale printed for 1 m legs gives the database's leg length.
    let o = stepwise([
        OsStr::new("classify"),
        example.as_os_str(),
        OsStr::new("--leg-length"),
        OsStr::new("1"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let scale: f64 = out
        .split("scaled by ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    let legs = 1.0 / scale;
    let mut small: Value =
        serde_json::from_str(&std::fs::read_to_string(&example).unwrap()).unwrap();
    common::scale_positions(&mut small, 0.8);
    let f = write(dir.path(), "small.json", &small.to_string());
    let leg = format!("{}", 0.8 * legs);
    let scaled = classify_json(&[f.as_os_str(), OsStr::new("--leg-length"), OsStr::new(&leg)]);
    assert_eq!(labels(&scaled), labels(&database));
    assert!(labels(&database).iter().any(|l| l == "run"));
    let unscaled = classify_json(&[f.as_os_str()]);
    assert_ne!(labels(&unscaled), labels(&database));
    for (row, input) in scaled["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .zip(small["footprints"].as_array().unwrap())
    {
        assert_eq!(row["corrected_from"], Value::Null);
        for (a, b) in row["position"]
            .as_array()
            .unwrap()
            .iter()
            .zip(input["position"].as_array().unwrap())
        {
            assert!((a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-12);
        }
    }
    // A character of the database's own skeleton.
    let same = mocap().join("cmu-deepmimic/02_02.bvh");
    let own = classify_json(&[
        example.as_os_str(),
        OsStr::new("--character"),
        same.as_os_str(),
    ]);
    assert_eq!(own, database);
    // A character file that is not there: one error naming it.
    let o = stepwise([
        OsStr::new("classify"),
        example.as_os_str(),
        OsStr::new("--character"),
        OsStr::new("no-such-character.bvh"),
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("no-such-character.bvh"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn classify_reports_corrections_and_insertions() {
    let dir = temp();
    // Footprints 6 on 0.75 m up: Eq. 4 raises 5 and 4 (limit 0.30 m).
    let high = write(
        dir.path(),
        "high.json",
        &walk_json(10, |i, v| {
            if i >= 6 {
                v["position"][1] = 0.75.into();
            }
        }),
    );
    let v = classify_json(&[high.as_os_str()]);
    let rows = v["footprints"].as_array().unwrap();
    assert_eq!(rows.len(), 10);
    assert_eq!(v["inserted"], Value::Array(vec![]));
    let moved: Vec<usize> = rows
        .iter()
        .filter(|r| !r["corrected_from"].is_null())
        .map(|r| r["index"].as_u64().unwrap() as usize)
        .collect();
    assert_eq!(moved, vec![4, 5]);
    assert!(
        (rows[5]["position"][1].as_f64().unwrap() - 0.45).abs() < 1e-9,
        "{}",
        rows[5]
    );
    assert_eq!(rows[5]["corrected_from"][1].as_f64().unwrap(), 0.0);
    let o = stepwise([OsStr::new("classify"), high.as_os_str()]);
    let out = text(&o.stdout);
    assert!(out.contains("moved from") && out.contains("Eq. 4"), "{out}");

    // A 10 m stride after the first two footprints: nothing to move, so
    // footprints are inserted; their indices are in the corrected sequence.
    let far = write(
        dir.path(),
        "far.json",
        &walk_json(3, |i, v| {
            if i == 2 {
                v["position"][2] = 10.0.into();
            }
        }),
    );
    let v = classify_json(&[far.as_os_str()]);
    let rows = v["footprints"].as_array().unwrap();
    let inserted = v["inserted"].as_array().unwrap();
    assert!(
        !inserted.is_empty() && rows.len() == 3 + inserted.len(),
        "{v}"
    );
    for ins in inserted {
        let i = ins["index"].as_u64().unwrap() as usize;
        assert!(i > 0 && i < rows.len() - 1, "{ins}");
        assert_eq!(ins["position"], rows[i]["position"]);
    }
    assert_eq!(rows.last().unwrap()["position"][2].as_f64().unwrap(), 10.0);
}

fn fails(args: &[&OsStr]) -> String {
    let o = stepwise(args);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let err = text(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(o.stdout.is_empty(), "{}", text(&o.stdout));
    err
}

#[test]
fn classify_errors_are_one_line_naming_the_footprint() {
    let dir = temp();
    let c = OsStr::new("classify");
    let one = write(dir.path(), "one.json", &walk_json(1, |_, _| {}));
    let e = fails(&[c, one.as_os_str()]);
    assert!(
        e.contains("one.json") && e.contains("at least two footprints"),
        "{e}"
    );

    let same = write(
        dir.path(),
        "same.json",
        &walk_json(5, |i, v| {
            if i == 3 {
                v["position"] = serde_json::json!([0.1, 0.0, 1.205]);
            }
        }),
    );
    let e = fails(&[c, same.as_os_str()]);
    assert!(
        e.contains("footprints 2 and 3 are at the same place"),
        "{e}"
    );

    let nan = write(
        dir.path(),
        "nan.ron",
        "(footprints: [(foot: left, position: (0.0, 0.0, 0.0), heading_deg: 0.0), \
         (foot: right, position: (NaN, 0.0, 0.6), heading_deg: 0.0)])",
    );
    let e = fails(&[c, nan.as_os_str()]);
    assert!(
        e.contains("footprint 1") && e.contains("not a finite number"),
        "{e}"
    );

    let hint = write(
        dir.path(),
        "hint.json",
        &walk_json(5, |i, v| {
            if i == 4 {
                v["behaviour"] = "moonwalk".into();
            }
        }),
    );
    let e = fails(&[c, hint.as_os_str()]);
    assert!(
        e.contains("footprint 4: unknown behaviour hint `moonwalk`"),
        "{e}"
    );

    let high = write(
        dir.path(),
        "high.json",
        &walk_json(8, |i, v| {
            if i >= 5 {
                v["position"][1] = 0.5.into();
            }
        }),
    );
    let e = fails(&[c, high.as_os_str(), OsStr::new("--strict")]);
    assert!(
        e.contains("footprint 5 is unreachable") && e.contains("strict"),
        "{e}"
    );
    // Without --strict the same file is corrected.
    assert!(stepwise([c, high.as_os_str()]).status.success());

    let bad = write(dir.path(), "bad.json", "{\"footprints\": [");
    let e = fails(&[c, bad.as_os_str()]);
    assert!(e.contains("bad.json"), "{e}");
    let e = fails(&[c, dir.path().join("missing.json").as_os_str()]);
    assert!(e.contains("missing.json"), "{e}");
    let walk = write(dir.path(), "walk.json", &walk_json(4, |_, _| {}));
    let e = fails(&[
        c,
        walk.as_os_str(),
        OsStr::new("--db"),
        dir.path().join("none.stepdb").as_os_str(),
    ]);
    assert!(e.contains("none.stepdb"), "{e}");
}

#[test]
fn patterns_prints_the_summary_and_draws_the_figures() {
    let dir = temp();
    let db = dir.path().join("cmu.stepdb");
    let o = stepwise([OsStr::new("build-db"), OsStr::new("--out"), db.as_os_str()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let plots = dir.path().join("plots");
    let o = stepwise([
        OsStr::new("patterns"),
        db.as_os_str(),
        OsStr::new("--plot"),
        plots.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.starts_with("footprint patterns of `cmu-deepmimic`"),
        "{out}"
    );
    assert!(
        out.contains("A_walk ∩ A_run") && out.contains("two-feet pattern"),
        "{out}"
    );
    for name in ["global-patterns", "jump-patterns"] {
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{name}");
        let png = std::fs::read(plots.join(format!("{name}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{name}");
        assert!(out.contains(&format!("{name}.png")), "{out}");
    }
    let svg = std::fs::read_to_string(plots.join("global-patterns.svg")).unwrap();
    assert!(
        svg.contains("A_walk ∩ A_run") && svg.contains("A_run ∩ A_jump"),
        "overlaps not labelled"
    );
    // Without --plot only the summary.
    let o = stepwise([OsStr::new("patterns"), db.as_os_str()]);
    assert!(o.status.success());
    assert!(!text(&o.stdout).contains("wrote"));
    // A missing database is one line, exit code 1.
    let e = fails(&[
        OsStr::new("patterns"),
        dir.path().join("none.stepdb").as_os_str(),
    ]);
    assert!(e.contains("none.stepdb"), "{e}");
}
