//! Forward kinematics against an independent implementation.
//!
//! For one clip of each skeleton in the shared mocap set, every joint and End
//! Site world position of every frame from `mocap_io::fk` must agree with the
//! Python library bvhio (`scripts/fk_reference.py`, pinned in
//! `scripts/requirements.txt`) within 1e-4 m.
//!
//! Needs `python3` with bvhio installed (`pip install -r scripts/requirements.txt`,
//! as CI does); without it the test fails rather than skipping. The mocap
//! directory is `$STEPWISE_MOCAP`, or `<workspace>/../shared/mocap`.
//! `cargo test -p stepwise-tests --test fk_reference -- --nocapture` prints the
//! largest error of each clip.

use mocap_io::fk::ClipPositions;
use mocap_io::summary::summarize;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Largest allowed distance between the two implementations, in metres.
const TOLERANCE_M: f64 = 1e-4;

const INSTALL_HINT: &str = "the FK reference needs python3 with bvhio 1.5.4: run \
     `pip install -r scripts/requirements.txt` in the workspace root (CI installs it)";

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn mocap_dir() -> PathBuf {
    match std::env::var_os("STEPWISE_MOCAP") {
        Some(dir) => PathBuf::from(dir),
        None => workspace_root().join("..").join("shared").join("mocap"),
    }
}

/// Removes the file when dropped, so a failing test leaves nothing behind.
struct TempFile(PathBuf);

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// One row of the reference CSV.
struct Row {
    frame: usize,
    name: String,
    position: [f64; 3],
}

/// Runs `scripts/fk_reference.py` on `bvh` and parses its CSV.
fn reference_positions(bvh: &Path) -> Vec<Row> {
    let stem = bvh.file_stem().unwrap_or_default().to_string_lossy();
    let csv = TempFile(std::env::temp_dir().join(format!(
        "stepwise-fk-reference-{}-{stem}.csv",
        std::process::id()
    )));
    let root = workspace_root();
    let output = Command::new("python3")
        .current_dir(&root)
        .arg("scripts/fk_reference.py")
        .arg(bvh)
        .arg(&csv.0)
        .output()
        .unwrap_or_else(|e| panic!("could not run python3 ({e}); {INSTALL_HINT}"));
    assert!(
        output.status.success(),
        "scripts/fk_reference.py {} failed ({}):\n{}\n{INSTALL_HINT}",
        bvh.display(),
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    let text = std::fs::read_to_string(&csv.0)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", csv.0.display()));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("frame,joint_name,x,y,z"), "CSV header");
    lines
        .enumerate()
        .map(|(i, line)| {
            parse_row(line).unwrap_or_else(|| panic!("CSV line {}: cannot parse `{line}`", i + 2))
        })
        .collect()
}

/// Parses `frame,joint_name,x,y,z`; the name may contain commas.
fn parse_row(line: &str) -> Option<Row> {
    let (frame, rest) = line.split_once(',')?;
    let mut fields = rest.rsplitn(4, ',');
    let z = fields.next()?.parse().ok()?;
    let y = fields.next()?.parse().ok()?;
    let x = fields.next()?.parse().ok()?;
    let name = fields.next()?.to_owned();
    Some(Row {
        frame: frame.parse().ok()?,
        name,
        position: [x, y, z],
    })
}

/// Compares our FK of `file` (relative to the mocap directory) with bvhio's.
fn compare(file: &str, expected_metres_per_unit: f64) {
    let path = mocap_dir().join(file);
    let clip = mocap_io::bvh::read_file(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
        .clip;
    let mpu = summarize(&clip, &Default::default()).metres_per_unit;
    assert_eq!(mpu, expected_metres_per_unit, "{file}: metres per unit");
    let tolerance = TOLERANCE_M / mpu;

    // Points in file order: each joint, then the End Sites it holds (bvhio,
    // and so the reference, only has End Sites on leaf joints).
    let s = clip.skeleton();
    let mut points: Vec<(String, Point)> = Vec::new();
    for (j, joint) in s.joints().iter().enumerate() {
        points.push((joint.name.clone(), Point::Joint(j)));
        for e in s.end_sites_of(j) {
            points.push((format!("{}/End Site", joint.name), Point::EndSite(e)));
        }
    }
    let ours = ClipPositions::compute(&clip);
    let frames = clip.frame_count();

    let reference = reference_positions(&path);
    assert_eq!(
        reference.len(),
        frames * points.len(),
        "{file}: reference rows (expected {frames} frames × {} joints and End Sites)",
        points.len()
    );

    let mut max_error = 0.0f64;
    let mut worst = String::new();
    let mut failures = Vec::new();
    for (row, (frame, k)) in reference
        .iter()
        .zip((0..frames).flat_map(|f| (0..points.len()).map(move |k| (f, k))))
    {
        let (name, point) = &points[k];
        assert_eq!(
            (row.frame, row.name.as_str()),
            (frame, name.as_str()),
            "{file}: reference rows out of order"
        );
        let p = match *point {
            Point::Joint(j) => ours.joint(frame, j),
            Point::EndSite(e) => ours.end_site(frame, e),
        };
        let p = p.to_array();
        let error = (0..3)
            .map(|i| (p[i] - row.position[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if error > max_error {
            max_error = error;
            worst = format!("frame {frame}, {name}");
        }
        if error > tolerance {
            failures.push(format!(
                "frame {frame}, {name}: ours {p:?}, bvhio {:?}, {:.3e} m",
                row.position,
                error * mpu
            ));
        }
    }
    println!(
        "{file}: {frames} frames × {} points, max |ours − bvhio| = {:.3e} m ({worst}), tolerance {TOLERANCE_M:e} m",
        points.len(),
        max_error * mpu
    );
    assert!(
        failures.is_empty(),
        "{file}: {} of {} positions differ from bvhio by more than {TOLERANCE_M:e} m; first ones:\n{}",
        failures.len(),
        reference.len(),
        failures[..failures.len().min(10)].join("\n")
    );
}

#[derive(Clone, Copy)]
enum Point {
    Joint(usize),
    EndSite(usize),
}

#[test]
fn bandai_namco_walk_matches_bvhio() {
    compare("bandai-namco/dataset-2_walk_normal_001.bvh", 0.01);
}

#[test]
fn cmu_deepmimic_127_04_matches_bvhio() {
    compare("cmu-deepmimic/127_04.bvh", 0.01);
}

#[test]
fn cmu_hahne_01_01_matches_bvhio() {
    compare("cmu-hahne/01_01.bvh", 0.0254 / 0.45);
}
