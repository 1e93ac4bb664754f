//! Footskate cleanup per frame against plain forward kinematics of the same
//! frames, in the same run.
//!
//! For each of a few shared clips (scaled to metres): `fk` runs
//! [`Pose::compute`] over every frame into one reused pose; `cleanup` runs
//! [`KovarCleaner::clean`] on the whole clip with plant constraints on its
//! feet (which includes its own forward kinematics of every frame, the IK of
//! every affected frame and the residual check). Throughput is in frames.
//! After each clip the bench prints cleanup time ÷ FK time, both taken from
//! the samples criterion measured in this run.
//!
//! footskate-ik does not depend on step-db, so the plants here come from a
//! simple rule, not step-db's detector: an ankle within 4 cm of its lowest
//! 10 % of heights and slower than 0.6 m/s (centred difference), runs of at
//! least 3 frames, each held where the clip has it
//! ([`PlantConstraint::holding`]).
//!
//! The mocap folder is `$STEPWISE_MOCAP` if set, else
//! `<workspace>/../shared/mocap`; if it is missing the bench says so and
//! measures nothing. About 30 s in all.

use criterion::{Criterion, Throughput};
use footskate_ik::leg::WorldPoses;
use footskate_ik::{FootskateCleaner, KovarCleaner, Legs, PlantConstraint};
use mocap_io::{Clip, FootJoints, Pose, Side, bvh};
use std::cell::RefCell;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const CLIPS: &[&str] = &[
    "cmu-deepmimic/07_03.bvh",
    "bandai-namco/dataset-2_walk_normal_001.bvh",
    "cmu-hahne/01_01.bvh",
];

fn mocap_dir() -> PathBuf {
    match std::env::var_os("STEPWISE_MOCAP").filter(|v| !v.is_empty()) {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap"),
    }
}

fn load(path: &Path) -> Result<(Clip, FootJoints), String> {
    let mut clip = bvh::read_file(path).map_err(|e| e.to_string())?.clip;
    let summary = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(summary.metres_per_unit)
        .map_err(|e| e.to_string())?;
    let feet = FootJoints::detect(clip.skeleton()).map_err(|e| e.to_string())?;
    Ok((clip, feet))
}

fn simple_plants(clip: &Clip, feet: &FootJoints) -> Result<Vec<PlantConstraint>, String> {
    let poses = WorldPoses::compute(clip);
    let legs = Legs::with_poses(clip.skeleton(), feet, &poses).map_err(|e| e.to_string())?;
    let n = clip.frame_count();
    let dt = clip.frame_time();
    let mut out = Vec::new();
    for side in [Side::Left, Side::Right] {
        let ankle = feet.side(side).ankle;
        let p: Vec<_> = (0..n).map(|f| poses.position(f, ankle)).collect();
        let mut heights: Vec<f64> = p.iter().map(|v| v.y).collect();
        heights.sort_by(f64::total_cmp);
        let low = heights.get(n / 10).copied().unwrap_or(0.0) + 0.04;
        let planted: Vec<bool> = (0..n)
            .map(|f| {
                let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
                let d = p[b] - p[a];
                let speed = d.x.hypot(d.z) / ((b - a).max(1) as f64 * dt);
                p[f].y < low && speed < 0.6
            })
            .collect();
        let mut f = 0;
        while f < n {
            if !planted[f] {
                f += 1;
                continue;
            }
            let start = f;
            while f < n && planted[f] {
                f += 1;
            }
            if f - start >= 3 {
                out.push(
                    PlantConstraint::holding(&poses, &legs, side, start, f - 1)
                        .map_err(|e| e.to_string())?,
                );
            }
        }
    }
    Ok(out)
}

/// Mean time per iteration over every sample criterion took.
fn mean(samples: &RefCell<Vec<(u64, Duration)>>) -> f64 {
    let s = samples.borrow();
    let iters: u64 = s.iter().map(|(i, _)| i).sum();
    let total: f64 = s.iter().map(|(_, d)| d.as_secs_f64()).sum();
    total / iters.max(1) as f64
}

fn bench_clip(c: &mut Criterion, rel: &str, clip: &Clip, feet: &FootJoints) -> Result<(), String> {
    let constraints = simple_plants(clip, feet)?;
    let cleaner = KovarCleaner::default();
    cleaner
        .clean(clip, feet, &constraints)
        .map_err(|e| format!("{rel}: {e}"))?;
    let frames = clip.frame_count();
    println!(
        "{rel}: {frames} frames, {} joints, {} plants",
        clip.skeleton().joint_count(),
        constraints.len()
    );
    let fk_samples = RefCell::new(Vec::new());
    let clean_samples = RefCell::new(Vec::new());
    let mut group = c.benchmark_group(format!("per_frame/{rel}"));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(frames as u64));
    let mut pose = Pose::for_skeleton(clip.skeleton());
    group.bench_function("fk", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                for f in 0..frames {
                    pose.compute(black_box(clip), f);
                    black_box(&pose);
                }
            }
            let d = start.elapsed();
            fk_samples.borrow_mut().push((iters, d));
            d
        })
    });
    group.bench_function("cleanup", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                let _ = black_box(cleaner.clean(black_box(clip), feet, &constraints));
            }
            let d = start.elapsed();
            clean_samples.borrow_mut().push((iters, d));
            d
        })
    });
    group.finish();
    let (fk, clean) = (mean(&fk_samples), mean(&clean_samples));
    println!(
        "{rel}: FK {:.2} µs/frame, cleanup {:.2} µs/frame, cleanup / FK = {:.2}",
        fk / frames as f64 * 1e6,
        clean / frames as f64 * 1e6,
        clean / fk
    );
    Ok(())
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let dir = mocap_dir();
    if !dir.is_dir() {
        println!(
            "cleanup bench: mocap folder {} is missing (set STEPWISE_MOCAP); nothing measured",
            dir.display()
        );
        return;
    }
    for rel in CLIPS {
        match load(&dir.join(rel)).and_then(|(clip, feet)| bench_clip(&mut c, rel, &clip, &feet)) {
            Ok(()) => {}
            Err(why) => println!("cleanup bench: skipping {rel}: {why}"),
        }
    }
    c.final_summary();
}
