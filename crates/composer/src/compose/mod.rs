//! Locomotion composition: footprints in, one continuous clip out (the
//! paper's Sections 3–6 end to end).
//!
//! [`Composer`] is built once per database (the candidate set of the blend
//! stage, without the steps whose own capture is abrupt where steps are
//! joined, [`smooth_join_candidates`]; the standing pose; the look-ahead
//! length); [`ComposeJob`] is one
//! composition (ozz-style: fill it, [`ComposeJob::validate`], then
//! [`ComposeJob::run`]). The stages, in order:
//!
//! 1. **Correction** (`patterns::correct`, Section 6.1): footprints the
//!    database cannot reach are moved or footprints inserted (or, strict,
//!    the first unreachable one is named).
//! 2. **Recognition** (`patterns::PaperClassifier`, Sections 4.1 and 5):
//!    one behaviour per footprint; the look-ahead length is the number of
//!    steps of the learned walk → run transition graph (four without one).
//! 3. **Planning** ([`plan`](mod@plan)): one step per footprint after the standing
//!    pair (a two-feet landing is one step), with its support, start and
//!    end footprints.
//! 4. **Speeds** (`transitions::speed_profile`, Section 4.2): a target root
//!    speed per step; inside a transition window a walking or running step
//!    is time-scaled towards it (by at most 0.8–1.25×, so the motion keeps
//!    its character; a running step is slowed but never played faster,
//!    which would raise its touch-downs' accelerations by up to 1.56×;
//!    jumps and leaps are never scaled: a ballistic flight has one
//!    duration). The first two footprints are the initial stance (speed 0)
//!    even when the path begins in motion, so such a path's first steps are
//!    slowed as if starting from standing (40 of the 53 held-out clips that
//!    begin in motion, 36 of them by the full 1.25×). Planning them at the
//!    first step's speed instead was measured leave-one-clip-out and not
//!    kept: skating ≤ the real clip's 58 → 56 of 63, joins ≤ 1.2× p99 59 →
//!    57 of 59 (cmu 127_08 1.23×, bandai run 002 1.27×). Footprint `time`s
//!    do not time the steps either: scaling each timed step to them (within
//!    the same ranges) gave skating 57 and joins 57; within 0.5–2×, joins
//!    48.
//! 5. **Blending** (`blend`, Sections 3.2–3.3): each step's examples are
//!    extracted and blended so the foot lands on its footprint; the clip is
//!    placed in the world by its support footprint. Where blending the
//!    examples' joint rotations swings the foot lower than the examples'
//!    own feet go (their weighted mean clearance), the swinging foot (and
//!    in a step that starts in the flight, the support foot coming down)
//!    is raised to it by leg IK ([`clearance`]; measured leave-one-clip-out:
//!    cmu-deepmimic clips composed with a skating ratio no higher than the
//!    real clip's rose from 20 to 25 of 39, bandai-namco stayed at 23 of
//!    24, both with 0.25 s cleanup fades; `ComposeOptions::swing_clearance`
//!    turns it off). Where the blend lands the foot beside its footprint
//!    (a target beyond its examples), the body travels three quarters of
//!    the miss during the swing ([`warp`]), so the next step, placed by
//!    that footprint, finds it there. A blend in which the support foot
//!    never stands before the touch-down (negative weights can extrapolate
//!    the examples' timings until that stance is gone), or that lifts a
//!    foot that has just landed at once (a run after a two-feet landing,
//!    from running examples, which start in the flight), is a last resort:
//!    the other candidate sets and the behaviour's substitutes are tried
//!    first (random cmu-deepmimic paths with 0–3 m strides: footprints
//!    never stood on fell from 125 to 7 in 1,000 paths; the last 7, the
//!    other foot of a two-feet landing before a hop, stand since the
//!    landing hold of `ComposeOptions::landing_stance_s`). A behaviour
//!    without examples is blended from the first of its substitutes that
//!    lands within 0.3 m of the footprint, else from the one that lands
//!    closest (`ComposeOptions::substitute_miss_m`): hops in place without
//!    hop examples become small two-feet jumps, not running one-foot jumps
//!    that land 1.2–2.0 m off.
//! 6. **Stairs.** When the database has no step of the stair behaviour a
//!    step asks for (it is blended as a walking step), or a walking or
//!    running step changes height by the database's stair threshold or more
//!    (0.10 m on the shared data; recognition makes only walking steps stair
//!    steps), the step is adapted: the pelvis rises (or sinks) by the height
//!    change during the swing, reaching it at 70 % of the swing
//!    (smoothstep), which lifts the swinging foot over the step edge with
//!    it; the plants and the legs are then fitted by the footskate stage.
//!    The report marks such steps `adapted`.
//! 7. **Stitching** ([`stitch`](mod@stitch)): the standing pose from the data
//!    ([`standing`]) placed on the first two footprints, the steps, and the
//!    standing pose on the last footprint of each foot, joined by
//!    inertialization at every touch-down; then every swinging foot is
//!    raised back to where its own step swings it wherever a join's
//!    decaying offsets lower it ([`clearance::keep_swing_heights`], with
//!    `ComposeOptions::swing_clearance`).
//! 8. **Footskate cleanup** (`footskate_ik::KovarCleaner`, Kovar et al.
//!    2002): every output frame in which a foot stands on a footprint is a
//!    plant constraint at that footprint; corrections fade over 0.5 s, so
//!    a foot's correction carries from one footprint to its next
//!    (`ComposeOptions::footskate`). A foot that has left a footprint (in
//!    a flight, or held up while the other foot hops) is not planted back
//!    on it when the blend puts it more than a leg's length away; a foot
//!    its step puts down where no footprint is (a hop's free foot in a
//!    substitute's two-feet jump) is held where it lands
//!    (`ComposeOptions::hold_free_contacts`). A
//!    footprint the cleanup cannot put its foot on
//!    (`ComposeOptions::placement_tolerance_m`) is noted in the report, or
//!    refused in strict mode ([`ComposeError::Unreached`]).
//!
//!    Where the output still skates (`eval::SkatingPlaces`, held-out
//!    compositions): 57 % (cmu-deepmimic) and 80 % (bandai-namco) of the
//!    skating foot-frame pairs are in the 0.2 s before a plant, the foot
//!    coming down still travelling as its examples' feet do, and 2 % and
//!    0 % inside plants; the real clips skate 26 % and 17 % of theirs
//!    inside their contacts. Bringing a landing foot over its stop point
//!    before it comes within 5 cm of the ground (leg IK after stitching;
//!    for at most 0.07–0.1 s there, after a 0.1–0.15 s ease) was measured
//!    leave-one-clip-out (before the run-after-landing rule of
//!    `ComposeOptions::landing_stance_s`) and not kept: skating ≤ the real
//!    clip's 58 → 59 of 63 (over the same span 61), mean skating 0.265 →
//!    0.18–0.22, but joins ≤ 1.2× p99 59 → 43–46 of 59 (worst 2.6–3.4×):
//!    the foot stops that much sooner. With the ease scaled down until the ankle's
//!    acceleration near the landing is no larger than without it:
//!    skating 59, mean 0.262, joins 58 (127_05 1.46×). At lift-off (28 %
//!    of cmu-deepmimic's skating pairs, mostly the toe sliding 2–3 cm in
//!    the first frame after the plant) holding the toe where it stood
//!    while it stays within 1 cm of that height (at most 0.1 s, leg IK
//!    after the cleanup, released over 0.1 s, never held back more than
//!    5 cm) took cmu-deepmimic's lift-off pairs 119 → 100 and mean
//!    skating 0.262 → 0.257, joins unchanged, and changed no clip's pass
//!    (held back up to 10 cm: 96 pairs, but 127_03's join 1.53× p99);
//!    not kept for that.
//!
//! 9. **Output** ([`portable`](mod@portable)): the motion carried by the root, constant
//!    position channels of other joints dropped, so three.js reads the
//!    same skeleton as Blender and bvhio.
//!
//! Four of these stages are traits of their crates, and [`Stages`] puts a
//! caller's own in place of the composer's — recognition
//! (`patterns::BehaviourClassifier`), transition planning
//! (`transitions::TransitionModel`), blending (`blend::BlendSolver`) and
//! footskate cleanup (`footskate_ik::FootskateCleaner`) — so a researcher
//! runs their stage through the whole pipeline without touching the
//! others. What such a stage returns is checked before it is used (one
//! label per footprint; blended steps and the cleaned clip on the database
//! skeleton, finite, with the frames the pipeline expects), and a stage
//! that breaks that is a [`ComposeError::Stage`] naming it and the
//! footprint, not a panic.
//!
//! The report ([`Report`]) lists every footprint with the output frames it
//! is planted in and the placement error measured by forward kinematics of
//! the output.

pub mod clearance;
pub mod plan;
pub mod portable;
pub mod report;
pub mod standing;
pub mod stitch;
pub mod warp;

use crate::database::Database;
use blend::{
    BlendError, BlendJob, BlendOptions, BlendSolver, CandidateSet, LabelMatch, TargetStep,
    solver_by_name,
};
use footskate_ik::metrics::{FootTracks, nearest_plant, plant_metrics};
use footskate_ik::{FootskateCleaner, KovarCleaner, PlantConstraint};
use glam::DVec3;
use mocap_io::geometry::horizontal_yaw_deg as yaw_deg;
use mocap_io::{Clip, Side};
use patterns::correct::{CorrectionError, CorrectionMode, correct};
use patterns::{BehaviourClassifier, Classification, PaperClassifier};
pub use plan::{PlannedStep, plan_steps};
pub use report::{FootprintReport, Report, SourceStep, StepReport};
use standing::{Standing, mean_heading};
use std::time::Instant;
use step_db::footprint::Footprint;
use step_db::steps::StepLabel;
use stitch::{Segment, Timed, retime, side_index, stitch};
use transitions::{Behaviour, TransitionModel, speed_profile};

