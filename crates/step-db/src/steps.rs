//! Plants, step segmentation and step records.
//!
//! **Plants.** Each contact interval of a foot is one plant. Its position is
//! the point on the ground under the ankle: the ankle's mean horizontal
//! position over the middle half of the contact (for a contact cut by the
//! clip's ends: over its frames with the ankle within 1 cm of its lowest),
//! at the height of the foot's lowest sole point during the contact. Its heading is the yaw of
//! the ankle → toe direction over the same frames (0° = +Z, 90° = +X).
//!
//! **Events.** Touch-downs of either foot; touch-downs of both feet within
//! `simultaneous_s` are one event (a two-feet landing).
//!
//! **Steps.** Every event ends one step: the action foot `p_act` goes from
//! its previous plant (`p_start`) to the plant that starts at the event
//! (`p_end`). The step starts at the previous event (in walking and running:
//! the support foot's touch-down), but at most `max_preroll_s` before the
//! action foot lifts off (so standing before a jump is not part of it). The
//! support foot `p_sup` is the other foot's plant during the swing; when the
//! step has a flight, it is the foot that left the ground last (the paper's
//! rule for jumps), which for a hop is the action foot itself.
//!
//! **Open steps.** When the action foot is already in the air at the clip's
//! first frame, its previous plant was not captured: the step is kept (its
//! support plant, landing, root velocity and motion are real, and the
//! transition stage needs every step's root speed) with `p_start: None`, and
//! the stages that need both stances (footprint patterns, blending) skip it
//! ([`StepRecord::is_complete`]). A touch-down with no support plant at all
//! cannot be a step and is counted as skipped.
//!
//! **Labels** come from the data, in this order: a flight of at least
//! `min_flight_s` whose hips follow a ballistic arc (fitted vertical
//! acceleration below `max_flight_accel`) makes a jump-type step, named by
//! the take-off and landing feet (the four patterns of the paper's Figure 5,
//! plus hop and the ordinary running flight); otherwise a height change of
//! at least `stair_height` is a stair step; a step that barely moves is a
//! step in place (`stand`); travel 60–120° from the body's facing is a side
//! step, beyond 120° a backward walk; an action-foot heading change of at
//! least `turn_deg` at `turn_rate_deg_s` or more (the verified labels' 20°/s)
//! is a turn variant. Runs are steps with a flight or with the hips faster
//! than `run_speed`.

use crate::contact::{FootContacts, Interval};
use glam::{DQuat, DVec3};
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side, ToePoint};
use serde::{Deserialize, Serialize};

/// A planted foot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    /// The planted foot.
    pub foot: Side,
    /// Contact frames.
    pub frames: Interval,
    /// True when the contact is cut by the clip's first or last frame.
    pub truncated: bool,
    /// The ground point under the ankle (metres).
    pub position: DVec3,
    /// Yaw of the ankle → toe direction, degrees (forward = (sin h, 0, cos h)).
    pub heading_deg: f64,
    /// Mean ankle position over the representative frames.
    pub ankle: DVec3,
    /// Mean toe position over the representative frames.
    pub toe: DVec3,
}

/// Which feet leave or reach the ground together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Feet {
    /// This foot alone.
    One(Side),
    /// Both feet.
    Both,
}

impl Feet {
    /// With left and right exchanged.
    pub fn mirrored(self) -> Feet {
        match self {
            Feet::One(s) => Feet::One(s.other()),
            Feet::Both => Feet::Both,
        }
    }
}

/// The semantic label ξ of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepLabel {
    /// A walking step.
    Walk,
    /// A walking step that turns (heading change and rate of at least the
    /// turn thresholds).
    WalkTurn,
    /// A walking step backward (travel beyond 120° from the body's facing).
    WalkBack,
    /// A step sideways (travel 60–120° from the body's facing).
    SideStep,
    /// A running step (a flight, or hips faster than the run speed).
    Run,
    /// A running step that turns.
    RunTurn,
    /// Both feet take off, both land (Figure 5a).
    JumpTwoFeet,
    /// One foot takes off, both land (Figure 5b).
    JumpOneFoot,
    /// Both feet take off, one lands (Figure 5c).
    JumpLandOneFoot,
    /// One foot takes off, the other lands after a long flight (Figure 5d).
    Leap,
    /// One foot takes off and the same foot lands.
    Hop,
    /// A step up (height change of at least the stair height).
    StairUp,
    /// A step down (height change of at least the stair height).
    StairDown,
    /// A small step or weight shift in place.
    Stand,
}

impl StepLabel {
    /// Every label, in display order.
    pub const ALL: [StepLabel; 14] = [
        StepLabel::Walk,
        StepLabel::WalkTurn,
        StepLabel::WalkBack,
        StepLabel::SideStep,
        StepLabel::Run,
        StepLabel::RunTurn,
        StepLabel::JumpTwoFeet,
        StepLabel::JumpOneFoot,
        StepLabel::JumpLandOneFoot,
        StepLabel::Leap,
        StepLabel::Hop,
        StepLabel::StairUp,
        StepLabel::StairDown,
        StepLabel::Stand,
    ];

