//! Footskate cleanup after Kovar, Schreiner and Gleicher (2002).
//!
//! [`KovarCleaner`] (behind the [`FootskateCleaner`] trait) takes a clip in
//! metres (Y up), its feet and plant constraints, and returns the cleaned
//! clip with a residual per constraint. Steps:
//!
//! 1. **Targets.** At every planted frame the ankle's target is the
//!    constraint's `x, z`. Its height, by default
//!    ([`PlantHeight::KeepSourceMotion`]), is the source ankle's height
//!    above the plant's ground moved to the constraint's ground: `y =
//!    ankle_y(f) − ground_source + position.y`, with `ground_source` the
//!    lowest sole point of that foot over the plant (ankle, toe, joints and
//!    End Sites below the ankle). Heel strike and toe-off keep their
//!    vertical motion; only horizontal sliding is removed — right for
//!    captured motion. Synthesised motion may sink through its stance (the
//!    composer's blended steps), which that rule turns into a foot landing
//!    high and sinking; [`PlantHeight::OnGround`] adds a per-frame settling
//!    `ground_source − sole_y(f) ≤ 0` that puts the lowest sole point on the
//!    ground at every planted frame, so the foot rolls about its heel and toe and no longer
//!    slides vertically. Its sole points include a heel
//!    ([`crate::Legs::estimate_heels`]: straight below the ankle, as deep as
//!    the toe in the plants' flat stance), so a foot pitched up at its heel
//!    strike lands on its heel, not with its ankle on the ground (why:
//!    `docs/decisions/footskate-ik-heel.md`). The settling comes in over the plant's first
//!    `settle_s`, or longer for a landing that would come down faster than
//!    `settle_speed_m_s` (a landing settles onto the ground instead of being pulled
//!    down before it touches; a plant at the clip's first frame has no
//!    landing) and, at a lift-off, fades out over the plant's last
//!    `unsettle_s`, so a foot the source is already lifting rises with it
//!    instead of being held down and let go at once (the knee pop at
//!    lift-off: `docs/decisions/footskate-ik-lift-off.md`); what is left
//!    fades out over `lift_release_s` after it, while the
//!    constant part is spread over the swing as in step 5, so a swinging
//!    foot keeps its clearance above the source's own ground (why:
//!    `docs/decisions/footskate-ik-settling.md`). The foot is turned about
//!    the vertical to the constraint's heading — or, with
//!    `pivot_tolerance_deg = Some(t)`, held there while the source foot
//!    stays within ±t of it and turned with the source beyond: a foot that
//!    pivots on the spot during its plant (cmu-hahne/01_01 turns one foot
//!    134° in one plant) keeps pivoting instead of snapping back by the
//!    whole turn in the few frames after the plant.
//! 2. **Toe-off.** With the ankle pinned, a heel that rises pulls the toe
//!    (pinned to the ground by its height) back toward the ankle. The foot's
//!    pitch is therefore allowed to rise only as fast as keeps that toe
//!    slide below `toe_slide_m_s` (0.4 m/s, 80 % of the speed the skating
//!    ratio counts as skating); the ankle is lowered by the lag so that the
//!    toe keeps its source height, and the lag is released after the plant:
//!    its height over `lift_release_s` (0.1 s, the foot is leaving the
//!    ground), its pitch over `blend_s`. The heel coming down is not limited.
//!    A constraint with a toe-off pivot (`PlantConstraint::toe_from`) holds
//!    the toe instead from that frame: the ankle moves toward it by the
//!    horizontal ankle → toe reach the source loses, with the source's
//!    pitch and no lag (why: `docs/decisions/compose-toe-off-pivot.md`).
//! 3. **Root.** The root translation moves by the smallest offset that puts
//!    every planted ankle target within reach of its hip (the intersection of
//!    one ball per planted foot, radius = the reach below). Offsets are
//!    spread to neighbouring frames with a raised-cosine kernel of half-width
//!    `root_smoothing_s`, iterated until every planted frame is feasible,
//!    smoothed by the same kernel and made feasible again (then projected
//!    exactly), so the root never jumps and eases in and out of a run of
//!    plants over up to twice that half-width. With `root_for_landing`
//!    a leg about to land counts too, over the `blend_s` before its plant
//!    while the other foot is planted (its target: the source ankle plus
//!    the correction fading in; its ball is left out where it does not
//!    meet the planted foot's). A root without position channels is not
//!    moved.
//! 4. **Reach.** A leg reaches exactly up to `max(soften · (L1 + L2),
//!    source hip–ankle distance)` and is softened beyond (see [`crate::ik`]):
//!    softening never pulls in a leg the source already had more extended.
//!    With `extension_slack = Some(s)` the root is moved (step 3) to keep
//!    a planted target within the source's distance plus `s · (L1 + L2)`,
//!    or `0.9 · (L1 + L2)` when that is more (never beyond the reach
//!    above), so that a plant does not stretch a
//!    leg into the range where the knee swings fast; where the root cannot
//!    (two feet pull apart), the leg still reaches exactly up to the reach
//!    above.
//! 5. **Blend.** The world offset of the ankle target from the source ankle
//!    and the foot's rotation are known at planted frames. Across a gap of
//!    at most `2 · blend_s` between two plants of one foot the offset is
//!    carried from one plant's value and rate to the next's along the curve
//!    of least acceleration, weighted to put that acceleration where the
//!    source ankle's own is small (mid-swing, not at the lift-off and the
//!    touch-down; why: `docs/decisions/footskate-ik-calm-swing.md`); the
//!    foot's rotation is interpolated (smoothstep), scaled by the smooth
//!    union `a + b − a·b` of the two fades below (not the larger of the
//!    two, which has a corner where they cross; why:
//!    `docs/decisions/footskate-ik-blend-union.md`), and so is the offset
//!    next to a one-frame plant or where the source leg folds (a jump's
//!    tuck). Across a longer gap both fade to zero over
//!    `blend_s` after a plant and before the next. Where the offset is
//!    zero the IK keeps the source ankle's world position, so a lowered
//!    root does not drag a swinging foot into the floor. Frames with no
//!    offset, no foot rotation and no root offset keep their values.
//!    Height offsets spreading into a swing never push the foot's lowest
//!    sole point below the ground of the nearer plant, or below the
//!    source's when that is lower; with [`PlantHeight::OnGround`] a
//!    swinging foot that the source itself carries below that ground, or
//!    that the toe-off lag's release (step 2) lowers below it, is lifted
//!    onto it (a smooth envelope over `lift_release_s`).
//! 6. **Solve.** Per frame and leg: two-bone IK to the target (pole from the
//!    input pose), then the ankle's local rotation that gives the foot its
//!    source world orientation turned by the blended correction
//!    ([`crate::ik::corrected_local_rotation`]); a toe joint directly below
//!    the ankle gets the yaw only, so the toe segment keeps its source pitch
//!    and its tip its height. Only hip, knee, ankle and toe rotations and
//!    the root translation change, so bone lengths are those of the input.
//! 7. **Length (optional).** With `max_length_change > 0` a plant that is
//!    still out of reach after the root offset scales that leg's thigh and
//!    shank by up to `1 + max_length_change`, spread over `blend_s` (Kovar's
//!    small length adjustment). It needs position channels on the knee and
//!    ankle (a BVH cannot store a per-frame bone length otherwise).
//!
//! Residuals are taken by forward kinematics of the result at every
//! planted frame.
//!
//! Where this departs from Kovar et al.:
//! `docs/decisions/footskate-ik-kovar-deviations.md`.

use crate::constraint::{ConstraintError, PlantConstraint, validate};
use crate::ik::{
    IkError, JointTransform, TwoBoneIkJob, corrected_local_rotation, foot_correction, foot_pitch,
};
use crate::leg::{LegChain, LegError, Legs, WorldPoses};
use glam::{DQuat, DVec3};
use mocap_io::geometry::{horizontal_yaw_deg, smoothstep, wrap_deg};
use mocap_io::{Clip, FootJoints, Pose, Side, ToePoint};
use serde::{Deserialize, Serialize};

