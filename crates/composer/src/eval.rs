//! Leave-one-clip-out evaluation of the whole composition on real data.
//!
//! For a clip of a set: the database is rebuilt without it (its steps and
//! their mirrored twins removed, the yardstick of rough joins taken again
//! over the other clips, patterns and transition graphs learned again
//! from the rest; [`held_out_database`]), its footprints are taken from
//! its own plants (as `stepwise footprints` writes them), composed, and
//! the output is compared with the footprints and with the real clip over
//! the frames its footprints describe ([`described_span`]: first
//! footprint's touch-down to last footprint's lift-off):
//!
//! - placement: horizontal distance between the planted ankle and its
//!   footprint over the planted frames (mean per footprint, then mean and
//!   max over footprints), heading error likewise, planted-ankle drift
//!   (mm per frame), and the footprints never stood on;
//! - smoothness over the whole output ([`Smoothness`]): the largest and the
//!   99th percentile of each frame's largest joint acceleration
//!   `|p(f+1) − 2p(f) + p(f−1)|` (m/s²), of the output, of the same
//!   composition without the footskate cleanup, and of the real clip;
//! - skating: the project's ratio (`footskate_ik::metrics::foot_skating`)
//!   and the standard floor-referenced one (`floor_skating`), ours over
//!   the whole output, the real clip's over its described frames; and where
//!   the feet skate relative to their plants ([`skating_places`]: landing,
//!   lift-off, planted, swing);
//! - at step joins: the largest joint acceleration within two frames of a
//!   join ([`largest_acceleration_near`]), against the 99th percentile of
//!   each frame's largest joint acceleration over every frame of the set's
//!   real clips ([`real_frame_accel_p99`]; [`real_accel_p99`] is that of
//!   every frame *and joint*);
//! - planted feet's height above their footprints and swinging feet below
//!   the ground ([`plant_height`], [`swing_penetration`]).

use crate::compose::{ComposeJob, ComposeOptions, Composer, Composition, Report, Stages};
use crate::database::Database;
use footskate_ik::metrics::{
    FootTrack, FootTracks, Skating, SkatingSettings, floor_skating, foot_skating, percentile,
    skating_pairs,
};
use mocap_io::data::MocapRoots;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, Side};
use step_db::db::StepDatabase;
use step_db::footprint::Footprint;
use step_db::steps::{Plant, detect_plants};

/// The database without the steps of `clip` (ids and twin links renumbered).
pub(crate) fn without_clip(db: &StepDatabase, clip: &str) -> StepDatabase {
    let mut new_id = vec![usize::MAX; db.steps.len()];
    let mut steps = Vec::with_capacity(db.steps.len());
    for s in db.steps.iter().filter(|s| s.clip != clip) {
        new_id[s.id] = steps.len();
        steps.push(s.clone());
    }
    for s in &mut steps {
        s.id = new_id[s.id];
        s.twin = new_id.get(s.twin).copied().unwrap_or(s.id);
        if s.twin == usize::MAX {
            s.twin = s.id;
        }
    }
    StepDatabase {
        steps,
        ..db.clone()
    }
}

/// The database without the steps of `clip` (`without_clip`), with its
/// `frame_accel_p99` taken over the other clips of `db` (read from the
/// capture folders `mocap_dir` at the database's rate), so that nothing of
/// the held-out clip is left in it.
pub fn held_out_database(
    mocap_dir: impl Into<MocapRoots>,
    db: &StepDatabase,
    clip: &str,
) -> Result<StepDatabase, String> {
    let mocap_dir = mocap_dir.into();
    let mut rest = without_clip(db, clip);
    let mut peaks = Vec::new();
    for other in clips_of(&rest) {
        peaks.extend(frame_peaks_m_s2(&resolve(&mocap_dir, &other)?, db.build.fps)?.iter());
    }
    rest.frame_accel_p99 = percentile(&peaks, 0.99);
    Ok(rest)
}

