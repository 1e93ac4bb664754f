//! The standing pose the composition starts from and ends in, taken from
//! the data.
//!
//! Many database steps begin with the character standing (step-db keeps up
//! to 0.6 s before the action foot lifts off). We look at every complete
//! step for runs of frames in which both feet are on the ground, and score
//! each run (at most 0.6 s of it, at least 0.2 s) by how little the body
//! moves: the mean per-frame displacement of all joints (forward
//! kinematics), plus a penalty when the feet are not side by side (their
//! distance along the stance heading over 0.12 m, or their width outside
//! 0.12–0.40 m). The stillest window wins; it is played as it was captured
//! (breathing and small sway included), placed so that the midpoint of its
//! feet and their mean heading match the two standing footprints.

use blend::{CandidateSet, Rig};
use glam::{DQuat, DVec3};
use mocap_io::fk::{Pose, compute_local};
use mocap_io::geometry::{heading_dir, yaw_deg};
use mocap_io::{Clip, Side};

/// A window of standing frames (canonical form, the source step's support
/// frame) and where its feet are.
#[derive(Debug, Clone)]
pub struct Standing {
    pub(crate) frames: usize,
    pub(crate) frame_time: f64,
    translations: Vec<DVec3>,
    rotations: Vec<DQuat>,
    /// Midpoint of the two ankles' ground points (y = 0: the ground).
    pub(crate) centre: DVec3,
    /// Mean heading of the two feet (degrees).
    pub(crate) heading_deg: f64,
    /// Which data it comes from: `clip frames a–b`.
    pub(crate) source: String,
    /// The score (mean joint motion, m per frame, plus penalties).
    pub(crate) score: f64,
}

/// Mean heading of two feet headings (degrees).
pub(crate) fn mean_heading(a: f64, b: f64) -> f64 {
    let v = heading_dir(a) + heading_dir(b);
    if v.length() < 1e-9 { a } else { yaw_deg(v) }
}

const MAX_S: f64 = 0.6;
const MIN_S: f64 = 0.2;

/// The stillest standing window of a candidate set, if any step has one.
pub(crate) fn find(set: &CandidateSet) -> Option<Standing> {
    let rig = set.rig();
    let n = rig.skeleton.joint_count();
    let mut t = vec![DVec3::ZERO; n];
    let mut r = vec![DQuat::IDENTITY; n];
    let mut pose = Pose::for_skeleton(&rig.skeleton);
    let mut prev = Pose::for_skeleton(&rig.skeleton);
    let mut best: Option<Standing> = None;
    for c in set.candidates() {
        let step = &c.step;
        let dt = step.motion.frame_time;
        let frames = step.motion.frames;
        let both: Vec<bool> = (0..frames)
            .map(|f| {
                step.contacts.in_contact(Side::Left, f) && step.contacts.in_contact(Side::Right, f)
            })
            .collect();
        let max_len = (MAX_S / dt).round() as usize;
        let min_len = ((MIN_S / dt).round() as usize).max(2);
        for run in step_db::contact::Interval::runs(&both) {
            if run.len() < min_len {
                continue;
            }
            let len = run.len().min(max_len);
            // The last `len` frames of the run: the closest to the motion
            // that follows in the data, and past any settling at its start.
            let a = run.end + 1 - len;
            let mut motion = 0.0;
            for f in a..a + len {
                rig.canonical_pose(step, f, &mut t, &mut r);
                compute_local(&rig.skeleton, &t, &r, &mut pose);
                if f > a {
                    motion += pose
                        .positions
                        .iter()
                        .zip(&prev.positions)
                        .map(|(p, q)| (*p - *q).length())
                        .sum::<f64>()
                        / n as f64;
                }
                std::mem::swap(&mut pose, &mut prev);
            }
            let motion = motion / (len - 1) as f64;
            let mid = a + len / 2;
            rig.canonical_pose(step, mid, &mut t, &mut r);
            compute_local(&rig.skeleton, &t, &r, &mut pose);
            let (la, lt) = rig.foot_points(&pose, Side::Left);
            let (ra, rt) = rig.foot_points(&pose, Side::Right);
            let heading = mean_heading(yaw_deg(lt - la), yaw_deg(rt - ra));
            let fwd = heading_dir(heading);
            let d = ra - la;
            let along = (d.x * fwd.x + d.z * fwd.z).abs();
            let width = (d.x * fwd.z - d.z * fwd.x).abs();
            let penalty =
                (along - 0.12).max(0.0) + (0.12 - width).max(0.0) + (width - 0.40).max(0.0);
            let score = motion + 0.05 * penalty;
            if best.as_ref().is_some_and(|b| b.score <= score) {
                continue;
            }
            let mut translations = Vec::with_capacity(len * n);
            let mut rotations = Vec::with_capacity(len * n);
            for f in a..a + len {
                rig.canonical_pose(step, f, &mut t, &mut r);
                translations.extend_from_slice(&t);
                rotations.extend_from_slice(&r);
            }
            let mut centre = (la + ra) / 2.0;
            centre.y = 0.0;
            best = Some(Standing {
                frames: len,
                frame_time: dt,
                translations,
                rotations,
                centre,
                heading_deg: heading,
                source: format!(
                    "{}{} frames {}–{}",
                    step.clip,
                    if step.mirrored { " (mirrored)" } else { "" },
                    step.frames.start + a,
                    step.frames.start + a + len - 1
                ),
                score,
            });
        }
    }
    best
}

impl Standing {
    /// The window as a clip placed with its feet's midpoint on `centre`
    /// (y = the ground) and their mean heading `heading_deg`.
    pub fn placed(&self, rig: &Rig, centre: DVec3, heading_deg: f64) -> Result<Clip, String> {
        let n = rig.skeleton.joint_count();
        let carrier = rig.carrier();
        let base = rig.carrier_base();
        let yaw = DQuat::from_rotation_y((heading_deg - self.heading_deg).to_radians());
        let mut t = self.translations.clone();
        let mut r = self.rotations.clone();
        for f in 0..self.frames {
            let j = f * n + carrier;
            t[j] = yaw * (t[j] + base - self.centre) + centre - base;
            r[j] = (yaw * r[j]).normalize();
        }
        Clip::from_poses(rig.skeleton.clone(), self.frame_time, self.frames, t, r)
            .map_err(|e| e.to_string())
    }
}