    /// The kebab-case name (as in files).
    pub fn name(self) -> &'static str {
        match self {
            StepLabel::Walk => "walk",
            StepLabel::WalkTurn => "walk-turn",
            StepLabel::WalkBack => "walk-back",
            StepLabel::SideStep => "side-step",
            StepLabel::Run => "run",
            StepLabel::RunTurn => "run-turn",
            StepLabel::JumpTwoFeet => "jump-two-feet",
            StepLabel::JumpOneFoot => "jump-one-foot",
            StepLabel::JumpLandOneFoot => "jump-land-one-foot",
            StepLabel::Leap => "leap",
            StepLabel::Hop => "hop",
            StepLabel::StairUp => "stair-up",
            StepLabel::StairDown => "stair-down",
            StepLabel::Stand => "stand",
        }
    }

    /// The family this label belongs to ([`Family`]).
    pub fn family(self) -> Family {
        match self {
            StepLabel::Walk | StepLabel::WalkTurn | StepLabel::WalkBack | StepLabel::SideStep => {
                Family::Walking
            }
            StepLabel::Run | StepLabel::RunTurn => Family::Running,
            StepLabel::JumpTwoFeet
            | StepLabel::JumpOneFoot
            | StepLabel::JumpLandOneFoot
            | StepLabel::Leap
            | StepLabel::Hop => Family::Jumping,
            StepLabel::StairUp | StepLabel::StairDown => Family::Stairs,
            StepLabel::Stand => Family::Standing,
        }
    }

    /// True for the airborne behaviours (jumps, leap, hop): [`Family::Jumping`].
    pub fn is_jump(self) -> bool {
        self.family() == Family::Jumping
    }

    /// True for a stair step up or down: [`Family::Stairs`].
    pub fn is_stair(self) -> bool {
        self.family() == Family::Stairs
    }

    /// The manifest segment labels (labels.csv vocabulary) this label agrees with.
    pub fn agrees_with(self, manifest: &str) -> bool {
        let accepted: &[&str] = match self {
            StepLabel::Walk => &["walk", "start", "stop", "walk-turn"],
            StepLabel::WalkTurn => &["walk-turn", "walk", "start", "stop", "stand"],
            StepLabel::WalkBack => &["walk-back"],
            StepLabel::SideStep => &["sidestep"],
            StepLabel::Run => &["run", "start", "stop", "run-turn"],
            StepLabel::RunTurn => &["run-turn", "run"],
            StepLabel::JumpTwoFeet => &["jump-two-feet"],
            StepLabel::JumpOneFoot => &["jump-one-foot"],
            StepLabel::JumpLandOneFoot => &["jump-land-one-foot"],
            StepLabel::Leap => &["leap"],
            StepLabel::Hop => &["hop-one-foot"],
            StepLabel::StairUp => &["stair-up"],
            StepLabel::StairDown => &["stair-down"],
            StepLabel::Stand => &["stand", "start", "stop", "walk-turn"],
        };
        accepted.contains(&manifest)
    }
}

/// The families of [`StepLabel`]s, defined here once for every crate:
/// walking (walk, walk-turn, walk-back, side-step), running (run,
/// run-turn), jumping (the three jumps, leap and hop: every step with a
/// flight that is not a running stride), stairs (up and down) and standing.
/// A stage that groups labels otherwise (blending lets standing steps stand
/// in for walking ones; transition planning keeps the leap apart from the
/// other jumps) builds on these and says so.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Walk, walk-turn, walk-back, side-step.
    Walking,
    /// Run, run-turn.
    Running,
    /// The three jumps, leap and hop.
    Jumping,
    /// Stair-up, stair-down.
    Stairs,
    /// Stand.
    Standing,
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 5] = [
        Family::Walking,
        Family::Running,
        Family::Jumping,
        Family::Stairs,
        Family::Standing,
    ];

    /// The family's labels, in [`StepLabel::ALL`] order.
    pub fn labels(self) -> &'static [StepLabel] {
        use StepLabel::*;
        match self {
            Family::Walking => &[Walk, WalkTurn, WalkBack, SideStep],
            Family::Running => &[Run, RunTurn],
            Family::Jumping => &[JumpTwoFeet, JumpOneFoot, JumpLandOneFoot, Leap, Hop],
            Family::Stairs => &[StairUp, StairDown],
            Family::Standing => &[Stand],
        }
    }

    /// The lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Walking => "walking",
            Family::Running => "running",
            Family::Jumping => "jumping",
            Family::Stairs => "stairs",
            Family::Standing => "standing",
        }
    }
}

impl std::fmt::Display for StepLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Settings of segmentation and labelling; metres, seconds, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSettings {
    /// Touch-downs of both feet within this are one event (a two-feet
    /// landing), seconds.
    pub simultaneous_s: f64,
    /// Longest a step may start before its action foot lifts off, seconds.
    pub max_preroll_s: f64,
    /// Shortest airborne phase that counts as a flight, seconds.
    pub min_flight_s: f64,
    /// A flight is ballistic when the hips' fitted vertical acceleration is
    /// below this, m/s² (negative: downward).
    pub max_flight_accel: f64,
    /// A one-foot to other-foot flight at least this long is a leap, seconds.
    pub leap_flight_s: f64,
    /// A one-foot to other-foot flight whose hips rise at least this much is
    /// a leap, metres.
    pub leap_rise: f64,
    /// Smallest height change of a stair step, metres.
    pub stair_height: f64,
    /// Hips faster than this make a run, m/s.
    pub run_speed: f64,
    /// A stride shorter than this can be a step in place, metres.
    pub in_place_distance: f64,
    /// Hips slower than this can be a step in place, m/s.
    pub in_place_speed: f64,
    /// Smallest action-foot heading change of a turn, degrees.
    pub turn_deg: f64,
    /// Smallest heading change rate of a turn, degrees per second.
    pub turn_rate_deg_s: f64,
}

