//! The composition report (`stepwise compose --report`).
//!
//! ```json
//! {"frame_time": s, "frames": n,
//!  "footprints": [{"index": i, "foot": "left", "behaviour": "walk",
//!                  "planted_frames": [first, last], "toe_off_frame": t,
//!                  "position": [x, y, z],
//!                  "heading_deg": h, "corrected_from": null,
//!                  "placement_error_m": e, "heading_error_deg": d, …}, …],
//!  "corrections": […], "steps": […], "timings_ms": {…}}
//! ```
//!
//! Indices are those of the corrected sequence (`original_index` gives the
//! input's; inserted footprints have none). `planted_frames` are the output
//! frames during which that foot stands on that footprint (first and last;
//! `null` if it never does), `position` the footprint after correction.
//! Errors are measured by forward kinematics of the output over the planted
//! frames in which the ankle is held (a plant's toe-off pivots about the
//! toe, `PlantOptions::toe_pivot_m`: its ankle leaves the footprint as the
//! heel rises): `placement_error_m` is the mean horizontal distance between
//! the ankle and the footprint, `heading_error_deg` the mean |heading − yaw
//! of ankle → toe|, `drift_mm_per_frame` the ankle's horizontal motion.

use footskate_ik::metrics::PlantMetrics;
use mocap_io::Side;
use patterns::Classification;
use patterns::correct::{Corrected, Correction};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use step_db::footprint::Footprint;

/// Mean and maximum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MeanMax {
    /// The mean.
    pub mean: f64,
    /// The maximum.
    pub max: f64,
}

/// One footprint of the corrected sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FootprintReport {
    /// Index in the corrected sequence.
    pub index: usize,
    /// Index in the input file (`null` for an inserted footprint).
    pub original_index: Option<usize>,
    /// The foot that stands on it.
    pub foot: Side,
    /// Its behaviour from recognition (a step label name).
    pub behaviour: String,
    /// Recognition's confidence in that behaviour, 0–1.
    pub confidence: f64,
    /// First and last output frame its foot stands on it (`None`: never).
    pub planted_frames: Option<[usize; 2]>,
    /// The first frame of its plant's toe-off pivot (the toe held, the
    /// ankle leaving as the heel rises), if it has one; the ankle is held
    /// before it.
    #[serde(default)]
    pub toe_off_frame: Option<usize>,
    /// The footprint after correction (metres, Y up).
    pub position: [f64; 3],
    /// Its heading after correction (degrees, 0 = +Z, 90 = +X).
    pub heading_deg: f64,
    /// Its input position when correction moved it.
    pub corrected_from: Option<[f64; 3]>,
    /// Mean horizontal ankle–footprint distance over the planted frames,
    /// before the toe-off pivot (m).
    pub placement_error_m: Option<f64>,
    /// Largest horizontal ankle–footprint distance over those frames (m).
    pub max_placement_error_m: Option<f64>,
    /// Mean |footprint heading − yaw of ankle → toe| over those frames (°).
    pub heading_error_deg: Option<f64>,
    /// The planted ankle's horizontal motion per frame (mm), mean and largest.
    pub drift_mm_per_frame: Option<MeanMax>,
    /// A walking step adapted to a height change (no stair data).
    pub adapted: bool,
    #[serde(skip)]
    acc: Acc,
}

#[derive(Debug, Clone, Default, PartialEq)]
struct Acc {
    frames: f64,
    distance: f64,
    distance_max: f64,
    heading: f64,
    drift_pairs: f64,
    drift: f64,
    drift_max: f64,
}

impl FootprintReport {
    pub(crate) fn new(
        index: usize,
        fp: &Footprint,
        class: &Classification,
        corrected: &Corrected,
        input: &[Footprint],
    ) -> FootprintReport {
        let original_index = corrected.origin.get(index).copied().flatten();
        let corrected_from = original_index
            .and_then(|j| input.get(j))
            .filter(|o| o.position != fp.position)
            .map(|o| o.position);
        FootprintReport {
            index,
            original_index,
            foot: fp.foot,
            behaviour: class.label.name().to_owned(),
            confidence: class.confidence,
            planted_frames: None,
            toe_off_frame: None,
            position: fp.position,
            heading_deg: fp.heading_deg,
            corrected_from,
            placement_error_m: None,
            max_placement_error_m: None,
            heading_error_deg: None,
            drift_mm_per_frame: None,
            adapted: false,
            acc: Acc::default(),
        }
    }