/// Settings of [`KovarCleaner`]; lengths are fractions, times seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CleanupOptions {
    /// Fraction of the leg length (thigh + shank) up to which the ankle is
    /// placed exactly; softened beyond unless the source is already more
    /// extended. In (0, 1].
    pub soften: f64,
    /// Seconds over which corrections fade in before and out after a plant.
    pub blend_s: f64,
    /// Seconds over which the heel-lift lag (see `toe_slide_m_s`) is
    /// released after a plant: the foot is leaving the ground, and a slow
    /// release would keep its toe skimming it.
    pub lift_release_s: f64,
    /// Half-width (seconds) of the kernel that spreads and smooths root
    /// offsets (a root offset eases in and out over up to twice this).
    pub root_smoothing_s: f64,
    /// Largest relative change of thigh and shank length allowed to reach a
    /// target (0 = lengths never change).
    pub max_length_change: f64,
    /// During a plant the heel rises no faster than lets the toe, pinned
    /// horizontally with the ankle, slide this fast toward the ankle (m/s);
    /// the rest of the heel lift happens after the plant. `None`: the foot
    /// keeps the source's pitch.
    pub toe_slide_m_s: Option<f64>,
    /// Pivots (degrees). `None`: the foot is held at the constraint's
    /// heading for the whole plant. `Some(t)`: the foot is held there while
    /// the source foot's heading stays within ±t of it and follows the
    /// source's turn beyond (a dead zone), so a foot that turns on the spot
    /// during its plant keeps turning, offset by at most t, instead of
    /// turning back all at once after the plant.
    #[serde(default)]
    pub pivot_tolerance_deg: Option<f64>,
    /// How a planted foot's height is set (see [`PlantHeight`]).
    #[serde(default)]
    pub plant_height: PlantHeight,
    /// With [`PlantHeight::OnGround`], seconds over which a landing foot
    /// settles from the plant's constant height offset onto the ground,
    /// from the plant's first frame on (0: on the ground at once).
    #[serde(default = "default_settle_s")]
    pub settle_s: f64,
    /// With [`PlantHeight::OnGround`], seconds before a plant's last frame
    /// over which the settling fades out, so that a foot the source
    /// already lifts at the end of its plant rises with it instead of
    /// being held down and let go at once (0: settled to the last frame; a
    /// plant at the clip's last frame has no lift-off).
    #[serde(default = "default_unsettle_s")]
    pub unsettle_s: f64,
    /// With [`PlantHeight::OnGround`], the mean speed (m/s) a landing foot
    /// settles at, at most, on top of the source's own motion: one whose
    /// sole lands farther above the plant's ground than `settle_s` covers
    /// at this speed settles over as many frames as it takes at it, but
    /// over no more than half its plant unless `settle_s` alone is longer
    /// (`None`: always over `settle_s`).
    #[serde(default)]
    pub settle_speed_m_s: Option<f64>,
    /// The root is moved to keep a planted leg at most this fraction of its
    /// length (thigh + shank) farther from its hip than the source has it,
    /// or 0.9 of its length when that is more (and never beyond the reach
    /// `soften` gives): near full extension
    /// the knee swings about four times as fast as the hip–ankle distance
    /// changes, so a plant that stretches the leg makes the knee pop when
    /// it lets go. Where the root cannot, the IK still reaches up to
    /// `soften`. `None`: the root only keeps targets within that reach.
    #[serde(default)]
    pub extension_slack: Option<f64>,
    /// The root also keeps a leg about to land within that reach: over the
    /// `blend_s` before each plant (for a walk, most of its swing), while
    /// the other foot is planted, the swinging ankle's target (the
    /// source's, plus the correction fading in) counts for the root as a
    /// planted one does, where that does not take the planted foot out of
    /// reach. A leg reaching out to its footprint otherwise straightens
    /// towards full extension, where the knee swings fast. Off: only
    /// planted frames move the root (Kovar's).
    #[serde(default)]
    pub root_for_landing: bool,
}

fn default_settle_s() -> f64 {
    0.07
}

fn default_unsettle_s() -> f64 {
    0.1
}

/// How a planted ankle's height target is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PlantHeight {
    /// The source ankle's height, moved so that the foot's lowest sole point
    /// over the whole plant is on the constraint's ground: the source's
    /// vertical motion during the plant is kept (a foot that sinks through
    /// its stance in the source lands high and sinks in the result). Right
    /// for captured motion, whose vertical foot motion is real: the default.
    #[default]
    KeepSourceMotion,
    /// At every planted frame the foot's lowest sole point is on the
    /// constraint's ground (after a landing's first `settle_s`): the foot
    /// keeps its shape (the ankle's height above its lowest point, so heel
    /// strike and toe-off roll about the heel and the toe) but not the
    /// source's vertical sliding; and a swinging foot the source carries
    /// below the ground is lifted onto it. For synthesised motion whose
    /// feet sink through their stance (the composer's blended steps).
    OnGround,
}

impl Default for CleanupOptions {
    fn default() -> Self {
        CleanupOptions {
            soften: 0.97,
            blend_s: 0.25,
            lift_release_s: 0.1,
            root_smoothing_s: 0.25,
            max_length_change: 0.0,
            toe_slide_m_s: Some(0.4),
            pivot_tolerance_deg: None,
            plant_height: PlantHeight::KeepSourceMotion,
            settle_s: default_settle_s(),
            unsettle_s: default_unsettle_s(),
            settle_speed_m_s: None,
            extension_slack: None,
            root_for_landing: false,
        }
    }
}

/// Why a cleanup cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CleanupError {
    /// The constraints do not fit the clip.
    #[error(transparent)]
    Constraint(#[from] ConstraintError),
    /// The feet do not give two usable legs.
    #[error(transparent)]
    Leg(#[from] LegError),
    /// A [`CleanupOptions`] value out of its range, or not finite.
    #[error("option {name} = {value}: must be {expected}")]
    BadOption {
        /// The option's field name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must be in, in words.
        expected: &'static str,
    },
    /// `max_length_change > 0` but a knee or ankle has no position channels.
    #[error(
        "max_length_change needs per-frame bone lengths, but joint `{joint}` has no position channels"
    )]
    LengthChangeNeedsPositionChannels {
        /// The joint's name.
        joint: String,
    },
    /// An IK job of the solve was rejected.
    #[error("frame {frame}, {side:?} leg: {source}")]
    Ik {
        /// The frame.
        frame: usize,
        /// The leg.
        side: Side,
        /// Why the job was rejected.
        source: IkError,
    },
    /// The edited poses do not make a clip (the [`mocap_io::ClipError`]
    /// message).
    #[error("the cleaned clip is not valid: {0}")]
    Clip(String),
}

/// How well one constraint holds after cleanup (measured by forward
/// kinematics of the cleaned clip at its planted frames).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ConstraintResidual {
    /// Largest distance from the ankle to its target (m).
    pub max_position_error_m: f64,
    /// Largest horizontal distance from the ankle to the constraint's
    /// position (m), while the ankle is held (to
    /// [`PlantConstraint::ankle_last`]).
    pub max_horizontal_error_m: f64,
    /// Largest |heading − yaw(ankle → toe)| (degrees).
    pub max_heading_error_deg: f64,
    /// Planted frames at which the IK did not reach its target.
    pub unreached_frames: usize,
    /// Largest root offset applied during the plant (m).
    pub max_root_offset_m: f64,
    /// Largest relative bone-length change during the plant.
    pub max_length_change: f64,
}

/// A cleaned clip and one residual per constraint (same order).
#[derive(Debug, Clone)]
pub struct Cleaned {
    /// The cleaned clip: the input's skeleton, frame count and frame time.
    pub clip: Clip,
    /// One residual per constraint, in the constraints' order.
    pub residuals: Vec<ConstraintResidual>,
}

/// Removes foot sliding: a clip and its plant constraints in, a clip whose
/// planted feet stay on their targets out. Implement it to replace the method.
pub trait FootskateCleaner {
    /// Cleans `clip` (metres, Y up) so that the constraints hold.
    fn clean(
        &self,
        clip: &Clip,
        feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<Cleaned, CleanupError>;
}

/// Kovar, Schreiner and Gleicher's footskate cleanup (see the module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct KovarCleaner {
    /// The settings, checked by each [`FootskateCleaner::clean`].
    pub options: CleanupOptions,
}

impl CleanupOptions {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), CleanupError> {
        let check = |name, value: f64, ok: bool, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(CleanupError::BadOption {
                    name,
                    value,
                    expected,
                })
            }
        };
        check(
            "soften",
            self.soften,
            self.soften > 0.0 && self.soften <= 1.0,
            "in (0, 1]",
        )?;
        check("blend_s", self.blend_s, self.blend_s >= 0.0, "≥ 0")?;
        check(
            "lift_release_s",
            self.lift_release_s,
            self.lift_release_s >= 0.0,
            "≥ 0",
        )?;
        check(
            "root_smoothing_s",
            self.root_smoothing_s,
            self.root_smoothing_s >= 0.0,
            "≥ 0",
        )?;
        check("settle_s", self.settle_s, self.settle_s >= 0.0, "≥ 0")?;
        check("unsettle_s", self.unsettle_s, self.unsettle_s >= 0.0, "≥ 0")?;
        if let Some(v) = self.settle_speed_m_s {
            check("settle_speed_m_s", v, v > 0.0, "> 0")?;
        }
        if let Some(v) = self.extension_slack {
            check("extension_slack", v, v >= 0.0, "≥ 0")?;
        }

        check(
            "max_length_change",
            self.max_length_change,
            (0.0..=0.2).contains(&self.max_length_change),
            "in [0, 0.2]",
        )?;
        if let Some(v) = self.toe_slide_m_s {
            check("toe_slide_m_s", v, v > 0.0, "> 0")?;
        }
        if let Some(t) = self.pivot_tolerance_deg {
            check(
                "pivot_tolerance_deg",
                t,
                (0.0..=180.0).contains(&t),
                "in [0, 180]",
            )?;
        }
        Ok(())
    }
}