impl Default for SegmentSettings {
    fn default() -> Self {
        SegmentSettings {
            simultaneous_s: 0.067,
            max_preroll_s: 0.6,
            min_flight_s: 0.05,
            max_flight_accel: -5.0,
            leap_flight_s: 0.3,
            leap_rise: 0.15,
            stair_height: 0.10,
            run_speed: 2.0,
            in_place_distance: 0.15,
            in_place_speed: 0.25,
            turn_deg: 20.0,
            turn_rate_deg_s: 20.0,
        }
    }
}

/// What the segmentation needs of a clip: positions in metres, Y up.
#[derive(Debug, Clone)]
pub struct ClipKinematics {
    /// Seconds per frame.
    pub frame_time: f64,
    /// Number of frames.
    pub frames: usize,
    /// World positions of every joint and End Site at every frame, metres.
    pub positions: ClipPositions,
    /// The ankles and toes.
    pub feet: FootJoints,
    /// The pelvis joint (root trajectory).
    pub hips: usize,
    /// Thigh roots (parents of the knees), left and right.
    pub thighs: [usize; 2],
}

impl ClipKinematics {
    /// Forward kinematics of a clip in metres, Y up.
    pub fn new(clip: &Clip, feet: FootJoints) -> ClipKinematics {
        let s = clip.skeleton();
        let thigh = |ankle: usize| {
            s.joint(ankle)
                .and_then(|a| a.parent)
                .and_then(|k| s.joint(k).and_then(|j| j.parent))
                .unwrap_or(0)
        };
        ClipKinematics {
            frame_time: clip.frame_time(),
            frames: clip.frame_count(),
            positions: ClipPositions::compute(clip),
            hips: mocap_io::units::hips_joint(s, &feet),
            thighs: [thigh(feet.left.ankle), thigh(feet.right.ankle)],
            feet,
        }
    }

    fn toe(&self, side: Side, frame: usize) -> DVec3 {
        match self.feet.side(side).toe {
            ToePoint::Joint(j) => self.positions.joint(frame, j),
            ToePoint::EndSite(e) => self.positions.end_site(frame, e),
        }
    }

    fn ankle(&self, side: Side, frame: usize) -> DVec3 {
        self.positions.joint(frame, self.feet.side(side).ankle)
    }

    /// The lowest sole point of a foot (ankle, toe, End Sites below the ankle).
    fn sole_height(&self, side: Side, frame: usize, skeleton_sites: &[usize]) -> f64 {
        let mut h = self.ankle(side, frame).y.min(self.toe(side, frame).y);
        for &e in skeleton_sites {
            h = h.min(self.positions.end_site(frame, e).y);
        }
        h
    }

    /// Hips world position at `frame`, metres.
    pub(crate) fn hips_position(&self, frame: usize) -> DVec3 {
        self.positions.joint(frame, self.hips)
    }

    /// The body's facing at `frame` (horizontal unit vector) from the hip
    /// line; +Z when the hip line is vertical or degenerate.
    pub(crate) fn facing(&self, frame: usize) -> DVec3 {
        let l = self.positions.joint(frame, self.thighs[0]);
        let r = self.positions.joint(frame, self.thighs[1]);
        let mut left = l - r;
        left.y = 0.0;
        left.cross(DVec3::Y).try_normalize().unwrap_or(DVec3::Z)
    }
}

use mocap_io::geometry::{wrap_deg, yaw_deg};

/// The End Sites below an ankle (the sole points a foot has besides its
/// ankle and toe).
pub(crate) fn sole_end_sites(s: &mocap_io::Skeleton, ankle: usize) -> Vec<usize> {
    (0..s.end_sites().len())
        .filter(|&e| s.is_ancestor(ankle, s.end_sites()[e].parent))
        .collect()
}

/// Contacts and plants of a clip (metres, Y up) with a contact detector.
pub fn clip_plants(
    clip: &Clip,
    k: &ClipKinematics,
    detector: &dyn crate::contact::ContactDetector,
) -> (FootContacts, Vec<Plant>) {
    let soles = crate::contact::SoleTracks::from_positions(clip, &k.feet, &k.positions);
    let contacts = detector.detect(&soles);
    let s = clip.skeleton();
    let l = sole_end_sites(s, k.feet.left.ankle);
    let r = sole_end_sites(s, k.feet.right.ankle);
    let p = plants(k, &contacts, [&l, &r]);
    (contacts, p)
}

/// The plants of a clip (metres, Y up) found by the default contact
/// detector ([`VelocityHeightDetector::default`](crate::contact::VelocityHeightDetector)),
/// in time order: what `stepwise footprints` and `stepwise cleanup` find.
pub fn detect_plants(clip: &Clip, feet: FootJoints) -> Vec<Plant> {
    let k = ClipKinematics::new(clip, feet);
    clip_plants(clip, &k, &crate::contact::VelocityHeightDetector::default()).1
}

