//! `stepwise convert IN.bvh --out OUT.bvh [--fps N] [--metres]`.

use super::{CliResult, SkeletonArgs, load};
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
        super::scale_to_metres(&mut clip, &args.input, &args.skeleton)?;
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
