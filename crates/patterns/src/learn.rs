//! Footprint patterns learned from a step database (Sections 4.1 and 6.1).
//!
//! - **Global patterns** (Figure 4): per behaviour family (walk, run,
//!   travelling jump), the distribution of the plane distance between the two
//!   stances of the action foot (`StepRecord::stride`) over the database's
//!   complete steps. Each family's *upper* limit is its maximum, as in the
//!   paper, and its *lower* limit the 5th percentile:
//!   `A_walk ∩ A_run = [run.p05, walk.max]`,
//!   `A_run ∩ A_jump = [jump.p05, run.max]` (kept when non-empty). The
//!   longest example of all is the limit of what the database can reach
//!   (correction, Section 6.1). Beside the strides, the walking and running
//!   families' *reach*: how far from its support footprint a step lands. A
//!   footprint can be a walking stride away from its foot's last one and
//!   still land farther from the other foot than legs in double support
//!   span (a support footprint far out to the side, or behind); the paper's
//!   stride rule alone calls that a walk, which no walking example can
//!   blend. Likewise a running step lands only so far from its support.
//! - **Speed patterns**: the same steps' speed (stride over the time between
//!   the two touch-downs of the action foot) and the speed that best splits
//!   walking from running examples (candidate splits between distinct
//!   speeds only: mirrored twins repeat every value). A step that starts at
//!   its foot's first plant in the clip has no speed: that plant is where
//!   the capture begins, not a touch-down (the same rule as for
//!   footprints). Also the longest time between the two touch-downs of a
//!   hop (`hop_max_s`). Footprints carry an optional
//!   `time`; when they have one, recognition uses the speed where walking
//!   and running strides overlap instead of the look-ahead, which cannot
//!   tell a decelerating run from a long walk. As the
//!   paper says, a stride beyond the walking maximum is at least running and
//!   one beyond the running maximum is a jump. The jump family here is the
//!   jumps that *travel* by distance (one-foot take-offs: leaps and running
//!   jumps); two-feet jumps are told apart by their local pattern whatever
//!   their length (a standing long jump is no longer than a walking stride).
//! - **Local patterns** (Figures 5–6): per two-feet take-off or landing in
//!   the database, `Π = {θ, d}`: the angle of the line from the support foot
//!   to the other foot against the support foot's lateral axis (0° = side by
//!   side, + = the other foot ahead) and the distance between them. The
//!   thresholds are the largest `|θ|` and `d` of the examples, not the
//!   mean angle the paper suggests (kept beside them). The examples of walking and running steps give the same
//!   measure for ordinary gait, and the learner checks the two do not
//!   overlap.
//! - **Height**: stair steps' height changes when the database has stair
//!   steps; otherwise the segmentation's stair threshold and a documented
//!   fallback upper limit (see [`DEFAULT_STAIR_LIMIT_M`]).
//!
//! Why these limits: `docs/decisions/patterns-stride-limits.md`.

use glam::DVec3;
use mocap_io::Side;
use mocap_io::fk::Pose;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use step_db::db::StepDatabase;
use step_db::steps::{Family as LabelFamily, Feet, StepLabel, StepRecord};

/// Version of the stored patterns; bump when the fields or what is learned
/// change (4: the two-feet pattern skips jumps the manifest calls
/// something else), so cached databases are learned again.
pub const PATTERNS_VERSION: u32 = 4;

/// Upper limit of a step's height change when the database has no stair
/// steps: 0.30 m, above the 0.18–0.20 m maximum riser of building codes and
/// the 0.25 m of a steep garden step, so that stairs people actually climb
/// are reachable by adapted walking steps.
pub const DEFAULT_STAIR_LIMIT_M: f64 = 0.30;

/// Limits are inclusive up to this much (metres): a stride that the
/// correction brought to a limit, or a database example equal to one but
/// measured in another frame, is within it whatever the rounding.
pub const LIMIT_TOLERANCE_M: f64 = 1e-9;

