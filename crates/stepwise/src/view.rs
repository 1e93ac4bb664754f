//! The offline viewer: one self-contained HTML page that plays a clip in 3D
//! (`stepwise view`).
//!
//! The page (the template `view.html`, compiled in) has no external
//! resources: no network, no CDN, no other files; its script and style are
//! inline and the renderer is hand-written Canvas 2D with its own
//! perspective projection, so it works opened straight from disk. It draws
//! the skeleton as bones with joint dots (left side blue, right side red),
//! the ground grid, the root path on the ground, and the footprints as
//! foot-shaped marks coloured by behaviour with a legend: original positions
//! of corrected footprints hollow, with a line to the corrected mark, and the
//! footprint a foot stands on at the current frame highlighted. Orbit by
//! dragging, pan with shift-drag or the right button, zoom with the wheel;
//! play/pause, a frame slider, speed and "follow" controls; keys: space,
//! ←/→, `f`, `0`.
//!
//! The motion is embedded as JSON (in a `<script type="application/json">`
//! whose `<`, `>` and `&` are written `\u003c`, `\u003e`, `\u0026`, so no
//! name can end the script): per frame the world position of every joint
//! and End Site (forward kinematics in Rust, [`ClipPositions`], metres,
//! rounded to 0.1 mm), parent indices, the frame time, the ground height
//! under the character per frame (its lowest point within
//! ±[`GROUND_WINDOW_S`]; the root path is drawn there), and the footprints
//! ([`Overlay`]).
//!
//! For tests, the page keeps `window.stepwiseViewer = {frames, frame,
//! playing, played, errors: [], painted, planted, bones}` up to date (script errors
//! and unhandled rejections are caught into `errors`) and writes the same
//! as one JSON line into `<pre id="status">`; `document.title` ends in
//! `ok` or `error`. The URL fragment can set the start: `#frame=120&paused`,
//! `&speed=0.5`, `&yaw=30&pitch=20&dist=5` (degrees, metres).
//!
//! Footprints come from the composer's report when there is one
//! (`footprints[]`: `position`, `heading_deg`, `foot`, `behaviour`,
//! `corrected_from`, `planted_frames`, `placement_error_m`; any report with
//! those fields works, `stepwise cleanup`'s too: [`OverlayReport`]), else
//! from a footprint file (its `behaviour` hints). A footprint without
//! `planted_frames` gets an estimate from the clip: the longest run of
//! frames in which its foot's ankle is within [`PLANT_RADIUS_M`] of it
//! horizontally and slower than [`PLANT_SPEED_M_S`]. (This asks where the
//! foot is on a given footprint, so it is not step-db's contact detection,
//! [`step_db::steps::detect_plants`], and its plants may start or end a
//! few frames from the detected contacts.)

use composer::compose::Report;
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::Value;
use step_db::footprint::Footprint;
use step_db::steps::{Family, StepLabel};

/// The page template (`{{TITLE}}` and `{{DATA}}` are filled in).
const TEMPLATE: &str = include_str!("view.html");

/// Without a report's `planted_frames`, a footprint counts as planted while
/// its foot's ankle is at most this far from it horizontally (m)…
pub const PLANT_RADIUS_M: f64 = 0.12;
/// … and moves horizontally slower than this (m/s).
pub const PLANT_SPEED_M_S: f64 = 0.6;

/// The ground height under the character is the lowest point within this
/// many seconds (s).
pub const GROUND_WINDOW_S: f64 = 0.5;

/// Positions are rounded to this many decimals (metres) in the page.
const DECIMALS: f64 = 1e4;

/// Colour of footprints without a behaviour.
pub const NO_BEHAVIOUR: [u8; 3] = [150, 150, 150];

/// The display colour of a behaviour: a step label (`walk`, `walk-turn`,
/// `run`, `jump-one-foot`, …) or a coarse behaviour (`jump` colours as
/// `jump-two-feet`, `stairs` as `stair-up`); `None` and unknown names grey
/// ([`NO_BEHAVIOUR`]).
pub fn behaviour_colour(name: Option<&str>) -> [u8; 3] {
    let label = match name.map(str::trim) {
        Some("jump") => Some(StepLabel::JumpTwoFeet),
        Some("stairs") => Some(StepLabel::StairUp),
        Some(n) => StepLabel::ALL.into_iter().find(|l| l.name() == n),
        None => None,
    };
    label.map_or(NO_BEHAVIOUR, label_colour)
}