/// Each frame's largest joint acceleration (m/s²) of a capture file, as
/// the database build takes them; memoised, because holding out each clip
/// of a set in turn needs every other clip's.
fn frame_peaks_m_s2(path: &std::path::Path, fps: f64) -> Result<std::sync::Arc<Vec<f64>>, String> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    type Memo = HashMap<(std::path::PathBuf, u64), Arc<Vec<f64>>>;
    static MEMO: OnceLock<Mutex<Memo>> = OnceLock::new();
    let memo = MEMO.get_or_init(Default::default);
    let key = (path.to_owned(), fps.to_bits());
    if let Some(p) = memo.lock().map_err(|e| e.to_string())?.get(&key) {
        return Ok(p.clone());
    }
    let clip = read_metres_at(path, fps)?;
    let p = ClipPositions::compute(&clip);
    let per_s2 = 1.0 / (clip.frame_time() * clip.frame_time());
    let peaks: Arc<Vec<f64>> = Arc::new(
        p.peak_accelerations()
            .into_iter()
            .map(|a| a * per_s2)
            .collect(),
    );
    memo.lock()
        .map_err(|e| e.to_string())?
        .insert(key, peaks.clone());
    Ok(peaks)
}

/// A clip of the capture folder in metres (as the database build reads it).
pub fn read_metres(path: &std::path::Path) -> Result<Clip, String> {
    let shown = path.display().to_string();
    let mut clip = mocap_io::bvh::read_file(path)
        .map_err(|e| e.to_string())?
        .clip;
    let s = mocap_io::summary::summarize(&clip, &mocap_io::summary::SummaryOptions::default());
    if let Some(e) = &s.feet_error {
        return Err(format!("{shown}: {e}"));
    }
    clip.scale_lengths(s.metres_per_unit)
        .map_err(|e| format!("{shown}: {e}"))?;
    Ok(clip)
}

/// [`read_metres`] at `fps` frames per second, resampled as the database
/// build resamples a clip at another rate than its set's.
pub fn read_metres_at(path: &std::path::Path, fps: f64) -> Result<Clip, String> {
    let clip = read_metres(path)?;
    step_db::build::at_rate(&clip, fps, None).map_err(|e| format!("{}: {e}", path.display()))
}

fn resolve(mocap_dir: &MocapRoots, rel: &str) -> Result<std::path::PathBuf, String> {
    mocap_dir.resolve(rel).map_err(|e| e.to_string())
}

/// The footprints of a real clip: one per plant of either foot, in time order.
pub fn footprints_of(clip: &Clip, feet: mocap_io::FootJoints) -> Vec<Footprint> {
    to_footprints(&detect_plants(clip, feet), clip.frame_time())
}

fn to_footprints(plants: &[Plant], frame_time: f64) -> Vec<Footprint> {
    plants.iter().map(|p| p.to_footprint(frame_time)).collect()
}

/// The clips `db`'s steps come from (relative paths, sorted, each once).
pub fn clips_of(db: &StepDatabase) -> Vec<String> {
    db.steps
        .iter()
        .map(|s| s.clip.clone())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect()
}

/// `tracks` cut to the frames `first..=last`.
fn window(tracks: &FootTracks, first: usize, last: usize) -> FootTracks {
    let cut = |t: &FootTrack| FootTrack {
        ankle: t.ankle[first..=last].to_vec(),
        toe: t.toe[first..=last].to_vec(),
    };
    FootTracks {
        frame_time: tracks.frame_time,
        left: cut(&tracks.left),
        right: cut(&tracks.right),
    }
}

/// A plant for [`plant_height`] and [`swing_penetration`]: foot, first
/// and last planted frame, ground height (m).
pub type PlantSpan = (mocap_io::Side, usize, usize, f64);

/// Each frame's lowest sole point of each foot (m): ankle, heel, toe and
/// End Sites below the ankle, the points the cleanup puts on the ground
/// ([`footskate_ik::LegChain::sole_height`], heels estimated from the
/// plants' frames as the cleanup does: [`footskate_ik::Legs::estimate_heels`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SoleHeights {
    /// Per side (left, right), per frame.
    heights: [Vec<f64>; 2],
}

impl SoleHeights {
    /// The sole heights of `clip`'s `feet`, its heels estimated from the
    /// frames of `plants`.
    pub fn of(
        clip: &Clip,
        feet: &mocap_io::FootJoints,
        plants: &[PlantSpan],
    ) -> Result<SoleHeights, String> {
        let (mut legs, poses) =
            footskate_ik::Legs::with_leg_poses(clip, feet).map_err(|e| e.to_string())?;
        legs.estimate_heels(&poses, |side, f| {
            plants
                .iter()
                .any(|p| p.0 == side && (p.1..=p.2).contains(&f))
        });
        let heights = [Side::Left, Side::Right].map(|side| {
            let leg = legs.side(side);
            (0..clip.frame_count())
                .map(|f| leg.sole_height(&poses, f))
                .collect()
        });
        Ok(SoleHeights { heights })
    }

