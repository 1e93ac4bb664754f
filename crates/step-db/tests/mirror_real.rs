//! Mirroring on the real skeletons: involution, partner swap, foot heights.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use mocap_io::fk::ClipPositions;
use step_db::mirror::MirrorMap;

fn clip(rel: &str) -> mocap_io::Clip {
    let dir = mocap_io::data::mocap_dir(None).unwrap();
    mocap_io::bvh::read_file(dir.join(rel)).unwrap().clip
}

#[test]
fn mirroring_twice_gives_back_the_original_on_every_skeleton() {
    for rel in [
        "bandai-namco/dataset-2_walk-turn-left_normal_001.bvh",
        "cmu-deepmimic/127_25.bvh",
        "cmu-hahne/01_01.bvh",
    ] {
        let c = clip(rel);
        let map = MirrorMap::new(c.skeleton()).unwrap();
        let once = map.mirror_clip(&c).unwrap();
        let twice = map.mirror_clip(&once).unwrap();
        let (a, m, b) = (
            ClipPositions::compute(&c),
            ClipPositions::compute(&once),
            ClipPositions::compute(&twice),
        );
        let mut worst: f64 = 0.0;
        let mut worst_mirror: f64 = 0.0;
        for f in 0..c.frame_count() {
            for j in 0..c.skeleton().joint_count() {
                worst = worst.max((a.joint(f, j) - b.joint(f, j)).length());
                let p = a.joint(f, j);
                let q = m.joint(f, map.partner[j]);
                worst_mirror = worst_mirror.max((glam::DVec3::new(-p.x, p.y, p.z) - q).length());
            }
            for e in 0..c.skeleton().end_sites().len() {
                let p = a.end_site(f, e);
                let q = m.end_site(f, map.end_site_partner[e]);
                worst_mirror = worst_mirror.max((glam::DVec3::new(-p.x, p.y, p.z) - q).length());
            }
            for (qa, qb) in c.frame_rotations(f).iter().zip(twice.frame_rotations(f)) {
                assert!(qa.dot(*qb).abs() > 1.0 - 1e-9, "{rel} frame {f}");
            }
        }
        // File units (cm or CMU units): 1e-6 units is far below a micrometre.
        assert!(worst < 1e-6, "{rel}: mirror twice moved a joint by {worst}");
        // Bone-length asymmetry of the source skeleton bounds this.
        let asym = map.asymmetry(c.skeleton());
        assert!(
            worst_mirror < 1e-6 + 50.0 * asym,
            "{rel}: mirrored joint off by {worst_mirror} (asymmetry {asym})"
        );
        eprintln!("{rel}: twice {worst:e}, mirror {worst_mirror:e}, asymmetry {asym:e}");
    }
}
