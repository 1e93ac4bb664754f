//! `stepwise convert IN.bvh --out OUT.bvh [--fps N] [--metres]`.

use super::{CliResult, SkeletonArgs, load};
use mocap_io::summary::summarize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH file to read.
    input: PathBuf,
    /// Where to write the result (written atomically).
    #[arg(long)]
    out: PathBuf,
    /// Resample to this frame rate (linear translations, slerp rotations).
    #[arg(long)]
    fps: Option<f64>,
    /// Scale every length to metres (unit detected from the leg, or --unit).
    #[arg(long)]
    metres: bool,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

pub fn run(args: Args) -> CliResult {
    let mut clip = load(&args.input)?;
    if args.metres {
        let summary = summarize(&clip, &args.skeleton.summary_options());
        if args.skeleton.unit.is_none() && summary.leg_length_m.is_none() {
            return Err(format!(
                "{}: cannot tell the length unit: {}; pass --unit",
                args.input.display(),
                summary.feet_error.as_deref().unwrap_or("no leg found")
            ));
        }
        clip.scale_lengths(summary.metres_per_unit)
            .map_err(|e| format!("{}: {e}", args.input.display()))?;
        eprintln!(
            "scaled from {} to metres (× {})",
            summary.unit, summary.metres_per_unit
        );
    }
    if let Some(fps) = args.fps {
        clip = clip
            .resample(fps)
            .map_err(|e| format!("{}: {e}", args.input.display()))?;
    }
    if args.out == args.input {
        // Writing is atomic, so even this is safe; say so plainly.
        eprintln!("note: overwriting the input file");
    }
    mocap_io::bvh::write_file(&clip, &args.out).map_err(|e| e.to_string())?;
    eprintln!(
        "wrote {} ({} frames, {} fps)",
        args.out.display(),
        clip.frame_count(),
        clip.fps()
    );
    Ok(())
}