/// Coarse behaviour families of the global patterns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Walking steps ([`step_db::steps::Family::Walking`]).
    Walk,
    /// Running steps ([`step_db::steps::Family::Running`]).
    Run,
    /// Jumps, leaps and hops ([`step_db::steps::Family::Jumping`]).
    Jump,
}

impl Family {
    /// The family of a database label (its [`step_db::steps::Family`];
    /// `None` for stand and stairs, which have no stride pattern).
    pub fn of(label: StepLabel) -> Option<Family> {
        match label.family() {
            LabelFamily::Walking => Some(Family::Walk),
            LabelFamily::Running => Some(Family::Run),
            LabelFamily::Jumping => Some(Family::Jump),
            LabelFamily::Stairs | LabelFamily::Standing => None,
        }
    }

    /// Name as in files.
    pub fn name(self) -> &'static str {
        match self {
            Family::Walk => "walk",
            Family::Run => "run",
            Family::Jump => "jump",
        }
    }
}

/// The distribution of one family's examples: strides or reaches in metres,
/// or speeds in m/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DistanceRange {
    /// Number of examples (≥ 1).
    pub count: usize,
    /// The smallest example.
    pub min: f64,
    /// The largest example.
    pub max: f64,
    /// 5th percentile (the sorted sample at index `round(0.05 (count − 1))`),
    /// a limit recognition uses (see the module docs).
    pub p05: f64,
    /// 95th percentile (the sorted sample at index `round(0.95 (count − 1))`).
    pub p95: f64,
    /// Mean of the examples.
    pub mean: f64,
    /// Every example, sorted (for plots and percentiles).
    pub samples: Vec<f64>,
}

impl DistanceRange {
    fn from(mut samples: Vec<f64>) -> Option<DistanceRange> {
        samples.retain(|v| v.is_finite());
        if samples.is_empty() {
            return None;
        }
        samples.sort_by(f64::total_cmp);
        let count = samples.len();
        let q = |p: f64| samples[((count - 1) as f64 * p).round() as usize];
        Some(DistanceRange {
            count,
            min: samples[0],
            max: samples[count - 1],
            p05: q(0.05),
            p95: q(0.95),
            mean: samples.iter().sum::<f64>() / count as f64,
            samples,
        })
    }
}

/// Figure 4: per-family stride ranges and their overlaps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalPatterns {
    /// Strides of the walking family's complete steps, metres.
    pub walk: Option<DistanceRange>,
    /// Strides of the running family's complete steps, metres.
    pub run: Option<DistanceRange>,
    /// Strides of the travelling jumps (one-foot take-offs longer than a
    /// walking stride's 95th percentile, hops excluded), metres.
    pub jump: Option<DistanceRange>,
    /// `A_walk ∩ A_run`, when the ranges overlap.
    pub walk_run_overlap: Option<(f64, f64)>,
    /// `A_run ∩ A_jump`, when the ranges overlap.
    pub run_jump_overlap: Option<(f64, f64)>,
    /// The walking family's *reach*: the plane distance from the support
    /// footprint to where the action foot lands (`StepRecord::p_end`, in
    /// the support frame) over its steps. Both feet stand during a walking
    /// step's double support, so no walk lands farther from its support
    /// than the legs span, whatever its stride.
    pub walk_reach: Option<DistanceRange>,
    /// The same for the running family: a running step's flight carries the
    /// body only so far past its support footprint.
    pub run_reach: Option<DistanceRange>,
}

/// Where a stride falls among the global patterns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Area {
    WalkOnly,
    WalkRun,
    RunOnly,
    RunJump,
    JumpOnly,
    /// Beyond every family's maximum.
    Beyond,
}

impl GlobalPatterns {
    /// Upper limit of walking: the longest walking stride (0 without
    /// walking examples).
    pub fn walk_max(&self) -> f64 {
        self.walk.as_ref().map_or(0.0, |r| r.max)
    }

    /// Upper limit of running: the longest running stride, as the paper
    /// says (the lower limit of jumping); the walking limit without running
    /// examples.
    pub(crate) fn run_max(&self) -> f64 {
        self.run
            .as_ref()
            .map_or(self.walk_max(), |r| r.max.max(self.walk_max()))
    }

