//! Time of a whole composition (every stage) against the number of
//! footprints, with the per-stage split, and the cost per step against one
//! `blend::BlendJob` run (extraction + blending alone) on the same
//! candidate set.
//!
//! `cargo run --release -p composer --example bench_compose [-- [REPS]
//! [--sizes 10,100,1000] [--set NAME] [--motions N]]` (`REPS` multiplies
//! the default repetitions; `taskset -c 0 …` for one core). The database is
//! the shared set with the most steps unless `--set` names one (see
//! `benches/support/mod.rs`, shared with `cargo bench -p composer --bench
//! compose`); `--motions N` pads it (or thins it) to N motions, for timing
//! only (`support::padded`: shifted copies of its steps, not real motion;
//! issue 8's target is stated for 600). The footprints are a generated
//! walking path of 10, 100 and 1000 footprints, its stride from the real
//! database's patterns whatever `--motions` says, and the bundled
//! `examples/mixed.json`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a measuring script

#[path = "../benches/support/mod.rs"]
#[allow(dead_code)] // this script uses only some of the helpers
mod support;

use blend::{BlendJob, TargetStep, solver_by_name};
use composer::compose::{ComposeJob, ComposeOptions, Composer, Composition};
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::Instant;
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;

const STAGES: [&str; 7] = [
    "correct",
    "recognise",
    "plan_speeds",
    "blend",
    "stitch",
    "cleanup",
    "report",
];

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if !n.is_multiple_of(2) {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median wall time of a composition and of each stage (ms).
struct Timing {
    footprints: usize,
    steps: usize,
    corrections: usize,
    total_ms: f64,
    stages_ms: BTreeMap<&'static str, f64>,
}

fn compose(footprints: &[Footprint], composer: &Composer) -> Composition {
    ComposeJob::new(footprints, composer)
        .run()
        .expect("the benchmark footprints compose")
}

fn time(footprints: &[Footprint], composer: &Composer, reps: usize) -> Timing {
    let first = compose(footprints, composer); // warm-up
    let mut totals = Vec::with_capacity(reps);
    let mut stages: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    for _ in 0..reps {
        let t = Instant::now();
        let c = black_box(compose(footprints, composer));
        totals.push(t.elapsed().as_secs_f64() * 1e3);
        for s in STAGES {
            stages
                .entry(s)
                .or_default()
                .push(c.report.timings_ms.get(s).copied().unwrap_or(0.0));
        }
    }
    Timing {
        footprints: footprints.len(),
        steps: first.report.steps.len(),
        corrections: first.report.corrections.len(),
        total_ms: median(&mut totals),
        stages_ms: stages
            .into_iter()
            .map(|(k, mut v)| (k, median(&mut v)))
            .collect(),
    }
}

fn enclosed(c: &Composition) -> usize {
    c.report.steps.iter().filter(|s| s.enclosed).count()
}

/// The blend targets of a composition's steps (corrected footprints, the
/// behaviour the step was blended as).
fn blend_targets(c: &Composition) -> Vec<TargetStep> {
    let fp = &c.report.footprints;
    let b = |i: usize| blend::Footprint::new(fp[i].position.into(), fp[i].heading_deg);
    c.report
        .steps
        .iter()
        .map(|s| TargetStep {
            action: fp[s.footprint].foot,
            support: b(s.support),
            start: b(s.start),
            end: b(s.footprint),
            behaviour: StepLabel::ALL
                .into_iter()
                .find(|l| l.name() == s.blended_as)
                .expect("a known label"),
        })
        .collect()
}

/// The command line: repetitions scale, path sizes, one set, padding.
struct Args {
    scale: usize,
    sizes: Vec<usize>,
    only: Option<String>,
    motions: Option<usize>,
}

fn args() -> Args {
    let mut scale = 1usize;
    let mut sizes = vec![10, 100, 1000];
    let mut only = None;
    let mut motions = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--sizes" {
            let list = args.next().expect("--sizes N,N,…");
            sizes = list
                .split(',')
                .map(|n| n.parse().expect("--sizes: integers ≥ 4"))
                .collect();
        } else if a == "--motions" {
            let n = args.next().expect("--motions N");
            motions = Some(n.parse::<usize>().expect("--motions: an integer ≥ 2"));
        } else if a == "--set" {
            only = Some(args.next().expect("--set NAME"));
        } else {
            scale = a.parse::<usize>().expect("REPS: a positive integer").max(1);
        }
    }
    Args {
        scale,
        sizes,
        only,
        motions,
    }
}

