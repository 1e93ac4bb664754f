//! Leave-one-clip-out composition on the shared data (issue 8's table).
//!
//! `cargo run --release -p composer --example heldout [-- [--no-cleanup] [SET…]]`
//! (default sets: cmu-deepmimic bandai-namco).
//!
//! Columns: footprints, planted-ankle placement mean/max (mm), heading mean/
//! max (°), drift (mm/frame), skating ratio of the output, of the real
//! clip, and of the real clip over the span the output shows (`span`: a
//! path that begins or ends in motion shows its first and last steps, not
//! the real clip's frames before and after them; `eval::HeldOut`), the
//! largest joint acceleration near a join (mm/frame²), that over
//! the set's real 99th percentile of each frame's largest joint
//! acceleration (`eval::real_frame_accel_p99`), the real clip's own around
//! its touch-downs, and ours over it, and the mean height of the planted
//! feet's lowest sole point above their footprints over the planted frames,
//! ours and the real clip's over its contacts (mm, `eval::plant_height`),
//! and how deep a swinging foot goes below the ground, ours and the real
//! clip's (`sink`, mm, `eval::swing_penetration`). After each set, where
//! the feet skate relative to their plants, ours and the real clips'
//! (`eval::SkatingPlaces`).
//! Environment: `HELDOUT_WHERE=1` prints which joint and frame, and where
//! each clip's feet skate; `HELDOUT_DUMP=DIR` writes each composed clip and
//! report;
//! `HELDOUT_HALF_LIFE=S` overrides the join half-life (seconds);
//! `HELDOUT_TIME_SCALE=LO,HI` and `HELDOUT_RUN_TIME_SCALE=LO,HI` override
//! the time-scaling ranges (`SpeedOptions::time_scale`, `run_time_scale`);
//! `HELDOUT_KEEP_SOURCE_HEIGHT=1` keeps the source's vertical foot motion in
//! plants (`footskate_ik::PlantHeight::KeepSourceMotion`);
//! `HELDOUT_SOLVER=NAME` blends with another solver (`blend::SOLVER_NAMES`);
//! `HELDOUT_MIN_WEIGHT=W`, `HELDOUT_EXACT_HEADING=0|1` and
//! `HELDOUT_HEADING_WEIGHT=M_PER_DEG` blend with the paper's solver with
//! those settings (`blend::MousasSolver`, swapped in through
//! `compose::Stages`; the others as its defaults);
//! `HELDOUT_NO_CLEARANCE=1` turns off swing clearance
//! (`BlendingOptions::swing_clearance`);
//! `HELDOUT_CLIPS=A,B` evaluates only the clips whose path contains `A` or `B`
//! (the p99 is still over the whole set).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a measuring script

use blend::MousasSolver;
use composer::compose::{ComposeOptions, Stages};
use composer::eval::{
    SkatingPlaces, clips_of, held_out_with, real_accel_p99, real_frame_accel_p99,
};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let no_cleanup = args.iter().any(|a| a == "--no-cleanup");
    args.retain(|a| a != "--no-cleanup");
    let sets = if args.is_empty() {
        vec!["cmu-deepmimic".to_owned(), "bandai-namco".to_owned()]
    } else {
        args
    };
    // Every capture folder of the set (`STEPWISE_MOCAP=../shared/mocap`: the first alone).
    let dir = mocap_io::data::mocap_roots(&[]).expect("capture folder");
    let (options, mousas, tuned) = settings(no_cleanup);
    let stages = Stages {
        solver: tuned.then_some(&mousas as &(dyn blend::BlendSolver + Sync)),
        ..Stages::default()
    };
    for set in sets {
        evaluate_set(&dir, &set, &options, stages);
    }
}

