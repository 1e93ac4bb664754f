//! Candidate steps: the database's complete steps with what blending needs
//! precomputed once (landing features, time-warp keys) and a spatial index
//! per behaviour and action foot.

use crate::convention::MirrorConvention;
use crate::error::BlendError;
use crate::kdtree::KdTree;
use crate::target::family;
use glam::{DQuat, DVec2, DVec3};
use mocap_io::fk::{Pose, compute_local};
use mocap_io::geometry::yaw_deg;
use mocap_io::{FootJoints, Side, Skeleton, ToePoint};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};
use step_db::db::StepDatabase;
use step_db::steps::{StepLabel, StepMotion, StepRecord};

/// What synthesis needs of a database besides its steps.
///
/// **Motion carrier.** Step motions store the root (joint 0) in the support
/// frame and every other joint's local transform. In skeletons whose root
/// is a static reference joint and whose pelvis carries the world
/// translation (Bandai Namco: `joint_Root` at the origin, `Hips` animated),
/// the pelvis' local transform still holds the source clip's world offset,
/// which differs between steps: blending it would average positions of
/// unrelated clips. So before blending, every pose is put in canonical
/// form: when the pelvis (the joint above both ankles) is not the root and
/// has an animated translation, the transforms of the joints above it are
/// folded into it (they get their rest offset and no rotation), which
/// leaves forward kinematics unchanged and puts the whole support-frame
/// motion into the pelvis. Otherwise the root carries it already.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    /// The skeleton, metres.
    pub skeleton: Skeleton,
    /// The ankle and toe of each foot in `skeleton`.
    pub feet: FootJoints,
    /// Joints besides the root whose translation is animated (as in
    /// [`StepDatabase::translated_joints`]).
    pub translated_joints: Vec<usize>,
    /// The joint that carries the motion, and the joints above it (root first).
    carrier: usize,
    above: Vec<usize>,
    /// How mirrored twins' local rotations are made comparable with the
    /// originals' (`None`: they are used as stored).
    mirror: Option<MirrorConvention>,
}

impl Rig {
    /// A rig; finds the motion carrier.
    pub fn new(skeleton: Skeleton, feet: FootJoints, translated_joints: Vec<usize>) -> Rig {
        let hips = mocap_io::units::hips_joint(&skeleton, &feet);
        let (carrier, above) = if hips != 0 && translated_joints.contains(&hips) {
            let mut above = Vec::new();
            let mut cur = skeleton.joint(hips).and_then(|j| j.parent);
            while let Some(j) = cur {
                above.push(j);
                cur = skeleton.joint(j).and_then(|x| x.parent);
            }
            above.reverse();
            (hips, above)
        } else {
            (0, Vec::new())
        };
        Rig {
            skeleton,
            feet,
            translated_joints,
            carrier,
            above,
            mirror: None,
        }
    }

    /// The rig of a database. The conversion of its mirrored twins is
    /// estimated when a [`CandidateSet`] is built.
    pub fn of(db: &StepDatabase) -> Rig {
        Rig::new(db.skeleton.clone(), db.feet, db.translated_joints.clone())
    }

    /// The conversion applied to mirrored twins, if any.
    pub fn mirror_convention(&self) -> Option<&MirrorConvention> {
        self.mirror.as_ref()
    }

    /// The joint that carries the support-frame motion in canonical poses.
    pub fn carrier(&self) -> usize {
        self.carrier
    }

    /// Sum of the rest offsets of the joints above the carrier (its parent's
    /// position in a canonical pose).
    pub fn carrier_base(&self) -> DVec3 {
        self.above
            .iter()
            .map(|&j| self.skeleton.joints()[j].offset)
            .sum()
    }