/// The display colour of a step label: the labels of one family
/// ([`step_db::steps::Family`]) share a hue (walking blue, running orange,
/// jumping red to magenta with the leap purple, stairs green, standing
/// brown), one shade per label.
pub fn label_colour(label: StepLabel) -> [u8; 3] {
    use StepLabel::*;
    match (label.family(), label) {
        (Family::Walking, Walk) => [33, 113, 181],
        (Family::Walking, WalkTurn) => [74, 160, 220],
        (Family::Walking, WalkBack) => [8, 48, 120],
        (Family::Walking, _) => [120, 190, 230],
        (Family::Running, Run) => [235, 120, 20],
        (Family::Running, _) => [250, 180, 90],
        (Family::Jumping, JumpTwoFeet) => [205, 30, 40],
        (Family::Jumping, JumpOneFoot) => [231, 41, 138],
        (Family::Jumping, JumpLandOneFoot) => [150, 10, 30],
        (Family::Jumping, Hop) => [250, 90, 70],
        (Family::Jumping, _) => [125, 65, 180],
        (Family::Stairs, StairUp) => [30, 160, 80],
        (Family::Stairs, _) => [120, 200, 110],
        (Family::Standing, _) => [150, 110, 70],
    }
}

/// `#rrggbb`.
pub fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// One footprint as the viewer and the plots draw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewFootprint {
    /// Index in the report's (corrected) sequence, or in the footprint file.
    pub index: usize,
    pub foot: Side,
    /// Metres, Y up: the ground point under the ankle.
    pub position: [f64; 3],
    /// Yaw, forward = (sin h, 0, cos h).
    pub heading_deg: f64,
    pub behaviour: Option<String>,
    /// Where the footprint was before correction.
    pub corrected_from: Option<[f64; 3]>,
    /// Inserted by correction (no input footprint).
    pub inserted: bool,
    /// First and last frame the foot stands on it.
    pub planted_frames: Option<[usize; 2]>,
    /// `planted_frames` was estimated from the clip (not in the report).
    pub planted_estimated: bool,
    pub placement_error_m: Option<f64>,
    pub max_placement_error_m: Option<f64>,
}

/// One composed step of the report (`steps[]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewStep {
    /// The footprint it lands on.
    pub footprint: Option<usize>,
    pub behaviour: String,
    pub first_frame: usize,
    pub frames: usize,
    pub target_speed_m_s: Option<f64>,
}

/// What is drawn over the motion: footprints and composed steps, read
/// leniently from a report (a missing or malformed field is left out with a
/// warning, never an error) or a footprint file.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Overlay {
    pub footprints: Vec<ViewFootprint>,
    pub steps: Vec<ViewStep>,
    /// `report`, `footprints` or `none`.
    pub source: String,
    /// What could not be read, in words.
    pub warnings: Vec<String>,
}

/// A report as the viewer reads it: the composer's [`Report`] (by
/// `From`), or any JSON with a `footprints` list (by `Deserialize`, which
/// never fails: every field is optional, a malformed value reads as
/// missing and anything but an object as an empty report, so what cannot
/// be drawn is left out with a warning by [`Overlay::new`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OverlayReport {
    /// `None`: the report has no `footprints` list.
    pub footprints: Option<Vec<OverlayFootprint>>,
    pub steps: Vec<OverlayStep>,
}

/// One footprint of an [`OverlayReport`] (the fields of
/// [`composer::compose::FootprintReport`] the viewer draws). A finite
/// `position` and a `foot` are needed to draw it.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct OverlayFootprint {
    #[serde(deserialize_with = "lenient")]
    pub index: Option<usize>,
    /// `Some(None)`: `null`, a footprint inserted by correction.
    #[serde(deserialize_with = "original_index")]
    pub original_index: Option<Option<usize>>,
    /// `left` or `right` (also `l`, `r`, in any case).
    #[serde(deserialize_with = "foot")]
    pub foot: Option<Side>,
    #[serde(deserialize_with = "point")]
    pub position: Option<[f64; 3]>,
    #[serde(deserialize_with = "number")]
    pub heading_deg: Option<f64>,
    #[serde(deserialize_with = "lenient")]
    pub behaviour: Option<String>,
    #[serde(deserialize_with = "lenient")]
    pub planted_frames: Option<[usize; 2]>,
    #[serde(deserialize_with = "point")]
    pub corrected_from: Option<[f64; 3]>,
    #[serde(deserialize_with = "number")]
    pub placement_error_m: Option<f64>,
    #[serde(deserialize_with = "number")]
    pub max_placement_error_m: Option<f64>,
}