/// The database of the chosen set, padded or thinned to `--motions`, made
/// ready for composing, and the real database's walking stride (`None`
/// after a notice without the captures).
fn composer(args: &Args) -> Option<(Composer, f64)> {
    let (only, motions) = (&args.only, args.motions);
    let (db, counts) = support::database(only.as_deref())?;
    let set = db.steps.set.clone();
    let real = db.steps.steps.len();
    for (s, n) in &counts {
        println!("database {s}: {n} steps (motions, twins included)");
    }
    let g = &db.patterns.global;
    // The real database's stride, padded or not: the same footprints.
    let stride = support::walk_stride(&db.patterns);
    println!(
        "walking stride {stride:.3} m (walk examples {:.2}–{:.2} m, 5–95% {:.2}–{:.2}; walk/run overlap {:?})",
        g.walk.as_ref().map_or(f64::NAN, |w| w.min),
        g.walk.as_ref().map_or(f64::NAN, |w| w.max),
        g.walk.as_ref().map_or(f64::NAN, |w| w.p05),
        g.walk.as_ref().map_or(f64::NAN, |w| w.p95),
        g.walk_run_overlap,
    );
    let db = match motions {
        Some(n) => support::padded(&db, n).expect("the padded database"),
        None => db,
    };
    let composer = support::prepare(db)?;
    let n = composer.database().steps.steps.len();
    if n == real {
        println!("using {set}: {n} motions (the real set)");
    } else if n < real {
        println!("using {set} thinned to {n} motions (an even subset of its {real})");
    } else {
        println!(
            "using {set} padded to {n} motions ({real} real; the others are shifted copies, for timing only)"
        );
    }

    Some((composer, stride))
}

/// Times the walking paths of every size and mixed.json: the rows of the
/// table, and the 100-footprint composition (or the last) for the baseline.
fn time_paths(
    args: &Args,
    composer: &Composer,
    stride: f64,
) -> (Vec<(String, Timing)>, Composition) {
    let (sizes, scale) = (&args.sizes, args.scale);
    let mut rows = Vec::new();
    let mut path_100 = None;
    for &n in sizes {
        // About 0.2 ms per footprint: ~0.5 s of measuring per size.
        let reps = (2000 / n).clamp(3, 41);
        let f = support::walking_path(n, stride);
        let c = compose(&f, composer);
        let mut behaviours: BTreeMap<&str, usize> = BTreeMap::new();
        for r in &c.report.footprints {
            *behaviours.entry(r.behaviour.as_str()).or_default() += 1;
        }
        println!(
            "path of {n}: {} steps ({} enclosed by their blend polygon), {} corrections, {} frames; behaviours {behaviours:?}",
            c.report.steps.len(),
            enclosed(&c),
            c.report.corrections.len(),
            c.report.frames
        );
        if path_100.is_none() || n == 100 {
            path_100 = Some(c);
        }
        rows.push((format!("walk {n}"), time(&f, composer, reps * scale)));
    }
    let mixed = support::mixed().expect("examples/mixed.json");
    rows.push(("mixed.json".into(), time(&mixed, composer, 15 * scale)));

    (rows, path_100.expect("a path was composed"))
}