    /// The local pose of frame `f` of a step motion (root in the support
    /// frame) into `t` and `r` (one entry per joint).
    pub(crate) fn step_pose(&self, m: &StepMotion, f: usize, t: &mut [DVec3], r: &mut [DQuat]) {
        let n = self.skeleton.joint_count();
        for (j, joint) in self.skeleton.joints().iter().enumerate() {
            t[j] = joint.offset;
        }
        t[0] = m.root_translation[f];
        r[0] = m.root_rotation[f];
        r[1..n].copy_from_slice(&m.rotations[f * (n - 1)..(f + 1) * (n - 1)]);
        let k = self.translated_joints.len();
        for (i, &j) in self.translated_joints.iter().enumerate() {
            t[j] = m.translations[f * k + i];
        }
    }

    /// `Rig::step_pose` in canonical form (see the type's docs): same
    /// forward kinematics, the motion carried by [`Rig::carrier`], twins in
    /// the originals' convention ([`MirrorConvention`]).
    pub fn canonical_pose(&self, step: &StepRecord, f: usize, t: &mut [DVec3], r: &mut [DQuat]) {
        self.step_pose(&step.motion, f, t, r);
        self.fold(t, r);
        if step.mirrored
            && let Some(c) = &self.mirror
        {
            c.apply(&self.skeleton, t, r);
        }
    }

    /// Folds the joints above the carrier into it.
    fn fold(&self, t: &mut [DVec3], r: &mut [DQuat]) {
        if self.carrier == 0 {
            return;
        }
        let (mut p, mut q) = (t[0], r[0]);
        for &j in self
            .above
            .iter()
            .skip(1)
            .chain(std::iter::once(&self.carrier))
        {
            p += q * t[j];
            q = (q * r[j]).normalize();
        }
        let mut base = DVec3::ZERO;
        for &j in &self.above {
            t[j] = self.skeleton.joints()[j].offset;
            r[j] = DQuat::IDENTITY;
            base += t[j];
        }
        t[self.carrier] = p - base;
        r[self.carrier] = q;
    }

    /// Estimates the twins' conversion from candidates: each twin paired
    /// with the original of its label and action foot whose landing ankle
    /// is nearest (within 5 cm), compared at lift-off, mid-swing and
    /// touch-down. Kept only when it brings twins closer to the originals.
    fn estimate_mirror(&self, candidates: &[Candidate]) -> Option<MirrorConvention> {
        let n = self.skeleton.joint_count();
        let mut t = vec![DVec3::ZERO; n];
        let mut r = vec![DQuat::IDENTITY; n];
        let mut raw = |c: &Candidate, f: usize| -> Vec<DQuat> {
            self.step_pose(&c.step.motion, f, &mut t, &mut r);
            self.fold(&mut t, &mut r);
            r.clone()
        };
        let phases = |c: &Candidate| {
            let k = c.keys;
            [k.liftoff, (k.liftoff + k.touchdown) / 2, k.touchdown]
        };
        let mut pairs = Vec::new();
        for tw in candidates.iter().filter(|c| c.step.mirrored) {
            let best = candidates
                .iter()
                .filter(|o| {
                    !o.step.mirrored
                        && o.step.label == tw.step.label
                        && o.step.action == tw.step.action
                })
                .map(|o| (o, (o.params.ankle_xz() - tw.params.ankle_xz()).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let Some((or, d)) = best else { continue };
            if d > 0.05 {
                continue;
            }
            for (ft, fo) in phases(tw).into_iter().zip(phases(or)) {
                pairs.push((raw(tw, ft), raw(or, fo)));
            }
        }
        MirrorConvention::estimate(&self.skeleton, &pairs)
            .filter(|c| c.mean_angle_after_deg < c.mean_angle_before_deg)
    }

    /// A candidate's motion in canonical form, computed on first use.
    pub(crate) fn canonical_motion<'c>(&self, c: &'c Candidate) -> &'c CanonicalMotion {
        c.canonical.get_or_init(|| {
            let n = self.skeleton.joint_count();
            let frames = c.step.motion.frames;
            let (mut t, mut r) = (vec![DVec3::ZERO; n], vec![DQuat::IDENTITY; n]);
            let mut m = CanonicalMotion {
                joints: n,
                translations: Vec::with_capacity(frames * n),
                rotations: Vec::with_capacity(frames * n),
                action_sole: Vec::with_capacity(frames),
                support_sole: Vec::with_capacity(frames),
            };
            let mut pose = Pose::for_skeleton(&self.skeleton);
            for f in 0..frames {
                self.canonical_pose(&c.step, f, &mut t, &mut r);
                compute_local(&self.skeleton, &t, &r, &mut pose);
                let (ankle, toe) = self.foot_points(&pose, c.step.action);
                m.action_sole.push(ankle.y.min(toe.y));
                let (ankle, toe) = self.foot_points(&pose, c.step.support);
                m.support_sole.push(ankle.y.min(toe.y));
                m.translations.extend_from_slice(&t);
                m.rotations.extend_from_slice(&r);
            }
            m
        })
    }