impl Plant {
    /// The plant as a footprint, with its touch-down time.
    pub fn to_footprint(&self, frame_time: f64) -> crate::footprint::Footprint {
        crate::footprint::Footprint {
            foot: self.foot,
            position: self.position.to_array(),
            heading_deg: self.heading_deg,
            behaviour: None,
            time: Some(self.frames.start as f64 * frame_time),
        }
    }
}

/// Plants of both feet in time order (by start frame, then by end frame).
pub fn plants(k: &ClipKinematics, contacts: &FootContacts, end_sites: [&[usize]; 2]) -> Vec<Plant> {
    let mut out = Vec::new();
    for (si, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        for &interval in contacts.foot(side) {
            let len = interval.len();
            let truncated = interval.start == 0 || interval.end + 1 >= k.frames;
            // Representative frames: the middle half of a whole contact; for a
            // contact cut by the clip's ends (only its heel-strike or toe-off
            // is visible), the frames where the ankle is within 1 cm of its
            // lowest, i.e. closest to flat-footed.
            let frames: Vec<usize> = if truncated {
                let lowest = (interval.start..=interval.end)
                    .map(|f| k.ankle(side, f).y)
                    .fold(f64::INFINITY, f64::min);
                (interval.start..=interval.end)
                    .filter(|&f| k.ankle(side, f).y <= lowest + 0.01)
                    .collect()
            } else {
                let a = interval.start + len / 4;
                let b = (interval.start + (3 * len) / 4).max(a).min(interval.end);
                (a..=b).collect()
            };
            let n = frames.len().max(1) as f64;
            let mut ankle = DVec3::ZERO;
            let mut toe = DVec3::ZERO;
            let mut dir = DVec3::ZERO;
            for &f in &frames {
                let (an, to) = (k.ankle(side, f), k.toe(side, f));
                ankle += an;
                toe += to;
                let mut d = to - an;
                d.y = 0.0;
                dir += d.try_normalize().unwrap_or(DVec3::ZERO);
            }
            ankle /= n;
            toe /= n;
            let ground = (interval.start..=interval.end)
                .map(|f| k.sole_height(side, f, end_sites[si]))
                .fold(f64::INFINITY, f64::min);
            out.push(Plant {
                foot: side,
                frames: interval,
                truncated,
                position: DVec3::new(ankle.x, ground, ankle.z),
                heading_deg: yaw_deg(dir),
                ankle,
                toe,
            });
        }
    }
    // Plants that start together (both feet down at the first frame) are
    // ordered by lift-off: the stance that ends first is the older one.
    out.sort_by_key(|p| (p.frames.start, p.frames.end, p.foot == Side::Right));
    out
}

/// A position and heading relative to the support foot: +Z is the support
/// foot's forward, +X its left... precisely: the support frame is the world
/// frame turned by the support heading about +Y and moved to its position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalPlant {
    /// The ground point under the ankle, support frame, metres.
    pub position: DVec3,
    /// Yaw of the ankle → toe direction relative to the support foot's,
    /// degrees in (−180, 180].
    pub heading_deg: f64,
    /// Mean toe position over the representative frames, support frame, metres.
    pub toe: DVec3,
    /// First contact frame, relative to the step's first frame (may be
    /// negative for `p_start`, which begins before the step).
    pub start: i64,
    /// Last contact frame, relative to the step's first frame.
    pub end: i64,
}

/// The support foot's frame: origin and heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupportFrame {
    /// The support plant's ground point, world, metres.
    pub origin: DVec3,
    /// The support plant's heading, degrees (forward = (sin h, 0, cos h)).
    pub heading_deg: f64,
}

impl SupportFrame {
    fn yaw(&self) -> DQuat {
        DQuat::from_rotation_y(self.heading_deg.to_radians())
    }

    /// World point → support frame.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        self.yaw().inverse() * (p - self.origin)
    }

    /// World direction → support frame.
    pub(crate) fn dir_to_local(&self, v: DVec3) -> DVec3 {
        self.yaw().inverse() * v
    }

    /// World rotation → support frame.
    pub(crate) fn rot_to_local(&self, q: DQuat) -> DQuat {
        (self.yaw().inverse() * q).normalize()
    }

    /// Support-frame point → world.
    pub fn to_world(&self, p: DVec3) -> DVec3 {
        self.yaw() * p + self.origin
    }
}

/// The motion of one step: its frames with the root (joint 0) in the
/// support foot's frame and every other joint's local transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepMotion {
    /// Seconds per frame.
    pub frame_time: f64,
    /// Number of frames (≥ 1).
    pub frames: usize,
    /// Root translation per frame, support frame, metres.
    #[serde(with = "crate::blob")]
    pub root_translation: Vec<DVec3>,
    /// Root rotation per frame, support frame.
    #[serde(with = "crate::blob")]
    pub root_rotation: Vec<DQuat>,
    /// Local rotations of joints 1.., frame-major (`frame * (joints-1) + j-1`).
    #[serde(with = "crate::blob")]
    pub rotations: Vec<DQuat>,
    /// Local translations of the database's `translated_joints`, frame-major.
    #[serde(with = "crate::blob")]
    pub translations: Vec<DVec3>,
}

