#![allow(clippy::unwrap_used, clippy::expect_used)] // test code
//! An interrupted composition leaves the previous output intact (issue 10):
//! `stepwise compose` is killed at several moments while it composes a long
//! path over an existing output; afterwards the output is either the old
//! file, byte for byte, or the complete new one — never a partial file.

use composer::database::Database;
use std::process::Command;
use std::time::{Duration, Instant};
use step_db::build::{BuildOptions, build_database};
use step_db::footprint::{Encoding, Footprint, FootprintFile};

/// A straight walk of `n` footprints (0.34 m steps, feet 0.2 m apart),
/// starting and ending with the feet side by side.
fn long_walk(n: usize) -> FootprintFile {
    let mut footprints = Vec::with_capacity(n);
    let fp = |i: usize, z: f64| Footprint {
        foot: if i.is_multiple_of(2) {
            mocap_io::Side::Left
        } else {
            mocap_io::Side::Right
        },
        position: [if i.is_multiple_of(2) { 0.1 } else { -0.1 }, 0.0, z],
        heading_deg: 0.0,
        behaviour: None,
        time: None,
    };
    for i in 0..n {
        let z = match i {
            0 | 1 => 0.0,
            _ if i + 1 == n => 0.34 * (n - 2) as f64,
            _ => 0.34 * (i - 1) as f64,
        };
        footprints.push(fp(i, z));
    }
    FootprintFile { footprints }
}

#[test]
fn a_killed_composition_keeps_the_previous_output() {
    let Ok(mocap) = mocap_io::data::mocap_dir(None) else {
        eprintln!("skipped: no capture folder");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (steps, _) = build_database(&BuildOptions::new(&mocap, "cmu-deepmimic").unwrap()).unwrap();
    let db_file = dir.path().join("db.stepdb");
    Database::from_steps(steps).unwrap().save(&db_file).unwrap();
    let path = dir.path().join("long.json");
    std::fs::write(&path, long_walk(1500).to_text(Encoding::Json)).unwrap();
    let out = dir.path().join("out.bvh");
    let report = dir.path().join("out.json");
    let old = b"previous output\n".to_vec();
    let run = |kill_after: Option<Duration>| {
        std::fs::write(&out, &old).unwrap();
        std::fs::write(&report, &old).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_stepwise"))
            .args(["compose"])
            .arg(&path)
            .arg("--db")
            .arg(&db_file)
            .arg("--out")
            .arg(&out)
            .arg("--report")
            .arg(&report)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        if let Some(d) = kill_after {
            std::thread::sleep(d);
            let _ = child.kill();
        }
        let status = child.wait().unwrap();
        (status.success(), start.elapsed())
    };
    // How long a whole run takes here.
    let (ok, full) = run(None);
    assert!(ok, "the long composition fails");
    let complete = std::fs::read(&out).unwrap();
    assert!(mocap_io::bvh::read_bytes(&complete).is_ok());
    let mut killed = 0;
    let fractions = [0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 0.95, 0.99];
    for f in fractions {
        let at = full.mul_f64(f);
        let (ok, _) = run(Some(at));
        let now = std::fs::read(&out).unwrap();
        if !ok {
            killed += 1;
        }
        assert!(
            now == old || now == complete,
            "killed after {at:?}: the output is neither the old file nor the complete new one ({} bytes)",
            now.len()
        );
        let r = std::fs::read(&report).unwrap();
        assert!(r == old || serde_json::from_slice::<serde_json::Value>(&r).is_ok());
        // Nothing else is left behind but temporary files of the writer.
        for e in std::fs::read_dir(dir.path()).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(
                ["db.stepdb", "long.json", "out.bvh", "out.json"].contains(&name.as_str())
                    || name.contains("tmp"),
                "unexpected file {name}"
            );
        }
    }
    eprintln!(
        "a whole run takes {full:?}; {killed} of {} runs were killed before finishing",
        fractions.len()
    );
    assert!(
        killed > 0,
        "no run was interrupted: the path is too short to test this"
    );
}