    /// Ankle and toe of `side` in a computed pose.
    pub fn foot_points(&self, pose: &Pose, side: Side) -> (DVec3, DVec3) {
        let foot = self.feet.side(side);
        let toe = match foot.toe {
            ToePoint::Joint(j) => pose.positions[j],
            ToePoint::EndSite(e) => pose.end_sites[e],
        };
        (pose.positions[foot.ankle], toe)
    }
}

/// Where a foot is on landing: ankle and toe (support frame, metres) and
/// the heading of ankle → toe (degrees, relative to the support heading).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Landing {
    /// Mean ankle position (support frame, metres).
    pub ankle: DVec3,
    /// Mean toe position (support frame, metres).
    pub toe: DVec3,
    /// Yaw of ankle → toe, degrees, relative to the support heading.
    pub heading_deg: f64,
}

impl Landing {
    /// From mean ankle and toe positions.
    pub fn new(ankle: DVec3, toe: DVec3) -> Landing {
        Landing {
            ankle,
            toe,
            heading_deg: yaw_deg(toe - ankle),
        }
    }

    /// Horizontal ankle position (x, z).
    pub fn ankle_xz(&self) -> DVec2 {
        DVec2::new(self.ankle.x, self.ankle.z)
    }

    /// Horizontal toe position (x, z).
    pub fn toe_xz(&self) -> DVec2 {
        DVec2::new(self.toe.x, self.toe.z)
    }

    /// Horizontal ankle → toe distance.
    pub fn foot_length(&self) -> f64 {
        (self.toe_xz() - self.ankle_xz()).length()
    }
}

/// Frames of a step's contact events, relative to its first frame: the
/// keys of time normalisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Keys {
    /// Frames of the step.
    pub frames: usize,
    /// Seconds per frame.
    pub frame_time: f64,
    /// First frame with the action foot in the air.
    pub liftoff: usize,
    /// First frame of the support foot's contact when the step starts with
    /// that foot in the air (in the flight before it, as running steps
    /// do), else `None`. A key of the time warp (at `liftoff` when `None`),
    /// so the examples' support landings are aligned and the blended
    /// support foot lands once, where theirs do.
    pub support_touchdown: Option<usize>,
    /// First frame with the support foot in the air, when it leaves the
    /// ground before the action foot lands (a flight), else `None`.
    pub support_liftoff: Option<usize>,
    /// First frame of the action foot's final contact.
    pub touchdown: usize,
}

/// A step's motion in canonical form ([`Rig::canonical_pose`]), every
/// joint's local translation and rotation per frame (frame-major).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CanonicalMotion {
    /// Joints per frame.
    pub joints: usize,
    /// Local translations, `joints` per frame.
    pub translations: Vec<DVec3>,
    /// Local rotations, `joints` per frame.
    pub rotations: Vec<DQuat>,
    /// Per frame, the height of the action foot's lowest point (ankle or
    /// toe, support frame): what the blended step's swing clearance is
    /// compared with ([`crate::BlendedStep::action_sole_height`]).
    pub action_sole: Vec<f64>,
    /// The same for the support foot ([`crate::BlendedStep::support_sole_height`]).
    pub support_sole: Vec<f64>,
}