/// One composed step of an [`OverlayReport`] (of
/// [`composer::compose::StepReport`]); drawn with a `behaviour`,
/// `first_frame` and `frames`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct OverlayStep {
    #[serde(deserialize_with = "lenient")]
    pub footprint: Option<usize>,
    #[serde(deserialize_with = "lenient")]
    pub behaviour: Option<String>,
    #[serde(deserialize_with = "lenient")]
    pub first_frame: Option<usize>,
    #[serde(deserialize_with = "lenient")]
    pub frames: Option<usize>,
    #[serde(deserialize_with = "number")]
    pub target_speed_m_s: Option<f64>,
}

fn finite(x: f64) -> Option<f64> {
    Some(x).filter(|x| x.is_finite())
}

fn finite_point(p: [f64; 3]) -> Option<[f64; 3]> {
    Some(p).filter(|p| p.iter().all(|x| x.is_finite()))
}

/// Any value: `T` if it is one, else `None`.
fn lenient<'de, D: Deserializer<'de>, T: DeserializeOwned>(d: D) -> Result<Option<T>, D::Error> {
    Ok(serde_json::from_value(Value::deserialize(d)?).ok())
}

fn number<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(lenient(d)?.and_then(finite))
}

fn point<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    Ok(lenient(d)?.and_then(finite_point))
}

fn foot<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Side>, D::Error> {
    Ok(
        match lenient::<D, String>(d)?
            .map(|s| s.to_ascii_lowercase())
            .as_deref()
        {
            Some("left" | "l") => Some(Side::Left),
            Some("right" | "r") => Some(Side::Right),
            _ => None,
        },
    )
}

fn original_index<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Option<usize>>, D::Error> {
    Ok(match Value::deserialize(d)? {
        Value::Null => Some(None),
        v => serde_json::from_value(v).ok().map(Some),
    })
}

/// The elements of a list, each `T` read from an object (anything else,
/// or an object `T` cannot be read from, reads as `T::default()`).
fn objects<T: DeserializeOwned + Default>(v: Value) -> Option<Vec<T>> {
    match v {
        Value::Array(list) => Some(list.into_iter().map(object).collect()),
        _ => None,
    }
}

/// `T` from an object; `T::default()` from anything else (a struct would
/// read an array's elements as its fields, in order).
fn object<T: DeserializeOwned + Default>(v: Value) -> T {
    match v {
        Value::Object(_) => serde_json::from_value(v).unwrap_or_default(),
        _ => T::default(),
    }
}

impl<'de> Deserialize<'de> for OverlayReport {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<OverlayReport, D::Error> {
        #[derive(Default, Deserialize)]
        #[serde(default)]
        struct Lists {
            footprints: Value,
            steps: Value,
        }
        let lists: Lists = object(Value::deserialize(d)?);
        Ok(OverlayReport {
            footprints: objects(lists.footprints),
            steps: objects(lists.steps).unwrap_or_default(),
        })
    }
}

impl From<&Report> for OverlayReport {
    /// What the viewer draws of a composition (as it reads the JSON of
    /// the report: a non-finite number, written `null`, is missing).
    fn from(r: &Report) -> OverlayReport {
        let footprints = r
            .footprints
            .iter()
            .map(|f| OverlayFootprint {
                index: Some(f.index),
                original_index: Some(f.original_index),
                foot: Some(f.foot),
                position: finite_point(f.position),
                heading_deg: finite(f.heading_deg),
                behaviour: Some(f.behaviour.clone()),
                planted_frames: f.planted_frames,
                corrected_from: f.corrected_from.and_then(finite_point),
                placement_error_m: f.placement_error_m.and_then(finite),
                max_placement_error_m: f.max_placement_error_m.and_then(finite),
            })
            .collect();
        let steps = r
            .steps
            .iter()
            .map(|s| OverlayStep {
                footprint: Some(s.footprint),
                behaviour: Some(s.behaviour.clone()),
                first_frame: Some(s.first_frame),
                frames: Some(s.frames),
                target_speed_m_s: s.target_speed_m_s.and_then(finite),
            })
            .collect();
        OverlayReport {
            footprints: Some(footprints),
            steps,
        }
    }
}

