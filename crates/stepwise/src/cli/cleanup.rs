//! `stepwise cleanup IN.bvh [--footprints F.json] --out OUT.bvh [--report R.json]`.
//!
//! Footskate cleanup of a capture (footskate-ik's [`KovarCleaner`]). The
//! plants come from step-db's contact detector and plant rule (the same as
//! `stepwise footprints`); each becomes a constraint on its foot's frames.
//!
//! Without `--footprints` every detected plant is held where the clip has it
//! (its footprint: mean ankle position and heading over the middle half of
//! the contact, on its lowest sole point).
//!
//! With `--footprints`, each footprint is matched, in file order, to a
//! detected plant of the same foot that no earlier footprint took:
//!
//! - a footprint with a `time` takes the plant nearest in time (distance
//!   from the time to the plant's first…last frame time, 0 inside it; ties
//!   go to the nearer position), if that is at most 0.25 s;
//! - a footprint without a `time` takes the plant whose position is
//!   horizontally nearest, if that is at most 0.5 m.
//!
//! The plant gives the frames; the footprint gives position and heading. A
//! footprint that matches no plant is an error naming its index; plants no
//! footprint matched are not constrained.
//!
//! Pivots: a capture's foot may turn on the spot while it is planted (a
//! turn-around). Holding it at one heading for the whole plant makes it
//! snap back by the whole turn in the frames after the plant; so by
//! default a foot is held at its footprint's heading while the capture's
//! foot stays within `--pivot-tolerance` (60°) of it and follows the turn
//! beyond (footskate-ik's `pivot_tolerance_deg`; why 60°:
//! `docs/decisions/stepwise-pivot-tolerance.md`). `--hold-heading` holds
//! every plant exactly.

use super::{CliResult, SkeletonArgs, load};
use footskate_ik::metrics::{
    FootTracks, PlantMetrics, Skating, SkatingSettings, Stat, boundary_jump, foot_skating,
    max_introduced_jump, motion_percentile, plant_metrics,
};
use footskate_ik::{
    CleanupOptions, ConstraintResidual, FootskateCleaner, KovarCleaner, Legs, PlantConstraint,
};
use mocap_io::fk::ClipPositions;
use mocap_io::summary::summarize;
use mocap_io::{Clip, FootJoints, Side};
use serde::Serialize;
use std::path::{Path, PathBuf};
use step_db::footprint::{Footprint, FootprintFile};
use step_db::steps::{Plant, detect_plants};

/// A footprint with a time matches a plant at most this far away in time (s).
const MATCH_TIME_S: f64 = 0.25;
/// A footprint without a time matches a plant at most this far away (m).
const MATCH_DISTANCE_M: f64 = 0.5;
/// Default of `--pivot-tolerance` (degrees).
const PIVOT_TOLERANCE_DEG: f64 = 60.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH clip to clean (Y up).
    input: PathBuf,
    /// Footprints (`.json` or `.ron`) to plant the feet on, each matched to
    /// the clip's detected plant of the same foot nearest in time (or, without
    /// a time, in position). Default: the clip's own plants.
    #[arg(long, value_name = "FILE")]
    footprints: Option<PathBuf>,
    /// Where to write the cleaned clip, in the input's units (atomically).
    #[arg(long)]
    out: PathBuf,
    /// Where to write a JSON report: per footprint its plant and the drift,
    /// distance to target and heading error before and after; the
    /// foot-skating ratio before and after; the joint jumps introduced.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Allow thigh and shank to stretch by up to this fraction to reach a
    /// target (Kovar's length adjustment; needs position channels on knees
    /// and ankles). Default 0: bone lengths never change.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.0)]
    max_length_change: f64,
    /// A planted foot is held at its footprint's heading while the capture's
    /// foot stays within this many degrees of it, and follows the capture's
    /// turn beyond (a turn on the spot stays a turn, offset by at most this).
    #[arg(long, value_name = "DEGREES", default_value_t = PIVOT_TOLERANCE_DEG)]
    pivot_tolerance: f64,
    /// Hold every planted foot at its footprint's heading exactly, however
    /// far the capture's foot turns during the plant.
    #[arg(long, conflicts_with = "pivot_tolerance")]
    hold_heading: bool,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

fn horizontal_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).hypot(a[2] - b[2])
}