    /// The longest stride the database can make: the largest example of
    /// the highest family present. Beyond it a footprint is unreachable.
    pub fn jump_max(&self) -> f64 {
        [&self.walk, &self.run, &self.jump]
            .into_iter()
            .flatten()
            .map(|r| r.max)
            .fold(0.0, f64::max)
    }

    /// The farthest a walking step of the database lands from its support
    /// footprint (`None` without walking examples).
    pub fn walk_reach_max(&self) -> Option<f64> {
        self.walk_reach.as_ref().map(|r| r.max)
    }

    /// The farthest a running step of the database lands from its support
    /// footprint (`None` without running examples).
    pub fn run_reach_max(&self) -> Option<f64> {
        self.run_reach.as_ref().map(|r| r.max)
    }

    /// True when the database has travelling jumps.
    pub fn has_jumps(&self) -> bool {
        self.jump.is_some()
    }

    /// The area of a stride (limits inclusive up to [`LIMIT_TOLERANCE_M`]).
    pub(crate) fn area(&self, d: f64) -> Area {
        let tol = LIMIT_TOLERANCE_M;
        let within = |limit: f64| d <= limit + tol;
        let in_overlap =
            |o: Option<(f64, f64)>| o.is_some_and(|(a, b)| d >= a - tol && d <= b + tol);
        if within(self.walk_max()) {
            if in_overlap(self.walk_run_overlap) {
                Area::WalkRun
            } else {
                Area::WalkOnly
            }
        } else if within(self.run_max()) {
            if in_overlap(self.run_jump_overlap) {
                Area::RunJump
            } else {
                Area::RunOnly
            }
        } else if !self.has_jumps() {
            // Without jump examples, strides past the running percentile up to
            // the longest example are still runs.
            if within(self.jump_max()) {
                Area::RunOnly
            } else {
                Area::Beyond
            }
        } else if within(self.jump_max()) {
            Area::JumpOnly
        } else {
            Area::Beyond
        }
    }
}

/// One two-feet configuration of the database: `Π` at take-off or landing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FeetPair {
    /// Step id in the database.
    pub step: usize,
    /// The step's label.
    pub label: StepLabel,
    /// True when the step is a mirrored twin.
    pub mirrored: bool,
    /// True for take-off, false for landing.
    pub takeoff: bool,
    /// Angle of support → other foot against the support's lateral axis, degrees.
    pub theta_deg: f64,
    /// Distance between the feet, metres.
    pub distance: f64,
}

/// One jump example: `Π = {θ_i, θ_j, d_i}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpExample {
    /// Step id in the database.
    pub step: usize,
    /// The step's label.
    pub label: StepLabel,
    /// True when the step is a mirrored twin.
    pub mirrored: bool,
    /// The feet that take off.
    pub takeoff: Feet,
    /// The feet that land.
    pub landing: Feet,
    /// θ at lift-off (support → other foot), degrees; `None` for one foot.
    pub theta_lift_deg: Option<f64>,
    /// θ at landing, degrees; `None` for one foot.
    pub theta_land_deg: Option<f64>,
    /// Distance travelled by the action foot, metres (`None` for open steps).
    pub distance: Option<f64>,
}

/// Figures 5–6: the two-feet pattern and its thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalPatterns {
    /// Every jump-family step learned from, in database order.
    pub examples: Vec<JumpExample>,
    /// Every two-feet take-off and landing of the jumps (those the manifest
    /// agrees are jumps, `StepRecord::manifest_agrees`).
    pub pairs: Vec<FeetPair>,
    /// `θ_thres`: the largest `|θ|` of a two-feet pair, degrees.
    pub theta_thres_deg: f64,
    /// Mean `|θ|` of the two-feet pairs (the paper's averaged angle).
    pub theta_mean_deg: f64,
    /// `d_max`: the largest distance between the feet of a two-feet pair, metres.
    pub d_max: f64,
    /// The smallest `|θ|` between support and previous action footprint in
    /// ordinary walking and running steps (the pattern must stay below it).
    pub gait_theta_min_deg: f64,
}