/// Why a composition failed. Footprint indices are of the input file,
/// except where `corrected` says they are of the corrected sequence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComposeError {
    #[error("{}{message}", index.map(|i| format!("footprint {i}: ")).unwrap_or_default())]
    Footprints {
        index: Option<usize>,
        message: String,
    },
    #[error(transparent)]
    Correction(#[from] CorrectionError),
    #[error("step to footprint {index} (corrected sequence): {source}")]
    Blend { index: usize, source: BlendError },
    /// A footprint its foot is not put on (strict mode; otherwise the
    /// same sentence is a report note).
    #[error("{}", unreached_message(*index, "", *foot, *distance_m, *blend_miss_m, *tolerance_m))]
    Unreached {
        index: usize,
        foot: Side,
        /// The largest horizontal distance of its planted ankle from it
        /// (m); `None`: the foot never stands on it.
        distance_m: Option<f64>,
        /// How far the blended step onto it lands off it (before the
        /// landing warp and the cleanup), when by more than the tolerance.
        blend_miss_m: Option<f64>,
        tolerance_m: f64,
    },
    #[error("{stage}: {message}")]
    Stage {
        stage: &'static str,
        message: String,
    },
}

/// The sentence of [`ComposeError::Unreached`] and of its report note;
/// `origin` says where a footprint of the corrected sequence came from
/// (", input 5", ", inserted by correction"; empty when it is the input's).
fn unreached_message(
    index: usize,
    origin: &str,
    foot: Side,
    distance_m: Option<f64>,
    blend_miss_m: Option<f64>,
    tolerance_m: f64,
) -> String {
    let what = format!(
        "footprint {index} ({} foot{origin}) cannot be reached",
        foot.name()
    );
    let Some(d) = distance_m else {
        return format!("{what}: the foot never stands on it in the composed motion");
    };
    let blend = blend_miss_m
        .map(|m| format!("; the blended step onto it lands {m:.2} m off"))
        .unwrap_or_default();
    format!(
        "{what}: while planted, its ankle stays up to {:.1} cm from it (tolerance {:.1} cm), beyond the leg's reach from where the body is (a stride, jump or height change longer than the database's steps, or both feet planted farther apart than the legs span){blend}",
        d * 100.0,
        tolerance_m * 100.0
    )
}

/// Settings of a composition.
#[derive(Debug, Clone, PartialEq)]
pub struct ComposeOptions {
    pub correction: CorrectionMode,
    /// Run the footskate stage (off: the blended, stitched steps as they are).
    pub cleanup: bool,
    /// Blend solver name (`blend::solver_by_name`).
    pub solver: String,
    pub blend: BlendOptions,
    /// Inertialization half-life at joins between steps (s).
    pub step_half_life_s: f64,
    /// Inertialization half-life into and out of the standing pose (s).
    pub stand_half_life_s: f64,
    /// Hold a foot that its step puts on the ground where no footprint asks
    /// it to stand where it lands (for two frames or more; right after or
    /// before a plant on a footprint, on that footprint), as a plant
    /// constraint of the cleanup only (the report's footprints do not list
    /// it). Such contacts: the free foot of a hop blended from two-feet
    /// jumps (`substitute_miss_m`), a foot that lands beyond reach of its
    /// footprint. Measured leave-one-clip-out: only cmu-deepmimic 49_02
    /// changes (skating 0.139 → 0.062, the real clip's 0.139; joins
    /// 1.16× either way); off, its free foot slid on every substituted hop.
    pub hold_free_contacts: bool,
    /// A behaviour blended from a substitute (it has no examples, or its
    /// blends do not stand where they must) takes the first of its
    /// substitutes (`substitutes`, in order) whose blend lands within this
    /// distance (m) of the footprint, else the one that lands closest. On
    /// cmu-deepmimic 49_02 held out, the only capture of hops, its 13 hops
    /// in place were blended from the first substitute, running one-foot
    /// jumps, whose blends landed 1.2–2.0 m off (offsets of about 0.9 m at
    /// every join, the worst join acceleration of the held-out table,
    /// 1.95× the real p99). At 0.3 m they are two-feet jumps in place
    /// (10, landing 0.08–0.30 m off) or short runs (3, 0.27–0.38 m, the
    /// closest when no jump lands near enough): joins 1.95 → 1.16×, and no
    /// other held-out clip changes (0.5 m: the same). Skating went 0.089 →
    /// 0.139, just above the real clip's 0.139 (98 of 706 frame pairs
    /// against 72 of 519): those jumps put the free foot down, and it slid
    /// until `hold_free_contacts` held it (0.062).
    pub substitute_miss_m: f64,
    /// Range of time scaling inside transition windows (below 1: played
    /// faster).
    pub time_scale: (f64, f64),
    /// The same for running steps, which by default are slowed but never
    /// played faster (1.0, 1.25). Playing a step `s`× as long multiplies
    /// its accelerations by `1/s²`: at 0.8, 1.56×. A run's touch-downs
    /// already have the largest accelerations of any step (the real
    /// bandai-namco runs reach 80–120 mm/frame² there, against a p99 of
    /// 82 over all the set's frames), and runners go faster mainly by
    /// longer strides, not a quicker cadence, which footprints fix.
    /// Measured leave-one-clip-out (9 of 76 running steps were quickened):
    /// joins ≤ 1.2× the real p99 51 → 52 of 59 clips (bandai-namco run 001
    /// 1.51 → 1.19×; run 020 1.32 → 1.201×, cmu 127_21 1.63 → 1.39×, both
    /// still over), skating ≤ the real clip's on 57 of 63 either way (mean
    /// 0.262 → 0.263). Not scaling runs at all: skating 55, joins 50, the
    /// worst 1.95 → 2.64×; not quickening walks either: joins 52 and
    /// skating 57, as here, so walks keep the transition's speed-up.
    pub run_time_scale: (f64, f64),
    /// A plant ends once the blended motion moves the ankle faster than
    /// this (m/s) as the foot rolls onto its toe. 1.2 m/s was chosen by
    /// measurement (leave-one-clip-out, both sets): lower thresholds
    /// (0.5 m/s) make smoother joins but let the released foot skim the
    /// ground (more skating than the real clips), no trimming holds a
    /// travelling ankle and jerks it free at toe-off.
    pub plant_speed_m_s: f64,
    /// At most this share of a plant's frames is released early by
    /// `plant_speed_m_s` (the roll onto the toe comes at the end of a
    /// stance). Without a limit, a blended support foot that slides
    /// through its whole stance (examples out of step) lost all but one
    /// frame of its plant and was never held: measured leave-one-clip-out
    /// with the limit at 1/3 against the unlimited trimming before it,
    /// clips with a one-frame plant
    /// inside the path 9 → 4 (the landings of one-foot jumps, and 49_02's
    /// hops, blended from other jumps), skating ≤ real 47 → 50 of 63
    /// clips, mean skating 0.331 → 0.322, joins ≤ 1.2× p99 47 of 59
    /// either way; keeping at least 1/2, or never trimming: 49 and 49
    /// clips (joins 47 and 46). Measured again with the rough-join gate
    /// and `plant_start_trim_s`, it is a trade: a share of 0 or 0.1 gave
    /// skating ≤ real on 59 of 63 clips but joins ≤ 1.2× p99 on 57 of 59
    /// (bandai-namco run 020 1.59×: a foot held through its roll and let
    /// go with a jerk), 0.15–0.3 gave 58 and 59, 1/3 and 1/2 gave 57 and
    /// 59. A quarter (the middle of the plateau; cmu 127_07's skating
    /// 0.500 → 0.409 against the real 0.471) is the default.
    pub plant_trim_max_share: f64,
    /// A plant starts once the stitched motion moves the ankle slower than
    /// `plant_speed_m_s`, at most this late (s). A join at a touch-down
    /// keeps the landing foot's velocity (inertialization) and lets it
    /// decay over about the join's half-life (0.1 s), so a running foot
    /// could still slide when its plant began (2.4 m/s in held-out
    /// bandai-namco run 006, 6.5 cm on), and pinning it there stopped it
    /// in one frame. Measured leave-one-clip-out (`plant_trim_max_share`
    /// then 1/3): joins ≤ 1.2× the real p99 56 → 59 of 59 clips
    /// (bandai-namco run 006 1.36 → 1.18×, run 003 1.24 → 1.15×, run 020
    /// 1.20 → 1.01×; the worst 1.36 → 1.19×), skating no worse than the real clip's on 57 of 63
    /// either way (mean 0.260 → 0.269: the frames let go are counted as
    /// skating where the foot still moves); only clips with runs, hops or
    /// side steps change. Up to one frame (0.033 s) or 0.067 s: the
    /// same counts, mean skating 0.268; at 1.0 or 1.5 m/s instead of
    /// `plant_speed_m_s`, the same counts too. 0 keeps the contact's
    /// first frame.
    pub plant_start_trim_s: f64,
    /// A step whose action foot has just landed (the previous step put it
    /// on this step's start footprint: after a two-feet landing, or a hop)
    /// blends only examples whose action foot also stands for at least
    /// this long at their start, when its pool has at least eight of them
    /// (three for a run, below; standing "steps" not counted: they always
    /// start standing); otherwise its examples lift that foot at once
    /// (running steps start at the action foot's lift-off, walking ones
    /// after a short double support) and the landing foot stands for a
    /// frame. 0 turns it off. At least eight, not four (one blend
    /// polygon): measured leave-one-clip-out, 127_25's walk after its
    /// one-foot jump (37 such examples) skating 0.267 → 0.180 (real
    /// 0.232), join 2.10 → 1.22× p99, nothing else changed.
    /// examples/jump-two-feet.json: the foot stepping on after the landing
    /// stands 20 frames instead of 8.
    ///
    /// The same holds for a run that sets off from a foot on the ground:
    /// one that has just landed, as above, or one that stands (after a
    /// walking, stair or standing step). Running examples start in the
    /// flight, so that foot left the ground
    /// at full swing speed; the examples that start on it are the walk →
    /// run changes and starts from standing, of which the held-out
    /// databases have only 3–4 per foot, so here at least three are enough
    /// (they are the right kind; the alternative is not). Measured: the
    /// largest joint acceleration at the walk → run change 140 → 46
    /// mm/frame² on examples/walk-run-walk.json and 130 → 34 on mixed.json;
    /// leave-one-clip-out (63 clips) joins ≤ 1.2× p99 49 → 50 (cmu 127_04
    /// 1.45 → 0.79×, 16_40 0.97 → 0.80×), mean skating 0.303 → 0.301,
    /// mean join 0.91 → 0.89× p99, but skating ≤
    /// the real clip 53 → 52 (127_04 0.134 → 0.176, real 0.136: its run
    /// is blended from one transition example that lands 0.23 m off). The
    /// first run after the standing start is not included: measured with
    /// it, 127_03 (standing → run) had its join 1.04 → 0.98× but a knee
    /// that straightened in one frame at its first plant's end (187
    /// mm/frame², 135 without). A run after a landing took eight such
    /// examples until measured with three, leave-one-clip-out: cmu
    /// 127_28's run after its two-feet landing skating 0.304 → 0.148 (real
    /// 0.250; the foot that landed first stood one frame, then slid 12 cm
    /// along the ground into the run; now both feet stand 0.67 s and the
    /// run starts from them, as from standing), 127_27 0.228 → 0.216 (its
    /// join 0.74 → 1.01× p99), 49_02 0.071 → 0.069, nothing else changed:
    /// skating ≤ the real clip's 58 → 59 of 63, joins ≤ 1.2× p99 59 of 59
    /// either way; the example paths and 1,000 random cmu-deepmimic paths
    /// (plausible and wild) unchanged. (With four, for every behaviour,
    /// before the later landing rules, 127_27 had got worse: skating 0.316
    /// → 0.431, join 0.94 → 1.46×.) The same length holds the other foot of a
    /// two-feet landing on its footprint when the next step's blend never
    /// puts it down (a hop on one foot, whose examples hold the free foot
    /// up): on 1,000 random cmu-deepmimic paths with hops and two-feet
    /// landings, footprints never stood on went from 7 to 0, the held-out
    /// table is unchanged, and in the test path
    /// (`the_other_foot_of_a_two_feet_landing_stands_before_a_hop`) the
    /// foot's release is its largest acceleration there, 108 mm/frame²
    /// (1.06× the set's p99; 45 without the hold, which left the footprint
    /// unstood).
    pub landing_stance_s: f64,
    /// Height change (m) from which a non-stair step is adapted (`None`:
    /// the stair threshold of the database's patterns, 0.10 m on the
    /// shared data; smaller changes are left to the footskate stage).
    pub stair_min_m: Option<f64>,
    /// Raise each blended step's swinging foot to the clearance of its
    /// examples, and after stitching to its own step's swing where a join
    /// lowers it ([`clearance`]); off: the blend's own swing, as joined.
    pub swing_clearance: bool,
    /// Share (0–1) of a blended step's landing miss — the horizontal
    /// distance from where its action foot lands to its footprint — that
    /// the body travels during the swing ([`warp`]; 0: none, the cleanup
    /// moves only the foot). Measured leave-one-clip-out (63 clips, 59 with
    /// a join), shares 0 / 0.5 / 0.75 / 1: skating ≤ the real clip on
    /// 52 / 52 / 53 / 52 (over the same span 55 / 55 / 55 / 54), joins
    /// ≤ 1.2× p99 on 49 / 49 / 49 / 49, mean skating 0.307 / 0.304 /
    /// 0.303 / 0.305, worst join 2.02 / 1.90 / 1.95 / 1.95× p99; at 0.75
    /// cmu 127_27's skating 0.316 → 0.228 (real 0.250) and its join
    /// 0.94 → 0.76×, 127_25's join 0.97 → 0.83×; 127_07's skating 0.565 →
    /// 0.652 (real 0.471; it failed before too) and 06_09's join 0.85 →
    /// 1.09× (its side steps are blended from walks that land 0.3–0.5 m
    /// off).
    pub landing_warp: f64,
    /// A footprint whose planted ankle stays farther than this (m,
    /// horizontally, at any planted frame) from it, or that its foot never
    /// stands on (but the first of each foot when the path begins in
    /// motion), is not reached: with
    /// `CorrectionMode::Strict` the composition fails naming it, otherwise
    /// the report notes it. Checked only with the cleanup on (without it
    /// the feet are where the blends put them). Every held-out composition
    /// places its feet within 0.001 mm, and so does every one of 4,000
    /// random walking, running and stair paths (1,000 with and 1,000
    /// without stairs on each shared database); 1 cm leaves room for a
    /// stage swapped in that is not exact.
    pub placement_tolerance_m: f64,
    /// Settings of the footskate stage. As footskate-ik's defaults except
    /// `blend_s` = 0.5 s (there 0.25 s): between two plants of a foot less
    /// than 1 s apart — every stride of a composed path — the ankle's
    /// correction is carried from one footprint to the next instead of
    /// returning to the blend mid-swing and coming back before the next
    /// touch-down. Measured leave-one-clip-out (`examples/heldout.rs`, 59
    /// clips with a join, 63 in all): blend_s 0.15 / 0.25 / 0.35 / 0.5 /
    /// 0.75 s gave joins ≤ 1.2× p99 on 42 / 44 / 44 / 46 / 46 clips and
    /// skating no worse than the real clip on 43 / 48 / 51 / 52 / 53.
    /// Planted feet are put on the ground (`PlantHeight::OnGround`): the
    /// blended steps' feet sink through their stance (their lowest sole
    /// point in a plant is a median 27 mm below where they land), which
    /// the cleanup's default keeps as motion, floating the plant. Measured
    /// on the same 63 clips: mean height of the lowest sole point above the
    /// footprint over planted frames 3–62 mm (the real clips' contacts
    /// 3–24 mm) → 0–12 mm; skating ≤ real 50 → 51, over the same span
    /// 54 → 55; joins ≤ 1.2× p99 47 → 48. The same mode lifts a swinging
    /// foot that the blend carries through the floor (up to 131 mm on
    /// those clips, then at most 11 mm below the nearer footprint, and
    /// none since the lift counts the toe-off lag's release; the real
    /// clips go up to 26 mm below on their sloping floors): skating and
    /// join counts unchanged (127_04 skating 0.183 → 0.134 now passes,
    /// 127_21 0.221 → 0.494 now fails: its left foot, which was under the
    /// floor, shuffles along it at the path's start).
    pub footskate: footskate_ik::CleanupOptions,
}