/// Everything the solve needs about one leg, per frame.
struct LegPlan {
    /// The constraint planting this leg at each frame.
    planted: Vec<Option<usize>>,
    /// Ankle target at planted frames.
    target: Vec<DVec3>,
    /// Distance hip → ankle reached exactly.
    reach: Vec<f64>,
    /// Distance hip → ankle the root is moved to keep a planted target
    /// within (`extension_slack`; else `reach`).
    root_reach: Vec<f64>,
    /// Thigh + shank length.
    chain: Vec<f64>,
    /// Ankle offset beyond the root's rigid motion (blended).
    offset: Vec<DVec3>,
    /// Yaw correction of the foot about the ankle, world space (blended);
    /// the toe joint gets only this part.
    yaw: Vec<DQuat>,
    /// Heel-lift lag: the pitch correction of the foot, world space, applied
    /// after the yaw (blended over the lift window).
    pitch: Vec<DQuat>,
    /// Heel-lift lag: how much lower the ankle is than the source's (m,
    /// blended over the lift window).
    lift: Vec<f64>,
    /// Settling ([`PlantHeight::OnGround`]): how much lower the ankle
    /// target is than the plant's constant height offset puts it, so that
    /// the lowest sole point is on the ground (m, ≤ 0; blended over the
    /// lift window).
    settle: Vec<f64>,
    /// Thigh and shank length scale.
    scale: Vec<f64>,
}

impl LegPlan {
    /// The ankle's IK target at frame `f`: the source ankle moved by the
    /// blended offset and lowered by the heel-lift lag.
    fn ik_target(&self, poses: &WorldPoses, leg: &LegChain, f: usize) -> DVec3 {
        poses.position(f, leg.ankle) + self.offset[f] + DVec3::new(0.0, self.lift[f], 0.0)
    }
}

/// The share of a leg's length (thigh + shank) below which
/// `extension_slack` never asks the root to pull a hip in: the knee swings
/// fast only near full extension (about 4.6 rad per unit of extension at
/// 0.9, 8.1 at 0.97), and pulling a bent leg's hip in moves the root by
/// much in a frame. Measured: docs/decisions/compose-footskate-settings.md.
const SLACK_FROM_EXTENSION: f64 = 0.9;

/// Raised-cosine kernel of half-width `half` frames (1 at 0, 0 at ±(half+1)).
fn kernel(x: usize, half: usize) -> f64 {
    0.5 * (1.0 + (std::f64::consts::PI * x as f64 / (half + 1) as f64).cos())
}

fn frames_for(seconds: f64, frame_time: f64) -> usize {
    (seconds / frame_time).round().max(0.0) as usize
}

/// The frames a landing settles over: `frames` (`settle_s`), or as many
/// as `drop` (m, the sole's height above the plant's ground at its first
/// frame) takes at `speed` (m/s, `settle_speed_m_s`) when that is more,
/// those at most half the plant's `span` (last − first frame).
fn settle_frames(
    frames: usize,
    drop: f64,
    speed: Option<f64>,
    frame_time: f64,
    span: usize,
) -> usize {
    let Some(v) = speed else { return frames };
    let need = (drop.max(0.0) / (v * frame_time)).ceil();
    // (A NaN drop, a sole without a height, needs nothing.)
    let need = if need.is_finite() { need as usize } else { 0 };
    frames.max(need.min(span / 2))
}

/// Shortest-path slerp.
fn slerp(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a.slerp(b, t).normalize()
}

/// Maximal runs of consecutive planted frames.
fn runs(planted: &[Option<usize>]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (f, p) in planted.iter().enumerate() {
        match (p.is_some(), start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                out.push((s, f - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, planted.len() - 1));
    }
    out
}

/// The smooth union `a + b − a·b` of two fades in 0..=1: at least the
/// larger, at most 1, and as smooth as they are (the larger of the two
/// has a corner where they cross, a jump in the fading offset's rate).
fn either(a: f64, b: f64) -> f64 {
    a + b - a * b
}

/// Fills the frames outside plants: across gaps of at most `2 · window`
/// frames a smoothstep interpolation, scaled by the smooth union
/// ([`either`]) of the two fades below; else a fade to `zero` over
/// `window` frames after a plant and before the next.
fn blend_out<T: Copy>(
    planted: &[Option<usize>],
    values: &mut [T],
    window: usize,
    zero: T,
    lerp: impl Fn(T, T, f64) -> T,
) {
    let n = values.len();
    let runs = runs(planted);
    let fade_after = |values: &mut [T], end: usize| {
        let v = values[end];
        for k in 1..=window {
            if end + k >= n {
                break;
            }
            values[end + k] = lerp(zero, v, smoothstep(1.0 - k as f64 / (window + 1) as f64));
        }
    };
    let fade_before = |values: &mut [T], start: usize| {
        let v = values[start];
        for k in 1..=window.min(start) {
            values[start - k] = lerp(zero, v, smoothstep(1.0 - k as f64 / (window + 1) as f64));
        }
    };
    if let Some(&(s, _)) = runs.first() {
        fade_before(values, s);
    }
    for pair in runs.windows(2) {
        let ((_, ea), (sb, _)) = (pair[0], pair[1]);
        let gap = sb - ea - 1;
        if gap <= 2 * window {
            // Interpolate, pulled toward zero by as much as the two fades
            // would be: short gaps interpolate, gaps near 2·window come back
            // close to the source in their middle.
            let (va, vb) = (values[ea], values[sb]);
            let fade = |k: usize| smoothstep(1.0 - k as f64 / (window + 1) as f64);
            for (f, value) in values.iter_mut().enumerate().take(sb).skip(ea + 1) {
                let weight = either(fade(f - ea), fade(sb - f));
                let between = lerp(va, vb, smoothstep((f - ea) as f64 / (sb - ea) as f64));
                *value = lerp(zero, between, weight);
            }
        } else {
            fade_after(values, ea);
            fade_before(values, sb);
        }
    }
    if let Some(&(_, e)) = runs.last() {
        fade_after(values, e);
    }
}

/// Cubic Hermite from `(a, da)` at `u = 0` to `(b, db)` at `u = 1`
/// (tangents per unit of `u`).
fn hermite(a: DVec3, da: DVec3, b: DVec3, db: DVec3, u: f64) -> DVec3 {
    let (u2, u3) = (u * u, u * u * u);
    a * (2.0 * u3 - 3.0 * u2 + 1.0)
        + da * (u3 - 2.0 * u2 + u)
        + b * (-2.0 * u3 + 3.0 * u2)
        + db * (u3 - u2)
}

/// [`blend_out`] for the ankle offsets, continuous in horizontal velocity
/// too: at a plant's ends the offset changes at the rate the pinned
/// ankle's source moves (offset = target − source), so a fade that starts
/// flat would let the ankle jump from standing still to the source's speed
/// in one frame (a kink at every toe-off). A fade to zero after or before
/// a plant is a cubic Hermite curve that leaves the plant with the
/// offset's own rate. Across a gap of at most `2 · window` frames the
/// offset is carried from one plant's value and rate to the next's along
/// the curve of least weighted acceleration ([`calm_gap`]): its
/// acceleration is put where the source ankle's (`source`, world
/// positions per frame of `frame_time` s) is small, mid-swing, not at the
/// lift-off and the touch-down where the source's own is largest. Next to
/// a one-frame plant, or where the source leg folds (`extension`, hip–ankle
/// distance over leg length per frame, below [`FOLDED_EXTENSION`]), the
/// gap is the cubic Hermite curve pulled toward the source mid-gap by the
/// smooth union of the two fades ([`either`]). Height rates are not carried
/// (the rising heel's rate would keep the swinging foot low, skimming the
/// ground). Why: `docs/decisions/footskate-ik-calm-swing.md`.
fn blend_out_offsets(
    planted: &[Option<usize>],
    values: &mut [DVec3],
    window: usize,
    source: &[DVec3],
    extension: &[f64],
    frame_time: f64,
) {
    debug_assert_eq!(source.len(), values.len());
    let n = values.len();
    let runs = runs(planted);
    // Per-frame rate of the offset at a run's ends (zero for one-frame
    // runs), horizontal only.
    let rate_end = |values: &[DVec3], (s, e): (usize, usize)| {
        if e > s {
            (values[e] - values[e - 1]).with_y(0.0)
        } else {
            DVec3::ZERO
        }
    };
    let rate_start = |values: &[DVec3], (s, e): (usize, usize)| {
        if e > s {
            (values[s + 1] - values[s]).with_y(0.0)
        } else {
            DVec3::ZERO
        }
    };
    let span = (window + 1) as f64;
    let fade_after = |values: &mut [DVec3], run: (usize, usize)| {
        let (v, d) = (values[run.1], rate_end(values, run) * span);
        for k in 1..=window {
            if run.1 + k >= n {
                break;
            }
            values[run.1 + k] = hermite(v, d, DVec3::ZERO, DVec3::ZERO, k as f64 / span);
        }
    };
    let fade_before = |values: &mut [DVec3], run: (usize, usize)| {
        let (v, d) = (values[run.0], rate_start(values, run) * span);
        for k in 1..=window.min(run.0) {
            // Backwards from the plant: u = k / span, tangent reversed.
            values[run.0 - k] = hermite(v, -d, DVec3::ZERO, DVec3::ZERO, k as f64 / span);
        }
    };
    if let Some(&first) = runs.first() {
        fade_before(values, first);
    }
    for pair in runs.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (ea, sb) = (a.1, b.0);
        let gap = sb - ea - 1;
        // (A one-frame plant has no rate to carry, and a leg that folds
        // would swing its knee by the offset times its leg length over the
        // hip–ankle distance: those gaps keep the smoothstep
        // interpolation, pulled toward the source mid-gap.)
        let folded = extension[ea..=sb].iter().any(|&e| e < FOLDED_EXTENSION);
        if gap <= 2 * window && a.1 > a.0 && b.1 > b.0 && !folded {
            let (ra, rb) = (rate_end(values, a), rate_start(values, b));
            calm_gap(values, source, frame_time, (ea, sb), (ra, rb));
        } else if gap <= 2 * window {
            let len = (sb - ea) as f64;
            let (va, da) = (values[ea], rate_end(values, a) * len);
            let (vb, db) = (values[sb], rate_start(values, b) * len);
            let fade = |k: usize| smoothstep(1.0 - k as f64 / (window + 1) as f64);
            for (f, value) in values.iter_mut().enumerate().take(sb).skip(ea + 1) {
                let weight = either(fade(f - ea), fade(sb - f));
                *value = hermite(va, da, vb, db, (f - ea) as f64 / len) * weight;
            }
        } else {
            fade_after(values, a);
            fade_before(values, b);
        }
    }
    if let Some(&last) = runs.last() {
        fade_after(values, last);
    }
}