impl CanonicalMotion {
    /// Translations of frame `f`.
    pub fn translations(&self, f: usize) -> &[DVec3] {
        &self.translations[f * self.joints..(f + 1) * self.joints]
    }

    /// Rotations of frame `f`.
    pub fn rotations(&self, f: usize) -> &[DQuat] {
        &self.rotations[f * self.joints..(f + 1) * self.joints]
    }
}

/// One candidate step with its precomputed blend features.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// The database step.
    pub step: Arc<StepRecord>,
    /// The motion in canonical form, as blended: computed on the first
    /// blend that uses the candidate ([`CandidateSet::canonical`]).
    canonical: Arc<OnceLock<CanonicalMotion>>,
    /// The blend parameters: the action foot as the step's own motion lands
    /// it (forward kinematics over the frames of its final contact inside
    /// the step, i.e. the touch-down frame or frames), support frame; not
    /// the database's `p_end`.
    ///
    /// Why: `docs/decisions/blend-landing-features.md`.
    pub params: Landing,
    /// Ground height of the landing, `p_end.position.y` (support frame).
    pub ground: f64,
    /// Action foot's start (`p_start`, support frame) and heading.
    pub start: DVec3,
    /// Heading of the action foot's start, degrees, relative to the support heading.
    pub start_heading_deg: f64,
    /// The step's contact-event frames (time-warp keys).
    pub keys: Keys,
}

impl Candidate {
    /// Horizontal start position.
    pub fn start_xz(&self) -> DVec2 {
        DVec2::new(self.start.x, self.start.z)
    }
}

/// How a target's behaviour picks candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LabelMatch {
    /// Only steps of the target's behaviour.
    Exact,
    /// Steps of any behaviour of its family ([`crate::target::family`]):
    /// the granularity of the paper's ξ (walking, running, each jump,
    /// stairs); turning, side and backward steps are our finer labels.
    #[default]
    Family,
    /// The target's behaviour when it has at least four steps with the
    /// target's action foot (one blend polygon), else its family.
    ExactOrFamily,
}

/// How the candidate groups answer nearest-neighbour queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum IndexKind {
    /// A k-d tree over the landing ankle and another over the landing toe.
    #[default]
    KdTree,
    /// A linear scan (for comparison).
    BruteForce,
}

/// Settings of a candidate set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CandidateOptions {
    /// How nearest-neighbour queries are answered.
    pub index: IndexKind,
}

#[derive(Debug, Clone)]
struct Group {
    members: Vec<usize>,
    ankle: KdTree<2>,
    toe: KdTree<2>,
}

/// The candidate steps of one skeleton, grouped by (behaviour, action foot).
#[derive(Debug, Clone)]
pub struct CandidateSet {
    rig: Arc<Rig>,
    options: CandidateOptions,
    candidates: Vec<Candidate>,
    groups: BTreeMap<(StepLabel, u8), Group>,
    /// Steps left out because they are open (no `p_start`).
    open_steps: usize,
}

fn side_key(s: Side) -> u8 {
    match s {
        Side::Left => 0,
        Side::Right => 1,
    }
}

fn rel(frame: usize, step_start: usize) -> i64 {
    frame as i64 - step_start as i64
}

