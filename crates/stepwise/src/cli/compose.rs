//! `stepwise compose` and `stepwise demo`.
//!
//! `compose FOOTPRINTS.{json,ron} [--db DB | --mocap DIR --set NAME] --out
//! OUT.{bvh,gltf,glb} [--report REPORT.json] [--strict] [--no-cleanup] [--solver S]`:
//! the whole pipeline (`composer::compose`). Without `--db` the database of
//! `--set` (default `cmu-deepmimic`) is built from the capture folder, or
//! reused from `out/cache/` while the data is unchanged.
//!
//! `demo [--mocap DIR] [--out-dir DIR]`: composes the bundled
//! `examples/mixed.json` on the default database and writes
//! `DIR/demo.bvh` and `DIR/demo.report.json` (default `out/`), then prints
//! the per-step table and the timings.
//!
//! Everything is computed before anything is written, and each file is
//! written to a temporary file in its folder and renamed into place, so a
//! failure leaves no partial output and earlier outputs intact.

use super::CliResult;
use composer::character::Character;
use composer::compose::{ComposeJob, ComposeOptions, Composer, Composition};
use composer::database::{Database, cached};
use patterns::correct::CorrectionMode;
use std::path::{Path, PathBuf};
use std::time::Instant;
use step_db::footprint::{Encoding, FootprintFile};
use stepwise::view::OverlayReport;

const DEFAULT_SET: &str = "cmu-deepmimic";
/// The bundled demo path (`examples/mixed.json`).
const MIXED: &str = include_str!("../../../../examples/mixed.json");

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The footprints (`.json` or `.ron`).
    footprints: PathBuf,
    #[command(flatten)]
    database: super::compose::DatabaseArgs,
    /// The output animation (`.bvh`, or glTF 2.0: `.gltf` / `.glb`).
    #[arg(long)]
    out: PathBuf,
    /// Also write the report (JSON).
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Also write the offline HTML viewer of the result (one self-contained file).
    #[arg(long, value_name = "FILE")]
    html: Option<PathBuf>,
    /// Refuse footprints the database cannot reach instead of correcting
    /// them, and a path with a footprint its foot cannot be put on (with the
    /// cleanup on; without `--strict` such a footprint is a note).
    #[arg(long)]
    strict: bool,
    /// Skip the footskate stage (the blended, stitched steps as they are).
    #[arg(long)]
    no_cleanup: bool,
    /// Keep each blended step's own swing (no lift of a swinging foot that
    /// the blend carries lower than its examples do); with `--no-cleanup`
    /// the output is the blend stage's result alone.
    #[arg(long)]
    no_swing_clearance: bool,
    /// Blend solver: mousas2014-convex (the paper's, whose completion never extrapolates; default), mousas2014 (the paper's with extrapolating completion), mousas2014-as-printed, step-space-idw or step-space-shepard.
    #[arg(long, default_value = "mousas2014-convex")]
    solver: String,
    #[command(flatten)]
    character: super::CharacterArgs,
}

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// A capture folder, repeatable (default: the `:`-separated folders of
    /// $STEPWISE_MOCAP, else ../shared/mocap and ../shared/mocap-extra).
    #[arg(long, value_name = "DIR")]
    mocap: Vec<PathBuf>,
    /// Where to write demo.bvh, demo.report.json, demo.html and the plots
    /// (plan, speed, placement as SVG and PNG).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out_dir: PathBuf,
}

/// Where the database comes from: `--db`, or the (cached) default database
/// of `--set` built from `--mocap` (`stepwise compose` and `serve`).
#[derive(Debug, clap::Args)]
pub struct DatabaseArgs {
    /// A database written by `stepwise build-db`.
    #[arg(long, value_name = "DB", conflicts_with_all = ["mocap", "set"])]
    db: Option<PathBuf>,
    /// A capture folder, repeatable (default: the `:`-separated folders of
    /// $STEPWISE_MOCAP, else ../shared/mocap and ../shared/mocap-extra).
    #[arg(long, value_name = "DIR")]
    mocap: Vec<PathBuf>,
    /// The skeleton set whose database is built (default cmu-deepmimic).
    #[arg(long, value_name = "NAME")]
    set: Option<String>,
}