    fn side(&self, side: Side) -> &[f64] {
        &self.heights[usize::from(side == Side::Right)]
    }
}

/// Mean height (m) of a foot's lowest sole point above the ground of its
/// plant, over the planted frames of `plants`; 0 without planted frames.
pub fn plant_height(soles: &SoleHeights, plants: &[PlantSpan]) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for &(side, first, last, ground) in plants {
        for y in soles.side(side).iter().take(last + 1).skip(first) {
            sum += y - ground;
            count += 1;
        }
    }
    if count > 0 { sum / count as f64 } else { 0.0 }
}

/// The deepest (m) a foot's lowest sole point goes below the ground while
/// it swings: over the frames outside its plants in `plants`, against the
/// ground of the plant of that foot nearest in time (the earlier on a tie,
/// `footskate_ik::metrics::nearest_plant`); 0 when it never goes
/// below.
pub fn swing_penetration(soles: &SoleHeights, plants: &[PlantSpan]) -> f64 {
    let mut deepest: f64 = 0.0;
    for side in [mocap_io::Side::Left, mocap_io::Side::Right] {
        let heights = soles.side(side);
        // (The cleanup's rule for the nearer plant.)
        let nearest =
            footskate_ik::metrics::nearest_plant(&planted_grounds(plants, side, heights.len()));
        for (h, near) in heights.iter().zip(nearest) {
            if let Some((d, ground)) = near
                && d > 0
            {
                deepest = deepest.max(ground - h);
            }
        }
    }
    deepest
}

/// Per frame of `frames`, the ground of `side`'s plant in `plants` that
/// holds that frame, `None` between plants.
fn planted_grounds(plants: &[PlantSpan], side: Side, frames: usize) -> Vec<Option<f64>> {
    let mut grounds = vec![None; frames];
    for &(_, first, last, ground) in plants.iter().filter(|p| p.0 == side) {
        for g in grounds.iter_mut().take(last + 1).skip(first) {
            *g = Some(ground);
        }
    }
    grounds
}

/// Per-frame joint accelerations `|p(f+1) − 2p(f) + p(f−1)|` of every
/// joint (m per frame²), frame-major from frame 1.
pub(crate) fn accelerations(p: &ClipPositions, joints: usize) -> Vec<f64> {
    let frames = p.frames();
    let mut out = Vec::with_capacity(frames.saturating_sub(2) * joints);
    for f in 1..frames.saturating_sub(1) {
        out.extend((0..joints).filter_map(|j| p.acceleration(f, j)));
    }
    out
}

/// The largest joint acceleration `|p(f+1) − 2p(f) + p(f−1)|` (m per
/// frame²) over the frames within two of `centre` that have both
/// neighbours, with its frame and joint (the first of equal ones); zeros
/// when there is no such frame. What `held_out` measures at a join.
pub fn largest_acceleration_near(p: &ClipPositions, centre: usize) -> (f64, usize, usize) {
    let mut best = (0.0, 0, 0);
    for f in centre.saturating_sub(2)..centre + 3 {
        if let Some((a, k)) = p.peak_acceleration(f)
            && a > best.0
        {
            best = (a, f, k);
        }
    }
    best
}

/// Where a composition's largest join acceleration is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JoinAcceleration {
    /// m per frame².
    pub accel: f64,
    /// The output frame it is at.
    pub frame: usize,
    /// The joint.
    pub joint: usize,
    /// The join: the first output frame of the step into it.
    pub join: usize,
    /// That step's footprint.
    pub footprint: usize,
}

/// The largest [`largest_acceleration_near`] over the joins of a
/// composition (`positions` of its clip, `report` its report): the first
/// frame of every step but one that starts the output (a path that begins
/// in motion). `None` without a join (the first of equal ones otherwise).
pub fn largest_join_acceleration(
    positions: &ClipPositions,
    report: &Report,
) -> Option<JoinAcceleration> {
    let mut best: Option<JoinAcceleration> = None;
    for s in report.steps.iter().filter(|s| s.first_frame > 0) {
        let (accel, frame, joint) = largest_acceleration_near(positions, s.first_frame);
        if best.is_none_or(|b| accel > b.accel) {
            best = Some(JoinAcceleration {
                accel,
                frame,
                joint,
                join: s.first_frame,
                footprint: s.footprint,
            });
        }
    }
    best
}