/// Checks a step's motion against the rig and computes its features.
fn features(
    rig: &Rig,
    step: Arc<StepRecord>,
    pose: &mut Pose,
    t: &mut [DVec3],
    r: &mut [DQuat],
) -> Result<Option<Candidate>, BlendError> {
    let bad = |message: String| BlendError::BadCandidate {
        id: step.id,
        clip: step.clip.clone(),
        message,
    };
    let Some(p_start) = step.p_start else {
        return Ok(None);
    };
    let m = &step.motion;
    let n = rig.skeleton.joint_count();
    let sizes_ok = m.frames > 0
        && m.root_translation.len() == m.frames
        && m.root_rotation.len() == m.frames
        && m.rotations.len() == m.frames * (n - 1)
        && m.translations.len() == m.frames * rig.translated_joints.len();
    if !sizes_ok {
        return Err(bad(format!(
            "motion arrays do not fit the rig ({} joints, {} translated)",
            n,
            rig.translated_joints.len()
        )));
    }
    if !(m.frame_time.is_finite() && m.frame_time > 0.0) {
        return Err(bad(format!("frame time {}", m.frame_time)));
    }
    let finite = m.root_translation.iter().all(|v| v.is_finite())
        && m.translations.iter().all(|v| v.is_finite())
        && m.root_rotation
            .iter()
            .chain(&m.rotations)
            .all(|q| q.is_finite() && q.length_squared() > 1e-12);
    let plants_finite = step.p_end.position.is_finite()
        && step.p_end.toe.is_finite()
        && step.p_end.heading_deg.is_finite()
        && p_start.position.is_finite()
        && p_start.heading_deg.is_finite();
    if !finite || !plants_finite {
        return Err(bad("non-finite motion or plant values".into()));
    }
    let last = m.frames - 1;
    let touchdown = step.p_end.start.clamp(0, last as i64) as usize;
    let liftoff = (p_start.end + 1).clamp(0, touchdown as i64) as usize;
    let support_liftoff = if step.support != step.action {
        let s = rel(step.p_sup.frames.end + 1, step.frames.start);
        (s >= liftoff as i64 && s <= touchdown as i64).then_some(s as usize)
    } else {
        None
    };
    let support_touchdown = if step.support != step.action {
        let s = rel(step.p_sup.frames.start, step.frames.start);
        let hi = support_liftoff.unwrap_or(touchdown) as i64;
        (s > 0 && s >= liftoff as i64 && s <= hi).then_some(s as usize)
    } else {
        None
    };
    // Forward kinematics over the landing frames.
    let (mut ankle, mut toe) = (DVec3::ZERO, DVec3::ZERO);
    for f in touchdown..=last {
        rig.step_pose(m, f, t, r);
        compute_local(&rig.skeleton, t, r, pose);
        let (a, o) = rig.foot_points(pose, step.action);
        ankle += a;
        toe += o;
    }
    let count = (last - touchdown + 1) as f64;
    let td = Landing::new(ankle / count, toe / count);
    let params = td;
    if !(params.ankle.is_finite() && params.toe.is_finite() && params.heading_deg.is_finite()) {
        return Err(bad("non-finite landing".into()));
    }
    Ok(Some(Candidate {
        canonical: Arc::new(OnceLock::new()),
        params,
        ground: step.p_end.position.y,
        start: p_start.position,
        start_heading_deg: p_start.heading_deg,
        keys: Keys {
            frames: m.frames,
            frame_time: m.frame_time,
            liftoff,
            support_touchdown,
            support_liftoff,
            touchdown,
        },
        step,
    }))
}

impl CandidateSet {
    /// Every complete step of a database, default options.
    pub fn from_database(db: &StepDatabase) -> Result<CandidateSet, BlendError> {
        CandidateSet::with_options(db, CandidateOptions::default())
    }

    /// Every complete step of a database.
    pub(crate) fn with_options(
        db: &StepDatabase,
        options: CandidateOptions,
    ) -> Result<CandidateSet, BlendError> {
        CandidateSet::from_steps(
            Rig::of(db),
            db.steps.iter().map(|s| Arc::new(s.clone())),
            options,
        )
    }

    /// Candidates from explicit steps (open steps are left out and counted).
    pub fn from_steps(
        rig: Rig,
        steps: impl IntoIterator<Item = Arc<StepRecord>>,
        options: CandidateOptions,
    ) -> Result<CandidateSet, BlendError> {
        let n = rig.skeleton.joint_count();
        let mut pose = Pose::for_skeleton(&rig.skeleton);
        let mut t = vec![DVec3::ZERO; n];
        let mut r = vec![DQuat::IDENTITY; n];
        let mut candidates = Vec::new();
        let mut open_steps = 0;
        for step in steps {
            match features(&rig, step, &mut pose, &mut t, &mut r)? {
                Some(c) => candidates.push(c),
                None => open_steps += 1,
            }
        }
        Ok(CandidateSet::assemble(
            &rig, options, candidates, open_steps,
        ))
    }