/// A source leg whose hip–ankle distance falls below this share of its
/// length during a gap (a jump's tuck) has the gap's offset pulled toward
/// the source mid-gap, not carried: near the fold the knee moves by about
/// the offset times the leg's length over that distance. Measured:
/// `docs/decisions/footskate-ik-calm-swing.md`.
const FOLDED_EXTENSION: f64 = 0.4;

/// The source acceleration (m/s²) at which [`calm_gap`] weighs a frame
/// twice: about a walking ankle's mid-swing (the largest at a touch-down are
/// 30–80). Measured: `docs/decisions/footskate-ik-calm-swing.md`.
const CALM_ACCEL_M_S2: f64 = 18.0;

/// Fills `values` strictly between the plant frames `ea < sb` with the
/// curve of least weighted acceleration that leaves `values[ea]` at
/// `rates.0` and reaches `values[sb]` at `rates.1` (per frame): it
/// minimises `Σ w(f) |Δ²v(f)|²` over `f = ea..=sb` with `w(f) = 1 +
/// (|Δ²source(f)| / dt² / CALM_ACCEL_M_S2)²`. With a still source this is
/// the cubic Hermite curve.
fn calm_gap(
    values: &mut [DVec3],
    source: &[DVec3],
    frame_time: f64,
    (ea, sb): (usize, usize),
    rates: (DVec3, DVec3),
) {
    // Unknowns u(i) = v(ea + 1 + i), m of them; the frames ea − 1 and
    // sb + 1 are fixed by the rates.
    let m = sb - ea - 1;
    if m == 0 {
        return;
    }
    let last = source.len() - 1;
    // (Frame indices as isize: ea − 1 is −1 after a plant at frame 0.)
    let (ea_i, sb_i) = (ea as isize, sb as isize);
    let known = |f: isize| -> Option<DVec3> {
        match f {
            f if f == ea_i - 1 => Some(values[ea] - rates.0),
            f if f == ea_i => Some(values[ea]),
            f if f == sb_i => Some(values[sb]),
            f if f == sb_i + 1 => Some(values[sb] + rates.1),
            _ => None,
        }
    };
    // The normal equations, a symmetric pentadiagonal system: diagonals
    // d (0), e (+1), g (+2).
    let (mut d, mut e, mut g) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut rhs = vec![DVec3::ZERO; m];
    let scale = CALM_ACCEL_M_S2 * frame_time * frame_time;
    for r in ea..=sb {
        // (At the clip's first and last frames the missing neighbour is
        // the frame itself.)
        let (lo, hi) = (r.saturating_sub(1), (r + 1).min(last));
        let a = (source[hi] - source[r] * 2.0 + source[lo]).length();
        let w = 1.0 + (a / scale).powi(2);
        let r = r as isize;
        let terms = [(r - 1, 1.0), (r, -2.0), (r + 1, 1.0)];
        let fixed: DVec3 = terms
            .iter()
            .filter_map(|&(f, c)| known(f).map(|v| v * c))
            .sum();
        let free: Vec<(usize, f64)> = terms
            .iter()
            .filter(|&&(f, _)| f > ea_i && f < sb_i)
            .map(|&(f, c)| ((f - ea_i - 1) as usize, c))
            .collect();
        for &(i, ci) in &free {
            rhs[i] -= fixed * (w * ci);
            for &(j, cj) in &free {
                match j.checked_sub(i) {
                    Some(0) => d[i] += w * ci * cj,
                    Some(1) => e[i] += w * ci * cj,
                    Some(2) => g[i] += w * ci * cj,
                    _ => {}
                }
            }
        }
    }
    let u = solve_pentadiagonal(&d, &e, &g, &rhs);
    for (i, ui) in u.into_iter().enumerate() {
        values[ea + 1 + i] = ui;
    }
}

/// Solves the symmetric positive definite pentadiagonal system with
/// diagonal `d`, first super-diagonal `e` and second `g` (LDLᵀ).
fn solve_pentadiagonal(d: &[f64], e: &[f64], g: &[f64], rhs: &[DVec3]) -> Vec<DVec3> {
    let m = d.len();
    // L has unit diagonal and sub-diagonals l1 (i, i−1) and l2 (i, i−2).
    let (mut dd, mut l1, mut l2) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for i in 0..m {
        if i >= 2 {
            l2[i] = g[i - 2] / dd[i - 2];
        }
        if i >= 1 {
            let mut v = e[i - 1];
            if i >= 2 {
                v -= l2[i] * dd[i - 2] * l1[i - 1];
            }
            l1[i] = v / dd[i - 1];
        }
        let mut v = d[i];
        if i >= 1 {
            v -= l1[i] * l1[i] * dd[i - 1];
        }
        if i >= 2 {
            v -= l2[i] * l2[i] * dd[i - 2];
        }
        dd[i] = v;
    }
    let mut y = rhs.to_vec();
    for i in 0..m {
        if i >= 1 {
            y[i] = y[i] - y[i - 1] * l1[i];
        }
        if i >= 2 {
            y[i] = y[i] - y[i - 2] * l2[i];
        }
    }
    for i in 0..m {
        y[i] /= dd[i];
    }
    for i in (0..m).rev() {
        if i + 1 < m {
            y[i] = y[i] - y[i + 1] * l1[i + 1];
        }
        if i + 2 < m {
            y[i] = y[i] - y[i + 2] * l2[i + 2];
        }
    }
    y
}