impl Default for ComposeOptions {
    fn default() -> Self {
        ComposeOptions {
            correction: CorrectionMode::Correct,
            cleanup: true,
            solver: "mousas2014".into(),
            blend: BlendOptions {
                labels: LabelMatch::Family,
                ..BlendOptions::default()
            },
            step_half_life_s: 0.1,
            stand_half_life_s: 0.15,
            time_scale: (0.8, 1.25),
            run_time_scale: (1.0, 1.25),
            substitute_miss_m: 0.3,
            hold_free_contacts: true,
            stair_min_m: None,
            plant_speed_m_s: 1.2,
            plant_trim_max_share: 0.25,
            plant_start_trim_s: 0.1,
            landing_stance_s: 0.1,
            swing_clearance: true,
            landing_warp: 0.75,
            placement_tolerance_m: 0.01,
            footskate: footskate_ik::CleanupOptions {
                blend_s: 0.5,
                plant_height: footskate_ik::PlantHeight::OnGround,
                ..footskate_ik::CleanupOptions::default()
            },
        }
    }
}

impl ComposeOptions {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), ComposeError> {
        self.validate_for(&Stages::default())
    }

    /// Checks every value that `stages` leave in use: not the solver name
    /// when a solver is swapped in, nor the footskate settings when a
    /// cleaner is.
    pub fn validate_for(&self, stages: &Stages<'_>) -> Result<(), ComposeError> {
        let bad = |m: String| ComposeError::Stage {
            stage: "options",
            message: m,
        };
        for (name, v) in [
            ("step_half_life_s", self.step_half_life_s),
            ("stand_half_life_s", self.stand_half_life_s),
        ] {
            if !(v.is_finite() && (0.005..=2.0).contains(&v)) {
                return Err(bad(format!("{name} = {v} must be in 0.005–2 s")));
            }
        }
        for (name, (lo, hi)) in [
            ("time_scale", self.time_scale),
            ("run_time_scale", self.run_time_scale),
        ] {
            if !((0.25..=1.0).contains(&lo) && (1.0..=4.0).contains(&hi)) {
                return Err(bad(format!(
                    "{name} = ({lo}, {hi}) must satisfy 0.25 ≤ lo ≤ 1 ≤ hi ≤ 4"
                )));
            }
        }
        if !(self.substitute_miss_m.is_finite() && self.substitute_miss_m >= 0.0) {
            return Err(bad(format!(
                "substitute_miss_m = {} must be a distance ≥ 0 (m)",
                self.substitute_miss_m
            )));
        }
        if !(self.landing_stance_s.is_finite() && (0.0..=1.0).contains(&self.landing_stance_s)) {
            return Err(bad(format!(
                "landing_stance_s = {} must be in 0–1 s",
                self.landing_stance_s
            )));
        }
        if !(0.0..=1.0).contains(&self.landing_warp) {
            return Err(bad(format!(
                "landing_warp = {} must be in 0..=1",
                self.landing_warp
            )));
        }
        if !(self.placement_tolerance_m.is_finite() && self.placement_tolerance_m > 0.0) {
            return Err(bad(format!(
                "placement_tolerance_m = {} must be > 0",
                self.placement_tolerance_m
            )));
        }
        if !(0.0..=1.0).contains(&self.plant_trim_max_share) {
            return Err(bad(format!(
                "plant_trim_max_share = {} must be in 0..=1",
                self.plant_trim_max_share
            )));
        }
        if !(self.plant_start_trim_s.is_finite() && (0.0..=1.0).contains(&self.plant_start_trim_s))
        {
            return Err(bad(format!(
                "plant_start_trim_s = {} must be in 0–1 s",
                self.plant_start_trim_s
            )));
        }
        if !(self.plant_speed_m_s.is_finite() && self.plant_speed_m_s > 0.0) {
            return Err(bad(format!(
                "plant_speed_m_s = {} must be > 0",
                self.plant_speed_m_s
            )));
        }
        if let Some(h) = self.stair_min_m
            && !(h.is_finite() && h >= 0.0)
        {
            return Err(bad(format!("stair_min_m = {h} must be ≥ 0")));
        }
        if stages.cleaner.is_none() {
            self.footskate
                .validate()
                .map_err(|e| bad(format!("footskate: {e}")))?;
        }
        if stages.solver.is_none() {
            solver_by_name(&self.solver).map_err(|e| bad(e.to_string()))?;
        }
        Ok(())
    }
}

