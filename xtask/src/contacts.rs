//! `cargo xtask contacts-report`: detected touch-downs and flights per clip
//! next to the verified counts of the labels: the first capture folder's
//! labels.csv and the project's `data/labels-mocap-extra.csv` (the clips of
//! `../shared/mocap-extra`), each clip found under the capture folders.

use mocap_io::FootJoints;
use mocap_io::data::MocapRoots;
use step_db::contact::{ContactDetector, SoleTracks, VelocityHeightDetector};

/// The project's labels of the clips of `../shared/mocap-extra`.
pub const EXTRA_LABELS: &str = "data/labels-mocap-extra.csv";

pub fn report(roots: &MocapRoots) -> Result<(), String> {
    let first = roots.roots().first().ok_or("no capture folder")?;
    let mut labels = std::fs::read_to_string(first.join("labels.csv"))
        .map_err(|e| format!("{}: {e}", first.join("labels.csv").display()))?;
    let extra = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(EXTRA_LABELS);
    let extra = std::fs::read_to_string(&extra).map_err(|e| format!("{}: {e}", extra.display()))?;
    for line in extra.lines().skip(1) {
        // Drop the `left_out` column: the rest is labels.csv's layout.
        let mut cols: Vec<&str> = line.splitn(9, ',').collect();
        if cols.len() == 9 {
            cols.remove(7);
        }
        labels.push('\n');
        labels.push_str(&cols.join(","));
    }
    let mut total = (0i64, 0i64);
    println!(
        "{:<46} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "clip", "onsets", "labels", "flights", "labels", "p99 m/s²"
    );
    for line in labels.lines().skip(1) {
        let cols: Vec<&str> = line.splitn(8, ',').collect();
        let [file, _, _, _, _, _, flights, notes] = cols.as_slice() else {
            continue;
        };
        let Ok(path) = roots.resolve(file) else {
            println!("{file:<46} (in no capture folder)");
            continue;
        };
        let expected: Option<i64> = notes
            .split(';')
            .find_map(|p| p.trim().strip_suffix(" foot-contact onsets after frame 0"))
            .and_then(|n| n.trim().parse().ok());
        let loaded = mocap_io::bvh::read_file(&path).map_err(|e| e.to_string())?;
        let mut clip = loaded.clip;
        let summary = mocap_io::summary::summarize(&clip, &Default::default());
        clip.scale_lengths(summary.metres_per_unit)
            .map_err(|e| e.to_string())?;
        let feet = FootJoints::detect(clip.skeleton()).map_err(|e| e.to_string())?;
        let soles = SoleTracks::from_clip(&clip, &feet);
        let c = VelocityHeightDetector::default().detect(&soles);
        let onsets = c.onsets().len() as i64;
        let fl = c
            .flights()
            .iter()
            .filter(|f| f.len() as f64 * clip.frame_time() >= 0.05)
            .count();
        if let Some(e) = expected {
            total.0 += onsets;
            total.1 += e;
        }
        let p = mocap_io::fk::ClipPositions::compute(&clip);
        let per_s2 = 1.0 / (clip.frame_time() * clip.frame_time());
        let peaks: Vec<f64> = p.peak_accelerations().iter().map(|a| a * per_s2).collect();
        println!(
            "{:<46} {:>8} {:>8} {:>8} {:>8} {:>9.0}",
            file,
            onsets,
            expected.map_or("-".into(), |e| e.to_string()),
            fl,
            flights,
            mocap_io::summary::percentile(&peaks, 0.99)
        );
    }
    println!("total onsets {} vs labels {}", total.0, total.1);
    Ok(())
}
