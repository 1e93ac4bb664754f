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
//! Rows: database size (`200` = 100 evenly spaced original steps of the
//! other clips and their twins; `all` = every other clip's step), solver,
//! and errors over all targets and over the *covered* targets (inside the
//! hull of the pool's landings, which an interpolating solver can reach).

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
        "{:<14} {:>4} {:>4}-{:<4} {:<22} {:>4} {:>3} | {} | {} | {:>4} | {} | {}",
        r.set,
        cap,
        lo,
        hi,
        name,
        r.cases.len(),
        r.failures().len(),
        cell(r.ankle(), 100.0),
        cell(r.heading(), 1.0),
        ca.map_or(0, |s| s.n),
        cell(ca, 100.0),
        cell(ch, 1.0),
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<String> = if args.is_empty() {
        vec!["cmu-deepmimic".into(), "bandai-namco".into()]
    } else {
        args
    };
    let dir = mocap_io::data::mocap_dir(None)?;
    println!(
        "{:<14} {:>4} {:>9} {:<22} {:>4} {:>3} | {:^20} | {:^20} | {:>4} | {:^20} | {:^20}",
        "set",
        "db",
        "motions",
        "solver",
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
        for cap in [Some(200), None] {
            for (name, solver) in solvers {
                let opts = EvalOptions {
                    motions: cap,
                    ..Default::default()
                };
                let r = leave_one_clip_out(&db, &full, solver, opts);
                row(&r, &cap.map_or("all".into(), |c| c.to_string()), name);
            }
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