    /// First and last output frame its ankle is held on it: the planted
    /// frames up to the toe-off pivot (`None`: never stood on).
    pub fn ankle_frames(&self) -> Option<[usize; 2]> {
        self.planted_frames
            .map(|[a, b]| [a, self.toe_off_frame.map_or(b, |t| (t - 1).max(a))])
    }

    /// Adds a plant over `first..=last` whose ankle is held to `ankle_last`
    /// (`m` measures those frames).
    pub(crate) fn add_plant(
        &mut self,
        first: usize,
        last: usize,
        ankle_last: usize,
        m: &PlantMetrics,
    ) {
        let n = (ankle_last - first + 1) as f64;
        // (The pivot of the footprint's latest plant.)
        if self.planted_frames.is_none_or(|[_, b]| last >= b) {
            self.toe_off_frame = (ankle_last < last).then_some(ankle_last + 1);
        }
        self.planted_frames = Some(match self.planted_frames {
            Some([a, b]) => [a.min(first), b.max(last)],
            None => [first, last],
        });
        let a = &mut self.acc;
        a.frames += n;
        a.distance += m.target_distance_mm.mean * n;
        a.distance_max = a.distance_max.max(m.target_distance_mm.max);
        a.heading += m.heading_error_deg.mean * n;
        a.drift_pairs += n - 1.0;
        a.drift += m.drift_mm_per_frame.mean * (n - 1.0);
        a.drift_max = a.drift_max.max(m.drift_mm_per_frame.max);
    }

    pub(crate) fn finish(&mut self) {
        let a = &self.acc;
        if a.frames > 0.0 {
            self.placement_error_m = Some(a.distance / a.frames / 1000.0);
            self.max_placement_error_m = Some(a.distance_max / 1000.0);
            self.heading_error_deg = Some(a.heading / a.frames);
            self.drift_mm_per_frame = Some(MeanMax {
                mean: if a.drift_pairs > 0.0 {
                    a.drift / a.drift_pairs
                } else {
                    0.0
                },
                max: a.drift_max,
            });
        }
    }
}

/// One composed step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// The footprint it lands on (and the second one of a two-feet landing).
    pub footprint: usize,
    /// The second footprint of a two-feet landing.
    pub also: Option<usize>,
    /// The footprint the support foot stands on.
    pub support: usize,
    /// The footprint the action foot leaves.
    pub start: usize,
    /// Behaviour from recognition.
    pub behaviour: String,
    /// Behaviour whose examples were blended (differs for adapted stairs).
    pub blended_as: String,
    /// A walking step adapted to a height change (no stair data).
    pub adapted: bool,
    /// The blend solver's name.
    pub solver: String,
    /// The blend reproduced the target by interpolating its examples
    /// (`blend::Selection::enclosed`: inside the polygons, ankle and toe
    /// met with no negative weight); false: the closest blend the solver
    /// found (possibly with negative weights), the rest closed by cleanup.
    pub enclosed: bool,
    /// How many examples were blended.
    pub examples: usize,
    /// The captured steps blended, heaviest first: which clip and frames
    /// each comes from and its weight (weights sum to 1; some may be
    /// negative, as the default solver's exact-heading completion allows
    /// down to −0.25).
    #[serde(default)]
    pub sources: Vec<SourceStep>,
    /// Landing error of the blended step, before the landing warp
    /// (which carries `carried_m` of it) and the cleanup.
    pub blend_ankle_error_m: f64,
    /// Heading error of the blended step's landing foot, before cleanup (°).
    pub blend_heading_error_deg: f64,
    /// How far the body was moved to carry the landing miss
    /// (`BlendingOptions::landing_warp`), metres.
    #[serde(default)]
    pub carried_m: f64,
    /// The speed plan's root speed for the step (m/s; `None` without a plan).
    pub target_speed_m_s: Option<f64>,
    /// Duration factor applied (1 = as blended): the speed plan's times
    /// `reach_time_scale`.
    pub time_scale: f64,
    /// How much longer than the speed plan alone asks the step is played,
    /// to give its action foot the time to travel farther than its blend
    /// carries it (`SpeedOptions::reach_time_scale`; 1 = no longer).
    #[serde(default = "one")]
    pub reach_time_scale: f64,
    /// First output frame of the step and the number of output frames it
    /// plays (from the previous touch-down to the frame before its own).
    pub first_frame: usize,
    /// The number of output frames it plays.
    pub frames: usize,
}