/// One step of the database: `m = {p_sup, p_start, p_end, v_root, ξ}` and
/// what later stages need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Index in the database.
    pub id: usize,
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// Frames of the source clip (inclusive).
    pub frames: Interval,
    /// True for the twin taken from the mirrored clip.
    pub mirrored: bool,
    /// Index of the mirrored twin.
    pub twin: usize,
    /// ξ, derived from the data.
    pub label: StepLabel,
    /// The manifest's segment label for this step, if the clip has segments.
    pub manifest_label: Option<String>,
    /// The support foot.
    pub support: Side,
    /// The action foot, which moves from `p_start` to `p_end`.
    pub action: Side,
    /// Support plant, global (world of the source clip, metres).
    pub p_sup: Plant,
    /// The support foot's frame (from `p_sup`).
    pub support_frame: SupportFrame,
    /// Action foot before (`None` for an open step: its plant is before
    /// the clip's first frame) and after, in the support frame.
    pub p_start: Option<LocalPlant>,
    /// Action foot's plant at the step's end, support frame.
    pub p_end: LocalPlant,
    /// Mean root (hips) velocity over the step, support frame, m/s.
    pub root_velocity: DVec3,
    /// Contacts of both feet within the step (frames relative to its start).
    pub contacts: FootContacts,
    /// Airborne phases within the step (relative frames).
    pub flights: Vec<Interval>,
    /// The feet that left the ground last before the step's flight (else
    /// the support foot).
    pub takeoff: Feet,
    /// The feet that touch down at the step's end.
    pub landing: Feet,
    /// `p_end.y − p_start.y` (support plant for open steps), metres.
    pub height_change: f64,
    /// Direction of travel relative to the body's facing, degrees
    /// (0 forward, +90 left, ±180 backward).
    pub travel_deg: f64,
    /// Heading change of the action foot from `p_start` to `p_end` (the
    /// body's facing change over the step for open steps), degrees, + = left.
    pub turn_deg: f64,
    /// Horizontal distance between `p_start` and `p_end`, metres (`None` for
    /// open steps).
    pub stride: Option<f64>,
    /// The largest joint acceleration of the source clip (m/s²) at the
    /// frames a composition plays next to this step's joins: the first
    /// three from the support foot's first contact in the step and the two
    /// before the action foot's touch-down ([`join_frames`]). Compared with
    /// [`crate::db::StepDatabase::frame_accel_p99`], it tells a step whose
    /// own capture is already abrupt where steps are joined.
    pub join_accel: f64,
    /// The step's frames: the root in the support frame, every other joint local.
    pub motion: StepMotion,
}

struct Event {
    first: usize,
    last: usize,
    feet: Feet,
}

fn events(contacts: &FootContacts, simultaneous: usize) -> Vec<Event> {
    let onsets = contacts.onsets();
    let mut out: Vec<Event> = Vec::new();
    for (frame, side) in onsets {
        if let Some(last) = out.last_mut()
            && frame - last.first <= simultaneous
            && last.feet == Feet::One(side.other())
        {
            last.feet = Feet::Both;
            last.last = frame;
            continue;
        }
        out.push(Event {
            first: frame,
            last: frame,
            feet: Feet::One(side),
        });
    }
    out
}

fn frames_for(seconds: f64, frame_time: f64) -> usize {
    (seconds / frame_time).round().max(0.0) as usize
}

/// Fitted vertical acceleration of the hips over `a..=b` (m/s²).
fn vertical_accel(k: &ClipKinematics, a: usize, b: usize) -> Option<f64> {
    if b < a + 2 {
        return None;
    }
    // Least-squares quadratic y = c0 + c1 t + c2 t²; acceleration = 2 c2.
    let n = (b - a + 1) as f64;
    let t0 = (a + b) as f64 / 2.0;
    let (mut s2, mut s4, mut sy, mut sy2) = (0.0, 0.0, 0.0, 0.0);
    for f in a..=b {
        let t = (f as f64 - t0) * k.frame_time;
        let y = k.hips_position(f).y;
        s2 += t * t;
        s4 += t * t * t * t;
        sy += y;
        sy2 += y * t * t;
    }
    // Centred times make the odd sums vanish.
    let det = n * s4 - s2 * s2;
    (det.abs() > 1e-18).then(|| 2.0 * (n * sy2 - s2 * sy) / det)
}

/// A step before its motion is extracted.
#[derive(Debug, Clone)]
pub(crate) struct StepSpan {
    pub(crate) frames: Interval,
    pub(crate) support: Side,
    pub(crate) action: Side,
    pub(crate) p_sup: Plant,
    pub(crate) p_start: Option<Plant>,
    pub(crate) p_end: Plant,
    pub(crate) takeoff: Feet,
    pub(crate) landing: Feet,
    pub(crate) flights: Vec<Interval>,
    pub(crate) label: StepLabel,
    pub(crate) travel_deg: f64,
    pub(crate) turn_deg: f64,
}

