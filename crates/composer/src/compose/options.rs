//! Settings of a composition, grouped by the stage they concern (a setting
//! another stage also reads is passed to it explicitly).
//!
//! [`ComposeOptions::default`] is the composer's own configuration; each
//! group's `Default` is its part of it.

use super::error::ComposeError;
use super::stages::Stages;
use blend::{BlendOptions, LabelMatch, solver_by_name};
use patterns::correct::CorrectionMode;

/// Settings of a composition, one group per stage.
#[derive(Debug, Clone, PartialEq)]
pub struct ComposeOptions {
    /// Correction of unreachable footprints (`patterns::correct`).
    /// [`CorrectionMode::Strict`] also makes a footprint the cleanup cannot
    /// put its foot on an error ([`ComposeError::Unreached`]) instead of a
    /// report note.
    pub correction: CorrectionMode,
    /// Time scaling of steps inside transition windows.
    pub speeds: SpeedOptions,
    /// Blending of each step, its swing clearance, landing warp and stairs
    /// adaptation.
    pub blending: BlendingOptions,
    /// Joining the steps and the standing poses.
    pub stitch: StitchOptions,
    /// Plant constraints of the cleanup, and how long a landed foot stands.
    pub plants: PlantOptions,
    /// The footskate stage and the placement check after it.
    pub cleanup: CleanupOptions,
}

impl Default for ComposeOptions {
    fn default() -> Self {
        ComposeOptions {
            correction: CorrectionMode::Correct,
            speeds: SpeedOptions::default(),
            blending: BlendingOptions::default(),
            stitch: StitchOptions::default(),
            plants: PlantOptions::default(),
            cleanup: CleanupOptions::default(),
        }
    }
}

/// Settings of the speed plan's time scaling (`transitions::speed_profile`
/// gives each step a target root speed; a walking or running step inside a
/// transition window is played slower or faster towards it, jumps and
/// leaps never).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedOptions {
    /// Range (lo, hi) of the time scale of a non-running step inside a
    /// transition window: a step is played at most `hi`× as long and at
    /// least `lo`× (below 1: played faster). Default (0.8, 1.25).
    /// Why the first steps of a path that begins in motion are planned from
    /// standing, and footprint times are not used:
    /// docs/decisions/compose-speed-plan.md.
    pub time_scale: (f64, f64),
    /// The same for running steps. Default (1.0, 1.25): runs are slowed but
    /// never played faster (a run without a flight may be slowed further
    /// for its reach, `reach_time_scale`).
    /// Why: docs/decisions/compose-run-time-scale.md.
    pub run_time_scale: (f64, f64),
    /// A step without a flight whose footprints ask its action foot to
    /// travel more than `reach_slack`× as far as its blend carries it (and
    /// at least 5 cm more) is played at least (required ÷ blended ÷
    /// `reach_slack`)× as long, the speed plan's slowing counted towards
    /// it, and at most this long in all (1: never; the speed plan's own
    /// scale when that is more), so the foot keeps about the blend's swing
    /// speed. Not a step whose action foot is up at its blend's first frame
    /// or was already up as the previous step touched down, nor the
    /// lead-out's. Default 1.5.
    /// Why: docs/decisions/compose-reach-time-scale.md.
    pub reach_time_scale: f64,
    /// How much farther than its blend (≥ 1×) a step's action foot may
    /// travel before the step is slowed for it. Default 1.2.
    pub reach_slack: f64,
}

impl Default for SpeedOptions {
    fn default() -> Self {
        SpeedOptions {
            time_scale: (0.8, 1.25),
            run_time_scale: (1.0, 1.25),
            reach_time_scale: 1.5,
            reach_slack: 1.2,
        }
    }
}