/// Keeps a swinging foot (frames between plants) above the ground of the
/// nearer plant. First, the fading height offsets ([`blend_out_offsets`]
/// spreads a plant's correction into the swing) never push its lowest sole
/// point below that ground or below the source's, when that is lower: a
/// plant pulled down by a few centimetres lowers the frames before and
/// after it, whose source foot may already be at ground level. Then a
/// swinging foot still below the ground (the source's own) is lifted onto
/// it, by a smooth envelope of the shortfall that eases in and out over
/// `lift_window` frames and tapers to nothing at the plants, and never
/// less than the frame's own shortfall, counting the heel-lift lag still
/// being released (`plan.lift`, blended before this). The foot's turn,
/// blended later, is not counted. `None` leaves the source's swings as
/// they are (captured motion).
///
/// Why: `docs/decisions/footskate-ik-settling.md`.
fn keep_above_ground(
    leg: &LegChain,
    poses: &WorldPoses,
    constraints: &[PlantConstraint],
    plan: &mut LegPlan,
    lift_window: Option<usize>,
) {
    let n = plan.planted.len();
    // Per frame, the nearest planted frame of this leg: (distance in
    // frames, that plant's ground); the earlier plant on a tie.
    let grounds: Vec<Option<f64>> = plan
        .planted
        .iter()
        .map(|p| p.map(|ci| constraints[ci].position.y))
        .collect();
    let nearest = crate::metrics::nearest_plant(&grounds);
    // Limit the offsets, and note how far each swinging frame's sole is
    // still below the ground (for the lift below).
    let mut need = vec![0.0; n];
    for f in 0..n {
        let (Some((d, ground)), None) = (nearest[f], plan.planted[f]) else {
            continue;
        };
        debug_assert!(d > 0);
        let sole = leg.sole_height(poses, f);
        if plan.offset[f].y < 0.0 {
            let floor = (ground - sole).min(0.0);
            if plan.offset[f].y < floor {
                plan.offset[f].y = floor;
            }
        }
        need[f] = (ground - sole - plan.offset[f].y - plan.lift[f]).max(0.0);
    }
    let Some(w) = lift_window else { return };
    // A smooth envelope over the needs: at least each frame's own, easing
    // in and out over `w` frames, planted frames untouched. The spread part
    // tapers to nothing at the plants (a dip a few frames after a toe-off
    // would otherwise lift the frame next to the plant by almost as much:
    // a jump out of the plant).
    let mut lift = vec![0.0_f64; n];
    for (g, &d) in need.iter().enumerate() {
        if d <= 0.0 {
            continue;
        }
        let first = g.saturating_sub(w);
        for (f, l) in lift
            .iter_mut()
            .enumerate()
            .take((g + w).min(n - 1) + 1)
            .skip(first)
        {
            let k = smoothstep(1.0 - f.abs_diff(g) as f64 / (w + 1) as f64);
            let to_plant = nearest[f].map_or(usize::MAX, |(d, _)| d);
            let taper = smoothstep((to_plant as f64 / (w + 1) as f64).min(1.0));
            *l = l.max(d * k * taper);
        }
    }
    for (l, &d) in lift.iter_mut().zip(&need) {
        *l = l.max(d);
    }
    for ((o, l), p) in plan.offset.iter_mut().zip(&lift).zip(&plan.planted) {
        if p.is_none() && *l > 0.0 {
            o.y += l;
        }
    }
}

/// The point nearest `p` inside every ball `(centre, radius)` (at most two);
/// when two balls do not intersect, the point that violates both equally.
fn project(p: DVec3, balls: &[(DVec3, f64)]) -> DVec3 {
    let inside = |q: DVec3, (c, r): (DVec3, f64)| (q - c).length() <= r * (1.0 + 1e-12) + 1e-15;
    let onto = |q: DVec3, (c, r): (DVec3, f64)| {
        let d = q - c;
        let len = d.length();
        if len <= r { q } else { c + d * (r / len) }
    };
    match balls {
        [] => p,
        [b] => onto(p, *b),
        [b1, b2, ..] => {
            if inside(p, *b1) && inside(p, *b2) {
                return p;
            }
            let q1 = onto(p, *b1);
            if inside(q1, *b2) {
                return q1;
            }
            let q2 = onto(p, *b2);
            if inside(q2, *b1) {
                return q2;
            }
            let ((c1, r1), (c2, r2)) = (*b1, *b2);
            let axis = c2 - c1;
            let d = axis.length();
            if d <= 1e-15 {
                return if r1 <= r2 { q1 } else { q2 };
            }
            let e = axis / d;
            if d >= r1 + r2 {
                return c1 + e * ((d + r1 - r2) / 2.0);
            }
            // The intersection circle.
            let along = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
            let radius = (r1 * r1 - along * along).max(0.0).sqrt();
            let centre = c1 + e * along;
            let off = p - centre;
            let radial = (off - e * e.dot(off))
                .try_normalize()
                .unwrap_or_else(|| e.any_orthonormal_vector());
            centre + radial * radius
        }
    }
}

/// Root offsets that make every planted target reachable, smooth: the
/// smallest per-frame offsets spread over `half` frames either side (by
/// passes that add each frame's shortfall with the raised-cosine kernel),
/// then smoothed by the same kernel normalised, and what is still short
/// added the same way. The first alone gives a run of planted frames a flat
/// top that falls off within the kernel's last few frames (a 105 m/s² hip
/// in a held-out composition, docs/decisions/footskate-ik-calm-swing.md).
fn solve_root(balls: &[Vec<(DVec3, f64)>], half: usize) -> Vec<DVec3> {
    let n = balls.len();
    let norm = (half + 1) as f64;
    // One pass: each frame's shortfall spread by the kernel, divided by
    // the larger of the kernel weights reaching a frame and `floor`.
    let mut acc = vec![DVec3::ZERO; n];
    let mut weight = vec![0.0; n];
    let mut pass = |offsets: &mut [DVec3], floor: f64| -> f64 {
        acc.fill(DVec3::ZERO);
        weight.fill(0.0);
        let mut worst: f64 = 0.0;
        for f in 0..n {
            if balls[f].is_empty() {
                continue;
            }
            let need = project(offsets[f], &balls[f]) - offsets[f];
            if need == DVec3::ZERO {
                continue;
            }
            worst = worst.max(need.length());
            for g in f.saturating_sub(half)..=(f + half).min(n - 1) {
                let k = kernel(f.abs_diff(g), half);
                acc[g] += need * k;
                weight[g] += k;
            }
        }
        if worst > 1e-9 {
            for g in 0..n {
                if weight[g] > 0.0 {
                    offsets[g] += acc[g] / weight[g].max(floor);
                }
            }
        }
        worst
    };
    // The smallest offsets, spread: a flat top over a run of planted
    // frames that falls off within the kernel's last frames.
    let mut flat = vec![DVec3::ZERO; n];
    for _ in 0..64 {
        if pass(&mut flat, 1.0) <= 1e-9 {
            break;
        }
    }
    // Smoothed by the normalised kernel, then what is still short added
    // the same way (an isolated frame converges by half / (half + 1) a
    // pass).
    let mut offsets: Vec<DVec3> = (0..n)
        .map(|g| {
            let lo = g.saturating_sub(half);
            let hi = (g + half).min(n - 1);
            (lo..=hi)
                .map(|f| flat[f] * kernel(f.abs_diff(g), half))
                .sum::<DVec3>()
                / norm
        })
        .collect();
    for _ in 0..64 * (half + 1) {
        if pass(&mut offsets, norm) <= 1e-9 {
            break;
        }
    }
    for f in 0..n {
        if !balls[f].is_empty() {
            offsets[f] = project(offsets[f], &balls[f]);
        }
    }
    offsets
}

impl KovarCleaner {
    /// A cleaner with these options.
    pub fn new(options: CleanupOptions) -> KovarCleaner {
        KovarCleaner { options }
    }

