//! The `cmu-deepmimic` database of the shared captures, built once per test
//! binary ([`shared`]) and saved once under `CARGO_TARGET_TMPDIR` for the
//! program's `--db`; the footprint files of `examples/`.

use composer::compose::Composer;
use composer::database::Database;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use step_db::build::{BuildOptions, build_database};
use step_db::footprint::FootprintFile;

/// The capture folder, the database ready for composing, and the same
/// database saved for `--db`.
pub struct Shared {
    pub mocap: PathBuf,
    pub composer: Composer,
    pub db_file: PathBuf,
}

/// The shared capture folder, absolute (so that the program finds it from
/// any working directory), or `None` after a notice saying why not.
pub fn mocap() -> Option<PathBuf> {
    match mocap_io::data::mocap_dir(None) {
        Ok(dir) => Some(std::fs::canonicalize(&dir).unwrap()),
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

static SHARED: LazyLock<Option<Shared>> = LazyLock::new(|| {
    let mocap = mocap()?;
    let opts = BuildOptions::new(&mocap, "cmu-deepmimic").unwrap();
    let (steps, _) = build_database(&opts).unwrap();
    let db = Database::from_steps(steps).unwrap();
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{}-tests", env!("CARGO_CRATE_NAME")));
    std::fs::create_dir_all(&dir).unwrap();
    let db_file = dir.join("cmu-deepmimic.stepdb");
    db.save(&db_file).unwrap();
    let composer = Composer::new(db).unwrap();
    Some(Shared {
        mocap,
        composer,
        db_file,
    })
});

/// The shared database, or `None` after a notice (no capture data).
pub fn shared() -> Option<&'static Shared> {
    let s = SHARED.as_ref();
    if s.is_none() {
        eprintln!("skipped: the shared captures are not there");
    }
    s
}

/// The folder of the bundled footprint files.
pub fn examples_dir() -> PathBuf {
    super::workspace_root().join("examples")
}

/// Every `examples/*.json`, sorted.
pub fn example_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

/// `examples/NAME`, read.
pub fn example(name: &str) -> FootprintFile {
    FootprintFile::read(&examples_dir().join(name)).unwrap()
}

/// The shared clips `clips` (paths relative to a capture folder), or
/// `None` after a notice when a folder or a clip is missing.
pub fn shared_clips<const N: usize>(clips: [&str; N]) -> Option<[std::path::PathBuf; N]> {
    let roots = match mocap_io::data::mocap_roots(&[]) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("skipped: {e}");
            return None;
        }
    };
    let found: Vec<std::path::PathBuf> =
        clips.iter().filter_map(|c| roots.resolve(c).ok()).collect();
    match found.try_into() {
        Ok(all) => Some(all),
        Err(_) => {
            eprintln!("skipped: not every one of {clips:?} is there");
            None
        }
    }
}