/// The timing table, the stage shares of the largest path and the growth
/// between sizes.
fn print_table(rows: &[(String, Timing)], sizes: &[usize]) {
    println!();
    print!(
        "{:<12} {:>5} {:>5} {:>5} {:>10} {:>8} {:>8}",
        "footprints", "n", "steps", "corr", "ms/comp", "ms/fp", "ms/step"
    );
    for s in STAGES {
        print!(" {s:>11}");
    }
    println!();
    for (name, t) in rows {
        print!(
            "{:<12} {:>5} {:>5} {:>5} {:>10.2} {:>8.3} {:>8.3}",
            name,
            t.footprints,
            t.steps,
            t.corrections,
            t.total_ms,
            t.total_ms / t.footprints as f64,
            t.total_ms / t.steps.max(1) as f64
        );
        for s in STAGES {
            print!(" {:>11.3}", t.stages_ms[s]);
        }
        println!();
    }
    let (big_name, big) = &rows[sizes.len() - 1];
    println!("stage share of `{big_name}`:");
    let sum: f64 = big.stages_ms.values().sum();
    for s in STAGES {
        println!(
            "  {s:<12} {:>9.2} ms  {:>5.1} %",
            big.stages_ms[s],
            100.0 * big.stages_ms[s] / sum
        );
    }

    println!(
        "growth between consecutive sizes (linear ⇒ the ratio of the sizes, ≈ 10 for 10 → 100 → 1000):"
    );
    let ratio = |a: &Timing, b: &Timing, k: &str| {
        let (x, y) = if k == "total" {
            (a.total_ms, b.total_ms)
        } else {
            (a.stages_ms[k], b.stages_ms[k])
        };
        y / x
    };
    for k in std::iter::once("total").chain(STAGES) {
        print!("  {k:<12}");
        for w in rows[..sizes.len()].windows(2) {
            let (a, b) = (&w[0].1, &w[1].1);
            print!(
                "  t({})/t({}) = {:>6.2}",
                b.footprints,
                a.footprints,
                ratio(a, b, k)
            );
        }
        println!();
    }
}

/// The baseline (one BlendJob per step of `c`) and each row's ratio to it;
/// BlendJob per step of mixed.json by behaviour.
fn baseline(c: &Composition, composer: &Composer, rows: &[(String, Timing)], scale: usize) {
    // Baseline: one BlendJob run per step, on the composer's own candidate
    // set, with the composition's options and solver.
    let targets = blend_targets(c);
    let options = ComposeOptions::default();
    let solver = solver_by_name(&options.blending.solver).expect("the default solver");
    let run = |t: &TargetStep| {
        let mut job = BlendJob::new(*t, composer.candidates());
        job.options = options.blending.blend;
        black_box(job.run(solver.as_ref()).expect("a step of the path blends"))
    };
    // Mean time per step of `targets` (median over repetitions).
    let per_step = |targets: &[TargetStep], reps: usize| {
        for t in targets {
            run(t); // warm-up
        }
        let mut v: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                for target in targets {
                    run(target);
                }
                t.elapsed().as_secs_f64() * 1e3 / targets.len() as f64
            })
            .collect();
        median(&mut v)
    };
    let blend_step = per_step(&targets, 5 * scale);
    println!(
        "baseline: one BlendJob (extraction + blending, {} solver, {} candidates) {:.3} ms per step (median over the {} steps of the {}-footprint path)",
        options.blending.solver,
        composer.database().steps.steps.len(),
        blend_step,
        targets.len(),
        c.report.footprints.len()
    );
    for (name, t) in rows {
        let comp_step = t.total_ms / t.steps.max(1) as f64;
        println!(
            "  {name:<12} composition {comp_step:.3} ms/step = {:.2} × BlendJob; blend stage alone {:.2} ×",
            comp_step / blend_step,
            t.stages_ms["blend"] / t.steps.max(1) as f64 / blend_step
        );
    }

    // The mixed list's steps by the behaviour they were blended as.
    let mixed = support::mixed().expect("examples/mixed.json");
    let c = compose(&mixed, composer);
    println!(
        "mixed.json: {} steps ({} enclosed by their blend polygon), {} corrections",
        c.report.steps.len(),
        enclosed(&c),
        c.report.corrections.len()
    );
    let mut by_label: BTreeMap<String, Vec<TargetStep>> = BTreeMap::new();
    for (s, t) in c.report.steps.iter().zip(blend_targets(&c)) {
        let key = format!(
            "{} ({})",
            t.behaviour.name(),
            if s.enclosed { "enclosed" } else { "closest" }
        );
        by_label.entry(key).or_default().push(t);
    }
    println!("BlendJob per step on mixed.json's steps, by behaviour blended:");
    for (label, ts) in &by_label {
        println!(
            "  {label:<20} {:>3} steps {:>8.3} ms/step",
            ts.len(),
            per_step(ts, 5 * scale)
        );
    }
}

fn main() {
    let args = args();
    let Some((composer, stride)) = composer(&args) else {
        return;
    };
    let (rows, path_100) = time_paths(&args, &composer, stride);
    print_table(&rows, &args.sizes);
    baseline(&path_100, &composer, &rows, args.scale);
}