    fn plan_leg(
        &self,
        clip: &Clip,
        poses: &WorldPoses,
        leg: &LegChain,
        constraints: &[PlantConstraint],
    ) -> LegPlan {
        let n = clip.frame_count();
        let mut plan = LegPlan {
            planted: vec![None; n],
            target: vec![DVec3::ZERO; n],
            reach: vec![0.0; n],
            root_reach: vec![0.0; n],
            chain: vec![0.0; n],
            offset: vec![DVec3::ZERO; n],
            yaw: vec![DQuat::IDENTITY; n],
            pitch: vec![DQuat::IDENTITY; n],
            lift: vec![0.0; n],
            settle: vec![0.0; n],
            scale: vec![1.0; n],
        };
        for f in 0..n {
            let h = poses.position(f, leg.hip);
            let k = poses.position(f, leg.knee);
            let a = poses.position(f, leg.ankle);
            let chain = (k - h).length() + (a - k).length();
            plan.chain[f] = chain;
            let source = (a - h).length();
            plan.reach[f] = (self.options.soften * chain).max(source).min(chain);
            plan.root_reach[f] = match self.options.extension_slack {
                Some(slack) => {
                    plan.reach[f].min((source + slack * chain).max(SLACK_FROM_EXTENSION * chain))
                }
                None => plan.reach[f],
            };
        }
        for (ci, c) in constraints.iter().enumerate() {
            if c.foot != leg.side {
                continue;
            }
            let ground = (c.first_frame..=c.last_frame)
                .map(|f| leg.sole_height(poses, f))
                .fold(f64::INFINITY, f64::min);
            // (A toe-off pivot lets the heel rise as the clip has it.)
            let slide = self
                .options
                .toe_slide_m_s
                .filter(|_| c.toe_from.is_none())
                .map(|v| v * clip.frame_time());
            // (The toe point the pivot holds, set at the frame before it.)
            let mut held_toe: Option<DVec3> = None;
            let settle_frames = settle_frames(
                frames_for(self.options.settle_s, clip.frame_time()),
                leg.sole_height(poses, c.first_frame) - ground,
                self.options.settle_speed_m_s,
                clip.frame_time(),
                c.last_frame - c.first_frame,
            );
            let unsettle_frames = frames_for(self.options.unsettle_s, clip.frame_time());
            // (horizontal ankle → toe distance, pitch) of the previous frame.
            let mut previous: Option<(f64, f64)> = None;
            let mut pivot_heading = c.heading_deg;
            for f in c.first_frame..=c.last_frame {
                let a = poses.position(f, leg.ankle);
                let toe = leg.toe_position(poses, f) - a;
                let length = toe.length();
                let pitch_source = foot_pitch(toe).unwrap_or(0.0);
                // Toe-off: the heel rises no faster than the toe may slide.
                let mut pitch = pitch_source;
                if let (Some(v), Some((reach_before, pitch_before))) = (slide, previous)
                    && pitch_before >= 0.0
                    && pitch > pitch_before
                    && length > 0.0
                {
                    let reach_min = reach_before - v;
                    if length * pitch.cos() < reach_min {
                        pitch = (reach_min / length).clamp(-1.0, 1.0).acos();
                    }
                }
                previous = Some((length * pitch.cos(), pitch));
                let lift = length * (pitch.sin() - pitch_source.sin());
                plan.planted[f] = Some(ci);
                // A landing settles onto the ground over the plant's first
                // frames instead of being pulled down before it touches (a
                // plant at the clip's first frame has no landing).
                let settle_in = match f - c.first_frame {
                    i if c.first_frame > 0 && i < settle_frames => {
                        smoothstep((i + 1) as f64 / (settle_frames + 1) as f64)
                    }
                    _ => 1.0,
                };
                // A lift-off rises with the source over the plant's last
                // frames (a plant at the clip's last frame has none).
                let settle_out = match c.last_frame - f {
                    i if c.last_frame + 1 < n && i < unsettle_frames => {
                        smoothstep((i + 1) as f64 / (unsettle_frames + 1) as f64)
                    }
                    _ => 1.0,
                };
                let settle = match self.options.plant_height {
                    PlantHeight::KeepSourceMotion => 0.0,
                    PlantHeight::OnGround => {
                        (ground - leg.sole_height(poses, f)) * settle_in * settle_out
                    }
                };
                plan.settle[f] = settle;
                plan.target[f] = DVec3::new(
                    c.position.x,
                    a.y + lift - ground + c.position.y + settle,
                    c.position.z,
                );
                plan.lift[f] = lift;
                // (A toe straight above or below the ankle has no heading:
                // the previous frame's is kept.)
                let heading = match (self.options.pivot_tolerance_deg, horizontal_yaw_deg(toe)) {
                    (Some(t), Some(source)) => {
                        let d = wrap_deg(source - c.heading_deg);
                        c.heading_deg + (d - d.clamp(-t, t))
                    }
                    (Some(_), None) => pivot_heading,
                    (None, _) => c.heading_deg,
                };
                pivot_heading = heading;
                // Toe-off: the toe held where the foot put it the frame
                // before, the ankle at the clip's reach behind it.
                if let Some(t) = c.toe_from {
                    let h = heading.to_radians();
                    let forward = DVec3::new(h.sin(), 0.0, h.cos());
                    // The clip's horizontal ankle → toe reach.
                    let reach = toe.with_y(0.0).length();
                    if f + 1 == t {
                        held_toe = Some(plan.target[f].with_y(0.0) + forward * reach);
                    } else if let Some(held) = held_toe.filter(|_| f >= t) {
                        let ankle = held - forward * reach;
                        plan.target[f].x = ankle.x;
                        plan.target[f].z = ankle.z;
                    }
                }
                if let (Some(yaw), Some(both)) = (
                    foot_correction(toe, heading, None),
                    foot_correction(toe, heading, Some(pitch)),
                ) {
                    plan.yaw[f] = yaw;
                    plan.pitch[f] = (yaw.inverse() * both).normalize();
                }
            }
        }
        plan
    }
}