/// How many following steps recognition's look-ahead examines: the number
/// of steps of the learned walk → run transition graph (Section 5), four
/// (the paper's) without one. `stepwise classify`, `serve` and the
/// composer all use this, so a dry run recognises what composing does.
pub fn lookahead(transitions: &transitions::TransitionGraphs) -> usize {
    transitions
        .learned(Behaviour::Walk, Behaviour::Run)
        .map_or(4, |g| g.points.len().max(1))
}

/// Steps whose own capture is abrupt where steps are joined are left out of
/// blending ([`smooth_join_candidates`]): those whose
/// `join_accel` exceeds this many times the database's `frame_accel_p99`.
/// It is the composition's own bar (a join's largest joint acceleration at
/// most 1.2× the real clips' 99th percentile): a step over it at its own
/// joins brings that into every blend it dominates. On the shared data it
/// leaves out 4 of cmu-deepmimic's 169 captured steps and 5 of
/// bandai-namco's 221 (with their mirrored twins where those are over it
/// too), all of them runs: toes and ankles braking at a touch-down, up to
/// 1.45× the 99th percentile. Measured leave-one-clip-out, with
/// `ComposeOptions::plant_start_trim_s` (and `plant_trim_max_share` 1/3):
/// joins within the bar on 56 → 59 of 59 clips (cmu 127_22 1.80 → 0.85×,
/// bandai-namco run 002 1.51 → 1.02×, run 006 1.53 → 1.18×), the worst 1.80 → 1.19×, skating no worse
/// than the real clip's on 57 of 63 both ways (mean 0.272 → 0.269); before
/// that option, joins 53 → 56. Not tuned: 1.1 also gave 59 joins but
/// skating on 56 (bandai-namco dash 001 over the real clip's too), 1.3
/// left 127_22 at 1.80× (57 joins).
pub const ROUGH_JOIN_RATIO: f64 = 1.2;

/// A behaviour keeps its rough-join steps for an action foot when fewer
/// than this many of its candidates for that foot would be left (a blend
/// needs a polygon of up to four examples).
pub const MIN_SMOOTH_STEPS: usize = 4;

/// True when `step` is rough at its joins: its `join_accel` is above
/// `ratio` × `db`'s `frame_accel_p99` (never when the database has no p99).
pub fn rough_at_joins(
    step: &step_db::steps::StepRecord,
    db: &step_db::db::StepDatabase,
    ratio: f64,
) -> bool {
    let limit = ratio * db.frame_accel_p99;
    limit > 0.0 && step.join_accel > limit
}

/// The candidates of `candidates` whose steps are not rough at their joins
/// ([`rough_at_joins`]), unless their behaviour label would keep fewer than
/// [`MIN_SMOOTH_STEPS`] candidates for their action foot (then that group
/// keeps all of its own).
pub fn smooth_join_candidates(
    candidates: &CandidateSet,
    db: &step_db::db::StepDatabase,
    ratio: f64,
) -> CandidateSet {
    let rough = |st: &step_db::steps::StepRecord| rough_at_joins(st, db, ratio);
    let mut smooth: std::collections::HashMap<(StepLabel, Side), usize> = Default::default();
    for c in candidates.candidates().iter().filter(|c| !rough(&c.step)) {
        *smooth.entry((c.step.label, c.step.action)).or_default() += 1;
    }
    candidates.filtered(|st| {
        !rough(st) || smooth.get(&(st.label, st.action)).copied().unwrap_or(0) < MIN_SMOOTH_STEPS
    })
}

/// A database made ready for composing (built once, used by many jobs).
pub struct Composer {
    pub database: Database,
    pub candidates: CandidateSet,
    pub standing: Standing,
    /// Steps the look-ahead examines (from the walk → run graph).
    pub lookahead: usize,
}

impl Composer {
    /// Prepares `database`: candidate set (without the steps that are
    /// rough at their joins, [`smooth_join_candidates`] at
    /// [`ROUGH_JOIN_RATIO`]), standing pose, look-ahead.
    pub fn new(database: Database) -> Result<Composer, ComposeError> {
        let all =
            CandidateSet::from_database(&database.steps).map_err(|e| ComposeError::Stage {
                stage: "database",
                message: format!("`{}`: {e}", database.steps.set),
            })?;
        let candidates = smooth_join_candidates(&all, &database.steps, ROUGH_JOIN_RATIO);
        Composer::with_candidates(database, candidates)
    }

    /// Prepares a database whose candidate set is given (e.g. filtered).
    pub fn with_candidates(
        database: Database,
        candidates: CandidateSet,
    ) -> Result<Composer, ComposeError> {
        let standing = standing::find(&candidates).ok_or_else(|| ComposeError::Stage {
            stage: "database",
            message: format!(
                "`{}` has no step in which the character stands on both feet for 0.2 s; a standing pose is needed to start and end",
                database.steps.set
            ),
        })?;
        let lookahead = lookahead(&database.transitions);
        Ok(Composer {
            database,
            candidates,
            standing,
            lookahead,
        })
    }
}

/// One composition (fill, `validate()`, `run()`).
pub struct ComposeJob<'a> {
    pub footprints: &'a [Footprint],
    pub composer: &'a Composer,
    pub options: ComposeOptions,
    /// Stages of the caller's own in place of the composer's.
    pub stages: Stages<'a>,
}

/// Stages a caller puts in place of the composer's own, to run one of
/// their own through the whole pipeline without touching the others (each
/// `None`: the composer's). The composer checks what a swapped-in stage
/// returns before using it — one label per footprint, blended steps and a
/// cleaned clip on the database skeleton with finite values and the frames
/// the pipeline expects — and reports a stage that breaks that as a
/// [`ComposeError::Stage`] naming it (and the footprint), never a panic.
/// Stages are `Sync`, so a job can be shared by threads.
///
/// ```no_run
/// use blend::{BlendError, BlendSolver, LocalTarget, MousasSolver, Pool, Selection, Tolerance};
/// use composer::compose::{ComposeJob, Composer, Stages};
/// use composer::database::Database;
/// use step_db::footprint::FootprintFile;
///
/// /// The paper's solver under another name (a researcher's own would
/// /// choose its examples and weights here).
/// struct Mine(MousasSolver);
///
/// impl BlendSolver for Mine {
///     fn name(&self) -> &str {
///         "mine"
///     }
///     fn tolerance(&self) -> Tolerance {
///         self.0.tolerance()
///     }
///     fn select(&self, target: &LocalTarget, pool: &Pool<'_>) -> Result<Selection, BlendError> {
///         self.0.select(target, pool)
///     }
/// }
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let composer = Composer::new(Database::load("out/cmu-deepmimic.stepdb".as_ref())?)?;
/// let path = FootprintFile::read("examples/walk-run-walk.json".as_ref())?;
/// let mine = Mine(MousasSolver::default());
/// let mut job = ComposeJob::new(&path.footprints, &composer);
/// job.stages = Stages {
///     solver: Some(&mine),
///     ..Stages::default()
/// };
/// let composition = job.run()?;
/// assert_eq!(composition.report.solver, "mine");
/// # Ok(())
/// # }
/// ```
#[derive(Clone, Copy, Default)]
pub struct Stages<'a> {
    /// Recognition: one behaviour per footprint of the corrected sequence.
    /// Default: `patterns::PaperClassifier` with the composer's look-ahead.
    pub classifier: Option<&'a (dyn BehaviourClassifier + Sync)>,
    /// Transition planning between behaviours. Default: the database's
    /// transition graphs. Each behaviour's typical speed, which the plan
    /// starts from, is the database's either way.
    pub transitions: Option<&'a (dyn TransitionModel + Sync)>,
    /// Extraction and blending of each step. Default: the solver that
    /// [`ComposeOptions::solver`] names (which is then not used). The
    /// report's `solver` is this one's [`BlendSolver::name`].
    pub solver: Option<&'a (dyn BlendSolver + Sync)>,
    /// Footskate cleanup. Default: `footskate_ik::KovarCleaner` with
    /// [`ComposeOptions::footskate`] (which is then not used). The
    /// placement check after it measures what the stage did, as for the
    /// default.
    pub cleaner: Option<&'a (dyn FootskateCleaner + Sync)>,
}

impl std::fmt::Debug for Stages<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let own = |set: bool| if set { "swapped in" } else { "default" };
        f.debug_struct("Stages")
            .field("classifier", &own(self.classifier.is_some()))
            .field("transitions", &own(self.transitions.is_some()))
            .field("solver", &self.solver.map_or("default", |s| s.name()))
            .field("cleaner", &own(self.cleaner.is_some()))
            .finish()
    }
}

/// The frame times a clip from a stage may have (seconds): 10 kHz to 1 Hz.
const STAGE_FRAME_TIME_S: std::ops::RangeInclusive<f64> = 1e-4..=1.0;