/// Walking and running speeds of the examples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedPatterns {
    /// Speeds of the walking family's timed steps, m/s.
    pub walk: Option<DistanceRange>,
    /// Speeds of the running family's timed steps, m/s.
    pub run: Option<DistanceRange>,
    /// The speed (m/s) that misclassifies the fewest walking and running
    /// examples; `None` without both families.
    pub walk_run_split: Option<f64>,
    /// The longest time between the two touch-downs of a hop example
    /// (seconds); `None` without timed hops. The same foot twice in a row
    /// with a longer gap is not a hop but a step whose other-foot footprint
    /// is missing.
    #[serde(default)]
    pub hop_max_s: Option<f64>,
}

fn best_split(walk: &[f64], run: &[f64]) -> Option<f64> {
    if walk.is_empty() || run.is_empty() {
        return None;
    }
    let mut cands: Vec<f64> = walk.iter().chain(run).copied().collect();
    cands.sort_by(f64::total_cmp);
    // Mirrored twins repeat every speed (up to rounding): a split between
    // two such values would fall on an example and make its side depend on
    // the last bits of a footprint's coordinates.
    cands.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    let mut best = (usize::MAX, 0.0);
    for w in cands.windows(2) {
        let t = (w[0] + w[1]) / 2.0;
        let errors =
            walk.iter().filter(|&&v| v > t).count() + run.iter().filter(|&&v| v <= t).count();
        if errors < best.0 {
            best = (errors, t);
        }
    }
    Some(best.1)
}

/// Height limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeightPatterns {
    /// A height change at least this large is a stair step.
    pub stair_threshold: f64,
    /// The largest height change one step can make (up).
    pub up_limit: f64,
    /// The largest height change one step can make (down, positive).
    pub down_limit: f64,
    /// True when the limits come from stair steps of the database.
    pub from_data: bool,
}

/// Everything recognition and correction need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Patterns {
    /// [`PATTERNS_VERSION`] of the code that learned them.
    pub version: u32,
    /// The database set the patterns were learned from.
    pub set: String,
    /// Stride ranges and reaches per family (Figure 4).
    pub global: GlobalPatterns,
    /// Walking and running speeds, hop timing.
    pub speed: SpeedPatterns,
    /// The two-feet pattern of jumps (Figures 5–6).
    pub local: LocalPatterns,
    /// Height limits of one step.
    pub height: HeightPatterns,
    /// Direction of travel from the foot heading that makes a side step,
    /// degrees (from the database's segmentation settings).
    pub side_step_deg: (f64, f64),
    /// Heading change that makes a turn, degrees.
    pub turn_deg: f64,
    /// Touch-downs closer in time than this are simultaneous (a two-feet
    /// landing), seconds: the database segmentation's own rule.
    pub simultaneous_s: f64,
}

/// Why patterns cannot be learned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    /// The steps learned from include no complete walking step.
    #[error("the database has no complete walking step: the global patterns need at least one")]
    NoWalking,
}

/// `A_walk ∩ A_run = [run.p05, walk.max]`.
fn overlap(walk: &Option<DistanceRange>, run: &Option<DistanceRange>) -> Option<(f64, f64)> {
    let (w, r) = (walk.as_ref()?, run.as_ref()?);
    let lo = r.p05.max(w.min);
    (lo <= w.max).then_some((lo, w.max))
}

/// `[jump.p05, run.max]` — travelling jumps shorter than the longest run.
fn run_jump_overlap(
    run: &Option<DistanceRange>,
    jump: &Option<DistanceRange>,
) -> Option<(f64, f64)> {
    let (r, j) = (run.as_ref()?, jump.as_ref()?);
    let lo = j.p05.max(r.p05);
    (lo <= r.max).then_some((lo, r.max))
}

/// θ and distance of `other` seen from a support plant at the origin of the
/// support frame (+Z forward, +X lateral).
pub(crate) fn pair_measure(other: DVec3) -> (f64, f64) {
    let d = other.x.hypot(other.z);
    let theta = other.z.atan2(other.x.abs()).to_degrees();
    (theta, d)
}

