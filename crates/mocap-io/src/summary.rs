//! A summary of a clip: what `stepwise inspect` prints.
//!
//! Heights are measured along the detected up axis. The ground height is the
//! 10th percentile, over frames, of the lowest foot point (ankle, toe and the
//! End Sites below the ankle) of that frame: robust to jumps, which lift the
//! feet for part of the clip. Root speed is the horizontal speed of the hips
//! (the pelvis joint, whose world position is the root trajectory even when a
//! parent joint carries part of the motion), from a centred difference over
//! ±0.05 s so that 120 fps jitter does not inflate it.

use crate::clip::Clip;
use crate::feet::{FootError, FootJoints, FootMapping, ToePoint, toe_name};
use crate::fk::ClipPositions;
use crate::units::{LengthUnit, detect_up_axis, hips_joint, leg_length};
use serde::Serialize;

/// Options for [`summarize`].
#[derive(Debug, Clone, Default)]
pub struct SummaryOptions {
    /// Use this unit instead of detecting it.
    pub unit: Option<LengthUnit>,
    /// Use these feet instead of detecting them.
    pub feet: Option<FootMapping>,
}

/// One joint in the skeleton tree.
#[derive(Debug, Clone, Serialize)]
pub struct JointInfo {
    /// Index in the skeleton (file order).
    pub index: usize,
    /// Name as in the file.
    pub name: String,
    /// Parent joint's index; `None` for the root.
    pub parent: Option<usize>,
    /// Depth in the tree (the root is 0).
    pub depth: usize,
    /// Channel names in file order (`Xposition`, …).
    pub channels: Vec<String>,
    /// Rest offset from the parent, in file units.
    pub offset: [f64; 3],
    /// How many End Sites hang from the joint.
    pub end_sites: usize,
}

/// The joints of one foot, by name.
#[derive(Debug, Clone, Serialize)]
pub struct FootInfo {
    /// The ankle joint's name.
    pub ankle: String,
    /// The toe joint's name, or `End Site of <ankle>`.
    pub toe: String,
    /// True when the toe is an End Site (the skeleton has no toe joint).
    pub toe_is_end_site: bool,
}

/// Horizontal root speed statistics, metres per second.
#[derive(Debug, Clone, Serialize)]
pub struct SpeedSummary {
    /// Mean over frames.
    pub mean: f64,
    /// Median over frames.
    pub median: f64,
    /// 95th percentile over frames.
    pub p95: f64,
    /// Largest over frames.
    pub max: f64,
}

/// Everything `stepwise inspect` reports.
#[derive(Debug, Clone, Serialize)]
pub struct ClipSummary {
    /// Number of joints (End Sites not counted).
    pub joint_count: usize,
    /// Number of End Sites.
    pub end_site_count: usize,
    /// Channel values per frame.
    pub channel_count: usize,
    /// Number of frames.
    pub frames: usize,
    /// Seconds between frames.
    pub frame_time: f64,
    /// Frames per second (`1 / frame_time`).
    pub fps: f64,
    /// Time from the first to the last frame, in seconds.
    pub duration_s: f64,
    /// The file's length unit: given, detected, or metres when neither.
    pub unit: LengthUnit,
    /// How the unit was found: "detected from leg length …" or "given".
    pub unit_basis: String,
    /// Metres per file unit of [`ClipSummary::unit`].
    pub metres_per_unit: f64,
    /// Thigh + shank, in metres.
    pub leg_length_m: Option<f64>,
    /// The detected up axis (`+Y`, …); `None` without feet or when it
    /// could not be detected.
    pub up_axis: Option<String>,
    /// The hips joint's name; `None` without feet.
    pub hips: Option<String>,
    /// The left foot; `None` when the feet were not found.
    pub left_foot: Option<FootInfo>,
    /// The right foot; `None` when the feet were not found.
    pub right_foot: Option<FootInfo>,
    /// Why the feet could not be identified, when they could not.
    pub feet_error: Option<String>,
    /// Ground height along the up axis, in file units (see the module docs);
    /// `None` without an up axis.
    pub ground_height: Option<f64>,
    /// [`ClipSummary::ground_height`] in metres.
    pub ground_height_m: Option<f64>,
    /// Median height of the hips above the ground over the clip, metres
    /// (lower than standing in runs and crouches).
    pub hips_height_m: Option<f64>,
    /// Hip height of the character standing straight, metres: leg length
    /// (thigh + shank) plus the height of a planted ankle above the ground
    /// (10th percentile of the lower ankle's height, minus the ground height).
    /// Independent of the gait, so it checks the unit: an adult's is 0.8–1.05 m.
    pub standing_hips_height_m: Option<f64>,
    /// Horizontal speed of the hips over frames, metres per second; `None`
    /// without an up axis or with fewer than 2 frames.
    pub root_speed_m_s: Option<SpeedSummary>,
    /// Every joint in file order.
    pub joints: Vec<JointInfo>,
}

