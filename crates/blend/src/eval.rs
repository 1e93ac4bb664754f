//! Leave-one-clip-out evaluation on real steps: for each clip, the
//! candidates are the other clips' steps (the clip's mirrored twins are
//! held out with it), and every complete step of the clip is a target
//! (its support plant, start and end plants, label). The blended step's
//! landing is measured by forward kinematics of its clip over its landing
//! contact ([`crate::measure_landing`]) against the target `p_end`.

use crate::candidates::CandidateSet;
use crate::solver::{BlendJob, BlendOptions, BlendSolver};
use crate::synth::measure_landing;
use crate::target::TargetStep;
use glam::DVec3;
use mocap_io::geometry::wrap_deg;
use std::collections::{BTreeMap, BTreeSet};
use step_db::db::StepDatabase;
use step_db::steps::{StepLabel, StepRecord};

/// The outcome of one held-out target.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The held-out clip the step comes from.
    pub clip: String,
    /// Step id in the database.
    pub step: usize,
    /// The step's behaviour (the target's).
    pub label: StepLabel,
    /// The step is a mirrored twin.
    pub mirrored: bool,
    /// Steps (motions, twins included) in the database the step was blended from.
    pub motions: usize,
    /// What was measured, or why the job failed.
    pub outcome: Result<Measured, String>,
    /// Wall-clock seconds of the blend job (`BlendJob::run`).
    pub seconds: f64,
}

/// What was measured for one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Horizontal distance of the blended landing ankle from the target, m.
    pub ankle_m: f64,
    /// |heading error|, degrees.
    pub heading_deg: f64,
    /// The solver reports the target reproduced by interpolation ([`crate::Selection::enclosed`]).
    pub enclosed: bool,
    /// Solver-independent: the target ankle is inside the convex hull of
    /// the pool's landing ankles and the target toe point inside the hull
    /// of their toes (see `covered`).
    pub covered: bool,
    /// The held-out step's own motion: its touch-down ankle against its
    /// `p_end` (the data's own offset between landing and plant).
    pub data_ankle_m: f64,
    /// The same for the heading: its touch-down heading against `p_end`'s, |degrees|.
    pub data_heading_deg: f64,
    /// Examples with non-zero weight.
    pub examples: usize,
}

/// Mean, median and maximum of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Number of values.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their median.
    pub median: f64,
    /// Their maximum.
    pub max: f64,
}

impl Stats {
    /// `None` for no values.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Stats> {
        let mut v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Some(Stats {
            n,
            mean: v.iter().sum::<f64>() / n as f64,
            median,
            max: v[n - 1],
        })
    }
}

/// All cases of one evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The solver's [`crate::BlendSolver::name`].
    pub solver: String,
    /// The database's skeleton set.
    pub set: String,
    /// One case per held-out target.
    pub cases: Vec<Case>,
}

impl Report {
    fn measured(&self) -> impl Iterator<Item = &Measured> {
        self.cases.iter().filter_map(|c| c.outcome.as_ref().ok())
    }

    /// Ankle errors (m) of the blended steps.
    pub fn ankle(&self) -> Option<Stats> {
        Stats::of(self.measured().map(|m| m.ankle_m))
    }

    /// |Heading errors| (degrees) of the blended steps.
    pub fn heading(&self) -> Option<Stats> {
        Stats::of(self.measured().map(|m| m.heading_deg))
    }

    /// The held-out steps' own touch-down offsets (m, degrees).
    pub fn data(&self) -> (Option<Stats>, Option<Stats>) {
        (
            Stats::of(self.measured().map(|m| m.data_ankle_m)),
            Stats::of(self.measured().map(|m| m.data_heading_deg)),
        )
    }

    /// Targets whose blend was enclosed.
    pub fn enclosed(&self) -> usize {
        self.measured().filter(|m| m.enclosed).count()
    }

    /// Ankle and heading errors over the covered targets only.
    pub fn covered(&self) -> (Option<Stats>, Option<Stats>) {
        let c = || self.measured().filter(|m| m.covered);
        (
            Stats::of(c().map(|m| m.ankle_m)),
            Stats::of(c().map(|m| m.heading_deg)),
        )
    }