impl Overlay {
    /// The overlay of `clip` (metres, Y up) from a report (preferred) or a
    /// footprint file. `feet` is used to estimate planted frames where the
    /// report gives none (detected from joint names when `None`).
    pub fn new(
        clip: &Clip,
        feet: Option<FootJoints>,
        footprints: Option<&[Footprint]>,
        report: Option<&OverlayReport>,
    ) -> Overlay {
        let positions = ClipPositions::compute(clip);
        let feet = feet.or_else(|| FootJoints::detect(clip.skeleton()).ok());
        Overlay::with_positions(clip, &positions, feet, footprints, report)
    }

    fn with_positions(
        clip: &Clip,
        positions: &ClipPositions,
        feet: Option<FootJoints>,
        footprints: Option<&[Footprint]>,
        report: Option<&OverlayReport>,
    ) -> Overlay {
        let mut o = Overlay {
            source: "none".into(),
            ..Overlay::default()
        };
        let from_report = report.and_then(|r| {
            if r.footprints.is_none() {
                o.warnings
                    .push("the report has no `footprints` list".to_owned());
            }
            Some((r.footprints.as_ref()?, &r.steps))
        });
        if let Some((list, steps)) = from_report {
            o.source = "report".into();
            for (i, f) in list.iter().enumerate() {
                match report_footprint(i, f, footprints) {
                    Ok(fp) => o.footprints.push(fp),
                    Err(why) => o
                        .warnings
                        .push(format!("report footprint {i}: {why}; left out")),
                }
            }
            for (i, s) in steps.iter().enumerate() {
                match report_step(s) {
                    Some(step) => o.steps.push(step),
                    None => o.warnings.push(format!(
                        "report step {i}: no `first_frame`/`frames`/`behaviour`; left out"
                    )),
                }
            }
        } else if let Some(list) = footprints {
            o.source = "footprints".into();
            o.footprints = list
                .iter()
                .enumerate()
                .map(|(i, f)| ViewFootprint {
                    index: i,
                    foot: f.foot,
                    position: f.position,
                    heading_deg: f.heading_deg,
                    behaviour: f.behaviour.clone(),
                    corrected_from: None,
                    inserted: false,
                    planted_frames: None,
                    planted_estimated: false,
                    placement_error_m: None,
                    max_placement_error_m: None,
                })
                .collect();
        }
        let frames = clip.frame_count();
        for f in &mut o.footprints {
            if let Some([a, b]) = f.planted_frames
                && (a > b || b >= frames)
            {
                o.warnings.push(format!(
                    "footprint {}: planted frames {a}–{b} are outside the clip's {frames} frames; ignored",
                    f.index
                ));
                f.planted_frames = None;
            }
        }
        if let Some(feet) = feet {
            estimate_plants(&mut o.footprints, clip, positions, feet);
        }
        o
    }

    /// The footprint the foot `side` stands on at `frame`, if any.
    pub fn planted_at(&self, side: Side, frame: usize) -> Option<&ViewFootprint> {
        self.footprints.iter().find(|f| {
            f.foot == side
                && f.planted_frames
                    .is_some_and(|[a, b]| a <= frame && frame <= b)
        })
    }

    /// Behaviours in the order they first appear (`None` last if any).
    pub fn behaviours(&self) -> Vec<Option<String>> {
        let mut out: Vec<Option<String>> = Vec::new();
        for f in &self.footprints {
            if f.behaviour.is_some() && !out.contains(&f.behaviour) {
                out.push(f.behaviour.clone());
            }
        }
        if self.footprints.iter().any(|f| f.behaviour.is_none()) {
            out.push(None);
        }
        out
    }
}