/// Splits a clip into steps. Returns the steps and the number of events
/// that could not become a step (action foot without an earlier plant).
pub(crate) fn segment(
    k: &ClipKinematics,
    contacts: &FootContacts,
    plants: &[Plant],
    settings: &SegmentSettings,
) -> (Vec<StepSpan>, usize) {
    let dt = k.frame_time;
    let simultaneous = frames_for(settings.simultaneous_s, dt);
    let preroll = frames_for(settings.max_preroll_s, dt);
    let min_flight = frames_for(settings.min_flight_s, dt).max(1);
    let all_flights: Vec<Interval> = contacts
        .flights()
        .into_iter()
        .filter(|f| f.len() >= min_flight)
        .collect();
    let plant_at = |side: Side, start: usize| {
        plants
            .iter()
            .find(|p| p.foot == side && p.frames.start == start)
    };
    let last_before = |side: Side, frame: usize| {
        plants
            .iter()
            .filter(|p| p.foot == side && p.frames.start < frame)
            .max_by_key(|p| p.frames.start)
    };
    let evs = events(contacts, simultaneous);
    let mut steps = Vec::new();
    let mut skipped = 0;
    for (i, ev) in evs.iter().enumerate() {
        // Take-off: the foot (or feet) that left the ground last before the
        // flight that ends at this event, if any.
        let flight = all_flights
            .iter()
            .rev()
            .find(|f| f.end < ev.first && ev.first - f.end <= 1 + simultaneous)
            .copied();
        let lift_of = |side: Side| last_before(side, ev.first).map(|p| p.frames.end);
        let (lift_l, lift_r) = (lift_of(Side::Left), lift_of(Side::Right));
        let mut ballistic = false;
        let mut takeoff = None;
        if let Some(fl) = flight {
            let ended: Vec<(Side, usize)> = [(Side::Left, lift_l), (Side::Right, lift_r)]
                .into_iter()
                .filter_map(|(s, e)| {
                    e.filter(|&e| e < fl.start && fl.start - e <= 1 + simultaneous)
                        .map(|e| (s, e))
                })
                .collect();
            takeoff = match ended.as_slice() {
                [] => None,
                [(s, _)] => Some(Feet::One(*s)),
                [(s1, e1), (s2, e2)] => {
                    let _ = (s1, s2);
                    if e1.abs_diff(*e2) <= simultaneous {
                        Some(Feet::Both)
                    } else if e1 > e2 {
                        Some(Feet::One(Side::Left))
                    } else {
                        Some(Feet::One(Side::Right))
                    }
                }
                _ => None,
            };
            let a = fl.start.saturating_sub(1);
            let b = (fl.end + 1).min(k.frames - 1);
            ballistic = vertical_accel(k, a, b).is_some_and(|acc| acc < settings.max_flight_accel);
        }
        // The last foot to leave the ground before the flight.
        let last_off = match (lift_l, lift_r) {
            (Some(l), Some(r)) => Some(if l >= r { Side::Left } else { Side::Right }),
            (Some(_), None) => Some(Side::Left),
            (None, Some(_)) => Some(Side::Right),
            (None, None) => None,
        };
        let (action, support) = match ev.feet {
            Feet::One(a) => {
                let s = match (flight, takeoff) {
                    (Some(_), Some(Feet::One(t))) => t,
                    (Some(_), Some(Feet::Both)) => last_off.unwrap_or(a.other()),
                    _ => a.other(),
                };
                (a, s)
            }
            Feet::Both => {
                let s = last_off.unwrap_or(Side::Left);
                (s.other(), s)
            }
        };
        let p_start = last_before(action, ev.first).copied();
        let end_start = match ev.feet {
            Feet::One(_) => ev.first,
            Feet::Both => {
                // The action foot's own touch-down in the landing pair.
                [ev.first, ev.last]
                    .into_iter()
                    .find(|&f| plant_at(action, f).is_some())
                    .unwrap_or(ev.first)
            }
        };
        let Some(p_end) = plant_at(action, end_start).copied() else {
            skipped += 1;
            continue;
        };
        let p_sup = if support == action {
            match p_start {
                Some(p) => p,
                None => {
                    skipped += 1;
                    continue;
                }
            }
        } else {
            match last_before(support, ev.first) {
                Some(p) => *p,
                None => {
                    skipped += 1;
                    continue;
                }
            }
        };
        let prev = if i > 0 { evs[i - 1].last } else { 0 };
        let start = match p_start {
            Some(p) => {
                let liftoff = p.frames.end + 1;
                prev.max(liftoff.saturating_sub(preroll))
                    .min(liftoff.saturating_sub(1))
            }
            // Open step: the action foot is in the air from the first frame.
            None => prev,
        };
        let end = ev.last;
        let frames = Interval { start, end };
        let flights: Vec<Interval> = all_flights
            .iter()
            .filter(|f| f.start > start && f.end < end)
            .copied()
            .collect();
        let landing = ev.feet;
        let takeoff = takeoff.unwrap_or(Feet::One(support));
        // Label.
        let hips_a = k.hips_position(start);
        let hips_b = k.hips_position(end);
        let duration = (end - start) as f64 * dt;
        let mut travel = hips_b - hips_a;
        travel.y = 0.0;
        let speed = travel.length() / duration.max(dt);
        let mid = (start + end) / 2;
        let facing = k.facing(mid);
        let travel_deg = if travel.length() > 1e-6 {
            wrap_deg(yaw_deg(travel) - yaw_deg(facing))
        } else {
            0.0
        };
        let (turn_deg, turn_time) = match p_start {
            Some(p) => (
                wrap_deg(p_end.heading_deg - p.heading_deg),
                (p_end.frames.start - p.frames.start) as f64 * dt,
            ),
            None => (
                wrap_deg(yaw_deg(k.facing(end)) - yaw_deg(k.facing(start))),
                duration,
            ),
        };
        let turn_rate = turn_deg.abs() / turn_time.max(dt);
        let turning = turn_deg.abs() >= settings.turn_deg && turn_rate >= settings.turn_rate_deg_s;
        let height_change = p_end.position.y - p_start.unwrap_or(p_sup).position.y;
        let stride = p_start.map(|p| {
            let mut v = p_end.position - p.position;
            v.y = 0.0;
            v.length()
        });
        let flight_s = flight.map_or(0.0, |f| f.len() as f64 * dt);
        let rise = flight.map_or(0.0, |f| {
            (f.start..=f.end)
                .map(|x| k.hips_position(x).y)
                .fold(f64::NEG_INFINITY, f64::max)
                - k.hips_position(f.start.saturating_sub(1)).y
        });
        // Jump-type behaviours: a ballistic flight involving both feet, or
        // from one foot to the same foot, or a long one from foot to foot.
        let jump = match (flight.is_some() && ballistic, takeoff, landing) {
            (false, _, _) => None,
            (true, Feet::Both, Feet::Both) => Some(StepLabel::JumpTwoFeet),
            (true, Feet::One(_), Feet::Both) => Some(StepLabel::JumpOneFoot),
            (true, Feet::Both, Feet::One(_)) => Some(StepLabel::JumpLandOneFoot),
            (true, Feet::One(t), Feet::One(l)) if t == l => Some(StepLabel::Hop),
            (true, Feet::One(_), Feet::One(_)) => (flight_s >= settings.leap_flight_s
                || rise >= settings.leap_rise)
                .then_some(StepLabel::Leap),
        };
        let running = flight.is_some() || speed > settings.run_speed;
        let moving = speed > settings.in_place_speed;
        let label = if let Some(j) = jump {
            j
        } else if height_change >= settings.stair_height {
            StepLabel::StairUp
        } else if height_change <= -settings.stair_height {
            StepLabel::StairDown
        } else if !running && !moving && stride.is_none_or(|s| s < settings.in_place_distance) {
            StepLabel::Stand
        } else if moving && (60.0..=120.0).contains(&travel_deg.abs()) {
            StepLabel::SideStep
        } else if !running && moving && travel_deg.abs() > 120.0 {
            StepLabel::WalkBack
        } else if running {
            if turning {
                StepLabel::RunTurn
            } else {
                StepLabel::Run
            }
        } else if turning {
            StepLabel::WalkTurn
        } else {
            StepLabel::Walk
        };
        steps.push(StepSpan {
            frames,
            support,
            action,
            p_sup,
            p_start,
            p_end,
            takeoff,
            landing,
            flights,
            label,
            travel_deg,
            turn_deg,
        });
    }
    (steps, skipped)
}

