//! `cargo xtask …`: project chores.
//!
//! - `cargo xtask data-report [--mocap DIR]`: load every BVH in the capture
//!   folder and print one line per clip (joints, frames, fps, unit, standing
//!   hips height, warnings), or the error that stops a clip from loading.
//! - `cargo xtask contacts-report [--mocap DIR]`: detected touch-downs and
//!   airborne phases per clip beside the verified counts of labels.csv.

mod contacts;

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("data-report") => data_report(&args[1..]),
        Some("contacts-report") => mocap_arg(&args[1..]).and_then(|d| {
            let dir = mocap_io::data::mocap_dir(d.as_deref()).map_err(|e| e.to_string())?;
            contacts::report(&dir)
        }),
        _ => Err("usage: cargo xtask data-report|contacts-report [--mocap DIR]".to_owned()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn mocap_arg(args: &[String]) -> Result<Option<PathBuf>, String> {
    match args {
        [] => Ok(None),
        [flag, dir] if flag == "--mocap" => Ok(Some(PathBuf::from(dir))),
        _ => Err(format!("unexpected arguments: {}", args.join(" "))),
    }
}

fn data_report(args: &[String]) -> Result<(), String> {
    let explicit = mocap_arg(args)?;
    let dir = mocap_io::data::mocap_dir(explicit.as_deref()).map_err(|e| e.to_string())?;
    let files = mocap_io::data::bvh_files(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    println!(
        "{:<52} {:>6} {:>6} {:>8} {:>12} {:>8} {:>4}",
        "clip", "joints", "frames", "fps", "unit", "hips m", "warn"
    );
    let mut failed = 0;
    for path in &files {
        let rel = path
            .strip_prefix(&dir)
            .unwrap_or(path)
            .display()
            .to_string();
        match mocap_io::bvh::read_file(path) {
            Ok(loaded) => {
                let s = mocap_io::summary::summarize(&loaded.clip, &Default::default());
                println!(
                    "{:<52} {:>6} {:>6} {:>8.3} {:>12} {:>8} {:>4}",
                    rel,
                    s.joint_count,
                    s.frames,
                    s.fps,
                    s.unit.to_string(),
                    s.standing_hips_height_m
                        .map_or_else(|| "?".to_owned(), |h| format!("{h:.3}")),
                    loaded.warnings.len()
                );
            }
            Err(e) => {
                failed += 1;
                println!("{rel:<52} ERROR {e}");
            }
        }
    }
    println!("{} clips, {} failed to load", files.len(), failed);
    if failed > 0 {
        return Err(format!("{failed} clips failed to load"));
    }
    Ok(())
}