/// What is wrong with `clip` for the pipeline (`None`: nothing): another
/// skeleton than `skeleton`, fewer than two frames, or other frames than
/// `frames` (count and frame time, when given), a frame time outside
/// [`STAGE_FRAME_TIME_S`], a non-finite value.
fn clip_problem(
    clip: &Clip,
    skeleton: &mocap_io::Skeleton,
    frames: Option<(usize, f64)>,
) -> Option<String> {
    let n = clip.frame_count();
    if clip.skeleton() != skeleton {
        return Some(format!(
            "a clip on another skeleton ({} joints; the database's has {})",
            clip.skeleton().joint_count(),
            skeleton.joint_count()
        ));
    }
    let dt = clip.frame_time();
    match frames {
        Some((want, _)) if n != want => return Some(format!("{n} frames for {want}")),
        Some((_, want)) if (dt - want).abs() > 1e-9 * want => {
            return Some(format!("a frame time of {dt} s for {want} s"));
        }
        None if n < 2 => return Some(format!("a clip of {n} frames (at least 2 needed)")),
        None if !STAGE_FRAME_TIME_S.contains(&dt) => {
            return Some(format!(
                "a frame time of {dt} s (expected {} to {} s)",
                STAGE_FRAME_TIME_S.start(),
                STAGE_FRAME_TIME_S.end()
            ));
        }
        _ => {}
    }
    (0..n)
        .find(|&f| {
            !(clip.frame_translations(f).iter().all(|t| t.is_finite())
                && clip.frame_rotations(f).iter().all(|q| q.is_finite()))
        })
        .map(|f| format!("a non-finite joint translation or rotation at frame {f}"))
}

/// What is wrong with a blended step for the pipeline (`None`: nothing):
/// its clip ([`clip_problem`]), a lift-off after its touch-down or a
/// touch-down after its last frame, per-frame sole heights of another
/// length, contacts counted over other frames, a carrier joint it does not
/// have.
fn step_problem(step: &blend::BlendedStep, skeleton: &mocap_io::Skeleton) -> Option<String> {
    if let Some(p) = clip_problem(&step.clip, skeleton, None) {
        return Some(p);
    }
    let n = step.clip.frame_count();
    if step.liftoff > step.touchdown || step.touchdown >= n {
        return Some(format!(
            "lift-off at frame {} and touch-down at {} in {n} frames",
            step.liftoff, step.touchdown
        ));
    }
    if step.action_sole_height.len() != n || step.support_sole_height.len() != n {
        return Some(format!(
            "sole heights for {} and {} frames of {n}",
            step.action_sole_height.len(),
            step.support_sole_height.len()
        ));
    }
    if step.contacts.frames != n {
        return Some(format!(
            "contacts over {} frames of {n}",
            step.contacts.frames
        ));
    }
    if step.carrier.0 >= skeleton.joint_count() || !step.carrier.1.is_finite() {
        return Some(format!(
            "carrier joint {} of {}",
            step.carrier.0,
            skeleton.joint_count()
        ));
    }
    None
}

/// The result: the clip and its report.
pub struct Composition {
    pub clip: Clip,
    pub report: Report,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1000.0
}

fn to_blend(f: &Footprint) -> blend::Footprint {
    blend::Footprint::new(f.position(), f.heading_deg)
}

/// The report's list of what a blend used, heaviest first: the database's
/// records of the step ids the solver names (independent of which
/// candidate set, full or filtered, it chose them from).
fn sources_of(selection: &blend::Selection, db: &step_db::db::StepDatabase) -> Vec<SourceStep> {
    let mut out: Vec<SourceStep> = selection
        .examples
        .iter()
        .filter_map(|e| {
            let st = db.steps.get(e.step).filter(|st| st.id == e.step)?;
            Some(SourceStep {
                step: st.id,
                clip: st.clip.clone(),
                frames: [st.frames.start, st.frames.end],
                mirrored: st.mirrored,
                weight: e.weight,
            })
        })
        .collect();
    out.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    out
}

fn is_stair(l: StepLabel) -> bool {
    matches!(l, StepLabel::StairUp | StepLabel::StairDown)
}

/// What a behaviour without examples (or whose blends lack a stance they
/// need, see `ComposeJob::run`) is blended from, in order: other jumps for a jump, running for
/// a leap, the other gait family for walking and running (stairs are
/// adapted walking steps, see the module docs).
fn substitutes(l: StepLabel) -> &'static [StepLabel] {
    use StepLabel::*;
    match l {
        Hop => &[JumpOneFoot, JumpLandOneFoot, JumpTwoFeet, Run],
        JumpOneFoot => &[JumpLandOneFoot, JumpTwoFeet, Leap, Run],
        JumpLandOneFoot => &[JumpOneFoot, JumpTwoFeet, Leap, Run],
        JumpTwoFeet => &[JumpOneFoot, JumpLandOneFoot, Hop, Walk],
        Leap => &[Run, RunTurn],
        Run | RunTurn => &[Walk],
        Walk | WalkTurn | WalkBack | SideStep | Stand | StairUp | StairDown => &[Run],
    }
}

/// Whether a path that begins in motion with a step blended as `l` begins
/// at that step's lift-off (a run; see `ComposeJob::run`), not at its first
/// frame. `eval::held_out` cuts the real clip's span the same way.
pub fn begins_at_liftoff(l: StepLabel) -> bool {
    Behaviour::of_label(l) == Behaviour::Run
}

fn has_flight(l: StepLabel) -> bool {
    Behaviour::of_label(l) == Behaviour::Jump || l == StepLabel::Leap
}

/// Per output frame and foot (left, right): the foot is on the ground in
/// its step's blend but stands on no footprint there (a hop's free foot put
/// down by a substitute's examples, a foot that lands beyond reach of its
/// footprint). `step_offset` is the number of segments before the first
/// step (the standing start); `contacts` are the steps' contacts.
fn free_contacts(
    stitched: &stitch::Stitched,
    segments: &[Segment],
    step_offset: usize,
    contacts: &[&[[bool; 2]]],
) -> Vec<[bool; 2]> {
    let n = stitched.planted.len();
    let mut free = vec![[false; 2]; n];
    for (i, contact) in contacts.iter().enumerate() {
        let si = i + step_offset;
        let Some(seg) = segments.get(si) else {
            continue;
        };
        for (out, fr) in stitched.frames_of(si).zip(seg.first..) {
            let (Some(c), Some(p)) = (contact.get(fr), seg.planted.get(fr)) else {
                break;
            };
            for k in 0..2 {
                free[out][k] = c[k] && p[k].is_none();
            }
        }
    }
    free
}

/// Plant constraints for the runs of free contacts ([`free_contacts`]) of
/// at least two frames — Kovar et al.'s plants, for contacts no footprint
/// covers. A run right after (or before) a plant of that foot on a
/// footprint stays on (is already on) that footprint; any other is held
/// where the stitched motion puts it (the mean ankle position and heading
/// over the run), at the height of the foot's nearest plant in time (the
/// highest such over the run; the other foot's when it has none).
fn free_plants(
    free: &[[bool; 2]],
    planted: &[[Option<usize>; 2]],
    tracks: &FootTracks,
    f: &[Footprint],
) -> Vec<PlantConstraint> {
    let n = free.len();
    // Per foot and frame, the ground of that foot's plant nearest in time
    // (the cleanup's rule for a swinging foot's ground).
    let nearest = [0, 1].map(|k| {
        let grounds: Vec<Option<f64>> = planted
            .iter()
            .map(|r| r[k].map(|idx| f[idx].position[1]))
            .collect();
        nearest_plant(&grounds)
    });
    // ... else of the other foot's.
    let ground_at = |fr: usize, k: usize| {
        nearest[k][fr]
            .or(nearest[1 - k][fr])
            .map_or(0.0, |(_, y)| y)
    };
    let mut out = Vec::new();
    for side in [Side::Left, Side::Right] {
        let k = side_index(side);
        let track = tracks.foot(side);
        let mut fr = 0;
        while fr < n {
            if !free[fr][k] {
                fr += 1;
                continue;
            }
            let a = fr;
            while fr < n && free[fr][k] {
                fr += 1;
            }
            let b = fr - 1;
            if b == a {
                continue;
            }
            let len = (b - a + 1) as f64;
            let (mut ankle, mut dir) = (DVec3::ZERO, DVec3::ZERO);
            for x in a..=b {
                ankle += track.ankle[x] / len;
                dir += (track.toe[x] - track.ankle[x])
                    .with_y(0.0)
                    .normalize_or_zero();
            }
            // Right after (or before) a plant on a footprint, the foot is
            // still (already) on that footprint.
            let next_to = a
                .checked_sub(1)
                .and_then(|x| planted[x][k])
                .or_else(|| planted.get(b + 1).and_then(|r| r[k]));
            let (position, heading_deg) = match next_to {
                Some(idx) => (f[idx].position(), f[idx].heading_deg),
                None => (
                    // (The highest over the run, so that no frame of it is
                    // below the ground its swing is measured against.)
                    DVec3::new(
                        ankle.x,
                        (a..=b)
                            .map(|x| ground_at(x, k))
                            .fold(f64::NEG_INFINITY, f64::max),
                        ankle.z,
                    ),
                    yaw_deg(dir).unwrap_or(0.0),
                ),
            };
            out.push(PlantConstraint {
                foot: side,
                first_frame: a,
                last_frame: b,
                position,
                heading_deg,
            });
        }
    }
    out
}

