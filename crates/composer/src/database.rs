//! The database file: steps + footprint patterns + transition graphs.
//!
//! The patterns (Section 4.1) and the transition graphs (Section 4.2) are
//! learned from the step database during the build and saved with it, so
//! every later command reads the same models. The layering keeps step-db
//! free of the stages above it, so the bundle is defined here:
//!
//! - **Binary** (`.stepdb`): magic `STEPWBN\0`, the bundle's format version
//!   (`u32`, little-endian), then postcard of [`Database`] (the step
//!   database's motion arrays stay byte blobs inside).
//! - **RON** (`.ron`): the same fields as text, led by
//!   `kind: "stepwise database"`.
//!
//! [`Database::load`] also reads a bare step database (`StepDatabase::save`)
//! and learns the two models on the spot, saying so in `learned_on_load`.

use mocap_io::data::MocapRoots;
use patterns::Patterns;
use serde::{Deserialize, Serialize};
use std::path::Path;
use step_db::db::StepDatabase;
use transitions::TransitionGraphs;

/// Version of the bundle layout; bump when [`Database`] changes, including
/// the patterns or transition graphs inside it (2: the patterns gained the
/// hop gap and a new speed learning, `patterns::learn::PATTERNS_VERSION` 2;
/// 3: step database format 3, each step's `join_accel` and the database's
/// `frame_accel_p99`; 4: the patterns' walking reach, `PATTERNS_VERSION` 3).
pub const FORMAT_VERSION: u32 = 4;
const MAGIC: &[u8; 8] = b"STEPWBN\0";
const KIND: &str = "stepwise database";

/// Everything the composer needs for one skeleton set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Database {
    /// Always `"stepwise database"` (tells a bundle from a bare step database).
    pub kind: String,
    /// The bundle format it was written in ([`FORMAT_VERSION`] for a loaded one).
    pub format_version: u32,
    /// The step database.
    pub steps: StepDatabase,
    /// Footprint patterns learned from `steps`.
    pub patterns: Patterns,
    /// Transition graphs learned from `steps`.
    pub transitions: TransitionGraphs,
    /// True when the models were learned while loading a bare step database.
    #[serde(skip)]
    pub learned_on_load: bool,
}

#[derive(Deserialize)]
struct Header {
    kind: String,
    format_version: u32,
}

impl Database {
    /// Learns the patterns and transition graphs of a step database.
    pub fn from_steps(steps: StepDatabase) -> Result<Database, String> {
        let patterns = Patterns::learn(&steps)
            .map_err(|e| format!("footprint patterns of `{}`: {e}", steps.set))?;
        let transitions = TransitionGraphs::learn(&steps)
            .map_err(|e| format!("transition graphs of `{}`: {e}", steps.set))?;
        Ok(Database {
            kind: KIND.into(),
            format_version: FORMAT_VERSION,
            steps,
            patterns,
            transitions,
            learned_on_load: false,
        })
    }

    /// Saves atomically: RON for `.ron`, binary otherwise.
    pub fn save(&self, path: &Path) -> Result<(), String> {
        let shown = path.display();
        let bytes = if is_ron(path) {
            let config = ron::ser::PrettyConfig::new()
                .depth_limit(5)
                .struct_names(false)
                .separate_tuple_members(false);
            let mut t = ron::ser::to_string_pretty(self, config)
                .map_err(|e| format!("{shown}: cannot encode: {e}"))?;
            t.push('\n');
            t.into_bytes()
        } else {
            let mut out = MAGIC.to_vec();
            out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
            let body =
                postcard::to_stdvec(self).map_err(|e| format!("{shown}: cannot encode: {e}"))?;
            out.extend_from_slice(&body);
            out
        };
        mocap_io::atomic::write_atomic(path, &bytes).map_err(|e| format!("{shown}: {e}"))
    }

