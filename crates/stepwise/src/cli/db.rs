//! `stepwise build-db`, `stepwise db-info` and `stepwise footprints`.

use super::CliResult;
use composer::database::Database;
use mocap_io::FootJoints;
use std::path::PathBuf;
use step_db::build::{BuildOptions, build_database};
use step_db::footprint::FootprintFile;

#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// A capture folder, repeatable (default: the `:`-separated folders of
    /// $STEPWISE_MOCAP, else ../shared/mocap and ../shared/mocap-extra).
    #[arg(long, value_name = "DIR")]
    mocap: Vec<PathBuf>,
    /// The frame rate of the database's motions (default: the rate of most
    /// of the set's clips); clips at another rate are resampled.
    #[arg(long, value_name = "FPS")]
    fps: Option<f64>,
    /// The skeleton set (a folder of that name under each capture folder).
    #[arg(long, default_value = "cmu-deepmimic")]
    set: String,
    /// Output file: `.ron` for RON, anything else binary
    /// (default: out/SET.stepdb).
    #[arg(long)]
    out: Option<PathBuf>,
    /// A data manifest (RON) instead of the committed one for the shared data.
    #[arg(long, value_name = "FILE")]
    manifest: Option<PathBuf>,
}

/// Builds a database; shared with `cargo xtask build-db`.
pub fn build(args: BuildArgs) -> CliResult {
    let roots = mocap_io::data::mocap_roots(&args.mocap).map_err(|e| e.to_string())?;
    let mut opts = BuildOptions::new(roots, &args.set).map_err(|e| e.to_string())?;
    opts.fps = args.fps;
    if let Some(m) = &args.manifest {
        opts.manifest = step_db::manifest::DataManifest::read(m).map_err(|e| e.to_string())?;
    }
    opts.progress = true;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}.stepdb", args.set)));
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    let (db, report) = build_database(&opts).map_err(|e| e.to_string())?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    print!("{}", report.table(&db));
    let bundle = Database::from_steps(db)?;
    bundle.save(&out)?;
    println!();
    print!("{}", bundle.patterns.summary());
    println!();
    print!("{}", bundle.transitions.summary());
    println!(
        "wrote {} ({} steps) with its footprint patterns and {} transition graphs",
        out.display(),
        bundle.steps.steps.len(),
        bundle.transitions.graphs.len()
    );
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// A database written by `stepwise build-db`.
    db: PathBuf,
}

pub fn info(args: InfoArgs) -> CliResult {
    let db = Database::load(&args.db)?;
    print!("{}", db.summary());
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct FootprintArgs {
    /// A BVH clip.
    clip: PathBuf,
    /// Where to write the footprints (`.json` or `.ron`).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    skeleton: super::SkeletonArgs,
}

pub fn footprints(args: FootprintArgs) -> CliResult {
    let mut clip = super::load(&args.clip)?;
    let summary = mocap_io::summary::summarize(&clip, &args.skeleton.summary_options());
    if let Some(e) = &summary.feet_error {
        return Err(format!("{}: {e}", args.clip.display()));
    }
    if summary.up_axis.as_deref() != Some("+Y") {
        return Err(format!(
            "{}: up axis is {}; footprints need a Y-up clip",
            args.clip.display(),
            summary.up_axis.as_deref().unwrap_or("unknown")
        ));
    }
    clip.scale_lengths(summary.metres_per_unit)
        .map_err(|e| format!("{}: {e}", args.clip.display()))?;
    let feet = match &args.skeleton.feet {
        Some(m) => FootJoints::from_mapping(clip.skeleton(), m),
        None => FootJoints::detect(clip.skeleton()),
    }
    .map_err(|e| format!("{}: {e}", args.clip.display()))?;
    let file = FootprintFile {
        footprints: composer::eval::footprints_of(&clip, feet),
    };
    file.write(&args.out).map_err(|e| e.to_string())?;
    eprintln!(
        "wrote {} ({} footprints)",
        args.out.display(),
        file.footprints.len()
    );
    Ok(())
}
