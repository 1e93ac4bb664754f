//! Subcommands of `stepwise`.

mod classify;
mod cleanup;
mod compose;
mod convert;
pub mod db;
mod export;
mod graphs;
mod inspect;
mod patterns;
mod retarget;
mod serve;
mod view;

use clap::{Parser, Subcommand};
use mocap_io::LengthUnit;
use mocap_io::feet::FootMapping;
use std::path::PathBuf;

/// Footprint-driven locomotion composition.
#[derive(Debug, Parser)]
#[command(name = "stepwise", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Describe a BVH clip: skeleton, frames, units, up axis, feet, ground, root speed.
    Inspect(inspect::Args),
    /// Rewrite a BVH clip, optionally resampled and/or scaled to metres.
    Convert(convert::Args),
    /// Export a BVH clip as glTF 2.0 (.gltf with the buffer embedded, or .glb): skeleton, skin, animation.
    Export(export::Args),
    /// Build the step database of one skeleton set from the capture folder.
    BuildDb(db::BuildArgs),
    /// Print the summary of a step database.
    DbInfo(db::InfoArgs),
    /// Write the footprints (every plant of either foot) of a real clip.
    Footprints(db::FootprintArgs),
    /// Velocity transition graphs of a step database: what is learned, what falls back; `--plot DIR` draws Figure 8.
    Graphs(graphs::Args),
    /// Remove foot sliding: hold every plant (or the given footprints) with leg IK.
    Cleanup(cleanup::Args),
    /// Dry run of recognition: per footprint the behaviour, confidence, reason and any correction.
    Classify(classify::Args),
    /// Print the footprint patterns learned from a database; --plot draws Figure 4 and the jump patterns.
    Patterns(patterns::Args),
    /// Compose an animation from footprints: recognition, transitions, blending, stitching, footskate cleanup.
    Compose(compose::Args),
    /// Compose the bundled examples/mixed.json on the default database into out/demo.bvh.
    Demo(compose::DemoArgs),
    /// Write an offline HTML viewer (3D playback with the footprints) and/or plots of a clip.
    View(view::Args),
    /// The local web editor: place footprints on a grid, see their behaviours, compose and play.
    Serve(serve::Args),
    /// Play a clip on another skeleton (a BVH file's hierarchy and rest pose): bone directions aligned, root scaled by leg length.
    Retarget(retarget::Args),
}

/// Options that say how to read a clip's skeleton when detection is not enough.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SkeletonArgs {
    /// Length unit of the file (m, cm, mm, in, cmu, or metres per unit)
    /// instead of detecting it from the leg length.
    #[arg(long, value_name = "UNIT")]
    unit: Option<LengthUnit>,
    /// Explicit feet: LEFT_ANKLE,LEFT_TOE,RIGHT_ANKLE,RIGHT_TOE (a toe may be
    /// left empty to use the ankle's End Site).
    #[arg(long, value_name = "JOINTS", value_parser = parse_feet)]
    feet: Option<FootMapping>,
}

fn parse_feet(s: &str) -> Result<FootMapping, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [la, lt, ra, rt] = parts.as_slice() else {
        return Err("expected LEFT_ANKLE,LEFT_TOE,RIGHT_ANKLE,RIGHT_TOE".into());
    };
    let opt = |t: &str| (!t.is_empty()).then(|| t.to_owned());
    if la.is_empty() || ra.is_empty() {
        return Err("the ankle names may not be empty".into());
    }
    Ok(FootMapping {
        left_ankle: la.to_string(),
        left_toe: opt(lt),
        right_ankle: ra.to_string(),
        right_toe: opt(rt),
    })
}

impl SkeletonArgs {
    fn summary_options(&self) -> mocap_io::summary::SummaryOptions {
        mocap_io::summary::SummaryOptions {
            unit: self.unit,
            feet: self.feet.clone(),
        }
    }
}

/// The character a command's footprints are meant for (`compose`,
/// `classify`): a skeleton from a BVH file, or the database's scaled to a
/// leg length; none for the database's own.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct CharacterArgs {
    /// The footprints are this character's: a BVH file's skeleton (its
    /// motion is ignored). They are recognised at its proportions, and
    /// `compose` retargets the motion onto it and holds its feet on them.
    #[arg(long, value_name = "BVH")]
    character: Option<PathBuf>,
    /// RON map naming the character's joints for roles the guess misses
    /// (`{"Chest": "Spine2"}`); one that names `LeftFoot` and `RightFoot`
    /// (and the toes) also gives the feet the legs are found from.
    #[arg(long, value_name = "RON", requires = "character")]
    character_map: Option<PathBuf>,
    /// The footprints are those of a character of the database's build
    /// with legs (thigh plus shank) this long, in metres (`compose` outputs
    /// the database's skeleton scaled to it).
    #[arg(long, value_name = "M", conflicts_with = "character")]
    leg_length: Option<f64>,
}

impl CharacterArgs {
    /// The character, for a database of skeleton `database` (metres);
    /// `None` without either option.
    fn character(
        &self,
        database: &mocap_io::Skeleton,
    ) -> Result<Option<composer::character::Character>, String> {
        use composer::character::Character;
        match (&self.character, self.leg_length) {
            (Some(path), _) => Character::from_file(path, self.character_map.as_deref()).map(Some),
            (None, Some(m)) => Character::scaled(database, m).map(Some),
            (None, None) => Ok(None),
        }
    }
}

/// A user-facing error: one message.
pub type CliResult = Result<(), String>;

/// Runs one command.
pub fn run(cli: Cli) -> CliResult {
    match cli.command {
        Command::Inspect(a) => inspect::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Export(a) => export::run(a),
        Command::BuildDb(a) => db::build(a),
        Command::DbInfo(a) => db::info(a),
        Command::Footprints(a) => db::footprints(a),
        Command::Graphs(a) => graphs::run(a),
        Command::Cleanup(a) => cleanup::run(a),
        Command::Classify(a) => classify::run(a),
        Command::Patterns(a) => patterns::run(a),
        Command::Compose(a) => compose::run(a),
        Command::Demo(a) => compose::demo(a),
        Command::View(a) => view::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Retarget(a) => retarget::run(a),
    }
}

/// Scales a clip read from `path` to metres (unit from `--unit`, else
/// detected from the leg), saying so on stderr.
fn scale_to_metres(
    clip: &mut mocap_io::Clip,
    path: &std::path::Path,
    skeleton: &SkeletonArgs,
) -> CliResult {
    let summary = mocap_io::summary::summarize(clip, &skeleton.summary_options());
    if skeleton.unit.is_none() && summary.leg_length_m.is_none() {
        return Err(format!(
            "{}: cannot tell the length unit: {}; pass --unit",
            path.display(),
            summary.feet_error.as_deref().unwrap_or("no leg found")
        ));
    }
    clip.scale_lengths(summary.metres_per_unit)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!(
        "scaled from {} to metres (× {})",
        summary.unit, summary.metres_per_unit
    );
    Ok(())
}

/// Reads a BVH file, printing its warnings to stderr.
fn load(path: &PathBuf) -> Result<mocap_io::Clip, String> {
    let loaded = mocap_io::bvh::read_file(path).map_err(|e| e.to_string())?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(loaded.clip)
}