impl StepSpan {
    /// The same step in the mirrored clip (cut with the same contacts, sides
    /// exchanged): its plants are `mirrored_plants`' plants of the other foot
    /// over the same frames. Building the twin from the original, instead of
    /// segmenting the mirrored clip again, keeps every choice (ties between
    /// feet included) the mirror image of the original's.
    pub(crate) fn mirrored(&self, mirrored_plants: &[Plant]) -> Option<StepSpan> {
        let find = |p: &Plant| {
            mirrored_plants
                .iter()
                .find(|m| m.foot == p.foot.other() && m.frames == p.frames)
                .copied()
        };
        Some(StepSpan {
            frames: self.frames,
            support: self.support.other(),
            action: self.action.other(),
            p_sup: find(&self.p_sup)?,
            p_start: match &self.p_start {
                Some(p) => Some(find(p)?),
                None => None,
            },
            p_end: find(&self.p_end)?,
            takeoff: self.takeoff.mirrored(),
            landing: self.landing.mirrored(),
            flights: self.flights.clone(),
            label: self.label,
            travel_deg: -self.travel_deg,
            turn_deg: -self.turn_deg,
        })
    }
}

fn local_plant(frame: &SupportFrame, p: &Plant, step_start: usize) -> LocalPlant {
    LocalPlant {
        position: frame.to_local(p.position),
        heading_deg: wrap_deg(p.heading_deg - frame.heading_deg),
        toe: frame.to_local(p.toe),
        start: p.frames.start as i64 - step_start as i64,
        end: p.frames.end as i64 - step_start as i64,
    }
}

fn clip_interval(i: &Interval, within: &Interval) -> Option<Interval> {
    let start = i.start.max(within.start);
    let end = i.end.min(within.end);
    (start <= end).then(|| Interval {
        start: start - within.start,
        end: end - within.start,
    })
}

impl StepRecord {
    /// True when both stances of the action foot were captured.
    pub fn is_complete(&self) -> bool {
        self.p_start.is_some()
    }

    /// True unless the manifest labels this step's segment as something its
    /// data label does not agree with ([`StepLabel::agrees_with`]; a clip
    /// without segments agrees).
    pub fn manifest_agrees(&self) -> bool {
        self.manifest_label
            .as_deref()
            .is_none_or(|m| self.label.agrees_with(m))
    }
}