/// Matches footprints to plants (see the module documentation).
fn match_footprints(
    footprints: &[Footprint],
    plants: &[Plant],
    frame_time: f64,
    path: &Path,
) -> Result<Vec<usize>, String> {
    let mut used = vec![false; plants.len()];
    let mut out = Vec::with_capacity(footprints.len());
    for (i, fp) in footprints.iter().enumerate() {
        let candidates = || {
            plants
                .iter()
                .enumerate()
                .filter(|(p, plant)| !used[*p] && plant.foot == fp.foot)
        };
        let distance = |plant: &Plant| horizontal_distance(fp.position, plant.position.to_array());
        let best = match fp.time {
            Some(t) => candidates()
                .map(|(p, plant)| {
                    let (a, b) = (
                        plant.frames.start as f64 * frame_time,
                        plant.frames.end as f64 * frame_time,
                    );
                    let dt = if t < a {
                        a - t
                    } else if t > b {
                        t - b
                    } else {
                        0.0
                    };
                    (p, dt, distance(plant))
                })
                .min_by(|x, y| x.1.total_cmp(&y.1).then(x.2.total_cmp(&y.2)))
                .map(|(p, dt, _)| (p, dt, MATCH_TIME_S, "s")),
            None => candidates()
                .map(|(p, plant)| (p, distance(plant)))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .map(|(p, d)| (p, d, MATCH_DISTANCE_M, "m")),
        };
        let foot = fp.foot.name();
        match best {
            Some((p, gap, limit, _)) if gap <= limit => {
                used[p] = true;
                out.push(p);
            }
            Some((_, gap, limit, unit)) => {
                return Err(format!(
                    "{}: footprint {i} ({foot} foot) matches no plant: the nearest unused plant of the {foot} foot is {gap:.3} {unit} away (limit {limit} {unit})",
                    path.display()
                ));
            }
            None => {
                return Err(format!(
                    "{}: footprint {i} ({foot} foot) matches no plant: the clip has no unused plant of the {foot} foot",
                    path.display()
                ));
            }
        }
    }
    Ok(out)
}

#[derive(Debug, Serialize)]
struct FootprintReport {
    foot: Side,
    /// First and last planted frame (inclusive).
    planted_frames: [usize; 2],
    position: [f64; 3],
    heading_deg: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    time: Option<f64>,
    drift_before_mm_per_frame: Stat,
    drift_after_mm_per_frame: Stat,
    before: PlantMetrics,
    after: PlantMetrics,
    residual: ConstraintResidual,
}

#[derive(Debug, Serialize)]
struct JumpReport {
    /// Largest per-frame change of a correction where a plant's correction
    /// fades in and out: its blend windows, its leg's joints and the root
    /// (m per frame).
    plant_boundaries_m_per_frame: f64,
    /// Where: the frame pair (frame, frame + 1) and the joint.
    plant_boundaries_frame: usize,
    plant_boundaries_joint: String,
    /// The largest per-frame change of any joint's correction over every
    /// frame pair, plants included (m per frame).
    all_frames_m_per_frame: f64,
    /// The raw clip's 99th percentile of per-frame joint motion (m per frame).
    raw_joint_motion_p99_m_per_frame: f64,
}

#[derive(Debug, Serialize)]
struct SkatingReport {
    before: Skating,
    after: Skating,
    settings: SkatingSettings,
}

#[derive(Debug, Serialize)]
struct Report {
    input: String,
    output: String,
    /// `detected` or the footprint file.
    footprints_from: String,
    frames: usize,
    fps: f64,
    metres_per_unit: f64,
    options: CleanupOptions,
    footprints: Vec<FootprintReport>,
    skating: SkatingReport,
    introduced_jump: JumpReport,
}

/// The cleaned clip in the input's units and skeleton: offsets and
/// unchanged translations are the input's own values.
fn in_input_units(input: &Clip, metres: &Clip, cleaned: &Clip, m: f64) -> Result<Clip, String> {
    let n = cleaned.frame_count();
    let mut translations = Vec::with_capacity(n * input.skeleton().joint_count());
    let mut rotations = Vec::with_capacity(n * input.skeleton().joint_count());
    for f in 0..n {
        for ((t_in, t_m), t_c) in input
            .frame_translations(f)
            .iter()
            .zip(metres.frame_translations(f))
            .zip(cleaned.frame_translations(f))
        {
            translations.push(if t_c == t_m { *t_in } else { *t_c / m });
        }
        rotations.extend_from_slice(cleaned.frame_rotations(f));
    }
    Clip::from_poses(
        input.skeleton().clone(),
        input.frame_time(),
        n,
        translations,
        rotations,
    )
    .map_err(|e| e.to_string())
}