    /// Loads a bundle, or a bare step database (learning the models).
    pub fn load(path: &Path) -> Result<Database, String> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| format!("{shown}: {e}"))?;
        Database::from_bytes(&bytes, &shown, is_ron(path))
    }

    /// Decodes the bytes of a database file without touching the disk, as
    /// [`Database::load`] does: a bundle (binary or, when `ron`, RON) or a
    /// bare step database. `shown` names the source in errors.
    pub fn from_bytes(bytes: &[u8], shown: &str, ron: bool) -> Result<Database, String> {
        let rebuild = |found: u32| {
            format!(
                "{shown}: written by database bundle version {found}; this stepwise reads version {FORMAT_VERSION}. Rebuild it with `stepwise build-db`"
            )
        };
        let db = if let Some(rest) = bytes.strip_prefix(MAGIC.as_slice()) {
            let (version, body) = rest
                .split_at_checked(4)
                .ok_or_else(|| format!("{shown}: the file ends inside its header"))?;
            let found = u32::from_le_bytes([version[0], version[1], version[2], version[3]]);
            if found != FORMAT_VERSION {
                return Err(rebuild(found));
            }
            let (db, tail): (Database, &[u8]) = postcard::take_from_bytes(body)
                .map_err(|e| format!("{shown}: cannot decode: {e}"))?;
            if !tail.is_empty() {
                return Err(format!(
                    "{shown}: {} bytes after the end of the database",
                    tail.len()
                ));
            }
            db
        } else if ron
            && let Ok(text) = std::str::from_utf8(bytes)
            && let Ok(h) = ron::from_str::<Header>(text)
            && h.kind == KIND
        {
            if h.format_version != FORMAT_VERSION {
                return Err(rebuild(h.format_version));
            }
            ron::from_str::<Database>(text).map_err(|e| format!("{shown}: cannot decode: {e}"))?
        } else {
            // A bare step database.
            let steps = StepDatabase::from_bytes(bytes, shown, ron).map_err(|e| e.to_string())?;
            let mut db = Database::from_steps(steps)?;
            db.learned_on_load = true;
            return Ok(db);
        };
        let steps = db.steps.finish_load(shown).map_err(|e| e.to_string())?;
        db.transitions
            .validate()
            .map_err(|e| format!("{shown}: transition graphs: {e}"))?;
        Ok(Database { steps, ..db })
    }

    /// Steps (with those rough at their joins), patterns and transitions,
    /// as text.
    pub fn summary(&self) -> String {
        use crate::joins::{MIN_SMOOTH_STEPS, ROUGH_JOIN_RATIO, rough_at_joins};
        let mut o = self.steps.summary();
        let p99 = self.steps.frame_accel_p99;
        let rough: Vec<_> = self
            .steps
            .steps
            .iter()
            .filter(|st| rough_at_joins(st, &self.steps, ROUGH_JOIN_RATIO))
            .collect();
        o.push_str(&format!(
            "\nrough joins:  {} steps ({} captured, {} mirrored) over {ROUGH_JOIN_RATIO}× the clips' 99th percentile of each frame's largest joint acceleration ({p99:.1} m/s²) next to their joins; not blended unless their behaviour would keep fewer than {MIN_SMOOTH_STEPS} for that foot\n",
            rough.len(),
            rough.iter().filter(|st| !st.mirrored).count(),
            rough.iter().filter(|st| st.mirrored).count(),
        ));
        o.push('\n');
        o.push_str(&self.patterns.summary());
        o.push('\n');
        o.push_str(&self.transitions.summary());
        if self.learned_on_load {
            o.push_str(
                "\n(patterns and transitions learned while loading: the file holds only steps)\n",
            );
        }
        o
    }
}

fn is_ron(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}

/// A fingerprint of what a default database is built from: the bundle and
/// step-database format versions, this program's version, the data
/// manifest, the capture folders in order, and every BVH file of the set
/// under each (folder, relative path, size, modification time). A cached
/// database is reused only while it matches.
pub(crate) fn fingerprint(mocap: &MocapRoots, set: &str) -> Result<String, String> {
    use std::fmt::Write as _;
    let files = mocap.set_clips(set)?;
    if files.is_empty() {
        return Err(format!(
            "no BVH files for the skeleton set `{set}` in a folder `{set}` under {} (see the README for where the data comes from)",
            mocap.describe()
        ));
    }
    let manifest = step_db::manifest::DataManifest::shared().map_err(|e| e.to_string())?;
    let mut s = format!(
        "stepwise {} bundle {FORMAT_VERSION} steps {} patterns {} transitions {} set {set}\nmanifest {}\n",
        env!("CARGO_PKG_VERSION"),
        step_db::db::FORMAT_VERSION,
        patterns::learn::PATTERNS_VERSION,
        transitions::learned::FORMAT_VERSION,
        manifest.clips.len()
    );
    for c in &manifest.clips {
        let _ = writeln!(s, "  {c:?}");
    }
    for root in mocap.roots() {
        let _ = writeln!(s, "root {}", root.display());
    }
    for c in files {
        let f = mocap.roots()[c.root].join(&c.rel);
        let meta = std::fs::metadata(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        let mtime = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos());
        let _ = writeln!(s, "{} {} {} {mtime}", c.root, c.rel, meta.len());
    }
    Ok(s)
}

/// The database of `set` built from the capture folders `mocap`, reused
/// from `cache_dir` (`SET.stepdb` with its fingerprint in `SET.key`) when
/// the data has not changed since it was built, else built and cached.
/// Returns whether it was built.
pub fn cached(
    mocap: impl Into<MocapRoots>,
    set: &str,
    cache_dir: &Path,
) -> Result<(Database, bool), String> {
    let mocap = mocap.into();
    let key = fingerprint(&mocap, set)?;
    let db_path = cache_dir.join(format!("{set}.stepdb"));
    let key_path = cache_dir.join(format!("{set}.key"));
    if std::fs::read_to_string(&key_path).is_ok_and(|k| k == key)
        && let Ok(db) = Database::load(&db_path)
    {
        return Ok((db, false));
    }
    let opts = step_db::build::BuildOptions::new(mocap, set).map_err(|e| e.to_string())?;
    let (steps, _) = step_db::build::build_database(&opts).map_err(|e| e.to_string())?;
    let db = Database::from_steps(steps)?;
    std::fs::create_dir_all(cache_dir).map_err(|e| format!("{}: {e}", cache_dir.display()))?;
    db.save(&db_path)?;
    mocap_io::atomic::write_atomic(&key_path, key.as_bytes())
        .map_err(|e| format!("{}: {e}", key_path.display()))?;
    Ok((db, true))
}