/// Settings of the blending stage: which solver blends each step from
/// which examples, and what is done to each blended step before it is
/// stitched.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendingOptions {
    /// Blend solver name (`blend::solver_by_name`). Not used when
    /// [`Stages::solver`] is set. Default `mousas2014-convex`
    /// (`blend::MousasSolver::convex`: blends that never extrapolate their
    /// examples). Why: docs/decisions/compose-convex-blends.md.
    pub solver: String,
    /// The blend job's settings. Default: `blend`'s, with
    /// `LabelMatch::Family`.
    pub blend: BlendOptions,
    /// A behaviour blended from a substitute (it has no examples, or its
    /// blends do not stand where they must) takes the first of its
    /// substitutes, in order, whose blend lands within this distance (m) of
    /// the footprint, else the one that lands closest. Default 0.3 m.
    /// Why: docs/decisions/compose-substitute-miss.md.
    pub substitute_miss_m: f64,
    /// Height change (m) from which a walking or running step is adapted
    /// as a stair step (`None`: the stair threshold of the database's
    /// patterns; smaller changes are left to the footskate stage). Default
    /// `None`.
    pub stair_min_m: Option<f64>,
    /// Raise each blended step's swinging foot to the clearance of its
    /// examples, and after stitching to its own step's swing where a join
    /// lowers it ([`clearance`](super::clearance)); off: the blend's own
    /// swing, as joined. Default on.
    /// Why: docs/decisions/compose-swing-clearance.md.
    pub swing_clearance: bool,
    /// Share (0–1) of a blended step's landing miss — the horizontal
    /// distance from where its action foot lands to its footprint — that
    /// the body travels during the swing (`compose::warp`; 0: none,
    /// the cleanup moves only the foot). Default 0.75.
    /// Why: docs/decisions/compose-landing-warp.md.
    pub landing_warp: f64,
}

impl Default for BlendingOptions {
    fn default() -> Self {
        BlendingOptions {
            solver: "mousas2014-convex".into(),
            blend: BlendOptions {
                labels: LabelMatch::Family,
                ..BlendOptions::default()
            },
            substitute_miss_m: 0.3,
            stair_min_m: None,
            swing_clearance: true,
            landing_warp: 0.75,
        }
    }
}

/// Settings of stitching: inertialization half-lives of the joins
/// (`stitch`). Why these:
/// docs/decisions/compose-join-half-lives.md.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StitchOptions {
    /// Inertialization half-life at joins between steps (s). Default 0.1 s.
    pub step_half_life_s: f64,
    /// Inertialization half-life into and out of the standing pose (s).
    /// Default 0.15 s.
    pub stand_half_life_s: f64,
    /// A path that begins in motion with a run, or whose first step leaves
    /// its first footprint at once, begins with a lead-in step from an
    /// inserted footprint, halfway through the first footprint's plant, so
    /// that the first footprint is stood on. Off: it begins at the run's
    /// lift-off, and its first footprint is not reached (a report note;
    /// refused in strict mode). Default on.
    /// Why: docs/decisions/compose-lead-in.md.
    pub lead_in: bool,
    /// A path that ends in motion ends with a lead-out step to an inserted
    /// footprint a stride past the second-to-last one, played to halfway
    /// through the last footprint's plant, so that the last footprint is
    /// stood on as in a stride. Off: it ends on the last footprint's
    /// touch-down frame. Default on. Why: docs/decisions/compose-lead-out.md.
    pub lead_out: bool,
}

impl Default for StitchOptions {
    fn default() -> Self {
        StitchOptions {
            step_half_life_s: 0.1,
            stand_half_life_s: 0.15,
            lead_in: true,
            lead_out: true,
        }
    }
}