/// `clip` (metres, Y up) with its feet held on `footprints` (read from
/// `path`), each matched to a detected plant as `stepwise cleanup
/// --footprints` does, by the default cleaner (pivots followed beyond
/// 60°); returns the cleaned clip and the largest distance of a planted
/// ankle from its footprint (m).
pub(super) fn hold_on_footprints(
    clip: &Clip,
    feet: FootJoints,
    footprints: &[Footprint],
    path: &Path,
) -> Result<(Clip, f64), String> {
    let plants = detect_plants(clip, feet);
    let matched = match_footprints(footprints, &plants, clip.frame_time(), path)?;
    let constraints: Vec<PlantConstraint> = matched
        .iter()
        .zip(footprints)
        .map(|(&p, fp)| PlantConstraint {
            foot: fp.foot,
            first_frame: plants[p].frames.start,
            last_frame: plants[p].frames.end,
            position: fp.position(),
            heading_deg: fp.heading_deg,
            toe_from: None,
        })
        .collect();
    let options = CleanupOptions {
        pivot_tolerance_deg: Some(PIVOT_TOLERANCE_DEG),
        ..CleanupOptions::default()
    };
    let cleaned = KovarCleaner::new(options)
        .clean(clip, &feet, &constraints)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let worst = cleaned
        .residuals
        .iter()
        .map(|r| r.max_horizontal_error_m)
        .fold(0.0, f64::max);
    Ok((cleaned.clip, worst))
}

