//! Database build and load benchmarks on the shared `cmu-deepmimic` set.
//!
//! Groups (all run in one `cargo bench -p step-db`, so the ratios below are
//! measured under the same conditions):
//! - `db/parse_only/cmu-deepmimic`: every clip of the set read from disk with
//!   `mocap_io::bvh::read_file`, its poses forced (`frame_rotations(0)`;
//!   poses are built lazily on first use). This is the parsing the build
//!   itself has to do, and nothing else. The clip list is the build's: the
//!   manifest's entries for the set, or every `.bvh` under `<mocap>/<set>/`
//!   when the manifest has none.
//! - `db/build/cmu-deepmimic`: `step_db::build::build_database` with the
//!   default options (read, scale, contacts, segmentation, mirroring,
//!   records). Progress bar off.
//! - `db/load_binary/cmu-deepmimic`: `StepDatabase::from_binary` on the bytes
//!   of that database, encoded once before timing (decoding and the
//!   consistency checks of `finish_load`; no disk access).
//! - `db/load_ron/cmu-deepmimic`: `StepDatabase::from_ron` likewise, for
//!   information only.
//!
//! How to read the ratios (take the middle value of each `time: [lo mid hi]`
//! line criterion prints):
//! - build / parse = `db/build` ÷ `db/parse_only`. Target: ≤ 3. Above that,
//!   the build spends more on its own work than on reading the files.
//! - build / load = `db/build` ÷ `db/load_binary`. Target: ≥ 10. Loading the
//!   binary database must be clearly cheaper than rebuilding it.
//!
//! The database's size (steps, binary and RON bytes) is printed before the
//! timed runs.
//!
//! The mocap folder is found with `mocap_io::data::mocap_dir(None)`
//! (`$STEPWISE_MOCAP`, else `../shared/mocap`). If it is missing, or the set
//! cannot be built, the benchmarks are skipped with a message; nothing
//! panics.
//!
//! Budget: the whole `cargo bench -p step-db` takes about two to three
//! minutes on a 2-core machine (plus compilation).

use criterion::{Criterion, SamplingMode};
use mocap_io::bvh;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;

const SET: &str = "cmu-deepmimic";

/// The clip files of `set`, as the build takes them: the manifest's
/// entries, else every `.bvh` under `<dir>/<set>/`.
fn clip_paths(opts: &BuildOptions) -> Result<Vec<PathBuf>, String> {
    let mut files: Vec<PathBuf> = opts
        .manifest
        .clips
        .iter()
        .filter(|c| c.set == opts.set)
        .map(|c| opts.mocap_dir.join(&c.file))
        .collect();
    if files.is_empty() {
        let dir = opts.mocap_dir.join(&opts.set);
        files = mocap_io::data::bvh_files(&dir)
            .map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    }
    if files.is_empty() {
        return Err(format!("set `{}` has no clips", opts.set));
    }
    files.sort();
    Ok(files)
}

/// Reads every file and builds its poses; returns the total frame count.
fn parse_all(files: &[PathBuf]) -> usize {
    let mut frames = 0;
    for path in files {
        // Clips the build would skip as unreadable are skipped here too.
        if let Ok(loaded) = bvh::read_file(path) {
            let clip = loaded.clip;
            if clip.frame_count() > 0 {
                black_box(clip.frame_rotations(0));
            }
            frames += clip.frame_count();
        }
    }
    frames
}

fn run(c: &mut Criterion, dir: &Path) -> Result<(), String> {
    let opts = BuildOptions::new(dir, SET).map_err(|e| e.to_string())?;
    let files = clip_paths(&opts)?;
    let frames = parse_all(&files);
    let (db, _report) = build_database(&opts).map_err(|e| e.to_string())?;
    let binary = db.to_binary().map_err(|e| e.to_string())?;
    let ron = db.to_ron().map_err(|e| e.to_string())?;
    // Both encodings must load before they are timed.
    StepDatabase::from_binary(&binary, "bench").map_err(|e| e.to_string())?;
    StepDatabase::from_ron(&ron, "bench").map_err(|e| e.to_string())?;
    println!(
        "{SET}: {} files ({frames} frames), {} clips used, {} skipped, {} steps; \
         binary {} bytes, RON {} bytes",
        files.len(),
        db.build.sources.len(),
        db.build.skipped.len(),
        db.steps.len(),
        binary.len(),
        ron.len()
    );
    drop(db);

    let mut group = c.benchmark_group("db/parse_only");
    group
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(20))
        .sample_size(50);
    group.bench_function(SET, |b| b.iter(|| parse_all(black_box(&files))));
    group.finish();

    let mut group = c.benchmark_group("db/build");
    group
        .warm_up_time(Duration::from_secs(3))
        .measurement_time(Duration::from_secs(40))
        .sample_size(50);
    group.bench_function(SET, |b| b.iter(|| build_database(black_box(&opts))));
    group.finish();

    let mut group = c.benchmark_group("db/load_binary");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(15))
        .sample_size(50);
    group.bench_function(SET, |b| {
        b.iter(|| StepDatabase::from_binary(black_box(&binary), "bench"))
    });
    group.finish();

    let mut group = c.benchmark_group("db/load_ron");
    group
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10))
        .sample_size(10);
    group.bench_function(SET, |b| {
        b.iter(|| StepDatabase::from_ron(black_box(&ron), "bench"))
    });
    group.finish();
    Ok(())
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    match mocap_io::data::mocap_dir(None) {
        Ok(dir) => {
            if let Err(why) = run(&mut c, &dir) {
                println!("build: skipping the database benchmarks: {why}");
            }
        }
        Err(e) => println!("build: skipping the database benchmarks: {e}"),
    }
    c.final_summary();
}
