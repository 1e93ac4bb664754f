//! Time of a whole composition — every stage: correction, recognition,
//! speed plan, blending, stitching, footskate cleanup and the report
//! (`ComposeJob::run`) — per footprint list, with the throughput in
//! footprints so criterion prints per-footprint rates.
//!
//! Database: the shared set with the most steps among cmu-deepmimic and
//! bandai-namco, built once outside the measured code (skipped with a
//! notice when the captures are missing). Footprints: a generated walking
//! path with gentle curves of 10, 100 and 1000 footprints, starting and
//! ending standing, strides well inside the database's walking-only area
//! (`support::walking_path`), and the bundled `examples/mixed.json`.
//!
//! A second group composes the same walking paths on that database padded
//! to 600 motions (`support::padded`: its steps plus shifted copies, the
//! patterns and transition graphs learned again on them; for timing only,
//! the copies are not real motion), the size issue 8's target of 1 ms per
//! step is stated for; no captured skeleton has 600 motions.
//!
//! `cargo bench -p composer --bench compose` (about a minute on two
//! cores); `cargo run --release -p composer --example bench_compose` prints
//! the per-stage split and the growth ratios.

#![allow(clippy::unwrap_used, clippy::expect_used)] // bench code

#[allow(dead_code)] // this bench uses only some of the helpers
mod support;

use composer::compose::{ComposeJob, Composer};
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use std::hint::black_box;
use std::time::{Duration, Instant};
use step_db::footprint::Footprint;

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

/// Issue 8's timing target is stated for a 600-motion database.
const PADDED_MOTIONS: usize = 600;

fn bench(c: &mut Criterion) {
    let Some((db, counts)) = support::database(None) else {
        return;
    };
    for (set, n) in &counts {
        eprintln!("database {set}: {n} steps");
    }
    let set = db.steps.set.clone();
    // The real database's stride for both databases: the same footprints.
    let stride = support::walk_stride(&db.patterns);
    eprintln!("composing on {set}; walking stride {stride:.3} m");
    let padded = match support::padded(&db, PADDED_MOTIONS) {
        Ok(p) => support::prepare(p),
        Err(e) => {
            eprintln!("notice: cannot pad `{set}` to {PADDED_MOTIONS} motions ({e}); skipping it");
            None
        }
    };
    let Some(composer) = support::prepare(db) else {
        return;
    };

    let mut lists: Vec<(String, Vec<_>)> = [10, 100, 1000]
        .into_iter()
        .map(|n| (format!("walk/{n}"), support::walking_path(n, stride)))
        .collect();
    match support::mixed() {
        Ok(f) => lists.push(("mixed.json".into(), f)),
        Err(e) => eprintln!("notice: examples/mixed.json skipped ({e})"),
    }

    group(c, &format!("compose/{set}"), &composer, &lists);
    if let Some(padded) = &padded {
        // Walking paths only: mixed.json's behaviours are covered above.
        let n = padded.database().steps.steps.len();
        group(c, &format!("compose/{set}-padded-{n}"), padded, &lists[..3]);
    }
}

fn group(c: &mut Criterion, name: &str, composer: &Composer, lists: &[(String, Vec<Footprint>)]) {
    let mut g = c.benchmark_group(name);
    for (name, footprints) in lists {
        // A list that does not compose is a bug, not a timing.
        let t = Instant::now();
        ComposeJob::new(footprints, composer)
            .run()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let once = t.elapsed();
        // Long compositions (~0.25 s for 1000 footprints): criterion's
        // minimum of 10 samples, one composition each, in about 3 s.
        if once > Duration::from_millis(30) {
            g.sampling_mode(SamplingMode::Flat);
            g.measurement_time((once * 12).max(Duration::from_secs(3)));
        } else {
            g.sampling_mode(SamplingMode::Auto);
            g.measurement_time(Duration::from_secs(3));
        }
        g.throughput(Throughput::Elements(footprints.len() as u64));
        g.bench_with_input(
            BenchmarkId::from_parameter(name),
            footprints,
            |b, footprints| {
                b.iter(|| black_box(ComposeJob::new(footprints, composer).run().unwrap()))
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench
}
criterion_main!(benches);