/// The composition options and the paper solver's settings from the
/// environment (see the file's documentation); `true` when any of the
/// solver's settings is given (the solver is swapped in then).
fn settings(no_cleanup: bool) -> (ComposeOptions, MousasSolver, bool) {
    let mut options = ComposeOptions::default();
    options.cleanup.enabled = !no_cleanup;
    if let Ok(name) = std::env::var("HELDOUT_SOLVER") {
        options.blending.solver = name;
    }
    let setting = |name: &str| -> Option<f64> {
        std::env::var(name).ok().map(|v| {
            v.trim()
                .parse()
                .unwrap_or_else(|_| panic!("{name} is a number"))
        })
    };
    let (min_weight, exact, heading) = (
        setting("HELDOUT_MIN_WEIGHT"),
        setting("HELDOUT_EXACT_HEADING"),
        setting("HELDOUT_HEADING_WEIGHT"),
    );
    let paper = MousasSolver::default();
    let mousas = MousasSolver {
        min_weight: min_weight.unwrap_or(paper.min_weight),
        exact_heading: exact.map_or(paper.exact_heading, |e| e != 0.0),
        heading_weight_m_per_deg: heading.unwrap_or(paper.heading_weight_m_per_deg),
        ..paper
    };
    let tuned = min_weight.is_some() || exact.is_some() || heading.is_some();
    if tuned {
        assert!(
            std::env::var_os("HELDOUT_SOLVER").is_none(),
            "HELDOUT_SOLVER and the mousas2014 settings exclude each other"
        );
        println!(
            "solver: mousas2014 with min_weight {}, exact_heading {}, heading_weight_m_per_deg {}",
            mousas.min_weight, mousas.exact_heading, mousas.heading_weight_m_per_deg
        );
    }
    if std::env::var_os("HELDOUT_KEEP_SOURCE_HEIGHT").is_some() {
        options.cleanup.footskate.plant_height = footskate_ik::PlantHeight::KeepSourceMotion;
    }
    if std::env::var_os("HELDOUT_NO_CLEARANCE").is_some() {
        options.blending.swing_clearance = false;
    }
    let range = |name: &str| {
        std::env::var(name).ok().map(|v| {
            let (a, b) = v.split_once(',').expect("a time-scale range is LO,HI");
            (
                a.trim().parse().expect("LO is a number"),
                b.trim().parse().expect("HI is a number"),
            )
        })
    };
    if let Some(r) = range("HELDOUT_TIME_SCALE") {
        options.speeds.time_scale = r;
    }
    if let Some(r) = range("HELDOUT_RUN_TIME_SCALE") {
        options.speeds.run_time_scale = r;
    }
    if let Ok(h) = std::env::var("HELDOUT_HALF_LIFE") {
        options.stitch.step_half_life_s = h.parse().expect("HELDOUT_HALF_LIFE in seconds");
    }
    (options, mousas, tuned)
}

/// Evaluates every clip of `set` held out and prints its table.
fn evaluate_set(
    dir: &mocap_io::data::MocapRoots,
    set: &str,
    options: &ComposeOptions,
    stages: Stages<'_>,
) {
    let opts = step_db::build::BuildOptions::new(dir, set).unwrap();
    let (db, _) = step_db::build::build_database(&opts).unwrap();
    let clips = clips_of(&db);
    let p99 = real_frame_accel_p99(dir, &clips, db.build.fps).unwrap();
    let p99_joints = real_accel_p99(dir, &clips, db.build.fps).unwrap();
    println!(
        "== {set}: {} clips, real clips' p99 of each frame's largest joint acceleration {:.2} mm/frame² (of every joint and frame: {:.2})",
        clips.len(),
        p99 * 1000.0,
        p99_joints * 1000.0
    );
    print_header();
    let (mut sum_mean, mut n, mut worst_ratio, mut worst_max) = (0.0, 0, 0.0_f64, 0.0_f64);
    let (mut joined, mut smooth, mut skate_ok, mut skate_span_ok) = (0, 0, 0, 0);
    let only: Option<Vec<String>> = std::env::var("HELDOUT_CLIPS").ok().map(|v| {
        v.split(',')
            .filter(|o| !o.is_empty())
            .map(str::to_owned)
            .collect()
    });
    let mut tried = 0;
    let (mut ours, mut theirs) = (SkatingPlaces::default(), SkatingPlaces::default());
    for clip in &clips {
        if let Some(only) = &only
            && !only.iter().any(|o| clip.contains(o.as_str()))
        {
            continue;
        }
        tried += 1;
        match held_out_with(dir, &db, clip, options, stages) {
            Ok(h) => {
                let ratio = h.join_accel / p99;
                print_row(&h, ratio);
                ours += h.skating_places;
                theirs += h.skating_places_real;
                sum_mean += h.mean_error_m;
                n += 1;
                worst_ratio = worst_ratio.max(ratio);
                if h.join_accel > 0.0 {
                    joined += 1;
                    smooth += usize::from(ratio <= 1.2);
                }
                skate_ok += usize::from(h.skating <= h.skating_real);
                skate_span_ok += usize::from(h.skating <= h.skating_real_span);
                worst_max = worst_max.max(h.max_error_m);
            }
            Err(e) => println!("{clip:<44} failed: {e}"),
        }
    }
    println!(
        "{set}: {n}/{tried} clips composed; mean placement error {:.3} mm, worst max {:.3} mm, worst join acceleration {:.2}× p99; joins ≤ 1.2× p99 on {smooth} of {joined} clips with a join; skating ≤ real on {skate_ok} of {n} (≤ the real clip over the same span: {skate_span_ok})",
        sum_mean / n.max(1) as f64 * 1000.0,
        worst_max * 1000.0,
        worst_ratio
    );
    println!(
        "{set}: skating foot-frame pairs: ours {}; real clips {}",
        places(&ours),
        places(&theirs)
    );
}