/// Settings of the plant constraints: which frames a foot is held on a
/// footprint (or where it lands), and how long a foot that has just landed
/// stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOptions {
    /// Hold a foot that its step puts on the ground where no footprint asks
    /// it to stand where it lands (for two frames or more; right after or
    /// before a plant on a footprint, on that footprint), as a plant
    /// constraint of the cleanup only (the report's footprints do not list
    /// it). Default on. Why: docs/decisions/compose-free-contacts.md.
    pub hold_free_contacts: bool,
    /// A free contact holds the foot only in the frames where the stitched
    /// foot's lowest point (ankle or toe) is at most this high (m) above the
    /// ground of its nearest plant: a blend's contact vote can keep a foot
    /// down that half its examples lift. Default 0.05 m.
    /// Why: docs/decisions/compose-free-contacts.md.
    pub free_contact_height_m: f64,
    /// A plant ends once the stitched motion moves the ankle horizontally
    /// faster than this (m/s), and starts once it moves it slower (within
    /// the limits below). Default 1.2 m/s.
    /// Why: docs/decisions/compose-plant-trim.md.
    pub plant_speed_m_s: f64,
    /// At most this share (0–1) of a plant's frames is released early by
    /// `plant_speed_m_s` at its end. Default 0.25.
    /// Why: docs/decisions/compose-plant-trim.md.
    pub plant_trim_max_share: f64,
    /// A plant also ends once the stitched foot's lowest point (ankle or
    /// toe) has risen more than this (m) above its lowest in the plant, a
    /// foot its blend lifts before the footprint's plant is over,
    /// releasing at most half of the frames the speed trim above leaves;
    /// `None` keeps such plants. Default `Some(0.08)`.
    /// Why: docs/decisions/compose-plant-trim.md.
    pub plant_lift_m: Option<f64>,
    /// A plant starts at most this late (s) after the contact's first
    /// frame, while the ankle is faster than `plant_speed_m_s`; 0 keeps the
    /// contact's first frame. Default 0.1 s.
    /// Why: docs/decisions/compose-plant-start-trim.md.
    pub plant_start_trim_s: f64,
    /// A plant's toe-off pivots about the toe (`PlantConstraint::toe_from`)
    /// from the first frame after its flattest in which the stitched foot's
    /// horizontal ankle → toe reach is more than this (m) shorter than
    /// there; `None` holds the ankle to the plant's end. Default
    /// `Some(0.02)`. Why: docs/decisions/compose-toe-off-pivot.md.
    pub toe_pivot_m: Option<f64>,
    /// A step whose action foot has just landed (the previous step put it
    /// on this step's start footprint) blends only examples whose action
    /// foot also stands for at least this long (s) at their start, when its
    /// pool has at least eight of them; a run that sets off from a foot on
    /// the ground does so when there are at least three. The same length
    /// holds the other foot of a two-feet landing on its footprint when the
    /// next step's blend never puts it down. 0 turns both off. Default
    /// 0.1 s. Why: docs/decisions/compose-landing-stance.md.
    pub landing_stance_s: f64,
}

impl Default for PlantOptions {
    fn default() -> Self {
        PlantOptions {
            hold_free_contacts: true,
            free_contact_height_m: 0.05,
            plant_speed_m_s: 1.2,
            plant_trim_max_share: 0.25,
            plant_lift_m: Some(0.08),
            plant_start_trim_s: 0.1,
            toe_pivot_m: Some(0.02),
            landing_stance_s: 0.1,
        }
    }
}

/// Settings of the footskate stage and of the placement check after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CleanupOptions {
    /// Run the footskate stage (off: the blended, stitched steps as they
    /// are, and no placement check). Default on.
    pub enabled: bool,
    /// Settings of `footskate_ik::KovarCleaner` (not used when
    /// [`Stages::cleaner`] is set). Default: footskate-ik's, except
    /// `blend_s` = 0.5 s, `plant_height` = `PlantHeight::OnGround`,
    /// `settle_s` = 0.1 s (a landing foot settles onto the ground over its
    /// plant's first 0.1 s, or longer where it would come down faster
    /// than `settle_speed_m_s` = `Some(0.3)` m/s on average),
    /// `extension_slack` = `Some(0.0)` (the root keeps a planted leg no
    /// farther from its hip than the blend has it, or than 0.9 of its
    /// length, whichever is more) and `root_for_landing` = `true` (the root
    /// does the same for a leg about to land while the other foot is
    /// planted).
    /// Why: docs/decisions/compose-footskate-settings.md,
    /// docs/decisions/footskate-ik-calm-swing.md,
    /// docs/decisions/footskate-ik-settling.md and
    /// docs/decisions/footskate-ik-landing-root.md.
    pub footskate: footskate_ik::CleanupOptions,
    /// A footprint whose planted ankle stays farther than this (m,
    /// horizontally, at any planted frame) from it, or that its foot never
    /// stands on (but a lead-in's inserted start, `report::may_be_unplanted`),
    /// is not reached: with `CorrectionMode::Strict` the
    /// composition fails naming it, otherwise the report notes it. Checked
    /// only with the cleanup on. Default 0.01 m.
    /// Why: docs/decisions/compose-placement-tolerance.md.
    pub placement_tolerance_m: f64,
}

