//! `stepwise export IN.bvh --out OUT.{gltf,glb} [--metres] [--unit U]`:
//! a BVH clip as glTF 2.0 (`mocap_io::gltf`), `.gltf` (one JSON file with the
//! buffer embedded) or `.glb` (binary) by the output's extension.

use super::{CliResult, SkeletonArgs, load};
use mocap_io::gltf::{Container, GltfOptions};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH file to read.
    input: PathBuf,
    /// Where to write the glTF: `.gltf` (JSON, buffer embedded) or `.glb`
    /// (written atomically).
    #[arg(long)]
    out: PathBuf,
    /// Scale every length to metres, glTF's unit (unit detected from the
    /// leg, or --unit). Without it the file's units are kept.
    #[arg(long)]
    metres: bool,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

pub fn run(args: Args) -> CliResult {
    let container = Container::from_path(&args.out).ok_or_else(|| {
        format!(
            "{}: the output must be a .gltf or .glb file",
            args.out.display()
        )
    })?;
    let mut clip = load(&args.input)?;
    if args.metres {
        super::scale_to_metres(&mut clip, &args.input, &args.skeleton)?;
    }
    let options = GltfOptions {
        animation_name: args
            .input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| GltfOptions::default().animation_name),
        ..GltfOptions::default()
    };
    let bytes = mocap_io::gltf::to_bytes(&clip, container, &options)
        .map_err(|e| format!("{}: {e}", args.input.display()))?;
    mocap_io::atomic::write_atomic(&args.out, &bytes)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    eprintln!(
        "wrote {} ({} joints, {} end sites, {} frames at {} fps)",
        args.out.display(),
        clip.skeleton().joint_count(),
        clip.skeleton().end_sites().len(),
        clip.frame_count(),
        clip.fps()
    );
    Ok(())
}