impl FootskateCleaner for KovarCleaner {
    fn clean(
        &self,
        clip: &Clip,
        feet: &FootJoints,
        constraints: &[PlantConstraint],
    ) -> Result<Cleaned, CleanupError> {
        self.options.validate()?;
        let n = clip.frame_count();
        validate(constraints, n)?;
        let skeleton = clip.skeleton();
        let mut legs = Legs::topology(skeleton, feet)?;
        if constraints.is_empty() {
            return Ok(Cleaned {
                clip: clip.clone(),
                residuals: Vec::new(),
            });
        }
        let poses = WorldPoses::compute_for(clip, &legs.joints_used(), &legs.sites_used());
        legs.estimate_hinges(&poses)?;
        // (Settling onto the ground counts the heel of a foot pitched up at
        // its heel strike; kept source motion measures as constraints are
        // built, from the ankle and toe.)
        if self.options.plant_height == PlantHeight::OnGround {
            legs.estimate_heels(&poses, |side, f| {
                constraints
                    .iter()
                    .any(|c| c.foot == side && (c.first_frame..=c.last_frame).contains(&f))
            });
        }
        if self.options.max_length_change > 0.0 {
            for leg in [&legs.left, &legs.right] {
                for j in [leg.knee, leg.ankle] {
                    if !skeleton.joints()[j].has_position_channels() {
                        return Err(CleanupError::LengthChangeNeedsPositionChannels {
                            joint: skeleton.joints()[j].name.clone(),
                        });
                    }
                }
            }
        }
        let dt = clip.frame_time();
        let window = frames_for(self.options.blend_s, dt);
        let lift_window = frames_for(self.options.lift_release_s, dt);
        let root_half = frames_for(self.options.root_smoothing_s, dt);
        let chains = [&legs.left, &legs.right];
        let mut plans = chains.map(|leg| self.plan_leg(clip, &poses, leg, constraints));

        for (leg, plan) in chains.iter().zip(plans.iter_mut()) {
            // The offset without the settling: its constant height part is
            // spread like the horizontal one, the settling only over the
            // lift window (added back below).
            for f in 0..n {
                if plan.planted[f].is_some() {
                    plan.offset[f] = plan.target[f]
                        - poses.position(f, leg.ankle)
                        - DVec3::new(0.0, plan.lift[f] + plan.settle[f], 0.0);
                }
            }
            let source: Vec<DVec3> = (0..n).map(|f| poses.position(f, leg.ankle)).collect();
            let extension: Vec<f64> = (0..n)
                .map(|f| (source[f] - poses.position(f, leg.hip)).length() / plan.chain[f])
                .collect();
            blend_out_offsets(
                &plan.planted,
                &mut plan.offset,
                window,
                &source,
                &extension,
                clip.frame_time(),
            );
            blend_out(
                &plan.planted,
                &mut plan.settle,
                lift_window,
                0.0,
                |a, b, t| a + (b - a) * t,
            );
            for (o, s) in plan.offset.iter_mut().zip(&plan.settle) {
                o.y += s;
            }
            // The heel-lift lag's height is released first: it lowers the
            // ankle in the frames after a plant, which the swing's lift
            // below must count.
            blend_out(
                &plan.planted,
                &mut plan.lift,
                lift_window,
                0.0,
                |a, b, t| a + (b - a) * t,
            );
            // (Captured motion's swings are its own: lifted only for
            // synthesised motion.)
            let lift = (self.options.plant_height == PlantHeight::OnGround).then_some(lift_window);
            keep_above_ground(leg, &poses, constraints, plan, lift);
            blend_out(&plan.planted, &mut plan.yaw, window, DQuat::IDENTITY, slerp);
            blend_out(
                &plan.planted,
                &mut plan.pitch,
                window,
                DQuat::IDENTITY,
                slerp,
            );
        }

        // Root offsets.
        let root_movable = skeleton.joint(0).is_some_and(|j| j.has_position_channels());
        // With `root_for_landing`, per leg and frame, the frames to the
        // leg's next planted frame (`None`: there is none).
        let ahead = self.options.root_for_landing.then(|| {
            plans.each_ref().map(|p| {
                let mut ahead: Vec<Option<usize>> = vec![None; n];
                for f in (0..n.saturating_sub(1)).rev() {
                    ahead[f] = match p.planted[f + 1] {
                        Some(_) => Some(1),
                        None => ahead[f + 1].map(|k| k + 1),
                    };
                }
                ahead
            })
        });
        // A leg about to land: not planted, planted within the `blend_s`
        // that the correction fades in over (for a walk, most of its
        // swing), while the other foot is planted (in a flight the root's
        // path is ballistic).
        let landing = |i: usize, f: usize| {
            plans[i].planted[f].is_none()
                && plans[1 - i].planted[f].is_some()
                && ahead
                    .as_ref()
                    .is_some_and(|a| a[i][f].is_some_and(|k| k <= window))
        };
        let mut balls: Vec<Vec<(DVec3, f64)>> = vec![Vec::with_capacity(2); n];
        for (f, frame) in balls.iter_mut().enumerate() {
            for (leg, p) in chains.iter().zip(&plans) {
                if p.planted[f].is_some() {
                    frame.push((p.target[f] - poses.position(f, leg.hip), p.root_reach[f]));
                }
            }
            for (i, (leg, p)) in chains.iter().zip(&plans).enumerate() {
                if !landing(i, f) {
                    continue;
                }
                let ball = (
                    p.ik_target(&poses, leg, f) - poses.position(f, leg.hip),
                    p.root_reach[f],
                );
                // Never at the planted foot's expense: kept only where both
                // balls meet.
                if frame.iter().all(|&(c, r)| c.distance(ball.0) <= r + ball.1) {
                    frame.push(ball);
                }
            }
        }
        let root = if root_movable {
            solve_root(&balls, root_half)
        } else {
            vec![DVec3::ZERO; n]
        };

        for (leg, plan) in chains.iter().zip(plans.iter_mut()) {
            // Optional length scale for plants still out of reach.
            if self.options.max_length_change > 0.0 {
                let mut need = vec![0.0; n];
                for f in 0..n {
                    if plan.planted[f].is_some() {
                        let d = (plan.target[f] - poses.position(f, leg.hip) - root[f]).length();
                        if d > plan.reach[f] {
                            need[f] = (d / plan.reach[f] - 1.0).min(self.options.max_length_change);
                        }
                    }
                }
                for (f, &v) in need.iter().enumerate() {
                    if v > 0.0 {
                        for g in f.saturating_sub(window)..=(f + window).min(n - 1) {
                            let s = 1.0 + v * kernel(f.abs_diff(g), window);
                            plan.scale[g] = plan.scale[g].max(s);
                        }
                    }
                }
            }
        }

        // Solve frame by frame.
        // The output's poses, edited in place (cheaper than cloning the clip,
        // which also copies its channel values).
        let joints = skeleton.joint_count();
        let mut all_translations = Vec::new();
        let mut all_rotations = Vec::new();
        let mut edited = false;
        let mut unreached = [vec![false; n], vec![false; n]];
        for f in 0..n {
            let active: [bool; 2] = [0, 1].map(|i| {
                let p = &plans[i];
                root[f] != DVec3::ZERO
                    || p.offset[f] != DVec3::ZERO
                    || p.lift[f] != 0.0
                    || p.yaw[f] != DQuat::IDENTITY
                    || p.pitch[f] != DQuat::IDENTITY
                    || p.scale[f] != 1.0
            });
            if root[f] == DVec3::ZERO && !active[0] && !active[1] {
                continue;
            }
            if !edited {
                edited = true;
                all_translations.reserve_exact(n * joints);
                all_rotations.reserve_exact(n * joints);
                for g in 0..n {
                    all_translations.extend_from_slice(clip.frame_translations(g));
                    all_rotations.extend_from_slice(clip.frame_rotations(g));
                }
            }
            let translations = &mut all_translations[f * joints..(f + 1) * joints];
            let rotations = &mut all_rotations[f * joints..(f + 1) * joints];
            translations[0] += root[f];
            for i in 0..2 {
                if !active[i] {
                    continue;
                }
                let (leg, plan) = (chains[i], &plans[i]);
                let hip_rotation = poses.rotation(f, leg.hip);
                let knee_rotation = poses.rotation(f, leg.knee);
                let hip = poses.position(f, leg.hip) + root[f];
                let (knee, ankle) = if plan.scale[f] != 1.0 {
                    translations[leg.knee] *= plan.scale[f];
                    translations[leg.ankle] *= plan.scale[f];
                    let knee = hip + hip_rotation * translations[leg.knee];
                    (knee, knee + knee_rotation * translations[leg.ankle])
                } else {
                    (
                        poses.position(f, leg.knee) + root[f],
                        poses.position(f, leg.ankle) + root[f],
                    )
                };
                let job = TwoBoneIkJob {
                    target: plan.ik_target(&poses, leg, f),
                    mid_axis: leg.hinge_axis,
                    pole_vector: None,
                    soften: (plan.reach[f] / plan.chain[f]).clamp(f64::MIN_POSITIVE, 1.0),
                    weight: 1.0,
                    start: JointTransform {
                        position: hip,
                        rotation: hip_rotation,
                    },
                    mid: JointTransform {
                        position: knee,
                        rotation: knee_rotation,
                    },
                    end: ankle,
                };
                let solved = job.run().map_err(|source| CleanupError::Ik {
                    frame: f,
                    side: leg.side,
                    source,
                })?;
                rotations[leg.hip] = (rotations[leg.hip] * solved.start_correction).normalize();
                rotations[leg.knee] = (rotations[leg.knee] * solved.mid_correction).normalize();
                let ankle_source = poses.rotation(f, leg.ankle);
                let foot = (plan.yaw[f] * plan.pitch[f]).normalize();
                rotations[leg.ankle] =
                    corrected_local_rotation(solved.mid_rotation, ankle_source, foot);
                if let ToePoint::Joint(t) = leg.toe
                    && skeleton.joints()[t].parent == Some(leg.ankle)
                {
                    rotations[t] = corrected_local_rotation(
                        (foot * ankle_source).normalize(),
                        poses.rotation(f, t),
                        plan.yaw[f],
                    );
                }
                unreached[i][f] = !solved.reached;
            }
        }

        // An unedited clip keeps its channel values (its BVH rewrites bit for bit).
        let out = if edited {
            Clip::from_poses(
                skeleton.clone(),
                clip.frame_time(),
                n,
                all_translations,
                all_rotations,
            )
            .map_err(|e| CleanupError::Clip(e.to_string()))?
        } else {
            clip.clone()
        };

        // Residuals, from forward kinematics of the result.
        let mut pose = Pose::for_skeleton(skeleton);
        let mut residuals = Vec::with_capacity(constraints.len());
        for c in constraints {
            let i = usize::from(c.foot == Side::Right);
            let (leg, plan) = (chains[i], &plans[i]);
            let mut r = ConstraintResidual::default();
            for f in c.first_frame..=c.last_frame {
                pose.compute(&out, f);
                let a = pose.positions[leg.ankle];
                let toe = match leg.toe {
                    ToePoint::Joint(j) => pose.positions[j],
                    ToePoint::EndSite(e) => pose.end_sites[e],
                };
                let horizontal = (a - c.position) * DVec3::new(1.0, 0.0, 1.0);
                let heading =
                    horizontal_yaw_deg(toe - a).map_or(0.0, |y| wrap_deg(c.heading_deg - y).abs());
                r.max_position_error_m = r.max_position_error_m.max((a - plan.target[f]).length());
                if f <= c.ankle_last() {
                    r.max_horizontal_error_m = r.max_horizontal_error_m.max(horizontal.length());
                }
                r.max_heading_error_deg = r.max_heading_error_deg.max(heading);
                r.unreached_frames += usize::from(unreached[i][f]);
                r.max_root_offset_m = r.max_root_offset_m.max(root[f].length());
                r.max_length_change = r.max_length_change.max(plan.scale[f] - 1.0);
            }
            residuals.push(r);
        }
        Ok(Cleaned {
            clip: out,
            residuals,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code

    use super::*;

    #[test]
    fn projection_onto_one_and_two_balls() {
        let b1 = (DVec3::new(1.0, 0.0, 0.0), 0.5);
        let b2 = (DVec3::new(-1.0, 0.0, 0.0), 0.5);
        assert_eq!(project(DVec3::ZERO, &[]), DVec3::ZERO);
        assert!((project(DVec3::ZERO, &[b1]) - DVec3::new(0.5, 0.0, 0.0)).length() < 1e-15);
        // Disjoint: the point between them.
        assert!(project(DVec3::ZERO, &[b1, b2]).length() < 1e-15);
        // Intersecting: the nearest point of the lens.
        let b2 = (DVec3::new(1.0, 1.0, 0.0), 0.8);
        let p = project(DVec3::ZERO, &[b1, b2]);
        assert!((p - b1.0).length() <= b1.1 + 1e-12);
        assert!((p - b2.0).length() <= b2.1 + 1e-12);
        // No feasible point is nearer than it (sampled).
        for i in 0..2000 {
            let t = i as f64 * 0.01;
            let q = DVec3::new(
                0.5 + 0.5 * t.cos(),
                0.5 * (t * 1.3).sin(),
                0.3 * (t * 0.7).sin(),
            );
            if (q - b1.0).length() <= b1.1 && (q - b2.0).length() <= b2.1 {
                assert!(q.length() >= p.length() - 1e-12);
            }
        }
    }

    #[test]
    fn blending_interpolates_short_gaps_and_fades_long_ones() {
        let mut planted = vec![None; 20];
        planted[5] = Some(0);
        planted[8] = Some(1);
        planted[19] = Some(2);
        let mut v = vec![0.0; 20];
        v[5] = 1.0;
        v[8] = 3.0;
        v[19] = 2.0;
        blend_out(&planted, &mut v, 2, 0.0, |a, b, t| a + (b - a) * t);
        // Gap of 2 ≤ 2·2: interpolated.
        assert!(v[6] > 1.0 && v[7] > v[6] && v[7] < 3.0, "{v:?}");
        // Before the first plant: a fade over 2 frames.
        assert!(v[4] > 0.0 && v[4] < 1.0 && v[3] > 0.0 && v[3] < v[4] && v[2] == 0.0);
        // Gap 9..19 is long: fades after 8 and before 19, zero between.
        assert!(v[9] > 0.0 && v[11] == 0.0 && v[16] == 0.0 && v[18] > 0.0);
    }

    /// Across a gap of more than `window` frames between two plants with
    /// the same offset, the smoothstep fill of [`blend_out`] dips toward
    /// zero in the middle and comes back without a corner: its per-frame
    /// rate changes gradually. The larger of the two fades (the old weight)
    /// turned from falling to rising in one frame there, a jump in the rate
    /// of about twice the fade's slope (an ankle kick in mid-swing: cmu
    /// 127_25's join was 1.22× the real clips' p99 with it, 0.97× without).
    /// The ankle offsets are carried across such a gap instead, as smoothly.
    #[test]
    fn long_gap_interpolation_has_no_corner() {
        let (window, gap) = (15, 19);
        let n = gap + 4;
        let mut planted = vec![None; n];
        planted[..2].fill(Some(0));
        planted[n - 2..].fill(Some(1));
        let still = vec![DVec3::ZERO; n];
        for offsets in [false, true] {
            let mut v = vec![DVec3::ZERO; n];
            v[..2].fill(DVec3::X);
            v[n - 2..].fill(DVec3::X);
            if offsets {
                blend_out_offsets(&planted, &mut v, window, &still, &vec![1.0; n], 1.0 / 30.0);
            } else {
                blend_out(&planted, &mut v, window, DVec3::ZERO, |a, b, t| {
                    a.lerp(b, t)
                });
            }
            let mid = v[n / 2].x;
            if offsets {
                assert!((mid - 1.0).abs() < 1e-9, "middle {mid}");
            } else {
                assert!(mid > 0.2 && mid < 0.95, "middle {mid}");
            }
            let worst = (1..n - 1)
                .map(|f| (v[f + 1].x - 2.0 * v[f].x + v[f - 1].x).abs())
                .fold(0.0, f64::max);
            // Smooth: about the fades' curvature (< 0.01 here); a corner in
            // the middle: about twice a fade's slope there (≈ 0.18).
            assert!(worst < 0.05, "offsets {offsets}: rate jumps by {worst}");
        }
    }

    /// A swing's correction (the next footprint 0.3 m farther than the
    /// source lands) is added where the source ankle moves calmly, so the
    /// swing's largest acceleration grows less than with the cubic Hermite
    /// curve between the same values and rates, which puts its largest
    /// acceleration at the lift-off and the touch-down.
    #[test]
    fn a_swing_correction_goes_where_the_source_is_calm() {
        let dt = 1.0 / 30.0;
        let (ea, sb, n) = (2, 17, 20);
        let mut planted = vec![None; n];
        planted[..=ea].fill(Some(0));
        planted[sb..].fill(Some(1));
        // The source swings 0.9 m by a minimum-jerk curve: fast changes of
        // speed after lift-off and before touch-down, none mid-swing.
        let source: Vec<DVec3> = (0..n)
            .map(|f| {
                let u = ((f as f64 - ea as f64) / (sb - ea) as f64).clamp(0.0, 1.0);
                DVec3::X * (0.9 * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u))
            })
            .collect();
        let mut calm = vec![DVec3::ZERO; n];
        calm[sb..].fill(DVec3::X * 0.3);
        blend_out_offsets(&planted, &mut calm, 15, &source, &[1.0; 20], dt);
        let len = (sb - ea) as f64;
        let hermite: Vec<DVec3> = (0..n)
            .map(|f| match f {
                f if f <= ea => DVec3::ZERO,
                f if f >= sb => DVec3::X * 0.3,
                f => hermite(
                    DVec3::ZERO,
                    DVec3::ZERO,
                    DVec3::X * 0.3,
                    DVec3::ZERO,
                    (f - ea) as f64 / len,
                ),
            })
            .collect();
        let largest = |o: &[DVec3]| {
            (1..n - 1)
                .map(|f| {
                    let p = |g: usize| source[g] + o[g];
                    (p(f + 1) - p(f) * 2.0 + p(f - 1)).length() / (dt * dt)
                })
                .fold(0.0, f64::max)
        };
        let (with_calm, with_hermite, own) = (
            largest(&calm),
            largest(&hermite),
            largest(&[DVec3::ZERO; 20]),
        );
        // Measured: the source's 20.5 m/s² becomes 22.6 (Hermite: 24.8).
        assert!(
            with_calm - own < 0.6 * (with_hermite - own),
            "calm {with_calm:.2} m/s², Hermite {with_hermite:.2}, source {own:.2}"
        );
        // Both reach the footprint with the plant's rate.
        assert!((calm[sb - 1].x - 0.3).abs() < 0.05, "{:?}", calm[sb - 1]);
    }

    /// A run of planted frames that all need the root 0.3 m lower gets a
    /// ramp on either side as smooth as the kernel: the smallest offsets
    /// spread alone have a flat top that falls off within the kernel's last
    /// frames (a bend of 0.067 m per frame² here; now 0.006, and the middle
    /// of the run 0.312 m down).
    #[test]
    fn a_run_of_planted_frames_gets_a_smooth_root_ramp() {
        let (n, half) = (61, 8);
        let mut balls = vec![Vec::new(); n];
        for b in &mut balls[25..35] {
            *b = vec![(DVec3::new(0.0, -1.0, 0.0), 0.7)];
        }
        let d = solve_root(&balls, half);
        // Feasible, and hardly lower than it needs to be.
        for (f, o) in d.iter().enumerate().take(35).skip(25) {
            assert!(o.y <= -0.3 + 1e-9 && o.y > -0.32, "frame {f}: {o}");
        }
        let worst = (1..n - 1)
            .map(|f| (d[f + 1] - d[f] * 2.0 + d[f - 1]).length())
            .fold(0.0, f64::max);
        assert!(worst < 0.01, "the ramp bends by {worst} m per frame²");
    }

    #[test]
    fn root_offsets_are_feasible_and_smooth() {
        // One isolated frame needs 5 cm down.
        let n = 41;
        let mut balls = vec![Vec::new(); n];
        balls[20] = vec![(DVec3::new(0.0, -1.0, 0.0), 0.95)];
        let d = solve_root(&balls, 5);
        assert!(
            (d[20] - DVec3::new(0.0, -0.05, 0.0)).length() < 1e-9,
            "{}",
            d[20]
        );
        // Spread and smoothed by the kernel: ±2·half frames.
        assert_eq!(d[9], DVec3::ZERO);
        assert!(d[10] != DVec3::ZERO);
        for f in 0..n - 1 {
            assert!((d[f + 1] - d[f]).length() <= 0.05 * 0.5);
        }
    }
}
