//! `stepwise inspect FILE.bvh [--json]`.

use super::{CliResult, SkeletonArgs, load};
use mocap_io::summary::{ClipSummary, summarize};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The BVH file.
    file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    skeleton: SkeletonArgs,
}

pub fn run(args: Args) -> CliResult {
    let clip = load(&args.file)?;
    let summary = summarize(&clip, &args.skeleton.summary_options());
    if args.json {
        let mut value = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
        if let Some(obj) = value.as_object_mut() {
            obj.insert(
                "file".into(),
                serde_json::Value::String(args.file.display().to_string()),
            );
        }
        println!("{value}");
    } else {
        print!("{}", text(&args.file, &summary));
    }
    Ok(())
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "unknown".to_owned(), |v| format!("{v:.3} {unit}"))
}

fn text(file: &std::path::Path, s: &ClipSummary) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "file:          {}", file.display());
    let _ = writeln!(
        o,
        "joints:        {} ({} end sites, {} channels per frame)",
        s.joint_count, s.end_site_count, s.channel_count
    );
    let _ = writeln!(
        o,
        "frames:        {} at {} s ({:.3} fps), {:.3} s",
        s.frames, s.frame_time, s.fps, s.duration_s
    );
    let _ = writeln!(
        o,
        "length unit:   {} ({} m per unit; {})",
        s.unit, s.metres_per_unit, s.unit_basis
    );
    let _ = writeln!(o, "leg length:    {}", opt(s.leg_length_m, "m"));
    let _ = writeln!(
        o,
        "up axis:       {}",
        s.up_axis.as_deref().unwrap_or("unknown")
    );
    match (&s.left_foot, &s.right_foot) {
        (Some(l), Some(r)) => {
            let _ = writeln!(o, "left foot:     ankle {}, toe {}", l.ankle, l.toe);
            let _ = writeln!(o, "right foot:    ankle {}, toe {}", r.ankle, r.toe);
        }
        _ => {
            let _ = writeln!(
                o,
                "feet:          not found: {}",
                s.feet_error.as_deref().unwrap_or("unknown reason")
            );
        }
    }
    let _ = writeln!(
        o,
        "hips:          {} (median height above ground {})",
        s.hips.as_deref().unwrap_or("unknown"),
        opt(s.hips_height_m, "m")
    );
    let _ = writeln!(
        o,
        "ground height: {} file units ({})",
        s.ground_height
            .map_or_else(|| "unknown".to_owned(), |g| format!("{g:.3}")),
        opt(s.ground_height_m, "m")
    );
    match &s.root_speed_m_s {
        Some(v) => {
            let _ = writeln!(
                o,
                "root speed:    mean {:.2}, median {:.2}, p95 {:.2}, max {:.2} m/s (horizontal)",
                v.mean, v.median, v.p95, v.max
            );
        }
        None => {
            let _ = writeln!(o, "root speed:    unknown (fewer than 2 frames)");
        }
    }
    let _ = writeln!(o, "skeleton:");
    for j in &s.joints {
        let _ = writeln!(
            o,
            "  {}{} [{}]{}",
            "  ".repeat(j.depth),
            j.name,
            j.channels.join(" "),
            if j.end_sites > 0 { " + End Site" } else { "" }
        );
    }
    o
}
