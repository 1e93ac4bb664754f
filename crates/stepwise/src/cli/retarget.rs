//! `stepwise retarget IN.bvh --character TARGET.bvh --out OUT.bvh
//! [--map SOURCE.ron] [--character-map TARGET.ron]`.
//!
//! Plays a clip on another skeleton (retarget's [`BoneDirections`]): the
//! target's hierarchy, offsets and rest pose from `--character` (its motion
//! is ignored), joints matched by their roles ([`Roles::guess`], or named
//! in a RON map: `{"Chest": "Spine2"}`), bone directions aligned, the root
//! scaled by the ratio of leg lengths. Both files are read in their own
//! units and the output is written in metres. With `--footprints F.json`
//! the retargeted feet are then held on those footprints (each matched to
//! a plant of the retargeted clip as `stepwise cleanup --footprints`
//! matches them): positions are where the character's feet go.

use super::{CliResult, SkeletonArgs, load};
use retarget::{BoneDirections, Retargeter, Roles};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH clip to retarget.
    input: PathBuf,
    /// The target skeleton: a BVH file (its motion is ignored).
    #[arg(long, value_name = "BVH")]
    character: PathBuf,
    /// Where to write the retargeted clip, in metres (atomically).
    #[arg(long)]
    out: PathBuf,
    /// RON map naming the input's joints for roles the guess misses (with
    /// `LeftFoot` and `RightFoot`, the feet the legs are found from).
    #[arg(long, value_name = "RON")]
    map: Option<PathBuf>,
    /// RON map naming the character's joints for roles the guess misses
    /// (with `LeftFoot` and `RightFoot`, the feet the legs are found from).
    #[arg(long, value_name = "RON")]
    character_map: Option<PathBuf>,
    /// Footprints (`.json` or `.ron`) to hold the retargeted feet on, each
    /// matched to the retargeted clip's plant of that foot nearest in time
    /// (or, untimed, in position).
    #[arg(long, value_name = "FILE")]
    footprints: Option<PathBuf>,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

/// The roles of `clip`'s skeleton, guessed, with `map`'s overrides.
fn roles(clip: &mocap_io::Clip, path: &Path, map: Option<&PathBuf>) -> Result<Roles, String> {
    let s = clip.skeleton();
    match map {
        Some(m) => {
            let text = std::fs::read_to_string(m).map_err(|e| format!("{}: {e}", m.display()))?;
            // A map may name what the guess could not find, the feet too.
            Roles::guess_with(s, Some(&text))
                .map_err(|e| format!("{} with {}: {e}", path.display(), m.display()))
        }
        None => Roles::guess(s).map_err(|e| format!("{}: {e}", path.display())),
    }
}

pub fn run(args: Args) -> CliResult {
    let mut source = load(&args.input)?;
    super::scale_to_metres(&mut source, &args.input, &args.skeleton)?;
    let mut character = load(&args.character)?;
    super::scale_to_metres(&mut character, &args.character, &SkeletonArgs::default())?;
    let source_roles = roles(&source, &args.input, args.map.as_ref())?;
    let target_roles = roles(&character, &args.character, args.character_map.as_ref())?;
    let out = BoneDirections
        .retarget(&source, &source_roles, character.skeleton(), &target_roles)
        .map_err(|e| {
            format!(
                "{} onto {}: {e}",
                args.input.display(),
                args.character.display()
            )
        })?;
    let out = match &args.footprints {
        Some(path) => {
            let file = step_db::footprint::FootprintFile::read(path).map_err(|e| e.to_string())?;
            let feet = mocap_io::FootJoints::detect(out.skeleton())
                .map_err(|e| format!("{}: {e}", args.character.display()))?;
            let (held, worst) =
                super::cleanup::hold_on_footprints(&out, feet, &file.footprints, path)?;
            eprintln!(
                "held the feet on {} footprints of {} (largest horizontal miss {:.2} mm)",
                file.footprints.len(),
                path.display(),
                worst * 1000.0
            );
            held
        }
        None => out,
    };
    mocap_io::bvh::write_file(&out, &args.out).map_err(|e| e.to_string())?;
    let scale = retarget::bones::leg_length(character.skeleton(), &target_roles)
        / retarget::bones::leg_length(source.skeleton(), &source_roles);
    eprintln!(
        "wrote {} ({} frames on the {}-joint skeleton of {}; legs × {scale:.3})",
        args.out.display(),
        out.frame_count(),
        out.skeleton().joint_count(),
        args.character.display()
    );
    Ok(())
}