fn report_footprint(
    i: usize,
    f: &OverlayFootprint,
    file: Option<&[Footprint]>,
) -> Result<ViewFootprint, String> {
    let position = f.position.ok_or("no finite `position` [x, y, z]")?;
    let foot = f.foot.ok_or("no `foot` (left or right)")?;
    let index = f.index.unwrap_or(i);
    // The hint of the input footprint when the report names no behaviour.
    let hint = || {
        let j = f.original_index.flatten().unwrap_or(index);
        file.and_then(|fs| fs.get(j))
            .and_then(|fp| fp.behaviour.clone())
    };
    Ok(ViewFootprint {
        index,
        foot,
        position,
        heading_deg: f.heading_deg.unwrap_or(0.0),
        behaviour: f.behaviour.clone().or_else(hint),
        corrected_from: f.corrected_from,
        inserted: f.original_index == Some(None),
        planted_frames: f.planted_frames,
        planted_estimated: false,
        placement_error_m: f.placement_error_m,
        max_placement_error_m: f.max_placement_error_m,
    })
}

fn report_step(s: &OverlayStep) -> Option<ViewStep> {
    Some(ViewStep {
        footprint: s.footprint,
        behaviour: s.behaviour.clone()?,
        first_frame: s.first_frame?,
        frames: s.frames?,
        target_speed_m_s: s.target_speed_m_s,
    })
}

/// Fills in missing `planted_frames` (see the module documentation).
fn estimate_plants(
    footprints: &mut [ViewFootprint],
    clip: &Clip,
    positions: &ClipPositions,
    feet: FootJoints,
) {
    let frames = positions.frames();
    let dt = clip.frame_time();
    if frames < 2 || dt <= 0.0 {
        return;
    }
    for f in footprints.iter_mut().filter(|f| f.planted_frames.is_none()) {
        let ankle = match f.foot {
            Side::Left => feet.left.ankle,
            Side::Right => feet.right.ankle,
        };
        let near = |i: usize| {
            let p = positions.joint(i, ankle);
            let d = (p.x - f.position[0]).hypot(p.z - f.position[2]);
            let j = if i + 1 < frames { i + 1 } else { i - 1 };
            let q = positions.joint(j, ankle);
            let v = (q.x - p.x).hypot(q.z - p.z) / dt;
            d <= PLANT_RADIUS_M && v <= PLANT_SPEED_M_S
        };
        let (mut best, mut run): (Option<[usize; 2]>, Option<usize>) = (None, None);
        for i in 0..=frames {
            if i < frames && near(i) {
                run.get_or_insert(i);
            } else if let Some(start) = run.take() {
                let len = |r: [usize; 2]| r[1] - r[0];
                if best.is_none_or(|b| len([start, i - 1]) > len(b)) {
                    best = Some([start, i - 1]);
                }
            }
        }
        if best.is_some() {
            f.planted_frames = best;
            f.planted_estimated = true;
        }
    }
}

/// Page options.
#[derive(Debug, Clone, Default)]
pub struct ViewOptions {
    /// Shown as the page title (e.g. the BVH file's name).
    pub title: Option<String>,
    /// The feet (for the planted-foot highlight); detected when `None`.
    pub feet: Option<FootJoints>,
}

#[derive(Serialize)]
struct PageFootprint<'a> {
    #[serde(flatten)]
    footprint: &'a ViewFootprint,
    colour: String,
}

#[derive(Serialize)]
struct LegendEntry {
    name: String,
    colour: String,
}

#[derive(Serialize)]
struct PageData<'a> {
    title: &'a str,
    frame_time: f64,
    frames: usize,
    joints: Vec<&'a str>,
    parents: Vec<i64>,
    /// -1 left, 1 right, 0 neither.
    sides: Vec<i8>,
    end_site_parents: Vec<usize>,
    /// Frame-major `[x, y, z]` of every joint, flattened.
    positions: Vec<f64>,
    end_sites: Vec<f64>,
    /// Ground height under the character per frame.
    ground: Vec<f64>,
    /// Ankle joints `[left, right]`.
    ankles: Option<[usize; 2]>,
    footprints: Vec<PageFootprint<'a>>,
    legend: Vec<LegendEntry>,
    source: &'a str,
    warnings: &'a [String],
}