/// Where a clip's feet skate, relative to their plants, in foot-frame pairs
/// (a frame pair in which both feet skate counts once per foot).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct SkatingPlaces {
    /// Landing: in the `window` frame pairs before a plant of that foot
    /// begins (the last is the pair that ends on its first frame).
    pub landing: usize,
    /// Lift-off: in the `window` frame pairs after a plant of that foot
    /// ends (the first is the pair that starts on its last frame).
    pub liftoff: usize,
    /// Inside a plant (both frames planted).
    pub planted: usize,
    /// Anywhere else: mid-swing, or a foot with no plant near.
    pub swing: usize,
}

impl SkatingPlaces {
    /// All skating foot-frame pairs: the sum of the four places.
    pub fn total(&self) -> usize {
        self.landing + self.liftoff + self.planted + self.swing
    }
}

impl std::ops::AddAssign for SkatingPlaces {
    fn add_assign(&mut self, o: SkatingPlaces) {
        self.landing += o.landing;
        self.liftoff += o.liftoff;
        self.planted += o.planted;
        self.swing += o.swing;
    }
}

/// Sorts the skating pairs `flags` (per foot, left and right, and frame
/// pair, as [`skating_pairs`] gives them) by where they are relative to
/// `plants` (foot, first and last frame, inclusive); a pair that is both
/// near a plant's start and near another's end is a landing.
pub fn skating_places(
    flags: &[Vec<bool>; 2],
    plants: &[(Side, usize, usize)],
    window: usize,
) -> SkatingPlaces {
    let mut out = SkatingPlaces::default();
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let own: Vec<(usize, usize)> = plants
            .iter()
            .filter(|p| p.0 == side)
            .map(|p| (p.1, p.2))
            .collect();
        for (f, _) in flags[k].iter().enumerate().filter(|(_, s)| **s) {
            if own.iter().any(|&(a, b)| a <= f && f < b) {
                out.planted += 1;
            } else if own.iter().any(|&(a, _)| f < a && a - f <= window) {
                out.landing += 1;
            } else if own.iter().any(|&(_, b)| f >= b && f - b < window) {
                out.liftoff += 1;
            } else {
                out.swing += 1;
            }
        }
    }
    out
}

/// Seconds before a plant (after one) in which a skating foot counts as
/// landing (lifting off) in [`SkatingPlaces`].
pub(crate) const SKATING_PLACE_WINDOW_S: f64 = 0.2;

/// The outcome of one held-out clip.
#[derive(Debug, Clone, serde::Serialize)]
pub struct HeldOut {
    /// The held-out clip (relative path, as step records name clips).
    pub clip: String,
    /// Footprints of the input (the report's, but a lead-in's inserted one).
    pub footprints: usize,
    /// Steps composed (the report's).
    pub steps: usize,
    /// The steps' behaviours, repeats merged, joined by ` → `.
    pub behaviours: String,
    /// Mean of the footprints' `placement_error_m` over the footprints with planted frames (m).
    pub mean_error_m: f64,
    /// Largest `max_placement_error_m` over the footprints with planted frames (m).
    pub max_error_m: f64,
    /// Mean `heading_error_deg` over the footprints with planted frames (degrees).
    pub mean_heading_deg: f64,
    /// Largest `heading_error_deg` over the footprints with planted frames (degrees).
    pub max_heading_deg: f64,
    /// Mean of the footprints' mean `drift_mm_per_frame` over the footprints with planted frames (mm per frame).
    pub mean_drift_mm: f64,
    /// Largest mean `drift_mm_per_frame` over the footprints with planted frames (mm per frame).
    pub max_drift_mm: f64,
    /// Skating ratio of the output (`footskate_ik::metrics::foot_skating`,
    /// default settings), over the whole output.
    pub skating: f64,
    /// The same for the real clip over the frames its footprints describe
    /// ([`described_span`]).
    pub skating_real: f64,
    /// The standard foot-skating ratio of motion-generation papers
    /// (`footskate_ik::metrics::floor_skating`, the floor under each foot
    /// the height of its nearest footprint) of the whole output.
    pub floor_skating: f64,
    /// The same for the real clip over [`described_span`], the floor the
    /// height of its nearest plant.
    pub floor_skating_real: f64,
    /// Each frame's largest joint acceleration over the whole output.
    pub accel: Smoothness,
    /// The same for the same composition without the footskate cleanup
    /// (`CleanupOptions::enabled` off): what the cleanup adds.
    pub accel_no_cleanup: Smoothness,
    /// The same for the real clip over [`described_span`].
    pub accel_real: Smoothness,
    /// The real clip's frames the footprints describe (first and last, inclusive).
    pub real_span: (usize, usize),
    /// Where the output's feet skate, relative to the footprints' plants.
    pub skating_places: SkatingPlaces,
    /// The same for the whole real clip, relative to its contacts (found
    /// by the step database's detector, which starts a contact once the
    /// foot has slowed, not at the footprints' plants).
    pub skating_places_real: SkatingPlaces,
    /// Largest joint acceleration near a join (m/frame²).
    pub join_accel: f64,
    /// The same on the real clip, around its own touch-downs.
    pub real_join_accel: f64,
    /// Which joint, where.
    pub join_where: String,
    /// Mean height of the planted feet's lowest sole point above their
    /// footprints over the planted frames (m, [`plant_height`]).
    pub plant_height_m: f64,
    /// The same for the real clip, over its contacts.
    pub plant_height_real_m: f64,
    /// How deep a swinging foot goes below the ground (m,
    /// [`swing_penetration`]), ours and the real clip's.
    pub swing_below_m: f64,
    /// The real clip's (m).
    pub swing_below_real_m: f64,
    /// Footprints of the input with no planted frame in the output.
    pub never_stood_on: usize,
    /// The composition's report.
    pub report: Report,
    #[serde(skip)]
    /// The composed clip (not serialised).
    pub composed: Clip,
}