pub fn run(args: Args) -> CliResult {
    let shown = args.input.display().to_string();
    let input = load(&args.input)?;
    let summary = summarize(&input, &args.skeleton.summary_options());
    if let Some(e) = &summary.feet_error {
        return Err(format!("{shown}: {e}"));
    }
    if summary.up_axis.as_deref() != Some("+Y") {
        return Err(format!(
            "{shown}: up axis is {}; cleanup needs a Y-up clip",
            summary.up_axis.as_deref().unwrap_or("unknown")
        ));
    }
    if args.skeleton.unit.is_none() && summary.leg_length_m.is_none() {
        return Err(format!("{shown}: cannot tell the length unit; pass --unit"));
    }
    let m = summary.metres_per_unit;
    let mut clip = input.clone();
    clip.scale_lengths(m).map_err(|e| format!("{shown}: {e}"))?;
    let feet = match &args.skeleton.feet {
        Some(mapping) => FootJoints::from_mapping(clip.skeleton(), mapping),
        None => FootJoints::detect(clip.skeleton()),
    }
    .map_err(|e| format!("{shown}: {e}"))?;

    let plants = detect_plants(&clip, feet);
    let (chosen, footprints_from): (Vec<(usize, Footprint)>, String) = match &args.footprints {
        None => (
            plants
                .iter()
                .enumerate()
                .map(|(i, p)| (i, p.to_footprint(clip.frame_time())))
                .collect(),
            "detected".into(),
        ),
        Some(path) => {
            let file = FootprintFile::read(path).map_err(|e| e.to_string())?;
            let matched = match_footprints(&file.footprints, &plants, clip.frame_time(), path)?;
            (
                matched.into_iter().zip(file.footprints).collect(),
                path.display().to_string(),
            )
        }
    };
    let constraints: Vec<PlantConstraint> = chosen
        .iter()
        .map(|(p, fp)| PlantConstraint {
            foot: fp.foot,
            first_frame: plants[*p].frames.start,
            last_frame: plants[*p].frames.end,
            position: fp.position(),
            heading_deg: fp.heading_deg,
            toe_from: None,
        })
        .collect();

    let options = CleanupOptions {
        max_length_change: args.max_length_change,
        pivot_tolerance_deg: (!args.hold_heading).then_some(args.pivot_tolerance),
        ..CleanupOptions::default()
    };
    let cleaned = KovarCleaner::new(options)
        .clean(&clip, &feet, &constraints)
        .map_err(|e| format!("{shown}: {e}"))?;

    // Measurements.
    let raw_positions = ClipPositions::compute(&clip);
    let clean_positions = ClipPositions::compute(&cleaned.clip);
    let tracks = |p: &ClipPositions| {
        FootTracks::from_positions(p, &feet, clip.frame_time()).map_err(|e| e.to_string())
    };
    let (raw_tracks, clean_tracks) = (tracks(&raw_positions)?, tracks(&clean_positions)?);
    let settings = SkatingSettings::default();
    let skating = SkatingReport {
        before: foot_skating(&raw_tracks, &settings),
        after: foot_skating(&clean_tracks, &settings),
        settings,
    };
    let window = (options.blend_s / clip.frame_time()).round() as usize;
    let legs = Legs::from_clip(&clip, &feet).map_err(|e| format!("{shown}: {e}"))?;
    let (left, right) = (
        legs.left.joints(clip.skeleton()),
        legs.right.joints(clip.skeleton()),
    );
    let boundary = boundary_jump(
        &raw_positions,
        &clean_positions,
        &constraints,
        window,
        [&left, &right],
    )
    .map_err(|e| e.to_string())?;
    let introduced_jump = JumpReport {
        plant_boundaries_m_per_frame: boundary.max_m_per_frame,
        plant_boundaries_frame: boundary.frame,
        plant_boundaries_joint: clip
            .skeleton()
            .joint(boundary.joint)
            .map(|j| j.name.clone())
            .unwrap_or_default(),
        all_frames_m_per_frame: max_introduced_jump(&raw_positions, &clean_positions, |_| true)
            .map_err(|e| e.to_string())?,
        raw_joint_motion_p99_m_per_frame: motion_percentile(&raw_positions, 0.99),
    };
    let mut entries = Vec::with_capacity(constraints.len());
    for ((c, (_, fp)), residual) in constraints.iter().zip(&chosen).zip(&cleaned.residuals) {
        let before = plant_metrics(&raw_tracks, c).map_err(|e| e.to_string())?;
        let after = plant_metrics(&clean_tracks, c).map_err(|e| e.to_string())?;
        entries.push(FootprintReport {
            foot: c.foot,
            planted_frames: [c.first_frame, c.last_frame],
            position: fp.position,
            heading_deg: fp.heading_deg,
            time: fp.time,
            drift_before_mm_per_frame: before.drift_mm_per_frame,
            drift_after_mm_per_frame: after.drift_mm_per_frame,
            before,
            after,
            residual: *residual,
        });
    }

    let out = in_input_units(&input, &clip, &cleaned.clip, m)?;
    if args.out == args.input {
        eprintln!("note: overwriting the input file");
    }
    mocap_io::bvh::write_file(&out, &args.out).map_err(|e| e.to_string())?;
    let worst = |f: fn(&FootprintReport) -> f64| entries.iter().map(f).fold(0.0, f64::max);
    eprintln!(
        "wrote {} ({} plants held; planted ankle drift max {:.2} → {:.4} mm/frame; skating ratio {:.4} → {:.4}; largest introduced jump at plant boundaries {:.1} mm/frame, raw p99 motion {:.1} mm/frame)",
        args.out.display(),
        entries.len(),
        worst(|e| e.drift_before_mm_per_frame.max),
        worst(|e| e.drift_after_mm_per_frame.max),
        skating.before.ratio,
        skating.after.ratio,
        introduced_jump.plant_boundaries_m_per_frame * 1000.0,
        introduced_jump.raw_joint_motion_p99_m_per_frame * 1000.0,
    );
    let unreached: usize = entries.iter().map(|e| e.residual.unreached_frames).sum();
    if unreached > 0 {
        eprintln!(
            "warning: {unreached} planted frames could not be reached (see the report's residuals)"
        );
    }
    if let Some(path) = &args.report {
        let report = Report {
            input: shown.clone(),
            output: args.out.display().to_string(),
            footprints_from,
            frames: clip.frame_count(),
            fps: clip.fps(),
            metres_per_unit: m,
            options,
            footprints: entries,
            skating,
            introduced_jump,
        };
        let mut text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        text.push('\n');
        mocap_io::atomic::write_atomic(path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}