fn round(v: f64) -> f64 {
    (v * DECIMALS).round() / DECIMALS
}

/// The page for `clip` (metres, Y up) with footprints from `report` (of a
/// composer [`Report`], or the file `stepwise compose --report` writes) or,
/// without one, from `footprints`.
pub fn html(
    clip: &Clip,
    footprints: Option<&[Footprint]>,
    report: Option<&OverlayReport>,
) -> String {
    let positions = ClipPositions::compute(clip);
    let feet = FootJoints::detect(clip.skeleton()).ok();
    let overlay = Overlay::with_positions(clip, &positions, feet, footprints, report);
    page_with(clip, &positions, &overlay, &ViewOptions::default())
}

/// The page for `clip` with a prepared overlay.
pub fn page(clip: &Clip, overlay: &Overlay, options: &ViewOptions) -> String {
    page_with(clip, &ClipPositions::compute(clip), overlay, options)
}

fn page_with(
    clip: &Clip,
    positions: &ClipPositions,
    overlay: &Overlay,
    options: &ViewOptions,
) -> String {
    let s = clip.skeleton();
    let title = options.title.as_deref().unwrap_or("stepwise view");
    let feet = options.feet.or_else(|| FootJoints::detect(s).ok());
    let frames = positions.frames();
    let flat = |points: &[glam::DVec3]| -> Vec<f64> {
        points
            .iter()
            .flat_map(|p| [round(p.x), round(p.y), round(p.z)])
            .collect()
    };
    // The ground under the character: the lowest joint or End Site, as a
    // running minimum over ±GROUND_WINDOW_S (so it stays down in a flight).
    let lowest: Vec<f64> = (0..frames)
        .map(|f| {
            let joints = (0..positions.joints).map(|j| positions.joint(f, j).y);
            let sites = (0..positions.end_site_count).map(|e| positions.end_site(f, e).y);
            joints.chain(sites).fold(f64::INFINITY, f64::min)
        })
        .collect();
    let half = (GROUND_WINDOW_S / clip.frame_time()).round() as usize;
    let ground = (0..frames)
        .map(|f| {
            let (a, b) = (f.saturating_sub(half), (f + half).min(frames - 1));
            round(lowest[a..=b].iter().copied().fold(f64::INFINITY, f64::min))
        })
        .collect();
    let legend = overlay
        .behaviours()
        .into_iter()
        .map(|b| LegendEntry {
            colour: hex(behaviour_colour(b.as_deref())),
            name: b.unwrap_or_else(|| "no behaviour".to_owned()),
        })
        .collect();
    let data = PageData {
        title,
        frame_time: clip.frame_time(),
        frames,
        joints: s.joints().iter().map(|j| j.name.as_str()).collect(),
        parents: s
            .joints()
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i64))
            .collect(),
        sides: s
            .joints()
            .iter()
            .map(|j| match mocap_io::feet::name_side(&j.name) {
                Some(Side::Left) => -1,
                Some(Side::Right) => 1,
                None => 0,
            })
            .collect(),
        end_site_parents: s.end_sites().iter().map(|e| e.parent).collect(),
        positions: flat(&positions.positions),
        end_sites: flat(&positions.end_sites),
        ground,
        ankles: feet.map(|f| [f.left.ankle, f.right.ankle]),
        footprints: overlay
            .footprints
            .iter()
            .map(|f| PageFootprint {
                footprint: f,
                colour: hex(behaviour_colour(f.behaviour.as_deref())),
            })
            .collect(),
        legend,
        source: &overlay.source,
        warnings: &overlay.warnings,
    };
    // Serialising plain numbers and strings cannot fail; keep the page
    // working (with an error it shows) if it ever did.
    let json = serde_json::to_string(&data)
        .unwrap_or_else(|e| format!("{{\"error\": {}}}", Value::from(e.to_string())));
    TEMPLATE
        .replacen("{{TITLE}}", &escape_html(title), 1)
        .replacen("{{DATA}}", &escape_script_json(&json), 1)
}