    /// Targets that could not be blended, with the reasons.
    pub fn failures(&self) -> Vec<(&Case, &str)> {
        self.cases
            .iter()
            .filter_map(|c| c.outcome.as_ref().err().map(|e| (c, e.as_str())))
            .collect()
    }

    /// Mean wall-clock seconds per blend job.
    pub fn seconds_per_step(&self) -> f64 {
        self.cases.iter().map(|c| c.seconds).sum::<f64>() / self.cases.len().max(1) as f64
    }

    /// Range of database sizes used.
    pub fn motions(&self) -> (usize, usize) {
        let it = self.cases.iter().map(|c| c.motions);
        (it.clone().min().unwrap_or(0), it.max().unwrap_or(0))
    }
}

/// Settings of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvalOptions {
    /// Settings of every blend job.
    pub blend: BlendOptions,
    /// Cap on the database per held-out round: this many steps (twins
    /// included) taken evenly from the other clips' original steps, each
    /// with its twin. `None` = all of them.
    pub motions: Option<usize>,
}

/// The steps (ids) of a database kept when at most `cap` motions may be
/// used from those passing `allowed`: evenly spaced originals (by id),
/// each with its mirrored twin.
pub(crate) fn even_subset(
    db: &StepDatabase,
    allowed: impl Fn(&step_db::steps::StepRecord) -> bool,
    cap: Option<usize>,
) -> BTreeSet<usize> {
    let originals: Vec<usize> = db
        .steps
        .iter()
        .filter(|s| !s.mirrored && allowed(s))
        .map(|s| s.id)
        .collect();
    let take = cap.map_or(originals.len(), |c| (c / 2).min(originals.len()));
    let mut out = BTreeSet::new();
    for i in 0..take {
        let id = originals[i * originals.len() / take.max(1)];
        out.insert(id);
        if let Some(s) = db.steps.get(id) {
            out.insert(s.twin);
        }
    }
    out
}

/// A database of `n` motions for **timing only** (rounded down to an even
/// number: every motion comes with its mirrored twin). Up to the real size
/// it is an even subset of the real steps, as `even_subset` picks them;
/// beyond it, the real steps and then **copies that are not real motion**:
/// each real original again, with its whole motion (root translation,
/// `p_start`, `p_end`) shifted by a deterministic offset of up to ±5 cm in
/// its support frame so that the copies' landings differ from the real
/// ones, and its twin copied with the mirrored offset. This is how
/// benchmarks measure a set beyond its real size (bandai-namco has 442
/// motions; `cmu-deepmimic` from both capture folders 984), up to 10,000.
/// Never evaluate accuracy on it.
///
/// The result is laid out as a built database is: originals first (the
/// real ones, then the copies), then their twins in the same order; `id`
/// is the index and `twin` links each pair both ways, so it can replace
/// `db.steps` (`StepDatabase { steps, ..db.clone() }`). A copy's `clip` is
/// its source's with `#copyK` appended (K = 1, 2, … per round through the
/// originals); its other fields are the source's. `db` must be laid out as
/// [`step_db::build::build_database`] makes it (every original step with a
/// mirrored twin).
pub fn padded_steps(db: &StepDatabase, n: usize) -> Vec<StepRecord> {
    let originals: Vec<&StepRecord> = db.steps.iter().filter(|s| !s.mirrored).collect();
    let o = originals.len();
    let pairs = if o == 0 { 0 } else { n / 2 };
    let copy = |s: &StepRecord, round: usize, shift: DVec3| {
        let mut c = s.clone();
        if round > 0 {
            c.clip = format!("{}#copy{round}", s.clip);
            for t in &mut c.motion.root_translation {
                *t += shift;
            }
            c.p_end.position += shift;
            c.p_end.toe += shift;
            if let Some(p) = &mut c.p_start {
                p.position += shift;
                p.toe += shift;
            }
        }
        c
    };
    let mut out = Vec::with_capacity(2 * pairs);
    let mut twins = Vec::with_capacity(pairs);
    for i in 0..pairs {
        let (src, round, shift) = if pairs <= o {
            (originals[i * o / pairs], 0, DVec3::ZERO)
        } else if i < o {
            (originals[i], 0, DVec3::ZERO)
        } else {
            // A deterministic shift per copy, up to ±5 cm.
            let k = i - o;
            let a = (k as f64 * 2.399_963).sin();
            let b = (k as f64 * 1.618_034).cos();
            (
                originals[k % o],
                1 + k / o,
                DVec3::new(0.05 * a, 0.0, 0.05 * b),
            )
        };
        let twin = db.steps.get(src.twin).unwrap_or(src);
        out.push(copy(src, round, shift));
        // The support frame's x is lateral: the mirror negates it.
        twins.push(copy(twin, round, DVec3::new(-shift.x, shift.y, shift.z)));
    }
    out.extend(twins);
    for (i, s) in out.iter_mut().enumerate() {
        s.id = i;
        s.twin = if i < pairs { i + pairs } else { i - pairs };
    }
    out
}

