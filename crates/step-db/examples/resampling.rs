//! How to bring a 120 fps clip to a 30 fps set: the measurements behind
//! docs/decisions/step-db-mixed-frame-rates.md.
//!
//! `cargo run --release -p step-db --example resampling`
//!
//! For every 120 fps clip of `cmu-deepmimic` under the capture folders,
//! two ways to 30 fps: decimation (every fourth frame as captured, what
//! `Clip::resample` gives for an integer ratio) and a low-pass first (a
//! centred box of four frames, weights 1/8, 1/4, 1/4, 1/4, 1/8: translations
//! averaged, quaternions averaged in one hemisphere and normalised), then
//! every fourth frame. Printed per clip: the joint positions' content above
//! the 30 fps Nyquist frequency at 120 fps (RMS and largest distance between
//! the positions and their box-filtered version: the most decimation could
//! alias), the difference between the two 30 fps versions (RMS, largest),
//! how much the filter lifts the feet at their lowest in each plant (mean
//! of the lowest sole point per contact, filtered minus decimated), and the
//! contacts the default detector finds in each.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a measuring script

use glam::{DQuat, DVec3};
use mocap_io::fk::ClipPositions;
use mocap_io::{Clip, FootJoints, Side};
use step_db::contact::{ContactDetector, SoleTracks, VelocityHeightDetector};

const W: [f64; 5] = [0.125, 0.25, 0.25, 0.25, 0.125];

/// The box-filtered clip at the source rate.
fn filtered(clip: &Clip) -> Clip {
    let n = clip.frame_count();
    let j = clip.skeleton().joint_count();
    let (mut ts, mut rs) = (Vec::with_capacity(n * j), Vec::with_capacity(n * j));
    for f in 0..n {
        let frames: Vec<usize> = (0..5)
            .map(|k| (f + k).saturating_sub(2).min(n - 1))
            .collect();
        for joint in 0..j {
            let mut t = DVec3::ZERO;
            let q0 = clip.frame_rotations(f)[joint];
            let mut q = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
            for (k, &g) in frames.iter().enumerate() {
                t += clip.frame_translations(g)[joint] * W[k];
                let mut r = clip.frame_rotations(g)[joint];
                if r.dot(q0) < 0.0 {
                    r = -r;
                }
                q += r * W[k];
            }
            ts.push(t);
            rs.push(q.normalize());
        }
    }
    Clip::from_poses(clip.skeleton().clone(), clip.frame_time(), n, ts, rs).unwrap()
}

fn distances(a: &ClipPositions, b: &ClipPositions, joints: usize) -> (f64, f64) {
    let (mut sum, mut n, mut max) = (0.0, 0usize, 0.0f64);
    for f in 0..a.frames().min(b.frames()) {
        for j in 0..joints {
            let d = (a.joint(f, j) - b.joint(f, j)).length();
            sum += d * d;
            n += 1;
            max = max.max(d);
        }
    }
    ((sum / n.max(1) as f64).sqrt(), max)
}

/// Per contact of either foot, the lowest sole point's lowest height; and
/// the contact count.
fn plant_lows(clip: &Clip) -> (Vec<f64>, usize) {
    let feet = FootJoints::detect(clip.skeleton()).unwrap();
    let soles = SoleTracks::from_clip(clip, &feet);
    let c = VelocityHeightDetector::default().detect(&soles);
    let mut lows = Vec::new();
    for side in [Side::Left, Side::Right] {
        for i in c.foot(side) {
            let low = (i.start..=i.end)
                .flat_map(|f| soles.foot(side).points.iter().map(move |(_, p)| p[f].y))
                .fold(f64::INFINITY, f64::min);
            lows.push(low);
        }
    }
    let n = c.left.len() + c.right.len();
    (lows, n)
}

fn main() {
    let roots = mocap_io::data::mocap_roots(&[]).expect("capture folders");
    println!(
        "{:<38} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}",
        "clip (120 fps)", "hf rms", "hf max", "diff rms", "diff max", "lift mm", "contacts"
    );
    let mut all = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for c in roots.set_clips("cmu-deepmimic").unwrap() {
        let mut clip = mocap_io::bvh::read_file(roots.resolve(&c.rel).unwrap())
            .unwrap()
            .clip;
        if clip.nominal_fps() != 120.0 {
            continue;
        }
        let s = mocap_io::summary::summarize(&clip, &Default::default());
        clip.scale_lengths(s.metres_per_unit).unwrap();
        let joints = clip.skeleton().joint_count();
        let smooth = filtered(&clip);
        let (hf_rms, hf_max) = distances(
            &ClipPositions::compute(&clip),
            &ClipPositions::compute(&smooth),
            joints,
        );
        let decimated = clip.resample(30.0).unwrap();
        let lowpassed = smooth.resample(30.0).unwrap();
        let (d_rms, d_max) = distances(
            &ClipPositions::compute(&decimated),
            &ClipPositions::compute(&lowpassed),
            joints,
        );
        let (la, na) = plant_lows(&decimated);
        let (lb, nb) = plant_lows(&lowpassed);
        let lift = if la.len() == lb.len() {
            la.iter().zip(&lb).map(|(a, b)| b - a).sum::<f64>() / la.len().max(1) as f64
        } else {
            f64::NAN
        };
        let name = c.rel.trim_start_matches("cmu-deepmimic/");
        println!(
            "{:<38} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>4}/{:<3}",
            name,
            hf_rms * 1000.0,
            hf_max * 1000.0,
            d_rms * 1000.0,
            d_max * 1000.0,
            lift * 1000.0,
            na,
            nb
        );
        all.0 = all.0.max(hf_max);
        all.1 = all.1.max(d_max);
        if lift.is_finite() {
            all.2 += lift;
            all.3 += 1;
        }
    }
    println!(
        "largest: content above 15 Hz {:.2} mm, decimated vs low-passed {:.2} mm; mean lift of the plants by the filter {:.2} mm (mm; columns: decimated contacts / low-passed contacts)",
        all.0 * 1000.0,
        all.1 * 1000.0,
        all.2 / all.3.max(1) as f64 * 1000.0
    );
}
