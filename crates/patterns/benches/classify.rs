//! Recognition benchmark: `correct` + `PaperClassifier::classify` on
//! synthetic walking and running sequences of 100, 1,000 and 10,000
//! footprints, with the patterns learned once from the `cmu-deepmimic`
//! database of the shared captures.
//!
//! Groups: `recognise/100`, `recognise/1000`, `recognise/10000` (criterion),
//! then a direct timing (median of repeated runs) that prints the ratios
//! 1,000 / 100 and 10,000 / 1,000: recognition is linear in the number of
//! footprints (each step looks at a bounded number of neighbours), so both
//! ratios should be close to 10.
//!
//! The sequences alternate segments of walking (1.3 m strides at 1.3 m/s,
//! in `A_walk ∩ A_run`, decided by the speed split) and running (2.4 m
//! strides at 4 m/s, in the running-only area) along a gently winding path,
//! with touch-down times; every footprint is reachable, so correction only
//! validates and checks. Label counts are printed before timing.
//!
//! The mocap folder is found with `mocap_io::data::mocap_dir(None)`; if it
//! is missing or the database cannot be built, the benchmark is skipped
//! with a message.

use criterion::{BenchmarkId, Criterion};
use mocap_io::Side;
use patterns::correct::{CorrectionMode, correct};
use patterns::{BehaviourClassifier, PaperClassifier, Patterns};
use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};
use step_db::build::{BuildOptions, build_database};
use step_db::footprint::Footprint;

const SET: &str = "cmu-deepmimic";
const SIZES: [usize; 3] = [100, 1_000, 10_000];

/// `n` footprints: segments of 24 walking then 16 running footprints.
fn sequence(n: usize) -> Vec<Footprint> {
    let mut out = Vec::with_capacity(n);
    let (mut x, mut z, mut t) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let running = i % 40 >= 24;
        let (half_stride, speed) = if running { (1.2, 4.0) } else { (0.65, 1.3) };
        // Heading winds by ±25° over 60 footprints.
        let heading: f64 = 25.0 * (i as f64 * std::f64::consts::TAU / 60.0).sin();
        let (s, c) = heading.to_radians().sin_cos();
        if i > 0 {
            x += s * half_stride;
            z += c * half_stride;
            t += half_stride / speed;
        }
        let foot = if i % 2 == 0 { Side::Left } else { Side::Right };
        let lateral = if foot == Side::Left { 0.1 } else { -0.1 };
        out.push(Footprint {
            foot,
            position: [x + c * lateral, 0.0, z - s * lateral],
            heading_deg: heading,
            behaviour: None,
            time: Some(t),
        });
    }
    out
}

fn recognise(f: &[Footprint], p: &Patterns) -> usize {
    let c = correct(f, p, CorrectionMode::Correct).map(|c| c.footprints);
    match c {
        Ok(f) => PaperClassifier::default()
            .classify(&f, p)
            .map_or(0, |l| l.len()),
        Err(_) => 0,
    }
}

fn median_time(f: &[Footprint], p: &Patterns, runs: usize) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            black_box(recognise(black_box(f), p));
            start.elapsed()
        })
        .collect();
    times.sort();
    times[runs / 2]
}

fn run(c: &mut Criterion, dir: &Path) -> Result<(), String> {
    let opts = BuildOptions::new(dir, SET).map_err(|e| e.to_string())?;
    let (db, _) = build_database(&opts).map_err(|e| e.to_string())?;
    let p = Patterns::learn(&db).map_err(|e| e.to_string())?;
    let sequences: Vec<(usize, Vec<Footprint>)> = SIZES.iter().map(|&n| (n, sequence(n))).collect();
    for (n, f) in &sequences {
        let corrected = correct(f, &p, CorrectionMode::Correct).map_err(|e| e.to_string())?;
        let labels = PaperClassifier::default()
            .classify(&corrected.footprints, &p)
            .map_err(|e| e.to_string())?;
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for l in &labels {
            *counts.entry(l.label.name()).or_default() += 1;
        }
        println!(
            "{n} footprints: {} corrections; labels {counts:?}",
            corrected.corrections.len()
        );
    }
    let mut group = c.benchmark_group("recognise");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(30);
    for (n, f) in &sequences {
        group.bench_with_input(BenchmarkId::from_parameter(n), f, |b, f| {
            b.iter(|| recognise(black_box(f), &p))
        });
    }
    group.finish();
    let t: Vec<Duration> = sequences
        .iter()
        .map(|(n, f)| median_time(f, &p, if *n >= 10_000 { 31 } else { 301 }))
        .collect();
    for ((n, _), t) in sequences.iter().zip(&t) {
        println!("recognise/{n}: median {:.1} µs", t.as_secs_f64() * 1e6);
    }
    println!(
        "ratios (linear ⇒ ≈ 10): 1,000 / 100 = {:.1}, 10,000 / 1,000 = {:.1}",
        t[1].as_secs_f64() / t[0].as_secs_f64(),
        t[2].as_secs_f64() / t[1].as_secs_f64()
    );
    Ok(())
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    match mocap_io::data::mocap_dir(None) {
        Ok(dir) => {
            if let Err(why) = run(&mut c, &dir) {
                println!("classify: skipping the recognition benchmark: {why}");
            }
        }
        Err(e) => println!("classify: skipping the recognition benchmark: {e}"),
    }
    c.final_summary();
}