/// The support foot's landing position in the support frame: its ankle at
/// the step's last frame (both feet are down then), from the step's motion.
fn support_landing(db: &StepDatabase, step: &StepRecord, pose: &mut Pose) -> Option<DVec3> {
    let m = &step.motion;
    let last = m.frames.checked_sub(1)?;
    let s = &db.skeleton;
    let n = s.joint_count();
    let mut translations: Vec<DVec3> = s.joints().iter().map(|j| j.offset).collect();
    let mut rotations = vec![glam::DQuat::IDENTITY; n];
    translations[0] = *m.root_translation.get(last)?;
    rotations[0] = *m.root_rotation.get(last)?;
    let per = n - 1;
    rotations[1..].copy_from_slice(m.rotations.get(last * per..(last + 1) * per)?);
    let tj = db.translated_joints.len();
    for (k, &j) in db.translated_joints.iter().enumerate() {
        translations[j] = *m.translations.get(last * tj + k)?;
    }
    mocap_io::fk::compute_local(s, &translations, &rotations, pose);
    let ankle = db.feet.side(step.support).ankle;
    let mut p = *pose.positions.get(ankle)?;
    p.y = 0.0;
    Some(p)
}

/// The first contact frame of each foot in each clip (and mirrored copy),
/// over every plant the steps of the database name.
fn first_plants(db: &StepDatabase) -> HashMap<(&str, bool, Side), i64> {
    let mut first: HashMap<(&str, bool, Side), i64> = HashMap::new();
    for s in &db.steps {
        let base = s.frames.start as i64;
        let mut see = |side: Side, frame: i64| {
            let e = first
                .entry((s.clip.as_str(), s.mirrored, side))
                .or_insert(frame);
            *e = (*e).min(frame);
        };
        see(s.action, base + s.p_end.start);
        if let Some(p) = &s.p_start {
            see(s.action, base + p.start);
        }
        see(s.support, s.p_sup.frames.start as i64);
    }
    first
}

impl Patterns {
    /// Learns the patterns from a database (deterministic).
    pub fn learn(db: &StepDatabase) -> Result<Patterns, LearnError> {
        Patterns::learn_from(db, |_| true)
    }