/// Builds the full record of a step of `clip` (metres, Y up).
#[allow(clippy::too_many_arguments)]
pub(crate) fn record(
    id: usize,
    clip_name: &str,
    clip: &Clip,
    k: &ClipKinematics,
    contacts: &FootContacts,
    span: &StepSpan,
    mirrored: bool,
    translated_joints: &[usize],
    manifest_label: Option<String>,
) -> StepRecord {
    let frame = SupportFrame {
        origin: span.p_sup.position,
        heading_deg: span.p_sup.heading_deg,
    };
    let Interval { start, end } = span.frames;
    let duration = (end - start) as f64 * k.frame_time;
    let velocity = (k.hips_position(end) - k.hips_position(start)) / duration.max(k.frame_time);
    let n = clip.skeleton().joint_count();
    let frames = end - start + 1;
    let mut motion = StepMotion {
        frame_time: k.frame_time,
        frames,
        root_translation: Vec::with_capacity(frames),
        root_rotation: Vec::with_capacity(frames),
        rotations: Vec::with_capacity(frames * n.saturating_sub(1)),
        translations: Vec::with_capacity(frames * translated_joints.len()),
    };
    for f in start..=end {
        let t = clip.frame_translations(f);
        let r = clip.frame_rotations(f);
        motion.root_translation.push(frame.to_local(t[0]));
        motion.root_rotation.push(frame.rot_to_local(r[0]));
        motion.rotations.extend_from_slice(&r[1..]);
        motion
            .translations
            .extend(translated_joints.iter().map(|&j| t[j]));
    }
    let step_contacts = FootContacts {
        frames,
        left: contacts
            .left
            .iter()
            .filter_map(|i| clip_interval(i, &span.frames))
            .collect(),
        right: contacts
            .right
            .iter()
            .filter_map(|i| clip_interval(i, &span.frames))
            .collect(),
    };
    let touchdown = span.p_end.frames.start.saturating_sub(start).min(frames);
    let first = (0..touchdown)
        .find(|&f| step_contacts.in_contact(span.support, f))
        .unwrap_or(0);
    let join_accel = join_frames(first, touchdown)
        .filter_map(|f| k.positions.peak_acceleration(start + f))
        .map(|(a, _)| a)
        .fold(0.0, f64::max)
        / (k.frame_time * k.frame_time);
    let stride = span.p_start.map(|p| {
        let mut v = span.p_end.position - p.position;
        v.y = 0.0;
        v.length()
    });
    StepRecord {
        id,
        clip: clip_name.to_owned(),
        frames: span.frames,
        mirrored,
        twin: id,
        label: span.label,
        manifest_label,
        support: span.support,
        action: span.action,
        p_sup: span.p_sup,
        support_frame: frame,
        p_start: span.p_start.map(|p| local_plant(&frame, &p, start)),
        p_end: local_plant(&frame, &span.p_end, start),
        root_velocity: frame.dir_to_local(velocity),
        contacts: step_contacts,
        flights: span
            .flights
            .iter()
            .filter_map(|i| clip_interval(i, &span.frames))
            .collect(),
        takeoff: span.takeoff,
        landing: span.landing,
        height_change: span.p_end.position.y - span.p_start.unwrap_or(span.p_sup).position.y,
        travel_deg: span.travel_deg,
        turn_deg: span.turn_deg,
        stride,
        join_accel,
        motion,
    }
}

/// The frames (relative to a step's first) that a composition plays next
/// to the step's joins, when it plays `first..touchdown`: three after the
/// join into it and two before the join out of it, each once. The join
/// measure of the composer's evaluation looks two frames either side of a
/// join; the frames on the far side belong to the neighbouring steps.
pub fn join_frames(first: usize, touchdown: usize) -> impl Iterator<Item = usize> {
    let tail = touchdown.saturating_sub(2).max(first + 3);
    (first..(first + 3).min(touchdown)).chain(tail..touchdown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_is_in_exactly_its_familys_labels() {
        for l in StepLabel::ALL {
            let homes: Vec<Family> = Family::ALL
                .into_iter()
                .filter(|f| f.labels().contains(&l))
                .collect();
            assert_eq!(homes, vec![l.family()], "{l}");
        }
        // In StepLabel::ALL order.
        for f in Family::ALL {
            let in_order: Vec<StepLabel> = StepLabel::ALL
                .into_iter()
                .filter(|l| l.family() == f)
                .collect();
            assert_eq!(f.labels(), in_order.as_slice(), "{}", f.name());
        }
        assert!(StepLabel::Leap.is_jump() && StepLabel::Hop.is_jump());
        assert!(!StepLabel::Run.is_jump() && !StepLabel::Stand.is_jump());
        assert!(StepLabel::StairDown.is_stair() && !StepLabel::Walk.is_stair());
    }

    #[test]
    fn angles_wrap_and_yaw_follows_the_footprint_convention() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert!((yaw_deg(DVec3::X) - 90.0).abs() < 1e-12);
        assert!(yaw_deg(DVec3::Z).abs() < 1e-12);
        let f = SupportFrame {
            origin: DVec3::new(1.0, 0.0, 2.0),
            heading_deg: 90.0,
        };
        // The support foot faces +X: a point 1 m ahead of it is local +Z.
        let p = f.to_local(DVec3::new(2.0, 0.0, 2.0));
        assert!((p - DVec3::Z).length() < 1e-12, "{p}");
        assert!((f.to_world(p) - DVec3::new(2.0, 0.0, 2.0)).length() < 1e-12);
    }
}