/// True when the target's ankle point is inside the convex hull of the
/// landing ankles of the candidates it may blend, and its toe point (the
/// footprint plus the pool's mean foot length along its heading) inside the
/// hull of their toes: the targets an interpolating solver can reach.
pub(crate) fn covered(target: &TargetStep, set: &CandidateSet, labels: crate::LabelMatch) -> bool {
    let local = target.local();
    let Ok(pool) = set.pool(local.behaviour, local.action, labels) else {
        return false;
    };
    let (mut ankles, mut toes, mut length) = (Vec::new(), Vec::new(), 0.0);
    for i in pool.members() {
        let c = pool.candidate(i);
        ankles.push(c.params.ankle_xz());
        toes.push(c.params.toe_xz());
        length += c.params.foot_length();
    }
    let length = length / ankles.len().max(1) as f64;
    let a = glam::DVec2::new(local.end.x, local.end.z);
    let h = local.end_heading_deg.to_radians();
    let t = a + glam::DVec2::new(h.sin(), h.cos()) * length;
    crate::geometry::encloses(&ankles, a) && crate::geometry::encloses(&toes, t)
}

/// Leave-one-clip-out over a database. `full` must be the candidate set of
/// `db` (it is filtered per round, reusing its features).
pub fn leave_one_clip_out(
    db: &StepDatabase,
    full: &CandidateSet,
    solver: &dyn BlendSolver,
    options: EvalOptions,
) -> Report {
    let clips: BTreeSet<&str> = db.steps.iter().map(|s| s.clip.as_str()).collect();
    let own: BTreeMap<usize, &crate::candidates::Candidate> =
        full.candidates().iter().map(|c| (c.step.id, c)).collect();
    let mut cases = Vec::new();
    for clip in clips {
        let keep = even_subset(db, |s| s.clip != clip, options.motions);
        let set = full.filtered(|s| keep.contains(&s.id));
        for s in db.steps.iter().filter(|s| s.clip == clip) {
            let Some(target) = TargetStep::from_record(s) else {
                continue;
            };
            let mut job = BlendJob::new(target, &set);
            job.options = options.blend;
            let covered = covered(&target, &set, options.blend.labels);
            let clock = std::time::Instant::now();
            let run = job.run(solver);
            let seconds = clock.elapsed().as_secs_f64();
            let outcome = run.map_err(|e| e.to_string()).map(|r| {
                let landing = measure_landing(set.rig(), &r.step);
                let dx = landing.ankle - s.p_end.position;
                let (data_ankle_m, data_heading_deg) = own.get(&s.id).map_or((0.0, 0.0), |c| {
                    let d = c.params.ankle - s.p_end.position;
                    (
                        d.x.hypot(d.z),
                        wrap_deg(c.params.heading_deg - s.p_end.heading_deg).abs(),
                    )
                });
                Measured {
                    ankle_m: dx.x.hypot(dx.z),
                    heading_deg: wrap_deg(landing.heading_deg - s.p_end.heading_deg).abs(),
                    enclosed: r.selection.enclosed,
                    covered,
                    data_ankle_m,
                    data_heading_deg,
                    examples: r
                        .selection
                        .examples
                        .iter()
                        .filter(|e| e.weight != 0.0)
                        .count(),
                }
            });
            cases.push(Case {
                clip: clip.to_owned(),
                step: s.id,
                label: s.label,
                mirrored: s.mirrored,
                motions: keep.len(),
                outcome,
                seconds,
            });
        }
    }
    Report {
        solver: solver.name().to_owned(),
        set: db.set.clone(),
        cases,
    }
}