impl Default for CleanupOptions {
    fn default() -> Self {
        CleanupOptions {
            enabled: true,
            footskate: footskate_ik::CleanupOptions {
                blend_s: 0.5,
                plant_height: footskate_ik::PlantHeight::OnGround,
                settle_s: 0.1,
                settle_speed_m_s: Some(0.3),
                extension_slack: Some(0.0),
                root_for_landing: true,
                ..footskate_ik::CleanupOptions::default()
            },
            placement_tolerance_m: 0.01,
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
    /// cleaner is. An error is a [`ComposeError::Stage`] of stage
    /// `options` naming the field.
    pub(crate) fn validate_for(&self, stages: &Stages<'_>) -> Result<(), ComposeError> {
        let bad = |m: String| ComposeError::Stage {
            stage: "options",
            message: m,
        };
        let (speeds, blending, stitch, plants, cleanup) = (
            &self.speeds,
            &self.blending,
            &self.stitch,
            &self.plants,
            &self.cleanup,
        );
        for (name, v) in [
            ("step_half_life_s", stitch.step_half_life_s),
            ("stand_half_life_s", stitch.stand_half_life_s),
        ] {
            if !(v.is_finite() && (0.005..=2.0).contains(&v)) {
                return Err(bad(format!("{name} = {v} must be in 0.005–2 s")));
            }
        }
        for (name, (lo, hi)) in [
            ("time_scale", speeds.time_scale),
            ("run_time_scale", speeds.run_time_scale),
        ] {
            if !((0.25..=1.0).contains(&lo) && (1.0..=4.0).contains(&hi)) {
                return Err(bad(format!(
                    "{name} = ({lo}, {hi}) must satisfy 0.25 ≤ lo ≤ 1 ≤ hi ≤ 4"
                )));
            }
        }
        if !(speeds.reach_time_scale.is_finite() && (1.0..=4.0).contains(&speeds.reach_time_scale))
        {
            return Err(bad(format!(
                "reach_time_scale = {} must be in 1–4",
                speeds.reach_time_scale
            )));
        }
        if !(speeds.reach_slack.is_finite() && speeds.reach_slack >= 1.0) {
            return Err(bad(format!(
                "reach_slack = {} must be ≥ 1",
                speeds.reach_slack
            )));
        }
        if !(blending.substitute_miss_m.is_finite() && blending.substitute_miss_m >= 0.0) {
            return Err(bad(format!(
                "substitute_miss_m = {} must be a distance ≥ 0 (m)",
                blending.substitute_miss_m
            )));
        }
        if !(plants.landing_stance_s.is_finite() && (0.0..=1.0).contains(&plants.landing_stance_s))
        {
            return Err(bad(format!(
                "landing_stance_s = {} must be in 0–1 s",
                plants.landing_stance_s
            )));
        }
        if !(0.0..=1.0).contains(&blending.landing_warp) {
            return Err(bad(format!(
                "landing_warp = {} must be in 0..=1",
                blending.landing_warp
            )));
        }
        if !(cleanup.placement_tolerance_m.is_finite() && cleanup.placement_tolerance_m > 0.0) {
            return Err(bad(format!(
                "placement_tolerance_m = {} must be > 0",
                cleanup.placement_tolerance_m
            )));
        }
        if !(0.0..=1.0).contains(&plants.plant_trim_max_share) {
            return Err(bad(format!(
                "plant_trim_max_share = {} must be in 0..=1",
                plants.plant_trim_max_share
            )));
        }
        if !(plants.plant_start_trim_s.is_finite()
            && (0.0..=1.0).contains(&plants.plant_start_trim_s))
        {
            return Err(bad(format!(
                "plant_start_trim_s = {} must be in 0–1 s",
                plants.plant_start_trim_s
            )));
        }
        if let Some(h) = plants.plant_lift_m
            && !(h.is_finite() && h > 0.0)
        {
            return Err(bad(format!("plant_lift_m = {h} must be > 0")));
        }
        if let Some(h) = plants.toe_pivot_m
            && !(h.is_finite() && h >= 0.0)
        {
            return Err(bad(format!("toe_pivot_m = {h} must be ≥ 0")));
        }
        if !(plants.free_contact_height_m.is_finite() && plants.free_contact_height_m >= 0.0) {
            return Err(bad(format!(
                "free_contact_height_m = {} must be ≥ 0",
                plants.free_contact_height_m
            )));
        }
        if !(plants.plant_speed_m_s.is_finite() && plants.plant_speed_m_s > 0.0) {
            return Err(bad(format!(
                "plant_speed_m_s = {} must be > 0",
                plants.plant_speed_m_s
            )));
        }
        if let Some(h) = blending.stair_min_m
            && !(h.is_finite() && h >= 0.0)
        {
            return Err(bad(format!("stair_min_m = {h} must be ≥ 0")));
        }
        if stages.cleaner.is_none() {
            cleanup
                .footskate
                .validate()
                .map_err(|e| bad(format!("footskate: {e}")))?;
        }
        if stages.solver.is_none() {
            solver_by_name(&blending.solver).map_err(|e| bad(e.to_string()))?;
        }
        Ok(())
    }
}
