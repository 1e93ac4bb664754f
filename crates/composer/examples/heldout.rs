//! Leave-one-clip-out composition on the shared data (issue 8's table).
//!
//! `cargo run --release -p composer --example heldout [-- [--no-cleanup] [SET…]]`
//! (default sets: cmu-deepmimic bandai-namco).
//!
//! Columns (`eval::HeldOut`): footprints, footprints never stood on
//! (`not`), planted-ankle placement mean/max (mm), largest heading error
//! (°), largest drift (mm/frame); then over the whole output, against the
//! real clip over the frames its footprints describe
//! (`eval::described_span`), each frame's largest joint acceleration: its
//! largest (m/s²), the real clip's and the ratio, its 99th percentile, the
//! real clip's and the ratio; the same two ratios for the composition
//! without cleanup (`raw×`, `p99×`); the skating ratio, ours and the real
//! clip's, and the standard floor-referenced one (`floor`,
//! `footskate_ik::metrics::floor_skating`), ours and the real clip's.
//! After each set: the counts of the lines, the clips that miss the
//! acceleration line (and whether they are within 1.1× of their own
//! composition without cleanup), joins within 1.2× the set's real p99 of
//! each frame's largest joint acceleration (`eval::real_frame_accel_p99`),
//! and where the feet skate relative to their plants, ours and the real
//! clips' (`eval::SkatingPlaces`).
//! Environment: `HELDOUT_WHERE=1` prints, per clip, where the largest
//! acceleration is (ours, without cleanup, the real clip's), the largest
//! join acceleration, the planted feet's height and the swinging feet's
//! depth below the ground (`eval::plant_height`, `eval::swing_penetration`),
//! and where its feet skate; `HELDOUT_DUMP=DIR` writes each composed clip and
//! report;
//! `HELDOUT_HALF_LIFE=S` overrides the join half-life (seconds);
//! `HELDOUT_TIME_SCALE=LO,HI` and `HELDOUT_RUN_TIME_SCALE=LO,HI` override
//! the time-scaling ranges (`SpeedOptions::time_scale`, `run_time_scale`);
//! `HELDOUT_REACH_SCALE=X` (1 for none) and `HELDOUT_REACH_SLACK=X`
//! override `SpeedOptions::reach_time_scale` and `reach_slack`;
//! `HELDOUT_SETTLE_SPEED` (m/s, 0 for none) overrides
//! `footskate_ik::CleanupOptions::settle_speed_m_s`;
//! `HELDOUT_ROOT_FOR_LANDING=0|1` overrides its `root_for_landing`;
//! `HELDOUT_KEEP_SKIPPED=1` keeps the examples a blend's key times would
//! skip through (`blend::BlendOptions::drop_skipped` off);
//! `HELDOUT_KEEP_SOURCE_HEIGHT=1` keeps the source's vertical foot motion in
//! plants (`footskate_ik::PlantHeight::KeepSourceMotion`);
//! `HELDOUT_SOFTEN`, `HELDOUT_BLEND`, `HELDOUT_LIFT_RELEASE`,
//! `HELDOUT_SETTLE`, `HELDOUT_UNSETTLE` (seconds or a fraction) and
//! `HELDOUT_TOE_SLIDE` (m/s, 0 for none) override those
//! `footskate_ik::CleanupOptions`; `HELDOUT_PLANT_SPEED` (m/s) and
//! `HELDOUT_TRIM_SHARE` override `PlantOptions::plant_speed_m_s` and
//! `plant_trim_max_share`; `HELDOUT_PLANT_LIFT` (m, 0 for none) overrides
//! `PlantOptions::plant_lift_m`; `HELDOUT_FREE_HEIGHT` (m) overrides
//! `PlantOptions::free_contact_height_m`; `HELDOUT_TOE_PIVOT` (m, negative
//! for none) overrides `PlantOptions::toe_pivot_m`;
//! `HELDOUT_SOLVER=NAME` blends with another solver (`blend::SOLVER_NAMES`);
//! `HELDOUT_MIN_WEIGHT=W`, `HELDOUT_EXACT_HEADING=0|1`,
//! `HELDOUT_HEADING_WEIGHT=M_PER_DEG` and `HELDOUT_START_WEIGHT=PER_M`
//! blend with the paper's solver with
//! those settings (`blend::MousasSolver`, swapped in through
//! `compose::Stages`; the others as the composer's, `MousasSolver::convex`);
//! `HELDOUT_NO_LEAD_IN=1` turns off the lead-in of a path that begins in
//! motion (`StitchOptions::lead_in`); `HELDOUT_NO_LEAD_OUT=1` the lead-out
//! of one that ends in motion (`StitchOptions::lead_out`);
//! `HELDOUT_NO_CLEARANCE=1` turns off swing clearance
//! (`BlendingOptions::swing_clearance`);
//! `HELDOUT_CLIPS=A,B` evaluates only the clips whose path contains `A` or `B`
//! (the p99 is still over the whole set).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a measuring script