impl DatabaseArgs {
    /// The database these arguments name (see [`database`]).
    pub(super) fn load(&self) -> Result<Database, String> {
        database(self.db.as_deref(), &self.mocap, self.set.as_deref())
    }
}

/// The database of `--db`, or the cached default database of a set.
pub(super) fn database(
    db: Option<&Path>,
    mocap: &[PathBuf],
    set: Option<&str>,
) -> Result<Database, String> {
    if let Some(path) = db {
        return Database::load(path);
    }
    let roots = mocap_io::data::mocap_roots(mocap).map_err(|e| e.to_string())?;
    let set = set.unwrap_or(DEFAULT_SET);
    let t = Instant::now();
    let (db, built) = cached(&roots, set, Path::new("out/cache"))?;
    if built {
        eprintln!(
            "built the `{set}` database from {} in {:.2} s (cached in out/cache/)",
            roots.describe(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(db)
}

fn check_out(out: &Path, exts: &[&str]) -> Result<(), String> {
    let ok = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| exts.iter().any(|x| e.eq_ignore_ascii_case(x)));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{}: the output must be a .{} file",
            out.display(),
            exts.join(", .")
        ))
    }
}

fn compose(
    file: &FootprintFile,
    shown: &str,
    composer: &Composer,
    options: ComposeOptions,
) -> Result<Composition, String> {
    compose_onto(file, shown, composer, options, None)
}

fn compose_onto(
    file: &FootprintFile,
    shown: &str,
    composer: &Composer,
    options: ComposeOptions,
    character: Option<&Character>,
) -> Result<Composition, String> {
    let mut job = ComposeJob::new(&file.footprints, composer);
    job.options = options;
    job.character = character;
    job.run().map_err(|e| format!("{shown}: {e}"))
}

/// The report's notes (what a stage skipped or could not meet), one per
/// line on standard error, so they are seen without opening the report.
fn print_notes(c: &Composition) {
    for n in &c.report.notes {
        eprintln!("note: {n}");
    }
}

/// Writes the animation and the report, both computed beforehand.
/// The viewer page of a composition (its footprints and report drawn).
fn html_of(
    c: &Composition,
    footprints: &[step_db::footprint::Footprint],
) -> Result<String, String> {
    Ok(stepwise::view::html(
        &c.clip,
        Some(footprints),
        Some(&OverlayReport::from(&c.report)),
    ))
}

fn write_text(path: &Path, text: &str) -> Result<(), String> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    mocap_io::atomic::write_atomic(path, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn write_outputs(c: &Composition, out: &Path, report: Option<&Path>) -> Result<(), String> {
    // BVH, or glTF by the extension (`check_out` accepted it).
    let animation = match mocap_io::gltf::Container::from_path(out) {
        None => mocap_io::bvh::to_string(&c.clip).into_bytes(),
        Some(container) => {
            let options = mocap_io::gltf::GltfOptions {
                animation_name: "stepwise".into(),
                ..Default::default()
            };
            mocap_io::gltf::to_bytes(&c.clip, container, &options)
                .map_err(|e| format!("{}: {e}", out.display()))?
        }
    };
    let json = serde_json::to_string_pretty(&c.report).map_err(|e| e.to_string())?;
    for path in std::iter::once(out).chain(report) {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
    }
    mocap_io::atomic::write_atomic(out, &animation)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    if let Some(r) = report {
        mocap_io::atomic::write_atomic(r, json.as_bytes())
            .map_err(|e| format!("{}: {e}", r.display()))?;
    }
    Ok(())
}

fn summary(c: &Composition) -> String {
    let r = &c.report;
    let errors: Vec<f64> = r
        .footprints
        .iter()
        .filter_map(|f| f.placement_error_m)
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    let max = errors.iter().copied().fold(0.0, f64::max);
    let timings = r
        .timings_ms
        .iter()
        .map(|(k, v)| format!("{k} {v:.1}"))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "{} frames at {:.1} fps ({:.1} s), {} footprints, {} steps, {} corrections; placement error mean {:.2} mm, max {:.2} mm\ntimings (ms): {timings}",
        r.frames,
        1.0 / r.frame_time,
        r.frames as f64 * r.frame_time,
        r.footprints.len(),
        r.steps.len(),
        r.corrections.len(),
        mean * 1000.0,
        max * 1000.0,
    )
}