/// Composes the footprints of `clip_rel` (a path relative to one of the
/// capture folders `mocap_dir`, as step records name clips; read at the
/// database's frame rate) on `db` without that clip.
pub fn held_out(
    mocap_dir: impl Into<MocapRoots>,
    db: &StepDatabase,
    clip_rel: &str,
    options: &ComposeOptions,
) -> Result<HeldOut, String> {
    held_out_with(mocap_dir, db, clip_rel, options, Stages::default())
}

/// [`held_out`] with a caller's own stages in place of the composer's
/// ([`Stages`]): the same evaluation of another classifier, transition
/// model, blend solver or footskate cleaner. The composer's own learned
/// parts (patterns, transition graphs, look-ahead) are learned again
/// without the held-out clip; the stages are used as given, so one learned
/// from data must have been learned without that clip for the evaluation
/// to be held out.
pub fn held_out_with(
    mocap_dir: impl Into<MocapRoots>,
    db: &StepDatabase,
    clip_rel: &str,
    options: &ComposeOptions,
    stages: Stages<'_>,
) -> Result<HeldOut, String> {
    held_out_onto(mocap_dir, db, clip_rel, options, stages, None)
}

/// [`held_out_with`] composed onto `character` (`ComposeJob::character`):
/// the footprints are the real clip's, for the character; placement,
/// heading, drift, accelerations, skating, plant height and swing depth are
/// the character's output's (the real clip's own figures stay the real
/// clip's, on its skeleton).
pub fn held_out_onto(
    mocap_dir: impl Into<MocapRoots>,
    db: &StepDatabase,
    clip_rel: &str,
    options: &ComposeOptions,
    stages: Stages<'_>,
    character: Option<&crate::character::Character>,
) -> Result<HeldOut, String> {
    let mocap_dir = mocap_dir.into();
    let real = read_metres_at(&resolve(&mocap_dir, clip_rel)?, db.build.fps)?;
    let feet = db.feet;
    let our_feet = character.map_or(feet, |c| c.feet);
    let plants = detect_plants(&real, feet);
    let footprints = to_footprints(&plants, real.frame_time());
    let rest = held_out_database(&mocap_dir, db, clip_rel)?;
    let bundle = Database::from_steps(rest)?;
    let composer = Composer::new(bundle).map_err(|e| e.to_string())?;
    let compose = |options: &ComposeOptions| {
        let mut job = ComposeJob::new(&footprints, &composer);
        job.options = options.clone();
        job.stages = stages;
        job.character = character;
        job.run().map_err(|e| format!("{clip_rel}: {e}"))
    };
    let c = compose(options)?;
    let r = &c.report;
    let accuracy = Accuracy::of(r);
    let positions = ClipPositions::compute(&c.clip);
    let real_positions = ClipPositions::compute(&real);
    let accel = Smoothness::of_clip(&c.clip, &positions);
    let accel_no_cleanup = if options.cleanup.enabled {
        let mut raw = options.clone();
        raw.cleanup.enabled = false;
        let raw = compose(&raw)?.clip;
        Smoothness::of_clip(&raw, &ClipPositions::compute(&raw))
    } else {
        accel
    };
    let real_span = described_span(&plants, real.frame_count());
    let accel_real = Smoothness::over(&real_positions, real.frame_time(), real_span);
    let ours: Vec<PlantSpan> = r
        .footprints
        .iter()
        .filter_map(|f| {
            let [a, b] = f.planted_frames?;
            Some((f.foot, a, b, f.position[1]))
        })
        .collect();
    let theirs: Vec<PlantSpan> = plants
        .iter()
        .map(|p| (p.foot, p.frames.start, p.frames.end, p.position.y))
        .collect();
    let skating = HeldOutSkating::of(
        &c,
        &positions,
        &real,
        &real_positions,
        (&ours, &theirs),
        (our_feet, feet),
        real_span,
    )?;
    let (join_accel, join_where) = match largest_join_acceleration(&positions, r) {
        Some(w) => (
            w.accel,
            format!(
                "{} at frame {} (join {}, step to footprint {})",
                c.clip.skeleton().joints()[w.joint].name,
                w.frame,
                w.join,
                w.footprint
            ),
        ),
        None => (0.0, String::new()),
    };
    // The same measure on the real clip, around its own touch-downs.
    let mut real_join_accel: f64 = 0.0;
    for fp in footprints.iter().skip(2) {
        let Some(t) = fp.time else { continue };
        let j = (t / real.frame_time()).round() as usize;
        real_join_accel = real_join_accel.max(largest_acceleration_near(&real_positions, j).0);
    }
    let soles = SoleHeights::of(&c.clip, &our_feet, &ours)?;
    let real_soles = SoleHeights::of(&real, &feet, &theirs)?;
    let mut labels: Vec<&str> = r.steps.iter().map(|s| s.behaviour.as_str()).collect();
    labels.dedup();
    Ok(HeldOut {
        clip: clip_rel.to_owned(),
        footprints: r
            .footprints
            .iter()
            .filter(|f| f.original_index.is_some())
            .count(),
        steps: r.steps.len(),
        behaviours: labels.join(" → "),
        mean_error_m: accuracy.mean_error_m,
        max_error_m: accuracy.max_error_m,
        mean_heading_deg: accuracy.mean_heading_deg,
        max_heading_deg: accuracy.max_heading_deg,
        mean_drift_mm: accuracy.mean_drift_mm,
        max_drift_mm: accuracy.max_drift_mm,
        skating: skating.ours,
        skating_real: skating.real,
        floor_skating: skating.floor_ours,
        floor_skating_real: skating.floor_real,
        accel,
        accel_no_cleanup,
        accel_real,
        real_span,
        skating_places: skating.places,
        skating_places_real: skating.places_real,
        join_accel,
        join_where,
        real_join_accel,
        plant_height_m: plant_height(&soles, &ours),
        plant_height_real_m: plant_height(&real_soles, &theirs),
        swing_below_m: swing_penetration(&soles, &ours),
        swing_below_real_m: swing_penetration(&real_soles, &theirs),
        never_stood_on: accuracy.never_stood_on,
        report: c.report,
        composed: c.clip,
    })
}

