//! Shared by the `compose` benchmark and the `bench_compose` example: the
//! database (built once from the shared captures, optionally padded to a
//! given number of motions for timing, [`padded`]) and the footprint lists.
//!
//! The walking path is generated here, deterministically, like
//! `xtask/src/examples.rs` does: the feet alternate 0.1 m to each side of a
//! centre line of gentle curves, the first two footprints and the last two
//! are side by side (the character starts and ends standing). The stride
//! (plane distance between two footprints of the same foot) is taken from
//! the database's learned global patterns: the middle of the walking-only
//! area trimmed to the walking examples' 5–95 % range, so every stride is
//! well inside it (cmu-deepmimic: 0.58–0.76 m → 0.67 m, the 0.68 m of the
//! bundled examples; bandai-namco: 1.07–1.37 m → 1.22 m).

use composer::compose::Composer;
use composer::database::Database;
use mocap_io::Side;
use patterns::Patterns;
use std::path::Path;
use step_db::db::StepDatabase;
use step_db::footprint::{Footprint, FootprintFile};

/// The sets the benchmark chooses from (the one with the most steps wins).
pub const SETS: [&str; 2] = ["cmu-deepmimic", "bandai-namco"];
/// Half the distance between the feet across the path (metres).
pub const HALF_WIDTH_M: f64 = 0.1;
/// Radius of the path's arcs (metres).
pub const ARC_RADIUS_M: f64 = 12.0;
/// Heading change of one arc (degrees); arcs alternate left and right.
pub const ARC_TURN_DEG: f64 = 30.0;
/// Straight piece between two arcs (metres).
pub const STRAIGHT_M: f64 = 4.0;

/// The composer of the set with the most steps (or of `only`), and every
/// set's step count; `None` (after a notice) when the shared captures are
/// missing.
pub fn composer(only: Option<&str>) -> Option<(Composer, Vec<(&'static str, usize)>)> {
    let (db, counts) = database(only)?;
    Some((prepare(db)?, counts))
}

/// The database of the set with the most steps (or of `only`), and every
/// set's step count; `None` (after a notice) when the shared captures are
/// missing.
pub fn database(only: Option<&str>) -> Option<(Database, Vec<(&'static str, usize)>)> {
    let dir = match mocap_io::data::mocap_dir(None) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("notice: shared captures not found ({e}); skipping the compose benchmark");
            return None;
        }
    };
    let mut counts = Vec::new();
    let mut best: Option<Database> = None;
    for set in SETS {
        let built = step_db::build::BuildOptions::new(&dir, set)
            .map_err(|e| e.to_string())
            .and_then(|o| step_db::build::build_database(&o).map_err(|e| e.to_string()))
            .and_then(|(steps, _)| Database::from_steps(steps));
        let db = match built {
            Ok(db) => db,
            Err(e) => {
                eprintln!("notice: set `{set}` unavailable ({e})");
                continue;
            }
        };
        counts.push((set, db.steps.steps.len()));
        if only.is_some_and(|o| o != set) {
            continue;
        }
        if best
            .as_ref()
            .is_none_or(|b| db.steps.steps.len() > b.steps.steps.len())
        {
            best = Some(db);
        }
    }
    let Some(db) = best else {
        eprintln!("notice: no shared database could be built; skipping the compose benchmark");
        return None;
    };
    Some((db, counts))
}

/// `db` with `motions` steps (rounded down to even), **for timing only**:
/// an even subset of its steps, or its steps and shifted copies of them
/// (`blend::eval::padded_steps`; the copies are not real motion). The
/// patterns and transition graphs are learned again on the padded steps,
/// so every stage works on a database of that size. Issue 8's timing
/// target is stated for 600 motions; on `../shared/mocap` alone no set has
/// that many (bandai-namco, the largest, 442; with `../shared/mocap-extra`
/// `cmu-deepmimic` has 984).
pub fn padded(db: &Database, motions: usize) -> Result<Database, String> {
    let steps = StepDatabase {
        steps: blend::eval::padded_steps(&db.steps, motions),
        ..db.steps.clone()
    };
    let steps = steps
        .finish_load("padded database")
        .map_err(|e| e.to_string())?;
    Database::from_steps(steps)
}

/// The composer of `db`; `None` (after a notice) when it cannot be prepared.
pub fn prepare(db: Database) -> Option<Composer> {
    match Composer::new(db) {
        Ok(c) => Some(c),
        Err(e) => {
            eprintln!("notice: cannot prepare the composer ({e}); skipping");
            None
        }
    }
}

/// Walking stride (same foot, metres) well inside the walking-only area.
pub fn walk_stride(p: &Patterns) -> f64 {
    let g = &p.global;
    let Some(w) = &g.walk else {
        return 0.68;
    };
    let hi = g.walk_run_overlap.map_or(w.max, |(lo, _)| lo).min(w.p95);
    let lo = w.min.max(w.p05).min(hi);
    0.5 * (lo + hi)
}

/// The centre line at arc length `s`: point `(x, z)` and heading (rad).
/// Straight, arc left, straight, arc right, … from the origin along +Z.
fn centre_line(s: f64) -> ([f64; 2], f64) {
    let arc = ARC_RADIUS_M * ARC_TURN_DEG.to_radians();
    let (mut x, mut z, mut h) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut left = s;
    let mut piece = 0usize;
    while left > 0.0 {
        let straight = piece.is_multiple_of(2);
        let len = if straight { STRAIGHT_M } else { arc };
        let t = left.min(len);
        if straight {
            x += t * h.sin();
            z += t * h.cos();
        } else {
            // Odd pieces: left, right, left, … (heading up, down, up).
            let sign = if piece % 4 == 1 { 1.0 } else { -1.0 };
            let k = sign / ARC_RADIUS_M;
            let h1 = h + k * t;
            x += (h.cos() - h1.cos()) / k;
            z += (h1.sin() - h.sin()) / k;
            h = h1;
        }
        left -= t;
        piece += 1;
    }
    ([x, z], h)
}

fn footprint(foot: Side, s: f64) -> Footprint {
    let ([x, z], h) = centre_line(s);
    let side = match foot {
        Side::Left => HALF_WIDTH_M,
        Side::Right => -HALF_WIDTH_M,
    };
    Footprint {
        foot,
        position: [x + side * h.cos(), 0.0, z - side * h.sin()],
        heading_deg: h.to_degrees(),
        behaviour: None,
        time: None,
    }
}

/// `n ≥ 4` footprints: standing (left, right side by side), `n − 3`
/// alternating walking steps of half a stride each along the path, and
/// the trailing foot closing up beside the last one.
pub fn walking_path(n: usize, stride: f64) -> Vec<Footprint> {
    assert!(n >= 4, "a path needs at least 4 footprints");
    let mut out = vec![footprint(Side::Left, 0.0), footprint(Side::Right, 0.0)];
    let mut s = 0.0;
    for i in 0..n - 3 {
        s += 0.5 * stride;
        let foot = if i.is_multiple_of(2) {
            Side::Left
        } else {
            Side::Right
        };
        out.push(footprint(foot, s));
    }
    let last = out[out.len() - 1].foot;
    out.push(footprint(last.other(), s));
    out
}

/// The bundled `examples/mixed.json`.
pub fn mixed() -> Result<Vec<Footprint>, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/mixed.json");
    FootprintFile::read(&path)
        .map(|f| f.footprints)
        .map_err(|e| e.to_string())
}
