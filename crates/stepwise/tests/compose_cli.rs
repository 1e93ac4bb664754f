#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! `stepwise compose` and `stepwise demo` (the program) on the footprint
//! files of `examples/` and the `cmu-deepmimic` database of the shared data
//! (built once, `common::shared`, and saved for `--db`): what the program
//! writes is what the library composes. Without the shared captures every
//! test prints a notice and passes.

mod common;

use common::shared::{example, examples_dir, shared};
use common::{UNPLACED, check_in_threejs, joint_names, text};
use composer::compose::{ComposeJob, Composer, Composition};
use serde_json::Value;
use std::process::{Command, Output};
use step_db::footprint::Footprint;

fn compose(f: &[Footprint], composer: &Composer) -> Composition {
    ComposeJob::new(f, composer)
        .run()
        .unwrap_or_else(|e| panic!("compose: {e}"))
}

fn stepwise(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(args)
        .output()
        .expect("run stepwise")
}

fn os<S: AsRef<std::ffi::OsStr> + ?Sized>(s: &S) -> &std::ffi::OsStr {
    s.as_ref()
}

#[test]
fn compose_command_writes_the_animation_and_the_report() {
    let Some(s) = shared() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let (out, report) = (tmp.path().join("out.bvh"), tmp.path().join("r.json"));
    let input = examples_dir().join("walk-run-walk.json");
    let result = stepwise(&[
        os("compose"),
        os(&input),
        os("--db"),
        os(&s.db_file),
        os("--out"),
        os(&out),
        os("--report"),
        os(&report),
    ]);
    let (stdout, stderr) = (text(&result.stdout), text(&result.stderr));
    assert!(
        result.status.success(),
        "stepwise compose failed:\n{stderr}"
    );
    assert!(stdout.contains("wrote"), "{stdout}");
    assert!(stdout.contains("behaviour"), "no per-step table:\n{stdout}");

    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let frame_time = r["frame_time"].as_f64().expect("frame_time");
    let frames = r["frames"].as_u64().expect("frames") as usize;
    assert!(frame_time > 0.0 && frames > 0, "{r}");
    assert!(
        r["corrections"].is_array(),
        "corrections: {}",
        r["corrections"]
    );
    assert!(
        r["timings_ms"].is_object(),
        "timings_ms: {}",
        r["timings_ms"]
    );
    assert!(
        r["timings_ms"]["total"].as_f64().is_some(),
        "{}",
        r["timings_ms"]
    );
    let fps = r["footprints"].as_array().expect("footprints");
    let file = example("walk-run-walk.json");
    assert!(fps.len() >= file.footprints.len());
    for (i, f) in fps.iter().enumerate() {
        for key in [
            "index",
            "foot",
            "behaviour",
            "planted_frames",
            "position",
            "heading_deg",
            "corrected_from",
            "placement_error_m",
            "heading_error_deg",
        ] {
            assert!(f.get(key).is_some(), "footprint {i} has no `{key}`: {f}");
        }
        assert_eq!(f["index"], i, "{f}");
        assert!(matches!(f["foot"].as_str(), Some("left" | "right")), "{f}");
        assert!(f["behaviour"].is_string(), "{f}");
        let planted = f["planted_frames"].as_array().expect("planted_frames");
        assert_eq!(planted.len(), 2, "{f}");
        assert!(planted[1].as_u64().unwrap() < frames as u64, "{f}");
        assert_eq!(f["position"].as_array().map(Vec::len), Some(3), "{f}");
        assert!(f["heading_deg"].is_number(), "{f}");
        assert!(
            f["corrected_from"].is_null() || f["corrected_from"].is_array(),
            "{f}"
        );
        assert!(f["placement_error_m"].as_f64().unwrap() <= 0.001, "{f}");
        assert!(f["heading_error_deg"].as_f64().unwrap() <= 2.0, "{f}");
    }

    let loaded = mocap_io::bvh::read_file(&out).unwrap();
    let clip = &loaded.clip;
    assert_eq!(clip.frame_count(), frames);
    assert!((clip.frame_time() - frame_time).abs() < 1e-6);
    assert_eq!(
        joint_names(clip.skeleton()),
        joint_names(&s.composer.database().steps.skeleton)
    );
    // The program composes what the library composes.
    let c = compose(&file.footprints, &s.composer);
    assert_eq!(c.report.frames, frames);
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        mocap_io::bvh::to_string(&c.clip)
    );
}

