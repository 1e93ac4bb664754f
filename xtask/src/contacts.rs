//! `cargo xtask contacts-report`: detected touch-downs and flights per clip
//! next to the verified counts in the capture folder's labels.csv.

use mocap_io::FootJoints;
use std::path::Path;
use step_db::contact::{ContactDetector, SoleTracks, VelocityHeightDetector};

pub fn report(dir: &Path) -> Result<(), String> {
    let labels = std::fs::read_to_string(dir.join("labels.csv"))
        .map_err(|e| format!("{}: {e}", dir.join("labels.csv").display()))?;
    let mut total = (0i64, 0i64);
    println!(
        "{:<46} {:>8} {:>8} {:>8} {:>8}",
        "clip", "onsets", "labels", "flights", "labels"
    );
    for line in labels.lines().skip(1) {
        let cols: Vec<&str> = line.splitn(8, ',').collect();
        let [file, _, _, _, _, _, flights, notes] = cols.as_slice() else {
            continue;
        };
        let expected: Option<i64> = notes
            .split(';')
            .find_map(|p| p.trim().strip_suffix(" foot-contact onsets after frame 0"))
            .and_then(|n| n.trim().parse().ok());
        let loaded = mocap_io::bvh::read_file(dir.join(file)).map_err(|e| e.to_string())?;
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
        println!(
            "{:<46} {:>8} {:>8} {:>8} {:>8}",
            file,
            onsets,
            expected.map_or("-".into(), |e| e.to_string()),
            fl,
            flights
        );
    }
    println!("total onsets {} vs labels {}", total.0, total.1);
    Ok(())
}