/// The largest and the 99th percentile of each frame's largest joint
/// acceleration `|p(f+1) − 2p(f) + p(f−1)|` over a span of frames (m/s²),
/// and where the largest is.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Smoothness {
    /// The largest (m/s²); 0 over no frame.
    pub largest_m_s2: f64,
    /// The 99th percentile of each frame's largest (m/s², `percentile`).
    pub p99_m_s2: f64,
    /// The frame of the largest.
    pub frame: usize,
    /// Its joint.
    pub joint: usize,
}

impl Smoothness {
    /// Over every frame of `clip` (`positions` its forward kinematics).
    pub fn of_clip(clip: &Clip, positions: &ClipPositions) -> Smoothness {
        let last = clip.frame_count().saturating_sub(1);
        Smoothness::over(positions, clip.frame_time(), (0, last))
    }

    /// Over the frames `first..=last` of `p` that have both neighbours
    /// (`frame_time` seconds apart).
    pub fn over(p: &ClipPositions, frame_time: f64, (first, last): (usize, usize)) -> Smoothness {
        let per_s2 = 1.0 / (frame_time * frame_time);
        Smoothness::of_peaks(
            (first.max(1)..=last.min(p.frames().saturating_sub(2))).filter_map(|f| {
                p.peak_acceleration(f)
                    .map(|(a, joint)| (f, a * per_s2, joint))
            }),
        )
    }