    /// Learns from the steps `keep` accepts (for leave-one-clip-out tests).
    pub fn learn_from(
        db: &StepDatabase,
        keep: impl Fn(&StepRecord) -> bool,
    ) -> Result<Patterns, LearnError> {
        let steps: Vec<&StepRecord> = db.steps.iter().filter(|s| keep(s)).collect();
        let strides = |f: Family, one_foot_takeoff_only: bool| -> Vec<f64> {
            steps
                .iter()
                .filter(|s| Family::of(s.label) == Some(f))
                .filter(|s| !one_foot_takeoff_only || matches!(s.takeoff, Feet::One(_)))
                .filter(|s| f != Family::Jump || s.label != StepLabel::Hop)
                .filter_map(|s| s.stride)
                .collect()
        };
        let walk = DistanceRange::from(strides(Family::Walk, false));
        let Some(walk_p95) = walk.as_ref().map(|w| w.p95) else {
            return Err(LearnError::NoWalking);
        };
        let run = DistanceRange::from(strides(Family::Run, false));
        // Travelling jumps only: one-foot take-offs longer than a walking
        // stride (a one-foot jump in place is told apart by its feet, not its
        // length).
        let jump = DistanceRange::from(
            strides(Family::Jump, true)
                .into_iter()
                .filter(|&d| d > walk_p95)
                .collect(),
        );
        let reach = |f: Family| {
            DistanceRange::from(
                steps
                    .iter()
                    .filter(|s| Family::of(s.label) == Some(f))
                    .map(|s| s.p_end.position.x.hypot(s.p_end.position.z))
                    .collect(),
            )
        };
        let global = GlobalPatterns {
            walk_reach: reach(Family::Walk),
            run_reach: reach(Family::Run),
            walk_run_overlap: overlap(&walk, &run),
            run_jump_overlap: run_jump_overlap(&run, &jump),
            walk,
            run,
            jump,
        };
        // A foot's first plant in its clip is where the capture begins, not
        // a touch-down: a step that starts there has no cycle time (the
        // classifier's rule for footprints, `classify::step_speed`).
        let first_plant = first_plants(db);
        let timed = |s: &StepRecord| -> Option<f64> {
            let start = s.p_start.as_ref()?;
            let abs = s.frames.start as i64 + start.start;
            let first = first_plant.get(&(s.clip.as_str(), s.mirrored, s.action))?;
            (abs > *first).then_some(())?;
            let t = (s.p_end.start - start.start) as f64 * s.motion.frame_time;
            (t > 0.0).then_some(t)
        };
        let speeds = |f: Family| -> Vec<f64> {
            steps
                .iter()
                .filter(|s| Family::of(s.label) == Some(f))
                .filter_map(|s| Some(s.stride? / timed(s)?))
                .collect()
        };
        let (ws, rs) = (speeds(Family::Walk), speeds(Family::Run));
        let hop_max_s = steps
            .iter()
            .filter(|s| s.label == StepLabel::Hop)
            .filter_map(|s| timed(s))
            .reduce(f64::max);
        let speed = SpeedPatterns {
            walk_run_split: best_split(&ws, &rs),
            walk: DistanceRange::from(ws),
            run: DistanceRange::from(rs),
            hop_max_s,
        };
        // Local patterns.
        let mut pose = Pose::for_skeleton(&db.skeleton);
        let mut pairs = Vec::new();
        let mut examples = Vec::new();
        // (Not a jump the manifest calls something else: the last flight of
        // a running stop, landing with the feet staggered, is a one-foot
        // jump to the data, and its |θ| of 79° would make every walking
        // pair a two-feet jump. docs/decisions/patterns-two-feet-pairs.md.)
        for s in steps
            .iter()
            .filter(|s| s.label.is_jump() && s.manifest_agrees())
        {
            let lift = match (s.takeoff, &s.p_start) {
                (Feet::Both, Some(p)) => {
                    Some(pair_measure(DVec3::new(p.position.x, 0.0, p.position.z)))
                }
                _ => None,
            };
            let land = match s.landing {
                Feet::Both => support_landing(db, s, &mut pose).map(|sup| {
                    // From the support's landing to the action's landing, in
                    // the support frame turned to the landing support heading
                    // (close to the take-off heading for the shared jumps).
                    let d = s.p_end.position - sup;
                    pair_measure(DVec3::new(d.x, 0.0, d.z))
                }),
                Feet::One(_) => None,
            };
            for (takeoff, m) in [(true, lift), (false, land)] {
                if let Some((theta_deg, distance)) = m {
                    pairs.push(FeetPair {
                        step: s.id,
                        label: s.label,
                        mirrored: s.mirrored,
                        takeoff,
                        theta_deg,
                        distance,
                    });
                }
            }
            examples.push(JumpExample {
                step: s.id,
                label: s.label,
                mirrored: s.mirrored,
                takeoff: s.takeoff,
                landing: s.landing,
                theta_lift_deg: lift.map(|m| m.0),
                theta_land_deg: land.map(|m| m.0),
                distance: s.stride,
            });
        }
        let theta_thres_deg = pairs.iter().map(|p| p.theta_deg.abs()).fold(0.0, f64::max);
        let theta_mean_deg = if pairs.is_empty() {
            0.0
        } else {
            pairs.iter().map(|p| p.theta_deg.abs()).sum::<f64>() / pairs.len() as f64
        };
        let d_max = pairs.iter().map(|p| p.distance).fold(0.0, f64::max);
        let gait_theta_min_deg = steps
            .iter()
            .filter(|s| matches!(Family::of(s.label), Some(Family::Walk | Family::Run)))
            .filter(|s| s.label != StepLabel::SideStep)
            .filter_map(|s| s.p_start.as_ref())
            .map(|p| {
                pair_measure(DVec3::new(p.position.x, 0.0, p.position.z))
                    .0
                    .abs()
            })
            .fold(90.0, f64::min);
        let local = LocalPatterns {
            examples,
            pairs,
            theta_thres_deg,
            theta_mean_deg,
            d_max,
            gait_theta_min_deg,
        };
        // Height.
        let seg = &db.build.segmentation;
        let up: Vec<f64> = steps
            .iter()
            .filter(|s| s.label == StepLabel::StairUp)
            .map(|s| s.height_change)
            .collect();
        let down: Vec<f64> = steps
            .iter()
            .filter(|s| s.label == StepLabel::StairDown)
            .map(|s| -s.height_change)
            .collect();
        let from_data = !up.is_empty() || !down.is_empty();
        let height = HeightPatterns {
            stair_threshold: seg.stair_height,
            up_limit: up
                .iter()
                .copied()
                .fold(f64::NAN, f64::max)
                .max(if up.is_empty() {
                    DEFAULT_STAIR_LIMIT_M
                } else {
                    seg.stair_height
                }),
            down_limit: down
                .iter()
                .copied()
                .fold(f64::NAN, f64::max)
                .max(if down.is_empty() {
                    DEFAULT_STAIR_LIMIT_M
                } else {
                    seg.stair_height
                }),
            from_data,
        };
        Ok(Patterns {
            version: PATTERNS_VERSION,
            set: db.set.clone(),
            global,
            speed,
            local,
            height,
            side_step_deg: (60.0, 120.0),
            turn_deg: seg.turn_deg,
            simultaneous_s: seg.simultaneous_s,
        })
    }