/// JSON that is safe inside `<script>`: `<`, `>` and `&` (which only occur
/// inside strings) become `\u003c`, `\u003e`, `\u0026`, so neither
/// `</script>` nor `<!--` can appear.
pub fn escape_script_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use glam::{DQuat, DVec3};

    #[test]
    fn every_behaviour_name_has_its_colour() {
        let table: [(&str, [u8; 3]); 16] = [
            ("walk", [33, 113, 181]),
            ("walk-turn", [74, 160, 220]),
            ("walk-back", [8, 48, 120]),
            ("side-step", [120, 190, 230]),
            ("run", [235, 120, 20]),
            ("run-turn", [250, 180, 90]),
            ("jump", [205, 30, 40]),
            ("jump-two-feet", [205, 30, 40]),
            ("jump-one-foot", [231, 41, 138]),
            ("jump-land-one-foot", [150, 10, 30]),
            ("hop", [250, 90, 70]),
            ("leap", [125, 65, 180]),
            ("stairs", [30, 160, 80]),
            ("stair-up", [30, 160, 80]),
            ("stair-down", [120, 200, 110]),
            ("stand", [150, 110, 70]),
        ];
        for (name, colour) in table {
            assert_eq!(behaviour_colour(Some(name)), colour, "{name}");
            assert_eq!(
                behaviour_colour(Some(&format!(" {name} "))),
                colour,
                "{name}"
            );
        }
        assert_eq!(behaviour_colour(None), NO_BEHAVIOUR);
        assert_eq!(behaviour_colour(Some("crawl")), NO_BEHAVIOUR);
    }
    use mocap_io::{Channel, EndSite, Joint, Skeleton};

    /// A hip with two legs, still for frames 0–4, then gliding along +Z at
    /// 1 m/s; 10 frames at 10 fps.
    fn clip() -> Clip {
        let joint = |name: &str, parent: Option<usize>, offset: [f64; 3]| Joint {
            name: name.into(),
            parent,
            offset: DVec3::from_array(offset),
            channels: if parent.is_none() {
                vec![
                    Channel::Xposition,
                    Channel::Yposition,
                    Channel::Zposition,
                    Channel::Zrotation,
                    Channel::Xrotation,
                    Channel::Yrotation,
                ]
            } else {
                vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
            },
        };
        let joints = vec![
            joint("Hips", None, [0.0, 0.0, 0.0]),
            joint("LeftUpLeg", Some(0), [0.1, 0.0, 0.0]),
            joint("LeftLeg", Some(1), [0.0, -0.45, 0.0]),
            joint("LeftFoot", Some(2), [0.0, -0.45, 0.0]),
            joint("RightUpLeg", Some(0), [-0.1, 0.0, 0.0]),
            joint("RightLeg", Some(4), [0.0, -0.45, 0.0]),
            joint("RightFoot", Some(5), [0.0, -0.45, 0.0]),
        ];
        let sites = vec![
            EndSite {
                parent: 3,
                offset: DVec3::new(0.0, -0.08, 0.15),
            },
            EndSite {
                parent: 6,
                offset: DVec3::new(0.0, -0.08, 0.15),
            },
        ];
        let s = Skeleton::new(joints, sites).unwrap();
        let n = s.joint_count();
        let mut translations = Vec::new();
        for f in 0..10usize {
            translations.extend(s.joints().iter().map(|j| j.offset));
            let z = 0.1 * f.saturating_sub(4) as f64;
            translations[f * n] = DVec3::new(0.0, 0.98, z);
        }
        let rotations = vec![DQuat::IDENTITY; 10 * n];
        Clip::from_poses(s, 0.1, 10, translations, rotations).unwrap()
    }

    #[test]
    fn report_fields_are_read_leniently() {
        let c = clip();
        let report = serde_json::json!({"footprints": [
            {"index": 0, "original_index": 0, "foot": "left", "position": [0.1, 0.0, 0.0],
             "heading_deg": 0.0, "behaviour": "walk", "planted_frames": [0, 3],
             "corrected_from": null, "placement_error_m": 0.01},
            {"index": 1, "original_index": null, "foot": "right", "position": [-0.1, 0.0, 0.05],
             "heading_deg": 5.0, "behaviour": "run", "planted_frames": [2, 99],
             "corrected_from": [-0.1, 0.0, 0.45]},
            {"index": 2, "foot": "middle", "position": [0.0, 0.0, 1.0]},
        ], "steps": [{"footprint": 1, "behaviour": "run", "first_frame": 0, "frames": 5,
                      "target_speed_m_s": 2.5}, {"behaviour": 3}]});
        let report: OverlayReport = serde_json::from_value(report).unwrap();
        let o = Overlay::new(&c, None, None, Some(&report));
        assert_eq!(o.source, "report");
        assert_eq!(o.footprints.len(), 2, "{:?}", o.warnings);
        assert_eq!(o.footprints[0].planted_frames, Some([0, 3]));
        assert!(!o.footprints[0].inserted && o.footprints[1].inserted);
        assert_eq!(o.footprints[1].corrected_from, Some([-0.1, 0.0, 0.45]));
        // 2..99 is outside the clip: dropped, then estimated from the ankle,
        // which stands still until frame 4 (moving from 4 to 5).
        assert!(o.footprints[1].planted_estimated);
        assert_eq!(o.footprints[1].planted_frames, Some([0, 3]));
        assert_eq!(o.steps.len(), 1);
        assert_eq!(o.warnings.len(), 3, "{:?}", o.warnings);
        assert_eq!(o.planted_at(Side::Left, 2).map(|f| f.index), Some(0));
        assert!(o.planted_at(Side::Left, 4).is_none());
        assert_eq!(
            o.behaviours(),
            vec![Some("walk".to_owned()), Some("run".to_owned())]
        );
    }

    #[test]
    fn footprint_files_give_hints_and_estimated_plants() {
        let c = clip();
        // The right ankle passes z = 0.3 at frame 7, at 1 m/s.
        let fps = vec![Footprint {
            foot: Side::Right,
            position: [-0.1, 0.0, 0.3],
            heading_deg: 0.0,
            behaviour: Some("walk".into()),
            time: None,
        }];
        let o = Overlay::new(&c, None, Some(&fps), None);
        assert_eq!(o.source, "footprints");
        let f = &o.footprints[0];
        assert_eq!(f.behaviour.as_deref(), Some("walk"));
        // Within 0.12 m at frames 6–8, but faster than 0.6 m/s: no plant.
        assert_eq!(f.planted_frames, None);
    }

    #[test]
    fn the_page_is_self_contained_and_cannot_be_closed_early() {
        let mut c = clip();
        let report = serde_json::json!({"footprints": [
            {"foot": "left", "position": [0.1, 0.0, 0.0], "behaviour": "</script><!--x&"}]});
        let report: OverlayReport = serde_json::from_value(report).unwrap();
        let page = html(&c, None, Some(&report));
        assert_eq!(
            page.matches("</script>").count(),
            page.matches("<script").count()
        );
        assert!(!page.contains("<!--x"));
        assert!(page.contains("\\u003c/script\\u003e\\u003c!--x\\u0026"));
        for banned in ["http://", "https://", "src=", "href=", "@import", "url("] {
            assert!(!page.contains(banned), "the page refers to `{banned}`");
        }
        assert!(!page.contains("{{DATA}}") && !page.contains("{{TITLE}}"));
        // The embedded motion is the clip's FK, rounded.
        let start = page.find("id=\"motion\">").unwrap() + "id=\"motion\">".len();
        let end = start + page[start..].find("</script>").unwrap();
        let data: Value = serde_json::from_str(&page[start..end]).unwrap();
        assert_eq!(data["frames"], 10);
        assert_eq!(data["parents"][0], -1);
        assert_eq!(data["sides"][1], -1);
        assert_eq!(data["positions"].as_array().unwrap().len(), 10 * 7 * 3);
        assert_eq!(data["positions"][9 * 21 + 2], 0.5);
        assert_eq!(data["ankles"], serde_json::json!([3, 6]));
        assert_eq!(data["footprints"][0]["colour"], hex(NO_BEHAVIOUR));
        // Centimetre names do not matter; only that nothing panics on one frame.
        c = Clip::from_poses(
            c.skeleton().clone(),
            0.1,
            1,
            c.frame_translations(0).to_vec(),
            c.frame_rotations(0).to_vec(),
        )
        .unwrap();
        assert!(html(&c, None, None).contains("\"frames\":1"));
    }
}
