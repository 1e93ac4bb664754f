//! Retargeting per frame against forward kinematics of the same clip, in
//! one run (`cargo bench -p retarget`): the humanoid3d walk `02_02` onto
//! cmu `01_01`'s 31-joint skeleton. Skipped without the shared data.

#![allow(clippy::unwrap_used, clippy::expect_used)] // bench code

use criterion::{Criterion, criterion_group, criterion_main};
use mocap_io::fk::ClipPositions;
use retarget::{BoneDirections, Retargeter, Roles};

fn load(rel: &str) -> Option<mocap_io::Clip> {
    let path = mocap_io::data::mocap_roots(&[]).ok()?.resolve(rel).ok()?;
    let mut clip = mocap_io::bvh::read_file(path).ok()?.clip;
    let feet = mocap_io::FootJoints::detect(clip.skeleton()).ok()?;
    let l = mocap_io::units::leg_length(clip.skeleton(), &feet)?;
    let unit = mocap_io::units::LengthUnit::from_leg_length(l)?;
    clip.scale_lengths(unit.metres_per_unit()).ok()?;
    Some(clip)
}

fn bench(c: &mut Criterion) {
    let (Some(source), Some(target)) =
        (load("cmu-deepmimic/02_02.bvh"), load("cmu-hahne/01_01.bvh"))
    else {
        eprintln!("skipped: no shared capture data (set STEPWISE_MOCAP)");
        return;
    };
    let sr = Roles::guess(source.skeleton()).unwrap();
    let tr = Roles::guess(target.skeleton()).unwrap();
    let out = BoneDirections
        .retarget(&source, &sr, target.skeleton(), &tr)
        .unwrap();
    let mut g = c.benchmark_group(format!("{} frames", source.frame_count()));
    g.bench_function("forward kinematics of the source", |b| {
        b.iter(|| ClipPositions::compute(&source))
    });
    g.bench_function("forward kinematics of the result", |b| {
        b.iter(|| ClipPositions::compute(&out))
    });
    g.bench_function("retarget onto cmu 01_01", |b| {
        b.iter(|| BoneDirections.retarget(&source, &sr, target.skeleton(), &tr))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