    /// From each frame's largest joint acceleration: `(frame, m/s², joint)`.
    pub fn of_peaks(peaks: impl IntoIterator<Item = (usize, f64, usize)>) -> Smoothness {
        let mut out = Smoothness::default();
        let mut values = Vec::new();
        for (frame, a, joint) in peaks {
            if a > out.largest_m_s2 {
                out = Smoothness {
                    largest_m_s2: a,
                    frame,
                    joint,
                    ..out
                };
            }
            values.push(a);
        }
        out.p99_m_s2 = percentile(&values, 0.99);
        out
    }
}

/// The frames of a real clip its footprints describe (first and last,
/// inclusive): from the first footprint's touch-down to the last
/// footprint's lift-off, a plant cut by the clip's end lifting off at its
/// last frame; the whole clip without plants.
pub fn described_span(plants: &[Plant], frames: usize) -> (usize, usize) {
    let last_frame = frames.saturating_sub(1);
    match (plants.first(), plants.last()) {
        (Some(a), Some(b)) => (a.frames.start.min(last_frame), b.frames.end.min(last_frame)),
        _ => (0, last_frame),
    }
}

/// Placement, heading and drift of a held-out composition's planted
/// footprints (means and maxima over the footprints with planted frames),
/// and how many footprints are never stood on.
struct Accuracy {
    mean_error_m: f64,
    max_error_m: f64,
    mean_heading_deg: f64,
    max_heading_deg: f64,
    mean_drift_mm: f64,
    max_drift_mm: f64,
    never_stood_on: usize,
}

impl Accuracy {
    fn of(r: &Report) -> Accuracy {
        let planted: Vec<_> = r
            .footprints
            .iter()
            .filter(|f| f.placement_error_m.is_some())
            .collect();
        let never_stood_on = r
            .footprints
            .iter()
            .filter(|f| f.original_index.is_some() && f.planted_frames.is_none())
            .count();
        let n = planted.len().max(1) as f64;
        let mean = |g: &dyn Fn(&&crate::compose::FootprintReport) -> f64| {
            planted.iter().map(g).sum::<f64>() / n
        };
        let max = |g: &dyn Fn(&&crate::compose::FootprintReport) -> f64| {
            planted.iter().map(g).fold(0.0, f64::max)
        };
        Accuracy {
            mean_error_m: mean(&|f| f.placement_error_m.unwrap_or(0.0)),
            max_error_m: max(&|f| f.max_placement_error_m.unwrap_or(0.0)),
            mean_heading_deg: mean(&|f| f.heading_error_deg.unwrap_or(0.0)),
            max_heading_deg: max(&|f| f.heading_error_deg.unwrap_or(0.0)),
            mean_drift_mm: mean(&|f| f.drift_mm_per_frame.map_or(0.0, |d| d.mean)),
            max_drift_mm: max(&|f| f.drift_mm_per_frame.map_or(0.0, |d| d.mean)),
            never_stood_on,
        }
    }
}

/// Skating of a held-out composition (whole) and of its real clip (over
/// the frames its footprints describe), by the project's ratio and the
/// floor-referenced standard one, and where each skates.
struct HeldOutSkating {
    ours: f64,
    real: f64,
    floor_ours: f64,
    floor_real: f64,
    places: SkatingPlaces,
    places_real: SkatingPlaces,
}

impl HeldOutSkating {
    /// `positions` and `real_positions` are the forward kinematics of the
    /// composed and the real clip, `span` the real clip's described frames.
    fn of(
        c: &Composition,
        positions: &ClipPositions,
        real: &Clip,
        real_positions: &ClipPositions,
        (our_plants, real_plants): (&[PlantSpan], &[PlantSpan]),
        (our_feet, feet): (mocap_io::FootJoints, mocap_io::FootJoints),
        (first, last): (usize, usize),
    ) -> Result<HeldOutSkating, String> {
        let settings = SkatingSettings::default();
        let tracks = FootTracks::from_positions(positions, &our_feet, c.clip.frame_time())
            .map_err(|e| e.to_string())?;
        let pairs = skating_pairs(&tracks, &settings);
        let ours = Skating::of_pairs(&pairs).ratio;
        let real_tracks = FootTracks::from_positions(real_positions, &feet, real.frame_time())
            .map_err(|e| e.to_string())?;
        let real_pairs = skating_pairs(&real_tracks, &settings);
        let place_window = |dt: f64| (SKATING_PLACE_WINDOW_S / dt).round().max(1.0) as usize;
        let spans = |p: &[PlantSpan]| -> Vec<(Side, usize, usize)> {
            p.iter().map(|&(s, a, b, _)| (s, a, b)).collect()
        };
        let places = skating_places(
            &pairs,
            &spans(our_plants),
            place_window(c.clip.frame_time()),
        );
        let places_real = skating_places(
            &real_pairs,
            &spans(real_plants),
            place_window(real.frame_time()),
        );
        let floor_ours = floor_skating(
            &tracks,
            &floors(our_plants, c.clip.frame_count()),
            &settings,
        )
        .map_err(|e| e.to_string())?
        .ratio;
        // (A span of one frame has no frame pair: its ratios are 0.)
        let real_window = window(&real_tracks, first, last);
        let real_floor = floors(real_plants, real.frame_count()).map(|f| f[first..=last].to_vec());
        Ok(HeldOutSkating {
            ours,
            real: foot_skating(&real_window, &settings).ratio,
            floor_ours,
            floor_real: floor_skating(&real_window, &real_floor, &settings)
                .map_err(|e| e.to_string())?
                .ratio,
            places,
            places_real,
        })
    }
}

