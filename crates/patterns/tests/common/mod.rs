//! Shared helpers of the patterns tests: the databases of the shared
//! captures (built once per test binary), the real footprints of their
//! clips, rigid transforms and synthetic footprints.

#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)] // test code

use mocap_io::{Clip, FootJoints, Side};
use patterns::Patterns;
use std::collections::BTreeMap;
use std::sync::OnceLock;
use step_db::build::{BuildOptions, build_database};
use step_db::db::StepDatabase;
use step_db::footprint::Footprint;
use step_db::steps::{Plant, StepRecord, detect_plants};

/// The sets whose clips the tests use.
pub const SETS: [&str; 2] = ["cmu-deepmimic", "bandai-namco"];

/// One real clip: its plants and footprints (with touch-down times).
pub struct RealClip {
    pub set: &'static str,
    pub path: String,
    pub plants: Vec<Plant>,
    pub footprints: Vec<Footprint>,
}

pub struct Data {
    pub dbs: BTreeMap<&'static str, StepDatabase>,
    pub patterns: BTreeMap<&'static str, Patterns>,
    pub clips: Vec<RealClip>,
}

fn metres(dir: &std::path::Path, rel: &str) -> Clip {
    let mut clip = mocap_io::bvh::read_file(dir.join(rel)).unwrap().clip;
    let s = mocap_io::summary::summarize(&clip, &Default::default());
    clip.scale_lengths(s.metres_per_unit).unwrap();
    clip
}

/// The databases, patterns and clip footprints of [`SETS`], built once.
pub fn data() -> &'static Data {
    static DATA: OnceLock<Data> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = mocap_io::data::mocap_dir(None).unwrap_or_else(|e| panic!("{e}"));
        let mut dbs = BTreeMap::new();
        let mut patterns = BTreeMap::new();
        let mut clips = Vec::new();
        for set in SETS {
            let db = build_database(&BuildOptions::new(&dir, set).unwrap())
                .unwrap()
                .0;
            patterns.insert(set, Patterns::learn(&db).unwrap());
            for src in &db.build.sources {
                let clip = metres(&dir, &src.path);
                let feet = FootJoints::detect(clip.skeleton()).unwrap();
                let plants = detect_plants(&clip, feet);
                let footprints = plants
                    .iter()
                    .map(|p| p.to_footprint(clip.frame_time()))
                    .collect();
                clips.push(RealClip {
                    set,
                    path: src.path.clone(),
                    plants,
                    footprints,
                });
            }
            dbs.insert(set, db);
        }
        Data {
            dbs,
            patterns,
            clips,
        }
    })
}

/// The complete original database step that ends at plant `i` of `clip`.
pub fn step_at<'a>(db: &'a StepDatabase, clip: &RealClip, i: usize) -> Option<&'a StepRecord> {
    let plant = &clip.plants[i];
    db.steps.iter().find(|s| {
        !s.mirrored
            && s.clip == clip.path
            && s.is_complete()
            && s.action == plant.foot
            && s.p_end.start == plant.frames.start as i64 - s.frames.start as i64
    })
}

/// A motion of a whole footprint sequence (moved, turned, mirrored).
pub type Rigid = patterns::conformance::RigidMotion;

/// Any motion: mirrored or not, turned by up to two turns either way,
/// moved up to 5 km horizontally and 50 m vertically.
pub fn rigid() -> impl proptest::strategy::Strategy<Value = Rigid> {
    use proptest::prelude::*;
    (
        any::<bool>(),
        -720.0..720.0f64,
        -5000.0..5000.0f64,
        -50.0..50.0f64,
        -5000.0..5000.0f64,
    )
        .prop_map(|(mirror, angle_deg, x, y, z)| Rigid {
            mirror,
            angle_deg,
            translation: [x, y, z],
        })
}

/// A footprint without hint or time.
pub fn fp(foot: Side, x: f64, y: f64, z: f64, heading_deg: f64) -> Footprint {
    Footprint {
        foot,
        position: [x, y, z],
        heading_deg,
        behaviour: None,
        time: None,
    }
}

/// A straight walk along +Z from the origin: `n` footprints alternating
/// left and right (left first), `stride / 2` apart along the path and
/// `width` apart across it, on the ground (y = `y0`).
pub fn straight(n: usize, stride: f64, width: f64) -> Vec<Footprint> {
    (0..n)
        .map(|i| {
            let foot = if i % 2 == 0 { Side::Left } else { Side::Right };
            // Left foot on +X (a character facing +Z has its left at +X).
            let x = if foot == Side::Left {
                width / 2.0
            } else {
                -width / 2.0
            };
            fp(foot, x, 0.0, i as f64 * stride / 2.0, 0.0)
        })
        .collect()
}