pub fn run(args: Args) -> CliResult {
    check_out(&args.out, &["bvh", "gltf", "glb"])?;
    let shown = args.footprints.display().to_string();
    let file = FootprintFile::read(&args.footprints).map_err(|e| e.to_string())?;
    let db = args.database.load()?;
    let composer = Composer::new(db).map_err(|e| e.to_string())?;
    let character = args
        .character
        .character(&composer.candidates().rig().skeleton)?;
    let mut options = ComposeOptions {
        correction: if args.strict {
            CorrectionMode::Strict
        } else {
            CorrectionMode::Correct
        },
        ..ComposeOptions::default()
    };
    options.cleanup.enabled = !args.no_cleanup;
    options.blending.swing_clearance = !args.no_swing_clearance;
    options.blending.solver = args.solver.clone();
    let c = compose_onto(&file, &shown, &composer, options, character.as_ref())?;
    let html = match &args.html {
        Some(_) => Some(html_of(&c, &file.footprints)?),
        None => None,
    };
    write_outputs(&c, &args.out, args.report.as_deref())?;
    if let (Some(path), Some(text)) = (&args.html, &html) {
        write_text(path, text)?;
        println!("wrote {}", path.display());
    }
    print!("{}", c.report.table());
    print_notes(&c);
    println!("{}", summary(&c));
    println!(
        "wrote {}{}",
        args.out.display(),
        args.report
            .as_ref()
            .map(|r| format!(" and {}", r.display()))
            .unwrap_or_default()
    );
    Ok(())
}

pub fn demo(args: DemoArgs) -> CliResult {
    let t = Instant::now();
    let file = FootprintFile::parse(MIXED, Encoding::Json, "examples/mixed.json")
        .map_err(|e| e.to_string())?;
    let db = database(None, &args.mocap, None)?;
    let load_s = t.elapsed().as_secs_f64();
    let composer = Composer::new(db).map_err(|e| e.to_string())?;
    let c = compose(
        &file,
        "examples/mixed.json",
        &composer,
        ComposeOptions::default(),
    )?;
    let out = args.out_dir.join("demo.bvh");
    let report = args.out_dir.join("demo.report.json");
    let html = args.out_dir.join("demo.html");
    let page = html_of(&c, &file.footprints)?;
    write_outputs(&c, &out, Some(&report))?;
    write_text(&html, &page)?;
    let overlay = stepwise::view::Overlay::new(
        &c.clip,
        Some(composer.database().steps.feet),
        Some(&file.footprints),
        Some(&OverlayReport::from(&c.report)),
    );
    let plots = stepwise::plots::composition::write_all(&args.out_dir, &c.clip, &overlay)
        .map_err(|e| e.to_string())?;
    println!(
        "examples/mixed.json on the `{}` database (standing pose from {})",
        c.report.database, c.report.standing_pose
    );
    print!("{}", c.report.table());
    print_notes(&c);
    println!("{}", summary(&c));
    println!(
        "database ready in {:.2} s; wrote {}, {}, {} (open it in a browser) and {} plots in {}",
        load_s,
        out.display(),
        report.display(),
        html.display(),
        plots.len(),
        args.out_dir.display()
    );
    Ok(())
}
