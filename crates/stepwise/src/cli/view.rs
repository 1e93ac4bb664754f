//! `stepwise view OUT.bvh [--footprints F.json] [--report R.json] --out view.html [--plots DIR]`.
//!
//! Writes the offline viewer ([`stepwise::view`]): one self-contained HTML
//! file that plays the clip in 3D with the footprints, and/or the plots
//! ([`stepwise::plots`]) into a folder. The clip is scaled to metres first
//! (unit detected from the leg length, or `--unit`); the footprints come from
//! the report when there is one, else from the footprint file.

use super::{CliResult, SkeletonArgs, load};
use mocap_io::FootJoints;
use mocap_io::summary::summarize;
use std::path::PathBuf;
use step_db::footprint::FootprintFile;
use stepwise::view::{Overlay, OverlayReport, ViewOptions};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH clip to show (Y up).
    input: PathBuf,
    /// Footprints (`.json` or `.ron`) to draw when there is no report
    /// (coloured by their `behaviour` hints); with a report, only their
    /// hints are used, for footprints the report names no behaviour for.
    #[arg(long, value_name = "FILE")]
    footprints: Option<PathBuf>,
    /// The report of `stepwise compose --report` (or any JSON with
    /// `footprints[]` of `foot`, `position`, `heading_deg`, `behaviour`,
    /// `corrected_from`, `planted_frames`): footprints, behaviours,
    /// corrections, planted frames, placement errors, steps.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Where to write the HTML page (atomically).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also draw plan, speed and placement plots (SVG and PNG) into this folder.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

pub fn run(args: Args) -> CliResult {
    if args.out.is_none() && args.plots.is_none() {
        return Err("nothing to write: give --out view.html and/or --plots DIR".into());
    }
    let shown = args.input.display().to_string();
    let mut clip = load(&args.input)?;
    let summary = summarize(&clip, &args.skeleton.summary_options());
    if args.skeleton.unit.is_none() && summary.leg_length_m.is_none() {
        eprintln!(
            "warning: {shown}: cannot tell the length unit ({}); assuming metres (pass --unit)",
            summary.feet_error.as_deref().unwrap_or("no leg found")
        );
    } else if summary.metres_per_unit != 1.0 {
        clip.scale_lengths(summary.metres_per_unit)
            .map_err(|e| format!("{shown}: {e}"))?;
        eprintln!(
            "scaled from {} to metres (× {})",
            summary.unit, summary.metres_per_unit
        );
    }
    let feet = match &args.skeleton.feet {
        Some(m) => Some(FootJoints::from_mapping(clip.skeleton(), m).map_err(|e| e.to_string())?),
        None => FootJoints::detect(clip.skeleton()).ok(),
    };
    let footprints = match &args.footprints {
        Some(p) => Some(FootprintFile::read(p).map_err(|e| e.to_string())?),
        None => None,
    };
    let report = match &args.report {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            let report: OverlayReport = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not JSON: {e}", p.display()))?;
            Some(report)
        }
        None => None,
    };
    let overlay = Overlay::new(
        &clip,
        feet,
        footprints.as_ref().map(|f| f.footprints.as_slice()),
        report.as_ref(),
    );
    for w in &overlay.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(out) = &args.out {
        let title = args
            .input
            .file_name()
            .map_or_else(|| shown.clone(), |n| n.to_string_lossy().into_owned());
        let options = ViewOptions {
            title: Some(title),
            feet,
        };
        let page = stepwise::view::page(&clip, &overlay, &options);
        mocap_io::atomic::write_atomic(out, page.as_bytes())
            .map_err(|e| format!("{}: {e}", out.display()))?;
        let from = match overlay.source.as_str() {
            "none" => String::new(),
            s => format!(" from the {s}"),
        };
        eprintln!(
            "wrote {} ({} frames, {} footprints{from}, {} kB)",
            out.display(),
            clip.frame_count(),
            overlay.footprints.len(),
            page.len() / 1024
        );
    }
    if let Some(dir) = &args.plots {
        let files = stepwise::plots::composition::write_all(dir, &clip, &overlay)
            .map_err(|e| e.to_string())?;
        eprintln!("wrote {} plots to {}", files.len(), dir.display());
    }
    Ok(())
}