use blend::MousasSolver;
use composer::compose::{ComposeOptions, Stages};
use composer::eval::{HeldOut, SkatingPlaces, clips_of, held_out_with, real_frame_accel_p99};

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
    let (min_weight, exact, heading, start) = (
        setting("HELDOUT_MIN_WEIGHT"),
        setting("HELDOUT_EXACT_HEADING"),
        setting("HELDOUT_HEADING_WEIGHT"),
        setting("HELDOUT_START_WEIGHT"),
    );
    // The composer's default solver (`mousas2014-convex`), tuned.
    let paper = MousasSolver::convex();
    let mousas = MousasSolver {
        min_weight: min_weight.unwrap_or(paper.min_weight),
        exact_heading: exact.map_or(paper.exact_heading, |e| e != 0.0),
        heading_weight_m_per_deg: heading.unwrap_or(paper.heading_weight_m_per_deg),
        start_weight: start.unwrap_or(paper.start_weight),
        ..paper
    };
    let tuned = min_weight.is_some() || exact.is_some() || heading.is_some() || start.is_some();
    if tuned {
        assert!(
            std::env::var_os("HELDOUT_SOLVER").is_none(),
            "HELDOUT_SOLVER and the mousas2014 settings exclude each other"
        );
        println!(
            "solver: mousas2014 with min_weight {}, exact_heading {}, heading_weight_m_per_deg {}, start_weight {}",
            mousas.min_weight,
            mousas.exact_heading,
            mousas.heading_weight_m_per_deg,
            mousas.start_weight
        );
    }
    if std::env::var_os("HELDOUT_KEEP_SKIPPED").is_some() {
        options.blending.blend.drop_skipped = false;
    }
    if std::env::var_os("HELDOUT_KEEP_SOURCE_HEIGHT").is_some() {
        options.cleanup.footskate.plant_height = footskate_ik::PlantHeight::KeepSourceMotion;
    }
    if let Some(v) = setting("HELDOUT_REACH_SCALE") {
        options.speeds.reach_time_scale = v;
    }
    if let Some(v) = setting("HELDOUT_SETTLE_SPEED") {
        options.cleanup.footskate.settle_speed_m_s = (v > 0.0).then_some(v);
    }
    if let Some(v) = setting("HELDOUT_REACH_SLACK") {
        options.speeds.reach_slack = v;
    }
    if let Some(v) = setting("HELDOUT_PLANT_SPEED") {
        options.plants.plant_speed_m_s = v;
    }
    if let Some(v) = setting("HELDOUT_PLANT_LIFT") {
        options.plants.plant_lift_m = (v > 0.0).then_some(v);
    }
    if let Some(v) = setting("HELDOUT_FREE_HEIGHT") {
        options.plants.free_contact_height_m = v;
    }
    if let Some(v) = setting("HELDOUT_TOE_PIVOT") {
        options.plants.toe_pivot_m = (v >= 0.0).then_some(v);
    }
    if let Some(v) = setting("HELDOUT_TRIM_SHARE") {
        options.plants.plant_trim_max_share = v;
    }
    let f = &mut options.cleanup.footskate;
    if let Some(v) = setting("HELDOUT_LIFT_RELEASE") {
        f.lift_release_s = v;
    }
    if let Some(v) = setting("HELDOUT_EXTENSION_SLACK") {
        f.extension_slack = (v >= 0.0).then_some(v);
    }
    if let Some(v) = setting("HELDOUT_ROOT_FOR_LANDING") {
        f.root_for_landing = v != 0.0;
    }
    if let Some(v) = setting("HELDOUT_UNSETTLE") {
        f.unsettle_s = v;
    }
    if let Some(v) = setting("HELDOUT_SETTLE") {
        f.settle_s = v;
    }
    if let Some(v) = setting("HELDOUT_BLEND") {
        f.blend_s = v;
    }
    if let Some(v) = setting("HELDOUT_SOFTEN") {
        f.soften = v;
    }
    if let Some(v) = setting("HELDOUT_TOE_SLIDE") {
        f.toe_slide_m_s = (v > 0.0).then_some(v);
    }
    if std::env::var_os("HELDOUT_NO_LEAD_IN").is_some() {
        options.stitch.lead_in = false;
    }
    if std::env::var_os("HELDOUT_NO_LEAD_OUT").is_some() {
        options.stitch.lead_out = false;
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
    println!(
        "== {set}: {} clips (the set's real p99 of each frame's largest joint acceleration: {:.2} mm/frame²)",
        clips.len(),
        p99 * 1000.0,
    );
    print_header();
    let only: Option<Vec<String>> = std::env::var("HELDOUT_CLIPS").ok().map(|v| {
        v.split(',')
            .filter(|o| !o.is_empty())
            .map(str::to_owned)
            .collect()
    });
    let mut t = Tally::default();
    for clip in &clips {
        if let Some(only) = &only
            && !only.iter().any(|o| clip.contains(o.as_str()))
        {
            continue;
        }
        t.tried += 1;
        match held_out_with(dir, &db, clip, options, stages) {
            Ok(h) => {
                print_row(&h, p99);
                t.add(&h, p99);
            }
            Err(e) => println!("{clip:<44} failed: {e}"),
        }
    }
    t.print(set);
}