/// The table's header.
fn print_header() {
    println!(
        "{:<44} {:>3} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>5} {:>5} {:>5}  behaviours",
        "clip",
        "fp",
        "mean mm",
        "max mm",
        "head°",
        "max°",
        "drift",
        "skate",
        "real",
        "span",
        "join",
        "×p99",
        "TD",
        "×TD",
        "float",
        "real",
        "sink",
        "real"
    );
}

/// One clip's row (and with `HELDOUT_DUMP` / `HELDOUT_WHERE`, its files and
/// where it peaks).
fn print_row(h: &composer::eval::HeldOut, ratio: f64) {
    println!(
        "{:<44} {:>3} {:>7.3} {:>7.3} {:>6.2} {:>6.2} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.1} {:>6.2} {:>6.1} {:>6.2} {:>5.1} {:>5.1} {:>5.1} {:>5.1}  {}",
        h.clip,
        h.footprints,
        h.mean_error_m * 1000.0,
        h.max_error_m * 1000.0,
        h.mean_heading_deg,
        h.max_heading_deg,
        h.mean_drift_mm,
        h.skating,
        h.skating_real,
        h.skating_real_span,
        h.join_accel * 1000.0,
        ratio,
        h.real_join_accel * 1000.0,
        h.join_accel / h.real_join_accel.max(1e-9),
        h.plant_height_m * 1000.0,
        h.plant_height_real_m * 1000.0,
        h.swing_below_m * 1000.0,
        h.swing_below_real_m * 1000.0,
        h.behaviours
    );
    if let Some(d) = std::env::var_os("HELDOUT_DUMP") {
        let name = h.clip.replace('/', "_").replace(".bvh", ".json");
        mocap_io::bvh::write_file(
            &h.composed,
            std::path::Path::new(&d).join(name.replace(".json", ".bvh")),
        )
        .unwrap();
        std::fs::write(
            std::path::Path::new(&d).join(name),
            serde_json::to_string_pretty(&h.report).unwrap(),
        )
        .unwrap();
    }
    if std::env::var_os("HELDOUT_WHERE").is_some() {
        println!(
            "    largest join acceleration: {}; real clip at its touch-downs {:.1} mm/frame²",
            h.join_where,
            h.real_join_accel * 1000.0
        );
        println!(
            "    skating: {}; real clip: {}",
            places(&h.skating_places),
            places(&h.skating_places_real)
        );
    }
}

/// `n skating pairs: landing a, lift-off b, planted c, swing d` (shares).
fn places(p: &SkatingPlaces) -> String {
    let n = p.total();
    let pct = |x: usize| 100.0 * x as f64 / n.max(1) as f64;
    format!(
        "{n} (landing {} = {:.0} %, lift-off {} = {:.0} %, planted {} = {:.0} %, swing {} = {:.0} %)",
        p.landing,
        pct(p.landing),
        p.liftoff,
        pct(p.liftoff),
        p.planted,
        pct(p.planted),
        p.swing,
        pct(p.swing)
    )
}