/// A bad input for `stepwise compose`: what the file says, what the error
/// must name.
struct Bad {
    what: &'static str,
    /// File name and content of the footprints (`None`: no such file).
    input: (&'static str, Option<String>),
    extra: &'static [&'static str],
    out: &'static str,
    /// Substrings stderr must contain (besides the footprint file's path,
    /// or `out` when `names_out`).
    mentions: &'static [&'static str],
    names_out: bool,
}

fn walk_json(edit: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(
        &std::fs::read_to_string(examples_dir().join("straight-walk.json")).unwrap(),
    )
    .unwrap();
    edit(&mut v);
    v.to_string()
}

#[test]
fn compose_command_refuses_bad_input_and_writes_nothing() {
    let Some(s) = shared() else { return };
    let straight = example("straight-walk.json");
    let mut nan = straight.clone();
    nan.footprints[3].position[0] = f64::NAN;
    let nan_ron = nan.to_text(step_db::footprint::Encoding::Ron);
    assert!(nan_ron.contains("NaN"), "{nan_ron}");
    let cases = [
        Bad {
            what: "a NaN coordinate",
            input: ("nan.ron", Some(nan_ron)),
            extra: &[],
            out: "out.bvh",
            mentions: &["footprint 3"],
            names_out: false,
        },
        Bad {
            what: "an absurd coordinate",
            input: (
                "far.json",
                Some(walk_json(|v| {
                    v["footprints"][4]["position"][2] = 1e9.into()
                })),
            ),
            extra: &[],
            out: "out.bvh",
            mentions: &["footprint 4"],
            names_out: false,
        },
        Bad {
            what: "the first two footprints of one foot",
            input: (
                "same-foot.json",
                Some(walk_json(|v| v["footprints"][1]["foot"] = "left".into())),
            ),
            extra: &[],
            out: "out.bvh",
            mentions: &["footprint 1"],
            names_out: false,
        },
        Bad {
            what: "--strict and a 10 m stride",
            input: (
                "stride.json",
                Some(walk_json(|v| {
                    let fps = v["footprints"].as_array_mut().unwrap();
                    for f in fps.iter_mut().skip(5) {
                        let z = f["position"][2].as_f64().unwrap();
                        f["position"][2] = (z + 10.0).into();
                    }
                })),
            ),
            extra: &["--strict"],
            out: "out.bvh",
            mentions: &["footprint 5", "unreachable"],
            names_out: false,
        },
        Bad {
            what: "a footprint its foot cannot reach (strict)",
            input: ("unplaced.json", Some(UNPLACED.to_owned())),
            extra: &["--strict"],
            out: "out.bvh",
            mentions: &[
                "footprint 0 (left foot) cannot be reached",
                "tolerance 1.0 cm",
            ],
            names_out: false,
        },
        Bad {
            what: "an output that is not .bvh",
            input: (
                "ok.json",
                Some(std::fs::read_to_string(examples_dir().join("straight-walk.json")).unwrap()),
            ),
            extra: &[],
            out: "out.txt",
            mentions: &[".bvh"],
            names_out: true,
        },
        Bad {
            what: "a missing footprint file",
            input: ("missing.json", None),
            extra: &[],
            out: "out.bvh",
            mentions: &[],
            names_out: false,
        },
    ];
    let mut failures = Vec::new();
    for case in &cases {
        for pre_existing in [false, true] {
            let tmp = tempfile::tempdir().unwrap();
            let input = tmp.path().join(case.input.0);
            if let Some(content) = &case.input.1 {
                std::fs::write(&input, content).unwrap();
            }
            let out_dir = tmp.path().join("out");
            std::fs::create_dir(&out_dir).unwrap();
            let out = out_dir.join(case.out);
            let report = out_dir.join("report.json");
            let old_out = b"earlier animation, not to be touched\n".to_vec();
            let old_report = b"{\"earlier\": \"report\"}\n".to_vec();
            if pre_existing {
                std::fs::write(&out, &old_out).unwrap();
                std::fs::write(&report, &old_report).unwrap();
            }
            let mut args = vec![
                os("compose"),
                os(&input),
                os("--db"),
                os(&s.db_file),
                os("--out"),
                os(&out),
                os("--report"),
                os(&report),
            ];
            args.extend(case.extra.iter().map(os));
            let result = stepwise(&args);
            let stderr = text(&result.stderr);
            if !pre_existing {
                println!("{}: {}", case.what, stderr.trim());
            }
            let what = format!(
                "{}{}",
                case.what,
                if pre_existing {
                    " (outputs existed)"
                } else {
                    ""
                }
            );
            let mut fail = |m: String| failures.push(format!("{what}: {m}\nstderr: {stderr}"));
            if result.status.success() {
                fail("exit status 0".into());
            }
            let named = if case.names_out { &out } else { &input };
            if !stderr.contains(&named.display().to_string()) {
                fail(format!("stderr does not name {}", named.display()));
            }
            for m in case.mentions {
                if !stderr.contains(m) {
                    fail(format!("stderr does not say `{m}`"));
                }
            }
            if stderr.contains("panicked") {
                fail("the program panicked".into());
            }
            let mut left: Vec<String> = std::fs::read_dir(&out_dir)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            left.sort();
            if pre_existing {
                let expected = {
                    let mut v = vec![case.out.to_owned(), "report.json".to_owned()];
                    v.sort();
                    v
                };
                if left != expected {
                    fail(format!("the output folder holds {left:?}"));
                }
                if std::fs::read(&out).ok() != Some(old_out.clone()) {
                    fail(format!("{} was changed", out.display()));
                }
                if std::fs::read(&report).ok() != Some(old_report.clone()) {
                    fail(format!("{} was changed", report.display()));
                }
            } else if !left.is_empty() {
                fail(format!("the output folder holds {left:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn demo_writes_the_mixed_path_and_it_opens_in_threejs() {
    let Some(s) = shared() else { return };
    let cwd = tempfile::tempdir().unwrap();
    let out_dir = cwd.path().join("demo-out");
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_stepwise"))
            .arg("demo")
            .arg("--out-dir")
            .arg(&out_dir)
            .current_dir(cwd.path())
            .env(mocap_io::data::ENV_VAR, &s.mocap)
            .output()
            .expect("run stepwise demo")
    };
    let first = run();
    let (stdout, stderr) = (text(&first.stdout), text(&first.stderr));
    assert!(first.status.success(), "stepwise demo failed:\n{stderr}");
    // The database is built from STEPWISE_MOCAP and cached in ./out/cache/.
    assert!(
        stderr.contains("built the `cmu-deepmimic` database"),
        "{stderr}"
    );
    assert!(
        cwd.path().join("out/cache/cmu-deepmimic.stepdb").is_file(),
        "no cache in the working directory"
    );
    let bvh = out_dir.join("demo.bvh");
    let report_path = out_dir.join("demo.report.json");
    assert!(bvh.is_file() && report_path.is_file(), "{stdout}");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(&report_path).unwrap()).unwrap();
    let footprints = report["footprints"].as_array().unwrap().len();
    assert!(footprints >= example("mixed.json").footprints.len());
    // The per-step table: a header and one row per footprint.
    let header = stdout
        .lines()
        .position(|l| l.contains("behaviour") && l.contains("error mm"))
        .unwrap_or_else(|| panic!("no per-step table:\n{stdout}"));
    let rows = stdout
        .lines()
        .skip(header + 1)
        .take_while(|l| {
            let w: Vec<&str> = l.split_whitespace().take(2).collect();
            w.len() == 2 && w[0].parse::<usize>().is_ok() && matches!(w[1], "L" | "R")
        })
        .count();
    assert_eq!(rows, footprints, "{stdout}");
    println!("{stdout}");

    // A second run reuses the cached database and writes the same files.
    let bytes = std::fs::read(&bvh).unwrap();
    let second = run();
    assert!(second.status.success(), "{}", text(&second.stderr));
    assert!(
        !text(&second.stderr).contains("built the"),
        "the cached database was not reused: {}",
        text(&second.stderr)
    );
    assert!(
        std::fs::read(&bvh).unwrap() == bytes,
        "the second demo differs"
    );

    let frames = report["frames"].as_u64().unwrap() as usize;
    let loaded = mocap_io::bvh::read_file(&bvh).unwrap();
    let names = joint_names(&s.composer.database().steps.skeleton);
    assert_eq!(loaded.clip.frame_count(), frames);
    assert_eq!(joint_names(loaded.clip.skeleton()), names);
    // The demo is examples/mixed.json on the same database.
    let c = compose(&example("mixed.json").footprints, &s.composer);
    assert_eq!(c.clip.frame_count(), frames);
    if let Some(three) = check_in_threejs(&bvh) {
        println!("three.js BVHLoader: {three}");
        assert_eq!(three["frames"], frames, "{three}");
        let seen: Vec<&str> = three["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap())
            .collect();
        assert_eq!(seen, names, "{three}");
    }
}

/// `compose --character` writes the motion on the character's skeleton
/// with every footprint stood on exactly (cmu `01_01`'s 31 joints), and a
/// character file that is not a BVH is an error naming it, with nothing
/// written.
#[test]
fn compose_onto_a_character_and_a_bad_character_file() {
    let Some(s) = shared() else { return };
    let Some([character]) = common::shared::shared_clips(["cmu-hahne/01_01.bvh"]) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let (out, report) = (tmp.path().join("onto.bvh"), tmp.path().join("onto.json"));
    let input = examples_dir().join("straight-walk.json");
    let run = |character: &std::path::Path| {
        stepwise(&[
            os("compose"),
            os(&input),
            os("--db"),
            os(&s.db_file),
            os("--character"),
            os(character),
            os("--out"),
            os(&out),
            os("--report"),
            os(&report),
        ])
    };
    let ok = run(&character);
    assert!(ok.status.success(), "{}", text(&ok.stderr));
    let clip = mocap_io::bvh::read_file(&out).unwrap().clip;
    assert_eq!(clip.skeleton().joint_count(), 31);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for fp in r["footprints"].as_array().unwrap() {
        let e = fp["max_placement_error_m"].as_f64().expect("stood on");
        assert!(e <= 1e-3, "footprint {} is {e} m off", fp["index"]);
    }
    std::fs::remove_file(&out).unwrap();
    std::fs::remove_file(&report).unwrap();
    let bad = tmp.path().join("not-a-skeleton.bvh");
    std::fs::write(&bad, "HIERARCHY\nROOT Hips\n{\n").unwrap();
    let e = run(&bad);
    assert!(!e.status.success());
    assert!(
        text(&e.stderr).contains("not-a-skeleton.bvh"),
        "{}",
        text(&e.stderr)
    );
    assert!(
        !out.exists() && !report.exists(),
        "a failed compose wrote output"
    );
    // A character of the database's build, shorter; and no legs at all.
    let leg = |m: &str| {
        stepwise(&[
            os("compose"),
            os(&input),
            os("--db"),
            os(&s.db_file),
            os("--leg-length"),
            os(m),
            os("--out"),
            os(&out),
        ])
    };
    let short = leg("0.7");
    assert!(short.status.success(), "{}", text(&short.stderr));
    std::fs::remove_file(&out).unwrap();
    let none = leg("0");
    assert!(!none.status.success());
    assert!(
        text(&none.stderr).contains("leg length"),
        "{}",
        text(&none.stderr)
    );
    assert!(!out.exists());
}
