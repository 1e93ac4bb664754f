//! Parsing and forward-kinematics benchmarks on the shared mocap clips.
//!
//! Groups:
//! - `parse/largest_shared_clip`: our `bvh::read_bytes` against
//!   `bvh_anim::from_bytes` on the largest `.bvh` under the mocap folder
//!   (found by size at run time; `cmu-hahne/01_01.bvh`, ~2 MB), throughput in
//!   bytes. `ours_with_poses` also builds the clip's quaternion poses, which
//!   `read_bytes` leaves for first use (bvh_anim has no such step).
//! - `parse/synthetic_50mb`: the same two readers on a ~50 MB BVH built in
//!   memory from that clip: its hierarchy, then its motion lines repeated until
//!   the text reaches 50 MB, with `Frames:` adjusted. Flat sampling, 10
//!   samples.
//! - `fk/per_frame`: [`Pose::compute`] over every frame of the largest clip
//!   into one reused pose (the allocation-free path), and
//!   [`fk::ClipPositions::compute`] (allocates the whole clip's positions).
//!   Throughput in frames.
//!
//! The mocap folder is `$STEPWISE_MOCAP` if set, else
//! `<workspace>/../shared/mocap`. If it is missing (or holds no readable
//! clip), the data benchmarks are skipped with a message; nothing panics.
//!
//! Budget: the whole `cargo bench -p mocap-io` takes roughly two to three
//! minutes on a 2-core machine (mostly bvh_anim on the 50 MB input).

use criterion::{BenchmarkGroup, Criterion, SamplingMode, Throughput, measurement::WallTime};
use mocap_io::{Clip, Pose, bvh, fk};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Size the synthetic input is grown to (at least).
const SYNTHETIC_BYTES: usize = 50_000_000;

fn mocap_dir() -> PathBuf {
    match std::env::var_os("STEPWISE_MOCAP").filter(|v| !v.is_empty()) {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap"),
    }
}

fn collect_bvh(dir: &Path, out: &mut Vec<(u64, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect_bvh(&path, out);
        } else if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            && let Ok(meta) = entry.metadata()
        {
            out.push((meta.len(), path));
        }
    }
}

/// The largest `.bvh` under `dir`, by file size.
fn largest_clip(dir: &Path) -> Option<PathBuf> {
    let mut files = Vec::new();
    collect_bvh(dir, &mut files);
    files.into_iter().max().map(|(_, path)| path)
}

/// A BVH of at least `target` bytes: the hierarchy and MOTION header of
/// `bytes` with its motion section repeated, and `Frames:` set to match.
fn synthetic(bytes: &[u8], frames: usize, target: usize) -> Result<Vec<u8>, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("clip is not UTF-8: {e}"))?;
    let motion = text
        .find("\nMOTION")
        .ok_or_else(|| "no MOTION line".to_owned())?;
    let frame_time_at = text[motion..]
        .find("Frame Time")
        .map(|i| motion + i)
        .ok_or_else(|| "no Frame Time line".to_owned())?;
    let body_at = text[frame_time_at..]
        .find('\n')
        .map(|i| frame_time_at + i + 1)
        .ok_or_else(|| "nothing after Frame Time".to_owned())?;
    let frame_time_line = text[frame_time_at..body_at].trim_end();
    let mut body = text[body_at..].trim_end().to_owned();
    body.push('\n');
    let header = &text[..motion + 1];
    let copies = target
        .saturating_sub(header.len())
        .div_ceil(body.len())
        .max(1);
    let mut out = String::with_capacity(header.len() + 64 + copies * body.len());
    out.push_str(header);
    out.push_str(&format!(
        "MOTION\nFrames: {}\n{frame_time_line}\n",
        frames * copies
    ));
    for _ in 0..copies {
        out.push_str(&body);
    }
    Ok(out.into_bytes())
}

fn ours_vs_bvh_anim(group: &mut BenchmarkGroup<'_, WallTime>, bytes: &[u8]) {
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.bench_function("ours", |b| b.iter(|| bvh::read_bytes(black_box(bytes))));
    // Poses (quaternions) are built lazily; this variant includes building
    // them, i.e. everything a caller that runs FK afterwards pays.
    group.bench_function("ours_with_poses", |b| {
        b.iter(|| {
            let loaded = bvh::read_bytes(black_box(bytes));
            if let Ok(l) = &loaded
                && l.clip.frame_count() > 0
            {
                black_box(l.clip.frame_rotations(0));
            }
            loaded
        })
    });
    group.bench_function("bvh_anim", |b| {
        b.iter(|| bvh_anim::from_bytes(black_box(bytes)))
    });
}

fn fk_benches(c: &mut Criterion, clip: &Clip) {
    let frames = clip.frame_count();
    let mut group = c.benchmark_group("fk/per_frame");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .throughput(Throughput::Elements(frames as u64));
    let mut pose = Pose::for_skeleton(clip.skeleton());
    group.bench_function("pose_compute_all_frames", |b| {
        b.iter(|| {
            for f in 0..frames {
                pose.compute(black_box(clip), f);
                black_box(&pose);
            }
        })
    });
    group.bench_function("clip_positions", |b| {
        b.iter(|| fk::ClipPositions::compute(black_box(clip)))
    });
    group.finish();
}

fn run(c: &mut Criterion) -> Result<(), String> {
    let dir = mocap_dir();
    if !dir.is_dir() {
        return Err(format!(
            "mocap folder {} is missing (set STEPWISE_MOCAP)",
            dir.display()
        ));
    }
    let dir = dir.canonicalize().unwrap_or(dir);
    let path = largest_clip(&dir)
        .ok_or_else(|| format!("no .bvh file under the mocap folder {}", dir.display()))?;
    let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let loaded = bvh::read_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Err(e) = bvh_anim::from_bytes(&bytes) {
        return Err(format!("bvh_anim cannot read {}: {e}", path.display()));
    }
    let clip = loaded.clip;
    println!(
        "largest shared clip: {} ({} bytes, {} frames, {} joints)",
        path.display(),
        bytes.len(),
        clip.frame_count(),
        clip.skeleton().joint_count()
    );

    let mut group = c.benchmark_group("parse/largest_shared_clip");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(50);
    ours_vs_bvh_anim(&mut group, &bytes);
    group.finish();

    let big = synthetic(&bytes, clip.frame_count(), SYNTHETIC_BYTES)?;
    let big_frames = bvh::read_bytes(&big)
        .map_err(|e| format!("synthetic input: {e}"))?
        .clip
        .frame_count();
    if let Err(e) = bvh_anim::from_bytes(&big) {
        return Err(format!("bvh_anim cannot read the synthetic input: {e}"));
    }
    println!("synthetic input: {} bytes, {big_frames} frames", big.len());
    let mut group = c.benchmark_group("parse/synthetic_50mb");
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8));
    ours_vs_bvh_anim(&mut group, &big);
    group.finish();
    drop(big);

    fk_benches(c, &clip);
    Ok(())
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    if let Err(why) = run(&mut c) {
        println!("parse_fk: skipping the data benchmarks: {why}");
    }
    c.final_summary();
}
