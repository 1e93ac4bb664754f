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

static SHARED: LazyLock<Option<Shared>> = LazyLock::new(|| {
    let mocap = match mocap_io::data::mocap_dir(None) {
        Ok(dir) => dir,
        Err(e) => {
            eprintln!("skipped: {e}");
            return None;
        }
    };
    // Absolute, so that the program finds it from any working directory.
    let mocap = std::fs::canonicalize(&mocap).unwrap();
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

/// `examples/NAME`, read.
pub fn example(name: &str) -> FootprintFile {
    FootprintFile::read(&examples_dir().join(name)).unwrap()
}
