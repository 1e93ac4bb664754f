//! Time per step (extraction + blending, the whole `BlendJob::run`: pool,
//! selection, synthesis of the landing for the residual feedback, the
//! final clip) against database size, the paper's Figure 10, for both
//! solvers; and extraction alone with the k-d tree and with a linear scan,
//! up to 10,000 motions.
//!
//! Databases (`blend::eval::padded_steps`): bandai-namco (442 real
//! motions, twins included); 200 = 100 evenly spaced original steps and
//! their twins. Beyond 442 bandai-namco has no more real motion: the
//! 600-, 2,500- and 10,000-motion sets add copies of the real steps (each
//! with its twin) with the whole motion shifted by up to ±5 cm in the
//! support frame (so their landings differ), for timing only.
//! Targets: the real complete steps' own footprints moved by (+2, −1) cm
//! and +3°, cycled.

#![allow(clippy::unwrap_used, clippy::expect_used)] // bench code

use blend::{
    BlendJob, BlendSolver, CandidateOptions, CandidateSet, IndexKind, LabelMatch, MousasSolver,
    Rig, StepSpaceIdw, TargetStep,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;

fn database() -> StepDatabase {
    let dir = mocap_io::data::mocap_dir(None).expect("the shared captures (../shared/mocap)");
    build_database(&BuildOptions::new(dir, "bandai-namco").unwrap())
        .unwrap()
        .0
}

fn set(db: &StepDatabase, n: usize, index: IndexKind) -> CandidateSet {
    let options = CandidateOptions { index };
    let steps = blend::eval::padded_steps(db, n).into_iter().map(Arc::new);
    CandidateSet::from_steps(Rig::of(db), steps, options).unwrap()
}

fn targets(db: &StepDatabase) -> Vec<TargetStep> {
    db.steps
        .iter()
        .filter_map(TargetStep::from_record)
        .map(|mut t| {
            let f = t.support.frame();
            t.end.position = f.to_world(f.to_local(t.end.position) + DVec3::new(0.02, 0.0, -0.01));
            t.end.heading_deg += 3.0;
            t
        })
        .collect()
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(600))
        .measurement_time(Duration::from_secs(2))
}

fn bench(c: &mut Criterion) {
    let db = database();
    let targets = targets(&db);
    let paper = MousasSolver::default();
    let idw = StepSpaceIdw::default();
    let solvers: [&dyn BlendSolver; 2] = [&paper, &idw];

    let mut g = c.benchmark_group("step");
    for n in [200, 442, 600] {
        let s = set(&db, n, IndexKind::KdTree);
        for solver in solvers {
            let mut i = 0;
            g.bench_with_input(BenchmarkId::new(solver.name(), n), &s, |b, s| {
                b.iter(|| {
                    let t = targets[i % targets.len()];
                    i += 1;
                    black_box(BlendJob::new(t, s).run(solver).unwrap())
                })
            });
        }
    }
    g.finish();

    // Extraction alone (the selection: index queries, polygon search,
    // weights): the only part whose work depends on the database size.
    let mut g = c.benchmark_group("extraction");
    for n in [600, 2500, 10_000] {
        let kd = set(&db, n, IndexKind::KdTree);
        let brute = kd.with_index(IndexKind::BruteForce);
        for (name, s) in [("kd-tree", &kd), ("linear-scan", &brute)] {
            let mut i = 0;
            g.bench_with_input(
                BenchmarkId::new(format!("mousas2014/{name}"), n),
                s,
                |b, s| {
                    b.iter(|| {
                        let t = targets[i % targets.len()];
                        i += 1;
                        let l = t.local();
                        let pool = s
                            .pool(l.behaviour, l.action, LabelMatch::default())
                            .unwrap();
                        black_box(paper.select(&l, &pool).unwrap())
                    })
                },
            );
        }
    }
    g.finish();

    // The whole step at the largest size, both indexes.
    let mut g = c.benchmark_group("step-10000");
    let kd = set(&db, 10_000, IndexKind::KdTree);
    let brute = kd.with_index(IndexKind::BruteForce);
    for (name, s) in [("kd-tree", &kd), ("linear-scan", &brute)] {
        let mut i = 0;
        g.bench_function(format!("mousas2014/{name}"), |b| {
            b.iter(|| {
                let t = targets[i % targets.len()];
                i += 1;
                black_box(BlendJob::new(t, s).run(&paper).unwrap())
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench
}
criterion_main!(benches);
