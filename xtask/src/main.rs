//! `cargo xtask …`: project chores.
//!
//! - `cargo xtask data-report [--mocap DIR]`: load every BVH in the capture
//!   folder and print one line per clip (joints, frames, fps, unit, standing
//!   hips height, warnings), or the error that stops a clip from loading.
//! - `cargo xtask import-labels [--mocap DIR]`: regenerate
//!   `data/mocap-manifest.ron` from the capture folder's verified `labels.csv`
//!   and the project's `data/labels-mocap-extra.csv` (`../shared/mocap-extra`).
//! - `cargo xtask build-db [--mocap DIR]… [--set NAME] [--out FILE] [--fps N]`:
//!   build the step database of one set (from every capture folder given,
//!   else the default ones; default: every set of the committed manifest,
//!   into `out/SET.stepdb`) with `step_db::build::build_database` and
//!   `composer::database::Database`, as `stepwise build-db` does.
//! - `cargo xtask contacts-report [--mocap DIR]`: detected touch-downs and
//!   airborne phases per clip beside the verified counts of labels.csv.
//! - `cargo xtask examples [--out DIR]`: regenerate the example footprint
//!   files (default `examples/` at the workspace root).

mod contacts;
mod examples;

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("data-report") => data_report(&args[1..]),
        Some("import-labels") => mocap_arg(&args[1..]).and_then(|d| {
            let dir = mocap_io::data::mocap_dir(d.as_deref()).map_err(|e| e.to_string())?;
            import_labels(&dir)
        }),
        Some("build-db") => build_db(&args[1..]),
        Some("contacts-report") => mocap_arg(&args[1..]).and_then(|d| {
            let explicit: Vec<PathBuf> = d.into_iter().collect();
            let roots = mocap_io::data::mocap_roots(&explicit).map_err(|e| e.to_string())?;
            contacts::report(&roots)
        }),
        Some("examples") => examples::run(&args[1..]),
        _ => Err(
            "usage: cargo xtask data-report|contacts-report|import-labels [--mocap DIR] | build-db [--mocap DIR]… [--set NAME] [--out FILE] [--fps N] | examples [--out DIR]".to_owned(),
        ),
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

fn import_labels(dir: &std::path::Path) -> Result<(), String> {
    let path = dir.join("labels.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut manifest =
        step_db::manifest::DataManifest::from_labels_csv(&text, &path.display().to_string())
            .map_err(|e| e.to_string())?;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let extra_path = root.join(contacts::EXTRA_LABELS);
    let extra_text = std::fs::read_to_string(&extra_path)
        .map_err(|e| format!("{}: {e}", extra_path.display()))?;
    let extra =
        step_db::manifest::DataManifest::from_labels_csv(&extra_text, contacts::EXTRA_LABELS)
            .map_err(|e| e.to_string())?;
    manifest.clips.extend(extra.clips);
    let out = root.join("data/mocap-manifest.ron");
    let mut body = String::from(
        "// Generated by `cargo xtask import-labels` from ../shared/mocap/labels.csv and\n// data/labels-mocap-extra.csv (the clips of ../shared/mocap-extra, labelled here)\n// (verified behaviour per clip and per frame segment). Edit the sources, not this file.\n",
    );
    body.push_str(&manifest.to_ron());
    body.push('\n');
    mocap_io::atomic::write_atomic(&out, body.as_bytes())
        .map_err(|e| format!("{}: {e}", out.display()))?;
    println!("wrote {} ({} clips)", out.display(), manifest.clips.len());
    Ok(())
}

fn build_db(args: &[String]) -> Result<(), String> {
    let mut mocap = Vec::new();
    let mut set = None;
    let mut out = None;
    let mut fps = None;
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| format!("{flag} needs a value"))?
            .clone();
        match flag.as_str() {
            "--mocap" => mocap.push(PathBuf::from(value)),
            "--fps" => {
                fps = Some(
                    value
                        .parse::<f64>()
                        .map_err(|_| format!("--fps: bad number `{value}`"))?,
                )
            }
            "--set" => set = Some(value),
            "--out" => out = Some(PathBuf::from(value)),
            other => return Err(format!("unknown option {other}")),
        }
    }
    let roots = mocap_io::data::mocap_roots(&mocap).map_err(|e| e.to_string())?;
    let sets = match set {
        Some(s) => vec![s],
        None => step_db::manifest::DataManifest::shared()
            .map_err(|e| e.to_string())?
            .sets(),
    };
    if out.is_some() && sets.len() > 1 {
        return Err("--out needs --set".into());
    }
    let manifest_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest_dir.parent().unwrap_or(manifest_dir);
    for set in sets {
        let path = out
            .clone()
            .unwrap_or_else(|| root.join("out").join(format!("{set}.stepdb")));
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let mut opts =
            step_db::build::BuildOptions::new(&roots, &set).map_err(|e| e.to_string())?;
        opts.progress = true;
        opts.fps = fps;
        let (db, report) = step_db::build::build_database(&opts).map_err(|e| e.to_string())?;
        for w in &report.warnings {
            eprintln!("warning: {w}");
        }
        println!("== {set}");
        print!("{}", report.table(&db));
        // The same bundle `stepwise build-db` writes: steps + patterns + graphs.
        let bundle = composer::database::Database::from_steps(db)?;
        bundle.save(&path)?;
        println!(
            "wrote {} ({} steps)",
            path.display(),
            bundle.steps.steps.len()
        );
    }
    Ok(())
}
