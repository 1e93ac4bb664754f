//! `stepwise classify FOOTPRINTS.{json,ron} [--db DB | --mocap DIR --set NAME]
//! [--character C.bvh [--character-map M.ron] | --leg-length M] [--strict] [--json]`.
//!
//! A dry run of recognition: the footprints are read, corrected (or, with
//! `--strict`, checked) against the patterns of a step database
//! (`patterns::correct`), and every footprint of the corrected sequence gets
//! its behaviour, the confidence and the reason (`PaperClassifier`), plus
//! the correction that moved it, if any. Nothing is written.
//!
//! The patterns come from `--db` (a database written by `stepwise build-db`)
//! or, without it, from the database of `--set` (default `cmu-deepmimic`)
//! built in memory from the capture folder.
//!
//! With `--character` (or `--leg-length`) the footprints are a character's
//! of other proportions: they are recognised against the database's patterns
//! scaled by the ratio of leg lengths, as `stepwise compose --character`
//! recognises them (`composer::classify::classify_scaled`); the positions
//! printed are the character's.
//!
//! `--json` prints one object:
//! `{"footprints": [{"index", "foot", "behaviour", "confidence", "reason",
//! "corrected_from", "position"}, …], "inserted": [{"index", "foot",
//! "position"}, …]}` where `index` is the position in the corrected sequence
//! and `corrected_from` the input position of a footprint the correction
//! moved (`null` otherwise, and for inserted footprints).

use super::CliResult;
use mocap_io::{Side, Skeleton};
use patterns::Patterns;
use patterns::correct::{Corrected, CorrectionMode, Rule};
use std::fmt::Write as _;
use std::path::PathBuf;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;
use step_db::footprint::FootprintFile;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The footprints (`.json` or `.ron`).
    footprints: PathBuf,
    /// A step database written by `stepwise build-db` (default: build the
    /// database of `--set` from the capture folder in memory).
    #[arg(long, value_name = "DB", conflicts_with_all = ["mocap", "set"])]
    db: Option<PathBuf>,
    /// A capture folder, repeatable (default: the `:`-separated folders of
    /// $STEPWISE_MOCAP, else ../shared/mocap and ../shared/mocap-extra).
    #[arg(long, value_name = "DIR")]
    mocap: Vec<PathBuf>,
    /// The skeleton set whose database gives the patterns.
    #[arg(long, value_name = "NAME")]
    set: Option<String>,
    #[command(flatten)]
    character: super::CharacterArgs,
    /// Refuse footprints the database cannot reach instead of correcting them.
    #[arg(long)]
    strict: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// The default skeleton set.
const DEFAULT_SET: &str = "cmu-deepmimic";

use composer::classify::Report;

/// The patterns of a saved database, or of a set built in memory: the
/// patterns, the look-ahead length (`composer::compose::lookahead`) and the
/// database's skeleton.
fn patterns_of(args: &Args) -> Result<(Patterns, usize, Skeleton), String> {
    match &args.db {
        // The patterns saved with the database by `stepwise build-db`.
        Some(path) => {
            let db = composer::database::Database::load(path)?;
            let lookahead = composer::compose::lookahead(&db.transitions);
            Ok((db.patterns, lookahead, db.steps.skeleton))
        }
        None => {
            let db = build_default(&args.mocap, args.set.as_deref())?;
            let patterns =
                Patterns::learn(&db).map_err(|e| format!("database of `{}`: {e}", db.set))?;
            let lookahead = transitions::TransitionGraphs::learn(&db)
                .map_or(4, |t| composer::compose::lookahead(&t));
            Ok((patterns, lookahead, db.skeleton))
        }
    }
}

/// The character's legs ÷ the database's (`skeleton`'s), with `--character`
/// or `--leg-length`; 1 without.
fn scale_of(args: &Args, skeleton: &Skeleton) -> Result<f64, String> {
    match args.character.character(skeleton)? {
        Some(c) => c.scale_to(skeleton),
        None => Ok(1.0),
    }
}

/// Builds the database of `set` (default `cmu-deepmimic`) from the capture folder.
pub(super) fn build_default(mocap: &[PathBuf], set: Option<&str>) -> Result<StepDatabase, String> {
    let roots = mocap_io::data::mocap_roots(mocap).map_err(|e| e.to_string())?;
    let opts = BuildOptions::new(roots, set.unwrap_or(DEFAULT_SET)).map_err(|e| e.to_string())?;
    let (db, _report) = build_database(&opts).map_err(|e| e.to_string())?;
    Ok(db)
}

pub fn run(args: Args) -> CliResult {
    let shown = args.footprints.display().to_string();
    let file = FootprintFile::read(&args.footprints).map_err(|e| e.to_string())?;
    let (patterns, lookahead, skeleton) = patterns_of(&args)?;
    let scale = scale_of(&args, &skeleton)?;
    let mode = if args.strict {
        CorrectionMode::Strict
    } else {
        CorrectionMode::Correct
    };
    let classified = if scale == 1.0 {
        composer::classify::classify(&file.footprints, &patterns, mode, lookahead)
    } else {
        composer::classify::classify_scaled(&file.footprints, &patterns, mode, lookahead, scale)
    };
    let composer::classify::Classified {
        corrected, report, ..
    } = classified.map_err(|e| format!("{shown}: {e}"))?;
    if args.json {
        let text = serde_json::to_string(&report).map_err(|e| e.to_string())?;
        println!("{text}");
    } else {
        print!("{}", text(&shown, &patterns, scale, &corrected, &report));
    }
    Ok(())
}

fn rule_name(r: Rule) -> &'static str {
    match r {
        Rule::Height => "height, Eq. 4",
        Rule::Distance => "distance, Eq. 5",
        Rule::Inserted => "inserted",
    }
}

fn xyz(p: [f64; 3]) -> String {
    format!("({:.2}, {:.2}, {:.2})", p[0], p[1], p[2])
}

fn text(shown: &str, patterns: &Patterns, scale: f64, corrected: &Corrected, r: &Report) -> String {
    let mut o = String::new();
    let moved = r
        .footprints
        .iter()
        .filter(|f| f.corrected_from.is_some())
        .count();
    let scaled = if scale == 1.0 {
        String::new()
    } else {
        format!(" scaled by {scale:.3} (the character's legs ÷ the database's)")
    };
    let _ = writeln!(
        o,
        "{shown}: {} footprints, patterns of `{}`{scaled}; {} moved, {} inserted",
        r.footprints.len(),
        patterns.set,
        moved,
        r.inserted.len()
    );
    for row in &r.footprints {
        let origin = corrected.origin.get(row.index).copied().flatten();
        let foot = match row.foot {
            Side::Left => "L",
            Side::Right => "R",
        };
        let _ = write!(
            o,
            "{:>5} {foot} {:<20} {:<18} {:.2}  {}",
            row.index,
            xyz(row.position),
            row.behaviour,
            row.confidence,
            row.reason
        );
        match (origin, row.corrected_from) {
            (None, _) => {
                let _ = write!(o, "  [inserted]");
            }
            (Some(orig), Some(from)) => {
                let mut rules: Vec<&str> = corrected
                    .corrections
                    .iter()
                    .filter(|c| c.original_index == Some(orig))
                    .map(|c| rule_name(c.rule))
                    .collect();
                rules.dedup();
                let _ = write!(
                    o,
                    "  [input footprint {orig} moved from {} ({})]",
                    xyz(from),
                    rules.join(", ")
                );
            }
            (Some(orig), None) if orig != row.index => {
                let _ = write!(o, "  [input footprint {orig}]");
            }
            _ => {}
        }
        o.push('\n');
    }
    o
}