fn percentile_of_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let idx = ((sorted.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize;
    sorted[idx.min(sorted.len() - 1)]
}

/// The `p` quantile (0–1) of `values`, nearest rank (the value at rank
/// `round((n − 1) p)` in ascending order); 0 when there is none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    percentile_of_sorted(&sorted(values.to_vec()), p)
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Summarises a clip. Never fails: what cannot be found is reported as
/// missing, with the reason.
pub fn summarize(clip: &Clip, options: &SummaryOptions) -> ClipSummary {
    let s = clip.skeleton();
    let joints = s
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| JointInfo {
            index: i,
            name: j.name.clone(),
            parent: j.parent,
            depth: s.depth(i),
            channels: j.channels.iter().map(|c| c.name().to_owned()).collect(),
            offset: j.offset.to_array(),
            end_sites: s.end_sites_of(i).count(),
        })
        .collect();
    let feet: Result<FootJoints, FootError> = match &options.feet {
        Some(m) => FootJoints::from_mapping(s, m),
        None => FootJoints::detect(s),
    };
    let leg = feet.as_ref().ok().and_then(|f| leg_length(s, f));
    let (unit, unit_basis) = match (options.unit, leg) {
        (Some(u), _) => (u, "given".to_owned()),
        (None, Some(l)) => match LengthUnit::from_leg_length(l) {
            Some(u) => (u, format!("detected from leg length {l:.4} file units")),
            None => (
                LengthUnit::Metres,
                "assumed (leg length unusable)".to_owned(),
            ),
        },
        (None, None) => (
            LengthUnit::Metres,
            "assumed (feet not found, so the leg could not be measured)".to_owned(),
        ),
    };
    let mpu = unit.metres_per_unit();
    let mut summary = ClipSummary {
        joint_count: s.joint_count(),
        end_site_count: s.end_sites().len(),
        channel_count: s.channel_count(),
        frames: clip.frame_count(),
        frame_time: clip.frame_time(),
        fps: clip.fps(),
        duration_s: clip.duration(),
        unit,
        unit_basis,
        metres_per_unit: mpu,
        leg_length_m: leg.map(|l| l * mpu),
        up_axis: None,
        hips: None,
        left_foot: None,
        right_foot: None,
        feet_error: None,
        ground_height: None,
        ground_height_m: None,
        hips_height_m: None,
        standing_hips_height_m: None,
        root_speed_m_s: None,
        joints,
    };
    let feet = match feet {
        Ok(f) => f,
        Err(e) => {
            summary.feet_error = Some(e.to_string());
            return summary;
        }
    };
    let info = |foot: crate::feet::Foot| FootInfo {
        ankle: s.joints()[foot.ankle].name.clone(),
        toe: toe_name(s, foot.toe),
        toe_is_end_site: matches!(foot.toe, ToePoint::EndSite(_)),
    };
    summary.left_foot = Some(info(feet.left));
    summary.right_foot = Some(info(feet.right));
    let hips = hips_joint(s, &feet);
    summary.hips = Some(s.joints()[hips].name.clone());
    let Some(up) = detect_up_axis(clip, &feet) else {
        return summary;
    };
    summary.up_axis = Some(up.to_string());
    let height = |v: glam::DVec3| -> f64 {
        let h = v[up.axis.index()];
        if up.positive { h } else { -h }
    };
    let positions = ClipPositions::compute(clip);
    let frames = clip.frame_count();
    // Foot points: ankles, toe joints and every end site below an ankle.
    let mut joint_points = vec![feet.left.ankle, feet.right.ankle];
    let mut site_points = Vec::new();
    for foot in [feet.left, feet.right] {
        if let ToePoint::Joint(t) = foot.toe {
            joint_points.push(t);
        }
        for (e, site) in s.end_sites().iter().enumerate() {
            if s.is_ancestor(foot.ankle, site.parent) {
                site_points.push(e);
            }
        }
    }
    let lowest: Vec<f64> = (0..frames)
        .map(|f| {
            let j = joint_points.iter().map(|&j| height(positions.joint(f, j)));
            let e = site_points
                .iter()
                .map(|&e| height(positions.end_site(f, e)));
            j.chain(e).fold(f64::INFINITY, f64::min)
        })
        .collect();
    let ground = percentile_of_sorted(&sorted(lowest), 0.10);
    summary.ground_height = Some(ground);
    summary.ground_height_m = Some(ground * mpu);
    let hips_heights: Vec<f64> = (0..frames)
        .map(|f| (height(positions.joint(f, hips)) - ground) * mpu)
        .collect();
    summary.hips_height_m = Some(percentile_of_sorted(&sorted(hips_heights), 0.5));
    let lower_ankle = |f: usize| {
        height(positions.joint(f, feet.left.ankle))
            .min(height(positions.joint(f, feet.right.ankle)))
    };
    let ankle_heights: Vec<f64> = (0..frames).map(lower_ankle).collect();
    let planted_ankle = percentile_of_sorted(&sorted(ankle_heights), 0.10) - ground;
    summary.standing_hips_height_m = leg.map(|l| (l + planted_ankle) * mpu);
    if frames >= 2 {
        let k = ((0.05 / clip.frame_time()).round() as usize).max(1);
        let horizontal = |v: glam::DVec3| {
            let mut v = v;
            v[up.axis.index()] = 0.0;
            v
        };
        let speeds: Vec<f64> = (0..frames)
            .map(|f| {
                let a = f.saturating_sub(k);
                let b = (f + k).min(frames - 1);
                let d = horizontal(positions.joint(b, hips) - positions.joint(a, hips)).length();
                d * mpu / ((b - a) as f64 * clip.frame_time())
            })
            .collect();
        let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
        let sorted = sorted(speeds);
        summary.root_speed_m_s = Some(SpeedSummary {
            mean,
            median: percentile_of_sorted(&sorted, 0.5),
            p95: percentile_of_sorted(&sorted, 0.95),
            max: sorted.last().copied().unwrap_or(0.0),
        });
    }
    summary
}