    fn assemble(
        rig: &Rig,
        options: CandidateOptions,
        candidates: Vec<Candidate>,
        open_steps: usize,
    ) -> CandidateSet {
        let mut rig = rig.clone();
        rig.mirror = rig.estimate_mirror(&candidates);
        let rig = Arc::new(rig);
        // The twin convention may differ from the set these came from.
        let mut candidates = candidates;
        for c in &mut candidates {
            c.canonical = Arc::new(OnceLock::new());
        }
        let mut members: BTreeMap<(StepLabel, u8), Vec<usize>> = BTreeMap::new();
        for (i, c) in candidates.iter().enumerate() {
            members
                .entry((c.step.label, side_key(c.step.action)))
                .or_default()
                .push(i);
        }
        let groups = members
            .into_iter()
            .map(|(key, members)| {
                let tree = |f: &dyn Fn(&Candidate) -> DVec2| match options.index {
                    IndexKind::KdTree => KdTree::new(members.iter().map(|&i| {
                        let p = f(&candidates[i]);
                        ([p.x, p.y], i)
                    })),
                    IndexKind::BruteForce => KdTree::default(),
                };
                let group = Group {
                    ankle: tree(&|c| c.params.ankle_xz()),
                    toe: tree(&|c| c.params.toe_xz()),
                    members,
                };
                (key, group)
            })
            .collect();
        CandidateSet {
            rig,
            options,
            candidates,
            groups,
            open_steps,
        }
    }

    /// The candidates whose step passes `keep`, reusing the computed
    /// features (e.g. to hold out a clip); the open steps left out of this
    /// set stay counted.
    pub fn filtered(&self, keep: impl Fn(&StepRecord) -> bool) -> CandidateSet {
        let candidates = self
            .candidates
            .iter()
            .filter(|c| keep(&c.step))
            .cloned()
            .collect();
        CandidateSet::assemble(&self.rig, self.options, candidates, self.open_steps)
    }

    /// The same candidates with another index (features are reused).
    pub fn with_index(&self, index: IndexKind) -> CandidateSet {
        let options = CandidateOptions { index };
        CandidateSet::assemble(&self.rig, options, self.candidates.clone(), self.open_steps)
    }

    /// The skeleton, feet and motion carrier every candidate is blended on.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The settings the set was built with.
    pub fn options(&self) -> CandidateOptions {
        self.options
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.candidates.len()
    }

    /// True when there is no candidate.
    pub fn is_empty(&self) -> bool {
        self.candidates.is_empty()
    }

    /// All candidates; [`Pool`] and [`crate::Selection`] refer to them by
    /// index into this slice.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// Candidate `i`'s motion in canonical form (computed once, on first use).
    pub fn canonical(&self, i: usize) -> Option<&CanonicalMotion> {
        self.candidates.get(i).map(|c| self.rig.canonical_motion(c))
    }

    /// Open steps left out when the set was built.
    pub fn open_steps(&self) -> usize {
        self.open_steps
    }

    /// Number of candidates per (behaviour, action foot), e.g. for messages.
    pub fn counts(&self) -> Vec<(StepLabel, Side, usize)> {
        self.groups
            .iter()
            .map(|(&(l, s), g)| {
                (
                    l,
                    if s == 0 { Side::Left } else { Side::Right },
                    g.members.len(),
                )
            })
            .collect()
    }

    fn group(&self, label: StepLabel, side: Side) -> Option<&Group> {
        self.groups.get(&(label, side_key(side)))
    }