/// The floor under each foot (left, right) at each of `frames` frames: the
/// height of that foot's nearest plant in time (`plants`: foot, first and
/// last frame, height), the earlier on a tie; the lowest plant of either
/// foot for a foot without one (0 without any).
fn floors(plants: &[PlantSpan], frames: usize) -> [Vec<f64>; 2] {
    let lowest = plants.iter().map(|p| p.3).fold(f64::INFINITY, f64::min);
    let lowest = if lowest.is_finite() { lowest } else { 0.0 };
    [Side::Left, Side::Right].map(|side| {
        footskate_ik::metrics::nearest_plant(&planted_grounds(plants, side, frames))
            .into_iter()
            .map(|n| n.map_or(lowest, |(_, y)| y))
            .collect()
    })
}

/// The 99th percentile of each frame's largest joint acceleration over the
/// real clips `clips` (relative paths) of a set, at `fps`: the quantity
/// the join measure takes at every frame near a join.
pub fn real_frame_accel_p99(
    mocap_dir: impl Into<MocapRoots>,
    clips: &[String],
    fps: f64,
) -> Result<f64, String> {
    real_accel_quantile(&mocap_dir.into(), clips, fps, true)
}

/// The 99th percentile of per-frame joint accelerations (every frame and
/// joint) over the real clips `clips` (relative paths) of a set, at `fps`.
pub fn real_accel_p99(
    mocap_dir: impl Into<MocapRoots>,
    clips: &[String],
    fps: f64,
) -> Result<f64, String> {
    real_accel_quantile(&mocap_dir.into(), clips, fps, false)
}

/// The 99th percentile of the real clips' joint accelerations: of each
/// frame's largest (`per_frame`) or of every joint and frame.
fn real_accel_quantile(
    mocap_dir: &MocapRoots,
    clips: &[String],
    fps: f64,
    per_frame: bool,
) -> Result<f64, String> {
    let mut all = Vec::new();
    for rel in clips {
        let clip = read_metres_at(&resolve(mocap_dir, rel)?, fps)?;
        let p = ClipPositions::compute(&clip);
        if per_frame {
            all.extend(p.peak_accelerations());
        } else {
            all.extend(accelerations(&p, clip.skeleton().joint_count()));
        }
    }
    Ok(percentile(&all, 0.99))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skating_pairs_are_sorted_by_where_they_are_relative_to_the_plants() {
        // Left foot planted 5–10 and 20–25, right 0–30; window 3 pairs.
        let mut left = vec![false; 30];
        for f in [1, 2, 4, 7, 10, 12, 13, 15, 17, 19, 25, 27, 28] {
            left[f] = true;
        }
        let mut right = vec![false; 30];
        right[3] = true;
        let plants = [
            (Side::Left, 5, 10),
            (Side::Left, 20, 25),
            (Side::Right, 0, 30),
        ];
        let p = skating_places(&[left, right], &plants, 3);
        // Landing: 2 and 4 (before 5), 17 and 19 (before 20; 17 is also
        // beyond 10's lift-off window); lift-off: 10, 12 (after 10), 25, 27
        // (after 25); planted: 7 and the right foot's 3; swing: 1 (4 pairs
        // before 5), 13, 15, 28.
        assert_eq!(
            p,
            SkatingPlaces {
                landing: 4,
                liftoff: 4,
                planted: 2,
                swing: 4,
            }
        );
        assert_eq!(p.total(), 14);
    }
}