/// A set's counts over its clips.
#[derive(Default)]
struct Tally {
    tried: usize,
    n: usize,
    sum_mean: f64,
    worst_max: f64,
    worst_heading: f64,
    worst_drift: f64,
    never: usize,
    largest_ok: usize,
    p99_ok: usize,
    both_ok: usize,
    no_worse_than_raw: usize,
    skate_ok: usize,
    floor_ok: usize,
    joined: usize,
    smooth_joins: usize,
    misses: Vec<String>,
    ours: SkatingPlaces,
    theirs: SkatingPlaces,
}

impl Tally {
    fn add(&mut self, h: &HeldOut, p99: f64) {
        self.n += 1;
        self.sum_mean += h.mean_error_m;
        self.worst_max = self.worst_max.max(h.max_error_m);
        self.worst_heading = self.worst_heading.max(h.max_heading_deg);
        self.worst_drift = self.worst_drift.max(h.max_drift_mm);
        self.never += h.never_stood_on;
        let largest = h.accel.largest_m_s2 <= 1.2 * h.accel_real.largest_m_s2;
        let p99_ok = h.accel.p99_m_s2 <= 1.2 * h.accel_real.p99_m_s2;
        self.largest_ok += usize::from(largest);
        self.p99_ok += usize::from(p99_ok);
        self.both_ok += usize::from(largest && p99_ok);
        if !(largest && p99_ok) {
            let raw_ok = h.accel.largest_m_s2 <= 1.1 * h.accel_no_cleanup.largest_m_s2
                && h.accel.p99_m_s2 <= 1.1 * h.accel_no_cleanup.p99_m_s2;
            self.no_worse_than_raw += usize::from(raw_ok);
            self.misses.push(format!(
                "{} ({}cleaned ≤ 1.1× its --no-cleanup)",
                h.clip,
                if raw_ok { "" } else { "NOT " }
            ));
        }
        self.skate_ok += usize::from(h.skating <= h.skating_real);
        self.floor_ok += usize::from(h.floor_skating <= h.floor_skating_real);
        if h.join_accel > 0.0 {
            self.joined += 1;
            self.smooth_joins += usize::from(h.join_accel <= 1.2 * p99);
        }
        self.ours += h.skating_places;
        self.theirs += h.skating_places_real;
    }