    /// The candidates a target of `behaviour` with `action` acting may blend.
    pub fn pool(
        &self,
        behaviour: StepLabel,
        action: Side,
        labels: LabelMatch,
    ) -> Result<Pool<'_>, BlendError> {
        if self.candidates.is_empty() {
            return Err(BlendError::EmptyCandidates);
        }
        let exact: Vec<StepLabel> = vec![behaviour];
        let fam: Vec<StepLabel> = family(behaviour).to_vec();
        let chosen = match labels {
            LabelMatch::Exact => exact,
            LabelMatch::Family => fam,
            LabelMatch::ExactOrFamily => {
                let n = self.group(behaviour, action).map_or(0, |g| g.members.len());
                if n >= 4 { exact } else { fam }
            }
        };
        let groups: Vec<&Group> = chosen
            .iter()
            .filter_map(|&l| self.group(l, action))
            .filter(|g| !g.members.is_empty())
            .collect();
        if groups.is_empty() {
            return Err(BlendError::NoCandidates {
                behaviour,
                side: action,
                available: self
                    .counts()
                    .iter()
                    .map(|(l, s, n)| format!("{l} {s:?} ×{n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        Ok(Pool {
            set: self,
            labels: chosen,
            action,
            groups,
        })
    }
}

/// The candidates one target may blend: some behaviours, one action foot.
#[derive(Debug, Clone)]
pub struct Pool<'a> {
    set: &'a CandidateSet,
    /// The behaviours included.
    pub labels: Vec<StepLabel>,
    /// The action foot of every candidate in the pool.
    pub action: Side,
    groups: Vec<&'a Group>,
}

impl<'a> Pool<'a> {
    /// The candidate set this pool is part of.
    pub fn set(&self) -> &'a CandidateSet {
        self.set
    }

    /// A candidate by its index in the set.
    pub fn candidate(&self, i: usize) -> &'a Candidate {
        &self.set.candidates[i]
    }

    /// Number of candidates in the pool.
    pub fn len(&self) -> usize {
        self.groups.iter().map(|g| g.members.len()).sum()
    }

    /// Never true (a pool has at least one candidate).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Indices (into the set) of every candidate of the pool.
    pub fn members(&self) -> impl Iterator<Item = usize> + '_ {
        self.groups.iter().flat_map(|g| g.members.iter().copied())
    }

    /// True when candidate `i` belongs to the pool.
    pub fn contains(&self, i: usize) -> bool {
        self.set
            .candidates
            .get(i)
            .is_some_and(|c| c.step.action == self.action && self.labels.contains(&c.step.label))
    }

    fn nearest_by(
        &self,
        p: DVec2,
        k: usize,
        tree: impl Fn(&Group) -> &KdTree<2>,
        point: impl Fn(&Candidate) -> DVec2,
    ) -> Vec<(usize, f64)> {
        let mut out: Vec<(usize, f64)> = Vec::new();
        match self.set.options.index {
            IndexKind::KdTree => {
                for g in &self.groups {
                    out.extend(tree(g).nearest(&[p.x, p.y], k));
                }
            }
            IndexKind::BruteForce => {
                out.extend(
                    self.members()
                        .map(|i| (i, (point(&self.set.candidates[i]) - p).length_squared())),
                );
            }
        }
        let cmp = |a: &(usize, f64), b: &(usize, f64)| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0));
        if k == 0 {
            return Vec::new();
        }
        if out.len() > k {
            out.select_nth_unstable_by(k - 1, cmp);
            out.truncate(k);
        }
        out.sort_by(cmp);
        for o in &mut out {
            o.1 = o.1.sqrt();
        }
        out
    }

    /// The `k` candidates whose landing ankle is nearest to `p` (x, z), as
    /// `(index, distance)`, nearest first.
    pub fn nearest_ankle(&self, p: DVec2, k: usize) -> Vec<(usize, f64)> {
        self.nearest_by(p, k, |g| &g.ankle, |c| c.params.ankle_xz())
    }

    /// The `k` candidates whose landing toe is nearest to `p` (x, z).
    pub fn nearest_toe(&self, p: DVec2, k: usize) -> Vec<(usize, f64)> {
        self.nearest_by(p, k, |g| &g.toe, |c| c.params.toe_xz())
    }
}