fn one() -> f64 {
    1.0
}

/// One captured step of a blend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceStep {
    /// The step's id in the database.
    pub step: usize,
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// Frames of the source clip (inclusive).
    pub frames: [usize; 2],
    /// The step is the mirrored twin of the captured one.
    pub mirrored: bool,
    /// Its blend weight.
    pub weight: f64,
}

/// Everything `stepwise compose --report` writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Seconds per output frame.
    pub frame_time: f64,
    /// Output frames.
    pub frames: usize,
    /// The database's skeleton set.
    pub database: String,
    /// The blend solver's name (a swapped-in solver's own).
    pub solver: String,
    /// Whether the footskate cleanup ran.
    pub cleanup: bool,
    /// Where the standing pose at the start and end comes from.
    pub standing_pose: String,
    /// `standing` when the first footprints are side by side, else `in motion`.
    pub start: String,
    /// The same for the last footprints.
    pub end: String,
    /// Every footprint of the corrected sequence, in order.
    pub footprints: Vec<FootprintReport>,
    /// What correction changed.
    pub corrections: Vec<Correction>,
    /// Every composed step, in order.
    pub steps: Vec<StepReport>,
    /// What a stage skipped or could not meet, one sentence each: a speed
    /// plan not made, a swing clearance skipped, a footprint whose foot
    /// could not be placed on it (`CleanupOptions::placement_tolerance_m`).
    /// `stepwise compose` and `demo` print them.
    pub notes: Vec<String>,
    /// Wall time of each stage and in total (ms).
    pub timings_ms: BTreeMap<String, f64>,
}

/// Whether footprint `index` may have no planted frame: an inserted one
/// (no input index) that is the first of its foot on a path that does not
/// begin standing, the lead-in's start, where that foot lifted off before
/// the output begins, or the last of its foot on a path that does not end
/// standing, the lead-out's end, which that foot reaches after the output
/// ends. Every footprint of the input is stood on.
pub fn may_be_unplanted(
    footprints: &[FootprintReport],
    index: usize,
    starts_standing: bool,
    ends_standing: bool,
) -> bool {
    footprints.get(index).is_some_and(|f| {
        let same_foot = |g: &FootprintReport| g.foot == f.foot;
        f.original_index.is_none()
            && ((!starts_standing && !footprints[..index].iter().any(same_foot))
                || (!ends_standing && !footprints[index + 1..].iter().any(same_foot)))
    })
}

impl Report {
    /// [`may_be_unplanted`] of this report's footprint `index`.
    pub fn may_be_unplanted(&self, index: usize) -> bool {
        may_be_unplanted(
            &self.footprints,
            index,
            self.start == "standing",
            self.end == "standing",
        )
    }

    /// A short per-step table: behaviour, corrections, placement error.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:>4} {:<5} {:<15} {:>13} {:>9} {:>8} {:>6}  note",
            "#", "foot", "behaviour", "planted", "error mm", "head °", "drift"
        );
        for f in &self.footprints {
            let planted = f
                .planted_frames
                .map_or("-".to_owned(), |[a, b]| format!("{a}–{b}"));
            let num =
                |v: Option<f64>, k: f64| v.map_or("-".to_owned(), |v| format!("{:.1}", v * k));
            let mut note = Vec::new();
            if f.original_index.is_none() {
                note.push("inserted".to_owned());
            } else if let Some(c) = f.corrected_from {
                let d = [0, 1, 2].map(|i| f.position[i] - c[i]);
                note.push(format!(
                    "moved {:.2} m",
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                ));
            }
            if f.adapted {
                note.push("adapted (height change)".into());
            }
            let _ = writeln!(
                s,
                "{:>4} {:<5} {:<15} {:>13} {:>9} {:>8} {:>6}  {}",
                f.index,
                match f.foot {
                    Side::Left => "L",
                    Side::Right => "R",
                },
                f.behaviour,
                planted,
                num(f.placement_error_m, 1000.0),
                num(f.heading_error_deg, 1.0),
                num(f.drift_mm_per_frame.map(|d| d.mean), 1.0),
                note.join(", ")
            );
        }
        s
    }
}