/// Two footprints of different feet that a person stands on: side by
/// side (at most 0.3 m apart along their mean heading, 0.05–0.6 m across)
/// and at about one height (within 5 cm).
pub fn is_stance(a: &Footprint, b: &Footprint) -> bool {
    let h = mocap_io::geometry::heading_dir(mean_heading(a.heading_deg, b.heading_deg));
    let d = b.position() - a.position();
    let along = (d.x * h.x + d.z * h.z).abs();
    let across = (d.x * h.z - d.z * h.x).abs();
    a.foot != b.foot && along <= 0.3 && (0.05..=0.6).contains(&across) && d.y.abs() <= 0.05
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl ComposeJob<'_> {
    pub fn new<'a>(footprints: &'a [Footprint], composer: &'a Composer) -> ComposeJob<'a> {
        ComposeJob {
            footprints,
            composer,
            options: ComposeOptions::default(),
            stages: Stages::default(),
        }
    }

    /// Checks the options and the footprints' numbers (reachability is the
    /// correction stage's business).
    pub fn validate(&self) -> Result<(), ComposeError> {
        self.options.validate_for(&self.stages)?;
        patterns::correct::validate(self.footprints)?;
        let f = self.footprints;
        if f.len() >= 2 && f[0].foot == f[1].foot {
            return Err(ComposeError::Footprints {
                index: Some(1),
                message: "the first two footprints must be one of each foot (where the character stands at the start)".into(),
            });
        }
        Ok(())
    }

    /// Composes.
    pub fn run(&self) -> Result<Composition, ComposeError> {
        let total = Instant::now();
        self.validate()?;
        let comp = self.composer;
        let db = &comp.database;
        let rig = comp.candidates.rig();
        let mut timings = Vec::new();

        let t = Instant::now();
        let corrected = correct(self.footprints, &db.patterns, self.options.correction)?;
        let f = &corrected.footprints;
        timings.push(("correct", ms(t)));

        let t = Instant::now();
        let paper = PaperClassifier {
            lookahead: comp.lookahead,
        };
        let classifier: &dyn BehaviourClassifier = self.stages.classifier.unwrap_or(&paper);
        let labels: Vec<Classification> =
            classifier
                .classify(f, &db.patterns)
                .map_err(|e| ComposeError::Stage {
                    stage: "recognition",
                    message: e.to_string(),
                })?;
        let steps = plan_steps(f, &labels)?;
        timings.push(("recognise", ms(t)));

        let t = Instant::now();
        let behaviours: Vec<Behaviour> = labels
            .iter()
            .map(|c| Behaviour::of_label(c.label))
            .collect();
        let model: &dyn TransitionModel = self.stages.transitions.unwrap_or(&db.transitions);
        // Behaviours the data has no steps of: standing has speed 0,
        // adapted stairs walk, a leap without examples is a long running step.
        let speed_of = |b: Behaviour| match db.transitions.typical_speed(b) {
            Err(_) if b == Behaviour::Stand => Ok(0.0),
            Err(_) if b == Behaviour::Stairs => db.transitions.typical_speed(Behaviour::Walk),
            Err(_) if b == Behaviour::Leap => db.transitions.typical_speed(Behaviour::Run),
            other => other,
        };
        let (profile, base, speed_note) = match speed_profile(model, &behaviours, &speed_of) {
            Ok(p) => {
                let base: Vec<f64> = behaviours
                    .iter()
                    .map(|&b| speed_of(b).unwrap_or(0.0))
                    .collect();
                (Some(p), base, None)
            }
            Err(e) => (
                None,
                Vec::new(),
                Some(format!(
                    "no speed plan, steps keep their blended timing: {e}"
                )),
            ),
        };
        timings.push(("plan_speeds", ms(t)));

        // Blend every step.
        let t = Instant::now();
        let named: Box<dyn BlendSolver + Send + Sync>;
        let solver: &dyn BlendSolver = match self.stages.solver {
            Some(s) => s,
            None => {
                named = solver_by_name(&self.options.solver).map_err(|e| ComposeError::Stage {
                    stage: "options",
                    message: e.to_string(),
                })?;
                named.as_ref()
            }
        };
        let skeleton = &rig.skeleton;
        let stair_data = comp
            .candidates
            .counts()
            .iter()
            .any(|(l, _, n)| is_stair(*l) && *n > 0);
        let carrier = rig.carrier();
        let stair_min = self
            .options
            .stair_min_m
            .unwrap_or(db.patterns.height.stair_threshold);
        let mut timed: Vec<Timed> = Vec::with_capacity(steps.len());
        // Per step, the behaviour it was blended as.
        let mut blended: Vec<StepLabel> = Vec::with_capacity(steps.len());
        let mut notes: Vec<String> = Vec::new();
        let mut step_reports: Vec<StepReport> = Vec::with_capacity(steps.len());
        // Examples that start standing on their action foot, for steps
        // that leave a footprint the previous step landed on (a two-feet
        // landing, a hop) and for runs that set off from a standing foot
        // (built on first use).
        let landing_stance = self.options.landing_stance_s;
        let mut landed_candidates: Option<CandidateSet> = None;
        let mut landed_on: [Option<usize>; 2] = [None, None];
        // A run that sets off from a foot that stands (after a walking,
        // stair or standing step) begins with that foot's push-off, which
        // running steps (they start in the flight) do not have.
        let mut stood = false;
        for s in &steps {
            let support = &f[s.support];
            let just_landed = landed_on.contains(&Some(s.start));
            landed_on = [Some(s.end), s.also];
            let rise = f[s.end].position[1] - support.position[1];
            let mut label = s.label;
            let mut adapted = false;
            if is_stair(label) && !stair_data {
                label = StepLabel::Walk;
                adapted = true;
            } else if !is_stair(label) && !has_flight(label) && rise.abs() >= stair_min {
                adapted = true;
            }
            let target = TargetStep {
                action: s.action,
                support: to_blend(support),
                start: to_blend(&f[s.start]),
                end: to_blend(&f[s.end]),
                behaviour: label,
            };
            // A behaviour the database has no example of is blended from
            // the closest one it has that lands near its footprint
            // (`substitute_miss_m`; reported as `blended_as`).
            let mut first_error = None;
            // A blend whose support foot never comes down before the
            // touch-down would leave the support footprint unstood (its
            // examples' timings, extrapolated by negative weights, can
            // collapse the stance to nothing), as would one that lifts a
            // foot that has just landed at once (running examples start in
            // the flight). Such a result is kept only if no other candidate
            // set or substitute behaviour does better.
            let support_side = support.foot;
            let stands = |b: &blend::BlendedStep| {
                (0..b.touchdown.min(b.clip.frame_count()))
                    .any(|fr| b.contacts.in_contact(support_side, fr))
                    && (!just_landed || b.contacts.in_contact(s.action, 0))
            };
            // (behaviour blended as, result): the first that stands, else the
            // first that does not. A substitute behaviour must also land
            // within `substitute_miss_m` of the footprint; if none does, the
            // one that lands closest is taken.
            let mut chosen: Option<(StepLabel, blend::BlendResult)> = None;
            let mut unsupported = None;
            'labels: for &l in std::iter::once(&label).chain(substitutes(label)) {
                // Decided per behaviour tried: a run substituted by a walk
                // is a walk.
                // A run that sets off from a foot on the ground (one that
                // stood, or has just landed) takes the running examples
                // that start on it when there are three.
                let sets_off_running =
                    (stood || just_landed) && Behaviour::of_label(l) == Behaviour::Run;
                let least = if sets_off_running { 3 } else { 8 };
                let landed = if landing_stance > 0.0 && (just_landed || sets_off_running) {
                    Some(&*landed_candidates.get_or_insert_with(|| {
                        comp.candidates.filtered(|st| {
                            let k =
                                (landing_stance / st.motion.frame_time).round().max(1.0) as usize;
                            st.label != StepLabel::Stand
                                && (0..k).all(|fr| st.contacts.in_contact(st.action, fr))
                        })
                    }))
                } else {
                    None
                };
                let landed_pool = landed.map_or(0, |c| {
                    c.pool(l, s.action, self.options.blend.labels)
                        .map_or(0, |p| p.len())
                });
                // The examples that start on the action foot when there are
                // enough of them, else the whole set; then (if the blend
                // has no stance where it needs one) the whole set, and those
                // examples however few.
                let sets = if landed_pool >= least {
                    [landed, Some(&comp.candidates)]
                } else {
                    [
                        Some(&comp.candidates),
                        landed.filter(|_| just_landed && landed_pool > 0),
                    ]
                };
                for candidates in sets.into_iter().flatten() {
                    let mut job = BlendJob::new(
                        TargetStep {
                            behaviour: l,
                            ..target
                        },
                        candidates,
                    );
                    job.options = self.options.blend;
                    let run = job.run(solver);
                    if let Ok(r) = &run
                        && let Some(p) = step_problem(&r.step, skeleton)
                    {
                        return Err(ComposeError::Stage {
                            stage: "blend",
                            message: format!(
                                "step to footprint {} (corrected sequence): solver `{}` returned {p}",
                                s.end,
                                solver.name()
                            ),
                        });
                    }
                    match run {
                        Ok(r) if stands(&r.step) => {
                            let miss = r.residual.ankle_m;
                            if chosen
                                .as_ref()
                                .is_none_or(|(_, c)| miss < c.residual.ankle_m)
                            {
                                chosen = Some((l, r));
                            }
                            if l == label || miss <= self.options.substitute_miss_m {
                                break 'labels;
                            }
                        }
                        Ok(r) => {
                            unsupported.get_or_insert((l, r));
                        }
                        Err(e @ BlendError::NoCandidates { .. }) => {
                            first_error.get_or_insert(e);
                        }
                        Err(source) => {
                            return Err(ComposeError::Blend {
                                index: s.end,
                                source,
                            });
                        }
                    }
                }
            }
            let Some((l, mut result)) = chosen.or(unsupported) else {
                return Err(ComposeError::Blend {
                    index: s.end,
                    source: first_error.unwrap_or(BlendError::EmptyCandidates),
                });
            };
            label = l;
            let sources = sources_of(&result.selection, &db.steps);
            // What was blended, not what was planned, leaves the foot
            // standing or not.
            stood = matches!(
                Behaviour::of_label(label),
                Behaviour::Walk | Behaviour::Stairs | Behaviour::Stand
            );
            // Swing clearance is a refinement: a step it cannot lift keeps
            // the blend's own swing, with a note.
            if self.options.swing_clearance {
                match clearance::lift_swing(&result.step, &rig.feet) {
                    Ok(Some((clip, _))) => result.step.clip = clip,
                    Ok(None) => {}
                    Err(m) => notes.push(format!(
                        "step to footprint {}: swing clearance skipped ({m}); the blend's own swing is kept",
                        s.end
                    )),
                }
            }
            // The body travels a share of what the blend misses (a target
            // beyond its examples), so the next step finds it there.
            let carried = warp::carry_miss(&mut result, self.options.landing_warp).length();
            let b = &result.step;
            let mut clip = b.to_world(&target.support);
            let frames = clip.frame_count();
            let contact: Vec<[bool; 2]> = (0..frames)
                .map(|fr| {
                    [
                        b.contacts.in_contact(Side::Left, fr),
                        b.contacts.in_contact(Side::Right, fr),
                    ]
                })
                .collect();
            if adapted && rise.abs() > 1e-9 {
                // The pelvis follows the height change during the swing.
                let (a, z) = (b.liftoff as f64, b.touchdown.max(b.liftoff + 1) as f64);
                for fr in 0..frames {
                    let u = ((fr as f64 - a) / (0.7 * (z - a))).clamp(0.0, 1.0);
                    let (tr, _) = clip.frame_mut(fr);
                    tr[carrier].y += rise * smoothstep(u);
                }
            }
            let mut step = Timed {
                clip,
                contact,
                liftoff: b.liftoff,
                touchdown: b.touchdown,
                flights: b.flights.clone(),
            };
            // Time scaling inside transition windows.
            let mut scale = 1.0;
            if let Some(p) = &profile {
                let (target_v, own_v) = (p[s.end], base[s.end]);
                let in_window = (target_v - own_v).abs() > 1e-6;
                if in_window && !has_flight(label) && target_v > 0.05 && step.touchdown > 0 {
                    let c0 = step.clip.frame_translations(0)[carrier];
                    let c1 = step.clip.frame_translations(step.touchdown)[carrier];
                    let d = (c1 - c0).with_y(0.0).length();
                    let blended_v = d / (step.touchdown as f64 * step.clip.frame_time());
                    let (lo, hi) = if Behaviour::of_label(label) == Behaviour::Run {
                        self.options.run_time_scale
                    } else {
                        self.options.time_scale
                    };
                    scale = (blended_v / target_v).clamp(lo, hi);
                    step = retime(&step, scale).map_err(|m| ComposeError::Stage {
                        stage: "time scaling",
                        message: format!("step to footprint {}: {m}", s.end),
                    })?;
                }
            }
            step_reports.push(StepReport {
                footprint: s.end,
                also: s.also,
                support: s.support,
                start: s.start,
                behaviour: s.label.name().to_owned(),
                blended_as: label.name().to_owned(),
                adapted,
                solver: result.solver.clone(),
                enclosed: result.selection.enclosed,
                examples: result.selection.examples.len(),
                sources,
                blend_ankle_error_m: result.residual.ankle_m,
                blend_heading_error_deg: result.residual.heading_deg,
                carried_m: carried,
                target_speed_m_s: profile.as_ref().map(|p| p[s.end]),
                time_scale: scale,
                first_frame: 0,
                frames: step.touchdown,
            });
            timed.push(step);
            blended.push(label);
        }
        timings.push(("blend", ms(t)));

        // Segments: stand, steps, stand.
        let t = Instant::now();
        let first_of = |side: Side| f.iter().position(|x| x.foot == side);
        let last_of = |side: Side| f.iter().rposition(|x| x.foot == side);
        let (Some(l0), Some(r0), Some(l1), Some(r1)) = (
            first_of(Side::Left),
            first_of(Side::Right),
            last_of(Side::Left),
            last_of(Side::Right),
        ) else {
            return Err(ComposeError::Footprints {
                index: None,
                message: "both feet need a footprint".into(),
            });
        };
        let stand_at = |l: usize, r: usize| {
            let centre = (f[l].position() + f[r].position()) / 2.0;
            let heading = mean_heading(f[l].heading_deg, f[r].heading_deg);
            comp.standing
                .placed(rig, centre, heading)
                .map_err(|m| ComposeError::Stage {
                    stage: "standing pose",
                    message: m,
                })
        };
        // A path that begins (ends) with the feet side by side begins
        // (ends) standing; one that begins mid-stride, like a footprint
        // list taken from a clip of running, begins in motion with its
        // first step (a run: from its lift-off) and ends with its last
        // step's landing.
        let stands_start = steps.is_empty() || is_stance(&f[l0], &f[r0]);
        let stands_end = steps.is_empty() || is_stance(&f[l1], &f[r1]);
        let mut segments = Vec::with_capacity(timed.len() + 2);
        if stands_start {
            let start = stand_at(l0, r0)?;
            let sf = start.frame_count();
            segments.push(Segment {
                first: 0,
                emit: if steps.is_empty() {
                    sf
                } else {
                    sf.saturating_sub(1).max(1).min(sf)
                },
                clip: start,
                half_life_s: self.options.stand_half_life_s,
                planted: vec![[Some(l0), Some(r0)]; sf],
            });
        }
        let last_before = |k: usize, side: Side| (0..k).rev().find(|&j| f[j].foot == side);
        // Thigh plus shank (the rest offsets of ankle and knee, as the IK
        // chains take them), the longer leg.
        let leg_length = [rig.feet.left.ankle, rig.feet.right.ankle]
            .map(|ankle| {
                let joints = rig.skeleton.joints();
                let knee = joints[ankle].parent;
                joints[ankle].offset.length() + knee.map_or(0.0, |k| joints[k].offset.length())
            })
            .into_iter()
            .fold(0.0, f64::max);
        for (i, (s, step)) in steps.iter().zip(&timed).enumerate() {
            let frames = step.clip.frame_count();
            let other = s.action.other();
            let main_flight_end = step
                .flights
                .iter()
                .filter(|fl| fl.start >= step.liftoff)
                .map(|fl| fl.end)
                .max();
            let other_fp = if s.is_hop() {
                None
            } else {
                last_before(s.end, other)
            };
            // Before lift-off the action foot stands on its start footprint,
            // unless it is not on it at the join (it left it in an earlier
            // flight, or was held up while the other foot hopped) and the
            // blend, whose examples start in double support, puts it more
            // than a leg's length away: a plant there would pin it out of
            // reach, so it stays in the air. Measured on random paths with
            // hops, leaps and strides of 0–3 m (1,000 on cmu-deepmimic, 500
            // on bandai-namco), with the rule for the other foot below:
            // paths with a footprint more than 5 mm from its planted ankle
            // 375 → 71 and 85 → 24; the held-out table is unchanged. Should
            // this leave a footprint never stood on, the placement check
            // names it (keeping the plant when the footprint has not been
            // stood on yet was measured: paths with a footprint not
            // reached 168 → 205 of the 1,000).
            let beyond_reach = |side: Side, fr: usize, footprint: usize| {
                let mut pose = mocap_io::fk::Pose::for_skeleton(step.clip.skeleton());
                pose.compute(&step.clip, fr.min(frames - 1));
                let ankle = pose.positions[rig.feet.side(side).ankle];
                horizontal(ankle - f[footprint].position()) > leg_length
            };
            // On it at the join or the frame before (a hop lands on its
            // start at the join itself).
            let airborne = segments.last().is_some_and(|p| {
                let at = |fr: usize| p.planted[fr.min(p.planted.len() - 1)][side_index(s.action)];
                at(p.emit.saturating_sub(1)) != Some(s.start) && at(p.emit) != Some(s.start)
            });
            let on_start = !(airborne
                && step.liftoff > 0
                && beyond_reach(s.action, step.liftoff - 1, s.start));
            // Likewise the other foot, when it first comes down after the
            // step's flight farther than a leg's length from its last
            // footprint (a long one-foot jump's trailing foot): it lands
            // somewhere new, where no footprint asks it to stand.
            let other_left = match (main_flight_end, other_fp) {
                (Some(e), Some(o)) => ((e + 1)..frames)
                    .find(|&fr| step.contact[fr][side_index(other)])
                    .is_some_and(|fr| beyond_reach(other, fr, o)),
                _ => false,
            };
            // The join: the moment the previous step's action foot touches
            // down, i.e. its first contact in this step (frame 0 when the
            // step starts in double support; later for a running step,
            // which starts in the flight). That foot is this step's support,
            // except after a two-feet landing, where it may be this step's
            // action foot (then the join is at frame 0).
            let landed = match i.checked_sub(1).map(|j| steps[j].action) {
                Some(side) => side,
                None => {
                    if s.is_hop() {
                        s.action
                    } else {
                        other
                    }
                }
            };
            let join = (0..step.touchdown.min(frames))
                .find(|&fr| step.contact[fr][side_index(landed)])
                .unwrap_or(0);
            // After a two-feet landing the other foot has just come down on
            // its footprint. A step whose blend never puts it down (a hop on
            // the other foot: hop examples hold the free foot up) would
            // leave that footprint unstood, so it stands there for
            // `landing_stance_s` from the join.
            let never_down =
                !(0..step.touchdown.min(frames)).any(|fr| step.contact[fr][side_index(other)]);
            let landed_other = i.checked_sub(1).filter(|_| never_down).and_then(|j| {
                let p = &steps[j];
                p.also?;
                [Some(p.end), p.also]
                    .into_iter()
                    .flatten()
                    .find(|&k| f[k].foot == other)
            });
            let hold_until =
                join + (self.options.landing_stance_s / step.clip.frame_time()).round() as usize;
            let planted = (0..frames)
                .map(|fr| {
                    let mut row = [None, None];
                    if let Some(k) = landed_other
                        && fr < hold_until
                        && !step.contact[fr][side_index(other)]
                    {
                        row[side_index(other)] = Some(k);
                    }
                    if step.contact[fr][side_index(s.action)] {
                        row[side_index(s.action)] = if fr < step.liftoff {
                            on_start.then_some(s.start)
                        } else if fr >= step.touchdown {
                            Some(s.end)
                        } else {
                            None
                        };
                    }
                    if step.contact[fr][side_index(other)] {
                        // The other foot of a two-feet landing has landed
                        // once the step's own flight (after the action
                        // foot's lift-off) is over.
                        let landed = main_flight_end.is_some_and(|e| fr > e);
                        row[side_index(other)] = match (s.also, landed) {
                            (Some(a), true) => Some(a),
                            (None, true) if other_left => None,
                            _ => other_fp,
                        };
                    }
                    row
                })
                .collect();
            let first = if segments.is_empty() {
                // A path that begins in motion with a run begins at the
                // run's lift-off: before it, the blend has squeezed the
                // examples' different stretches of stance before their
                // toe-off (0 to several frames each) into its own one or
                // two, a kick in the first frames. Measured leave-one-clip-
                // out: the largest joint acceleration of 127_16 378 → 136
                // mm/frame², of 127_10 298 → 114; skating ≤ the real clip
                // 52 → 53 of 63 (08_07 0.440 → 0.375, real 0.378), mean
                // skating 0.301 → 0.292 (`eval` starts the real clip's span
                // at its lift-off too). Walks keep their double support.
                if begins_at_liftoff(blended[i]) {
                    step.liftoff.min(step.touchdown.saturating_sub(1))
                } else {
                    0
                }
            } else {
                join
            };
            let last = i + 1 == steps.len() && !stands_end;
            let emit = if last {
                frames
            } else {
                // Never `clamp` with lo > hi (it panics).
                let hi = frames.saturating_sub(1).max(1);
                step.touchdown.clamp((first + 1).min(hi), hi)
            };
            step_reports[i].frames = emit.saturating_sub(first);
            segments.push(Segment {
                first,
                clip: step.clip.clone(),
                emit,
                half_life_s: if i == 0 {
                    self.options.stand_half_life_s
                } else {
                    self.options.step_half_life_s
                },
                planted,
            });
        }
        if stands_end && !steps.is_empty() {
            let end = stand_at(l1, r1)?;
            let ef = end.frame_count();
            segments.push(Segment {
                first: 0,
                emit: ef,
                clip: end,
                half_life_s: self.options.stand_half_life_s,
                planted: vec![[Some(l1), Some(r1)]; ef],
            });
        }
        let mut stitched = stitch(&segments).map_err(|m| ComposeError::Stage {
            stage: "stitching",
            message: m,
        })?;
        // The joins' offsets must not lower a swinging foot below where its
        // own step swings it. A refinement, like the steps' swing
        // clearance: if it cannot be done, the joined swings are kept.
        if self.options.swing_clearance {
            match clearance::keep_swing_heights(&stitched, &segments, &db.steps.feet) {
                Ok(Some((clip, _))) => stitched.clip = clip,
                Ok(None) => {}
                Err(m) => notes.push(format!(
                    "swing heights after the joins skipped ({m}); the joined swings are kept"
                )),
            }
        }
        for (i, r) in step_reports.iter_mut().enumerate() {
            r.first_frame = stitched.starts[i + usize::from(stands_start)];
        }
        timings.push(("stitch", ms(t)));

        // Plant constraints: runs of frames with a foot on one footprint.
        let mut constraints: Vec<(usize, PlantConstraint)> = Vec::new();
        // Frames in which a step's foot is on the ground where no footprint
        // asks it to stand (see `free_plants`).
        let contacts: Vec<&[[bool; 2]]> = timed.iter().map(|t| t.contact.as_slice()).collect();
        let free = free_contacts(&stitched, &segments, usize::from(stands_start), &contacts);
        for side in [Side::Left, Side::Right] {
            let si = side_index(side);
            let mut run: Option<(usize, usize, usize)> = None;
            let flush = |run: Option<(usize, usize, usize)>,
                         out: &mut Vec<(usize, PlantConstraint)>| {
                if let Some((idx, a, b)) = run {
                    out.push((
                        idx,
                        PlantConstraint {
                            foot: side,
                            first_frame: a,
                            last_frame: b,
                            position: f[idx].position(),
                            heading_deg: f[idx].heading_deg,
                        },
                    ));
                }
            };
            for (fr, row) in stitched.planted.iter().enumerate() {
                match (row[si], run) {
                    (Some(idx), Some((ri, a, _))) if ri == idx => run = Some((ri, a, fr)),
                    (Some(idx), _) => {
                        flush(run.take(), &mut constraints);
                        run = Some((idx, fr, fr));
                    }
                    (None, _) => flush(run.take(), &mut constraints),
                }
            }
            flush(run, &mut constraints);
        }
        let feet = db.steps.feet;
        // A plant holds the ankle; while the foot rolls onto its toe (the
        // contact goes on, the ankle already travels) pinning the ankle
        // would hold it back and release it with a jerk. So each plant ends
        // at the last frame in which the stitched motion's ankle moves
        // horizontally slower than `plant_speed_m_s`, releasing at most
        // `plant_trim_max_share` of it. Likewise a plant starts once the
        // ankle has slowed below that speed, at most `plant_start_trim_s`
        // late: a join at a touch-down carries the landing foot's speed on
        // for about the join's half-life, and pinning it at once stops it
        // in one frame.
        let raw_positions = mocap_io::fk::ClipPositions::compute(&stitched.clip);
        let mut free_constraints =
            if self.options.hold_free_contacts && free.iter().any(|r| r[0] || r[1]) {
                let tracks =
                    FootTracks::from_positions(&raw_positions, &feet, stitched.clip.frame_time())
                        .map_err(|e| ComposeError::Stage {
                        stage: "footskate cleanup",
                        message: e.to_string(),
                    })?;
                free_plants(&free, &stitched.planted, &tracks, f)
            } else {
                Vec::new()
            };
        let dt = stitched.clip.frame_time();
        let vmax = self.options.plant_speed_m_s;
        let start_trim = (self.options.plant_start_trim_s / dt).round() as usize;
        for c in constraints
            .iter_mut()
            .map(|(_, c)| c)
            .chain(free_constraints.iter_mut())
        {
            let ankle = match c.foot {
                Side::Left => feet.left.ankle,
                Side::Right => feet.right.ankle,
            };
            let speed = |f: usize| {
                horizontal(raw_positions.joint(f + 1, ankle) - raw_positions.joint(f, ankle)) / dt
            };
            let len = c.last_frame - c.first_frame + 1;
            let trim = (len as f64 * self.options.plant_trim_max_share).floor() as usize;
            let floor = c.last_frame - trim.min(len - 1);
            while c.last_frame > floor && speed(c.last_frame - 1) > vmax {
                c.last_frame -= 1;
            }
            // The landing foot carried on by the join's inertialization.
            let mut late = 0;
            while late < start_trim && c.first_frame < c.last_frame && speed(c.first_frame) > vmax {
                c.first_frame += 1;
                late += 1;
            }
        }
        let t = Instant::now();
        let clip = if self.options.cleanup {
            let list: Vec<PlantConstraint> = constraints
                .iter()
                .map(|(_, c)| *c)
                .chain(free_constraints.iter().copied())
                .collect();
            let kovar = KovarCleaner::new(self.options.footskate);
            let cleaner: &dyn FootskateCleaner = self.stages.cleaner.unwrap_or(&kovar);
            let cleaned = cleaner
                .clean(&stitched.clip, &feet, &list)
                .map_err(|e| ComposeError::Stage {
                    stage: "footskate cleanup",
                    message: e.to_string(),
                })?
                .clip;
            let frames = (stitched.clip.frame_count(), stitched.clip.frame_time());
            if let Some(p) = clip_problem(&cleaned, stitched.clip.skeleton(), Some(frames)) {
                return Err(ComposeError::Stage {
                    stage: "footskate cleanup",
                    message: format!("the cleaner returned {p}"),
                });
            }
            cleaned
        } else {
            stitched.clip
        };
        // The motion on the root, for readers that disagree about position
        // channels on other joints (see `portable`).
        let clip = portable::portable(&clip, carrier).map_err(|m| ComposeError::Stage {
            stage: "output",
            message: m,
        })?;
        timings.push(("cleanup", ms(t)));

        let t = Instant::now();
        let tracks = FootTracks::from_clip(&clip, &feet).map_err(|e| ComposeError::Stage {
            stage: "report",
            message: e.to_string(),
        })?;
        let mut footprints: Vec<FootprintReport> = f
            .iter()
            .enumerate()
            .map(|(i, fp)| FootprintReport::new(i, fp, &labels[i], &corrected, self.footprints))
            .collect();
        for (idx, c) in &constraints {
            let m = plant_metrics(&tracks, c).map_err(|e| ComposeError::Stage {
                stage: "report",
                message: e.to_string(),
            })?;
            footprints[*idx].add_plant(c.first_frame, c.last_frame, &m);
        }
        for r in &mut footprints {
            r.finish();
        }
        for s in &step_reports {
            if s.adapted {
                footprints[s.footprint].adapted = true;
            }
        }
        if self.options.cleanup {
            let tolerance_m = self.options.placement_tolerance_m;
            for fp in &footprints {
                let distance_m = match fp.max_placement_error_m {
                    Some(d) if d > tolerance_m => Some(d),
                    Some(_) => continue,
                    None if report::may_be_unplanted(&footprints, fp.index, stands_start) => {
                        continue;
                    }
                    None => None,
                };
                let blend_miss_m = step_reports
                    .iter()
                    .find(|s| s.footprint == fp.index)
                    .map(|s| s.blend_ankle_error_m)
                    .filter(|&m| m > tolerance_m);
                if self.options.correction == CorrectionMode::Strict {
                    return Err(ComposeError::Unreached {
                        index: fp.index,
                        foot: fp.foot,
                        distance_m,
                        blend_miss_m,
                        tolerance_m,
                    });
                }
                let origin = match fp.original_index {
                    Some(o) if o == fp.index => String::new(),
                    Some(o) => format!(", input {o}"),
                    None => ", inserted by correction".to_owned(),
                };
                notes.push(unreached_message(
                    fp.index,
                    &origin,
                    fp.foot,
                    distance_m,
                    blend_miss_m,
                    tolerance_m,
                ));
            }
        }
        timings.push(("report", ms(t)));
        timings.push(("total", ms(total)));
        let report = Report {
            frame_time: clip.frame_time(),
            frames: clip.frame_count(),
            database: db.steps.set.clone(),
            solver: self
                .stages
                .solver
                .map_or_else(|| self.options.solver.clone(), |s| s.name().to_owned()),
            cleanup: self.options.cleanup,
            standing_pose: comp.standing.source.clone(),
            start: if stands_start {
                "standing"
            } else {
                "in motion"
            }
            .into(),
            end: if stands_end { "standing" } else { "in motion" }.into(),
            footprints,
            corrections: corrected.corrections.clone(),
            steps: step_reports,
            notes: speed_note.into_iter().chain(notes).collect(),
            timings_ms: timings
                .into_iter()
                .map(|(k, v)| (k.to_owned(), v))
                .collect(),
        };
        Ok(Composition { clip, report })
    }
}

/// Horizontal distance.
pub fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.z)
}
