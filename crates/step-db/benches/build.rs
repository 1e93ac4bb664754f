//! Database build and load benchmarks on the shared `cmu-deepmimic` set.
//!
//! Groups (all run in one `cargo bench -p step-db`, so the ratios below are
//! measured under the same conditions):
//! - `db/parse_only/cmu-deepmimic`: every clip of the set (under every
//!   capture folder) read from disk with `mocap_io::bvh::read_file`, its
//!   poses forced (`frame_rotations(0)`; poses are built lazily on first
//!   use). This is the parsing the build itself has to do, and nothing else.
//! - `db/build/cmu-deepmimic`: `step_db::build::build_database` with the
//!   default options on the default folders (`../shared/mocap` and
//!   `../shared/mocap-extra`: read, scale, resample, contacts,
//!   segmentation, mirroring, records). Progress bar off.
//! - `db/build/cmu-deepmimic-old`: the same on the first folder alone (the
//!   database before `mocap-extra`), for the ratio new ÷ old.
//! - `db/build_growth/N`: the build on the first N clips of the set (in
//!   path order, both folders; linked into a scratch folder), at 30 fps,
//!   for N = 16, 32, 48 and all: growth with the number of clips.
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
//! The databases' sizes (clips, frames, steps, binary and RON bytes) are
//! printed before the timed runs.
//!
//! The capture folders are found with `mocap_io::data::mocap_roots(&[])`
//! (`$STEPWISE_MOCAP`, else `../shared/mocap` and `../shared/mocap-extra`).
//! If they are missing, or the set cannot be built, the benchmarks are
//! skipped with a message; nothing panics.
//!
//! Budget: the whole `cargo bench -p step-db` takes about five minutes on a
//! 2-core machine (plus compilation).

use criterion::{Criterion, SamplingMode};
use mocap_io::bvh;
use mocap_io::data::MocapRoots;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;

const SET: &str = "cmu-deepmimic";

/// The clip files of the set, as the build takes them: every `.bvh` of
/// the set's folder under each capture folder.
fn clip_paths(opts: &BuildOptions) -> Result<Vec<PathBuf>, String> {
    let clips = opts.mocap.set_clips(&opts.set)?;
    if clips.is_empty() {
        return Err(format!("set `{}` has no clips", opts.set));
    }
    Ok(clips
        .iter()
        .map(|c| opts.mocap.roots()[c.root].join(&c.rel))
        .collect())
}

/// A scratch capture folder holding links to the first `n` clips of
/// `files` (absolute paths) under `SET/`.
fn subset(files: &[PathBuf], n: usize) -> Result<PathBuf, String> {
    let dir = std::env::temp_dir().join(format!("step-db-bench-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let set_dir = dir.join(SET);
    std::fs::create_dir_all(&set_dir).map_err(|e| format!("{}: {e}", set_dir.display()))?;
    for f in files.iter().take(n) {
        let name = f.file_name().ok_or("a clip without a file name")?;
        let abs = std::fs::canonicalize(f).map_err(|e| format!("{}: {e}", f.display()))?;
        #[cfg(unix)]
        std::os::unix::fs::symlink(&abs, set_dir.join(name))
            .map_err(|e| format!("{}: {e}", set_dir.display()))?;
        #[cfg(not(unix))]
        std::fs::copy(&abs, set_dir.join(name))
            .map_err(|e| format!("{}: {e}", set_dir.display()))?;
    }
    Ok(dir)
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

fn describe(what: &str, files: usize, db: &StepDatabase, binary: usize, ron: usize) {
    println!(
        "{what}: {files} files, {} clips used, {} left out, {} steps at {} fps; \
         binary {binary} bytes, RON {ron} bytes",
        db.build.sources.len(),
        db.build.skipped.len(),
        db.steps.len(),
        db.build.fps,
    );
}

fn run(c: &mut Criterion, roots: &MocapRoots) -> Result<(), String> {
    let opts = BuildOptions::new(roots, SET).map_err(|e| e.to_string())?;
    let old = BuildOptions::new(roots.roots()[0].clone(), SET).map_err(|e| e.to_string())?;
    let files = clip_paths(&opts)?;
    let frames = parse_all(&files);
    println!("{SET}: {} files, {frames} frames", files.len());
    let (db, _report) = build_database(&opts).map_err(|e| e.to_string())?;
    let binary = db.to_binary().map_err(|e| e.to_string())?;
    let ron = db.to_ron().map_err(|e| e.to_string())?;
    // Both encodings must load before they are timed.
    StepDatabase::from_binary(&binary, "bench").map_err(|e| e.to_string())?;
    StepDatabase::from_ron(&ron, "bench").map_err(|e| e.to_string())?;
    describe(SET, files.len(), &db, binary.len(), ron.len());
    drop(db);
    let (old_db, _) = build_database(&old).map_err(|e| e.to_string())?;
    let old_binary = old_db.to_binary().map_err(|e| e.to_string())?.len();
    let old_ron = old_db.to_ron().map_err(|e| e.to_string())?.len();
    describe(
        &format!("{SET}-old ({})", roots.roots()[0].display()),
        clip_paths(&old)?.len(),
        &old_db,
        old_binary,
        old_ron,
    );
    drop(old_db);

    let mut group = c.benchmark_group("db/parse_only");
    group
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(20))
        .sample_size(30);
    group.bench_function(SET, |b| b.iter(|| parse_all(black_box(&files))));
    group.finish();

    let mut group = c.benchmark_group("db/build");
    group
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(3))
        .measurement_time(Duration::from_secs(40))
        .sample_size(20);
    group.bench_function(SET, |b| b.iter(|| build_database(black_box(&opts))));
    group.bench_function(format!("{SET}-old"), |b| {
        b.iter(|| build_database(black_box(&old)))
    });
    group.finish();

    let mut group = c.benchmark_group("db/build_growth");
    group
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(20))
        .sample_size(10);
    let mut sizes: Vec<usize> = [16, 32, 48]
        .into_iter()
        .filter(|&n| n < files.len())
        .collect();
    sizes.push(files.len());
    let mut scratch = Vec::new();
    for n in sizes {
        let dir = subset(&files, n)?;
        let mut sub = BuildOptions::new(&dir, SET).map_err(|e| e.to_string())?;
        sub.fps = Some(30.0);
        let (db, _) = build_database(&sub).map_err(|e| e.to_string())?;
        println!(
            "growth {n} clips: {} steps, {} frames of motion",
            db.steps.len(),
            db.steps.iter().map(|s| s.motion.frames).sum::<usize>()
        );
        group.bench_function(format!("{n}"), |b| {
            b.iter(|| build_database(black_box(&sub)))
        });
        scratch.push(dir);
    }
    group.finish();
    for d in scratch {
        let _ = std::fs::remove_dir_all(d);
    }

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
    match mocap_io::data::mocap_roots(&[]) {
        Ok(roots) => {
            if let Err(why) = run(&mut c, &roots) {
                println!("build: skipping the database benchmarks: {why}");
            }
        }
        Err(e) => println!("build: skipping the database benchmarks: {e}"),
    }
    c.final_summary();
}