    fn print(&self, set: &str) {
        let n = self.n;
        println!(
            "{set}: {n}/{} clips composed; footprints never stood on {}; placement mean {:.3} mm, worst max {:.3} mm; worst heading {:.2}°; worst drift {:.3} mm/frame",
            self.tried,
            self.never,
            self.sum_mean / n.max(1) as f64 * 1000.0,
            self.worst_max * 1000.0,
            self.worst_heading,
            self.worst_drift,
        );
        println!(
            "{set}: largest joint acceleration ≤ 1.2× the real clip's on {} of {n}, p99 on {} of {n}, both on {} of {n}; of the {} others, {} are ≤ 1.1× their --no-cleanup composition{}",
            self.largest_ok,
            self.p99_ok,
            self.both_ok,
            n - self.both_ok,
            self.no_worse_than_raw,
            if self.misses.is_empty() {
                String::new()
            } else {
                format!(": {}", self.misses.join(", "))
            }
        );
        println!(
            "{set}: skating ≤ the real clip's (same span) on {} of {n}; floor skating ≤ the real clip's on {} of {n}; joins ≤ 1.2× the set's p99 on {} of {} clips with a join",
            self.skate_ok, self.floor_ok, self.smooth_joins, self.joined
        );
        println!(
            "{set}: skating foot-frame pairs: ours {}; real clips {}",
            places(&self.ours),
            places(&self.theirs)
        );
    }
}

/// The table's header.
fn print_header() {
    println!(
        "{:<44} {:>3} {:>3} {:>6} {:>6} {:>5} {:>5} | {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} | {:>5} {:>5} | {:>5} {:>5} {:>5} {:>5}  behaviours",
        "clip",
        "fp",
        "not",
        "mean",
        "max mm",
        "max°",
        "drift",
        "max",
        "real",
        "×",
        "p99",
        "real",
        "×",
        "raw×",
        "p99×",
        "skate",
        "real",
        "floor",
        "real",
    );
}

/// One clip's row (and with `HELDOUT_DUMP` / `HELDOUT_WHERE`, its files and
/// where it peaks).
fn print_row(h: &HeldOut, p99: f64) {
    let (a, raw, real) = (&h.accel, &h.accel_no_cleanup, &h.accel_real);
    let ratio = |x: f64, y: f64| x / y.max(1e-9);
    println!(
        "{:<44} {:>3} {:>3} {:>6.3} {:>6.3} {:>5.2} {:>5.3} | {:>5.0} {:>5.0} {:>5.2} {:>5.0} {:>5.0} {:>5.2} | {:>5.2} {:>5.2} | {:>5.3} {:>5.3} {:>5.3} {:>5.3}  {}",
        h.clip,
        h.footprints,
        h.never_stood_on,
        h.mean_error_m * 1000.0,
        h.max_error_m * 1000.0,
        h.max_heading_deg,
        h.max_drift_mm,
        a.largest_m_s2,
        real.largest_m_s2,
        ratio(a.largest_m_s2, real.largest_m_s2),
        a.p99_m_s2,
        real.p99_m_s2,
        ratio(a.p99_m_s2, real.p99_m_s2),
        ratio(raw.largest_m_s2, real.largest_m_s2),
        ratio(raw.p99_m_s2, real.p99_m_s2),
        h.skating,
        h.skating_real,
        h.floor_skating,
        h.floor_skating_real,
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
        let joint = |j: usize| h.composed.skeleton().joints()[j].name.clone();
        println!(
            "    largest acceleration: {} at frame {} ({:.0} m/s²; without cleanup {:.0} at frame {}, {}); real clip's {:.0} at frame {} over frames {}–{}",
            joint(a.joint),
            a.frame,
            a.largest_m_s2,
            raw.largest_m_s2,
            raw.frame,
            joint(raw.joint),
            real.largest_m_s2,
            real.frame,
            h.real_span.0,
            h.real_span.1
        );
        println!(
            "    largest join acceleration: {:.1} mm/frame², {:.2}× the set's p99, {}; real clip at its touch-downs {:.1} mm/frame²",
            h.join_accel * 1000.0,
            h.join_accel / p99,
            h.join_where,
            h.real_join_accel * 1000.0
        );
        println!(
            "    planted feet {:.1} mm above their footprints (real {:.1}); swinging feet {:.1} mm below the ground (real {:.1})",
            h.plant_height_m * 1000.0,
            h.plant_height_real_m * 1000.0,
            h.swing_below_m * 1000.0,
            h.swing_below_real_m * 1000.0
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