    /// A readable summary of the limits.
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(o, "footprint patterns of `{}`", self.set);
        for (name, r) in [
            ("walk", &self.global.walk),
            ("run", &self.global.run),
            ("jump (one-foot take-off)", &self.global.jump),
        ] {
            match r {
                Some(r) => {
                    let _ = writeln!(
                        o,
                        "  {name:<26} stride {:.2}–{:.2} m (5–95%: {:.2}–{:.2}, mean {:.2}, {} examples)",
                        r.min, r.max, r.p05, r.p95, r.mean, r.count
                    );
                }
                None => {
                    let _ = writeln!(o, "  {name:<26} no examples");
                }
            }
        }
        let show = |x: Option<(f64, f64)>| {
            x.map_or("none".to_owned(), |(a, b)| format!("{a:.2}–{b:.2} m"))
        };
        let _ = writeln!(
            o,
            "  A_walk ∩ A_run            {}",
            show(self.global.walk_run_overlap)
        );
        let _ = writeln!(
            o,
            "  A_run ∩ A_jump            {}",
            show(self.global.run_jump_overlap)
        );
        for (name, r) in [
            ("walk reach", &self.global.walk_reach),
            ("run reach", &self.global.run_reach),
        ] {
            if let Some(r) = r {
                let _ = writeln!(
                    o,
                    "  {name:<25} support → landing at most {:.2} m (5–95%: {:.2}–{:.2}, {} examples)",
                    r.max, r.p05, r.p95, r.count
                );
            }
        }
        if let Some(t) = self.speed.walk_run_split {
            let _ = writeln!(
                o,
                "  walk/run speed split       {t:.2} m/s (used when footprints have times)"
            );
        }
        if let Some(t) = self.speed.hop_max_s {
            let _ = writeln!(
                o,
                "  hop                       at most {t:.2} s between touch-downs"
            );
        }
        let _ = writeln!(
            o,
            "  two-feet pattern          |θ| ≤ {:.1}° (mean {:.1}°), d ≤ {:.2} m, from {} take-offs/landings; gait |θ| ≥ {:.1}°",
            self.local.theta_thres_deg,
            self.local.theta_mean_deg,
            self.local.d_max,
            self.local.pairs.len(),
            self.local.gait_theta_min_deg
        );
        let _ = writeln!(
            o,
            "  height                    stair from {:.2} m, limits +{:.2} / −{:.2} m ({})",
            self.height.stair_threshold,
            self.height.up_limit,
            self.height.down_limit,
            if self.height.from_data {
                "from stair steps"
            } else {
                "no stair steps: documented fallback"
            }
        );
        o
    }
}
