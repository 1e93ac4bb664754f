//! Leave-one-clip-out placement errors of the blend solvers on the shared
//! captures, before any IK (see `blend::eval`): for every clip, the
//! candidates are the other clips' steps (twins held out with their clip),
//! the targets are the clip's complete steps, and the blended step's
//! landing ankle (forward kinematics over its landing contact) and heading
//! are compared with the target `p_end`.
//!
//! ```sh
//! cargo run --release -p blend --example accuracy [-- SET...]
//! ```
//!
//! The clips of a set come from every capture folder
//! (`mocap_io::data::mocap_roots`: `../shared/mocap` and
//! `../shared/mocap-extra`; `STEPWISE_MOCAP=../shared/mocap` for the first
//! alone). Rows: database size (`200` = 100 evenly spaced original steps of
//! the other clips and their twins, `600` likewise 300, `all` = every other
//! clip's step), solver, the mean time per blended step (ms, the blend job
//! alone), and errors over all targets and over the *covered* targets
//! (inside the hull of the pool's landings, which an interpolating solver
//! can reach). After each set, for the default solver at each size: the
//! errors per behaviour and the worst targets (where the misses are).

use blend::eval::{EvalOptions, Report, Stats, leave_one_clip_out};
use blend::{BlendSolver, CandidateSet, MousasSolver, StepSpaceIdw};
use step_db::build::{BuildOptions, build_database};

fn cell(s: Option<Stats>, scale: f64) -> String {
    s.map_or_else(
        || format!("{:>20}", "-"),
        |s| {
            format!(
                "{:6.2} {:6.2} {:6.1}",
                s.mean * scale,
                s.median * scale,
                s.max * scale
            )
        },
    )
}

fn row(r: &Report, cap: &str, name: &str) {
    let (lo, hi) = r.motions();
    let (ca, ch) = r.covered();
    println!(
        "{:<14} {:>4} {:>4}-{:<4} {:<22} {:>6.3} {:>4} {:>3} | {} | {} | {:>4} | {} | {}",
        r.set,
        cap,
        lo,
        hi,
        name,
        r.seconds_per_step() * 1000.0,
        r.cases.len(),
        r.failures().len(),
        cell(r.ankle(), 100.0),
        cell(r.heading(), 1.0),
        ca.map_or(0, |s| s.n),
        cell(ca, 100.0),
        cell(ch, 1.0),
    );
}

/// Where the default solver misses: errors per behaviour, and the worst
/// targets with whether the pool's landings enclose them.
fn misses(size: &str, r: &Report) {
    use std::collections::BTreeMap;
    let mut per: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut worst: Vec<(f64, String)> = Vec::new();
    for c in &r.cases {
        if let Ok(m) = &c.outcome {
            per.entry(c.label.name().to_owned())
                .or_default()
                .push(m.ankle_m);
            worst.push((
                m.ankle_m,
                format!(
                    "{} step {}{} ({}, {}, {:.1}°)",
                    c.clip,
                    c.step,
                    if c.mirrored { " mirrored" } else { "" },
                    c.label.name(),
                    if m.covered {
                        "covered"
                    } else {
                        "outside the pool's landings"
                    },
                    m.heading_deg
                ),
            ));
        }
    }
    println!("   default solver, {size} motions: ankle cm per behaviour (n mean median max):");
    for (label, v) in &per {
        if let Some(s) = Stats::of(v.iter().copied()) {
            println!("     {label:<16} {:>4} {}", s.n, cell(Some(s), 100.0));
        }
    }
    let gait: Vec<f64> = r
        .cases
        .iter()
        .filter(|c| {
            matches!(
                c.label.family(),
                step_db::steps::Family::Walking | step_db::steps::Family::Running
            )
        })
        .filter_map(|c| c.outcome.as_ref().ok().map(|m| m.ankle_m))
        .collect();
    if let Some(s) = Stats::of(gait) {
        println!(
            "     walking and running families: {:>4} {}",
            s.n,
            cell(Some(s), 100.0)
        );
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    let over = worst.iter().filter(|w| w.0 > 0.02).count();
    println!(
        "   {over} of {} targets over 2 cm ({} of them outside the pool's landings); the worst:",
        worst.len(),
        worst
            .iter()
            .filter(|w| w.0 > 0.02 && w.1.contains("outside"))
            .count()
    );
    for (e, what) in worst.iter().take(6) {
        println!("     {:6.1} cm  {what}", e * 100.0);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<String> = if args.is_empty() {
        vec!["cmu-deepmimic".into(), "bandai-namco".into()]
    } else {
        args
    };
    let dir = mocap_io::data::mocap_roots(&[])?;
    println!("capture folders: {}", dir.describe());
    println!(
        "{:<14} {:>4} {:>9} {:<22} {:>6} {:>4} {:>3} | {:^20} | {:^20} | {:>4} | {:^20} | {:^20}",
        "set",
        "db",
        "motions",
        "solver",
        "ms",
        "n",
        "err",
        "ankle cm mean med max",
        "heading ° mean med max",
        "cov",
        "covered: ankle cm",
        "covered: heading °"
    );
    let printed = MousasSolver {
        heading_weight_m_per_deg: 0.0,
        exact_heading: false,
        ..MousasSolver::default()
    };
    let solvers: [(&str, &dyn BlendSolver); 3] = [
        ("mousas2014 (default)", &MousasSolver::default()),
        ("mousas2014 as printed", &printed),
        ("step-space-idw", &StepSpaceIdw::default()),
    ];
    for set in &sets {
        let (db, _) = build_database(&BuildOptions::new(&dir, set.as_str())?)?;
        let full = CandidateSet::from_database(&db)?;
        let mut defaults = Vec::new();
        for cap in [Some(200), Some(600), None] {
            for (name, solver) in solvers {
                let opts = EvalOptions {
                    motions: cap,
                    ..Default::default()
                };
                let r = leave_one_clip_out(&db, &full, solver, opts);
                let size = cap.map_or("all".into(), |c| c.to_string());
                row(&r, &size, name);
                if name.ends_with("(default)") {
                    defaults.push((size, r));
                }
            }
        }
        for (size, r) in &defaults {
            misses(size, r);
        }
        let r = leave_one_clip_out(&db, &full, &MousasSolver::default(), EvalOptions::default());
        let mut reasons: Vec<String> = r
            .failures()
            .iter()
            .map(|(c, _)| format!("{} ({})", c.clip, c.label))
            .collect();
        reasons.dedup();
        if !reasons.is_empty() {
            println!(
                "   not blended (no candidate of the behaviour family once the clip is held out): {}",
                reasons.join(", ")
            );
        }
        let (a, h) = r.data();
        println!(
            "   for reference, the held-out steps' own touch-down vs their p_end: ankle cm {} | heading ° {}",
            cell(a, 100.0),
            cell(h, 1.0)
        );
    }
    Ok(())
}
