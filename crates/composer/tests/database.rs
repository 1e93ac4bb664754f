//! The database bundle: steps with the patterns and transition graphs
//! learned in the same build.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code

use composer::database::Database;
use patterns::Patterns;
use step_db::build::{BuildOptions, build_database};
use transitions::TransitionGraphs;

#[test]
fn bundle_holds_the_learned_models_and_round_trips() {
    let dir = mocap_io::data::mocap_dir(None).unwrap();
    let (steps, _) = build_database(&BuildOptions::new(&dir, "cmu-deepmimic").unwrap()).unwrap();
    let bundle = Database::from_steps(steps.clone()).unwrap();
    assert_eq!(bundle.patterns, Patterns::learn(&steps).unwrap());
    assert_eq!(bundle.transitions, TransitionGraphs::learn(&steps).unwrap());
    let tmp = tempfile::tempdir().unwrap();
    for name in ["db.stepdb", "db.ron"] {
        let path = tmp.path().join(name);
        bundle.save(&path).unwrap();
        let back = Database::load(&path).unwrap();
        assert!(!back.learned_on_load, "{name}");
        assert_eq!(back, bundle, "{name}");
    }
    // A bare step database still loads; the models are learned on the spot.
    let bare = tmp.path().join("steps.stepdb");
    steps.save(&bare).unwrap();
    let back = Database::load(&bare).unwrap();
    assert!(back.learned_on_load);
    assert_eq!(back.patterns, bundle.patterns);
    // Another bundle version: a clear message to rebuild.
    let path = tmp.path().join("db.stepdb");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[8..12].copy_from_slice(&99u32.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let e = Database::load(&path).unwrap_err();
    assert!(e.contains("version 99") && e.contains("build-db"), "{e}");
    // Truncated: an error, not a panic.
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    assert!(Database::load(&path).is_err());
}

/// `Database::from_bytes` (what the `database` fuzz target drives) answers
/// damaged bytes with an error naming the source, never a panic.
#[test]
fn damaged_bytes_are_clear_errors() {
    let cases: &[(&[u8], bool, &str)] = &[
        (b"", false, "x: not a stepwise step database"),
        (
            b"NOTADB\0\0\0\0\0\0",
            false,
            "x: not a stepwise step database",
        ),
        (
            b"STEPWBN\0\x01\0",
            false,
            "x: the file ends inside its header",
        ),
        (
            b"STEPWBN\0\x63\0\0\0",
            false,
            "x: written by database bundle version 99",
        ),
        // A bundle of the current version (composer::database::FORMAT_VERSION
        // = 4) with a damaged body; one of version 3 (before the patterns'
        // walking reach) is refused with the rebuild message.
        (b"STEPWBN\0\x04\0\0\0\xff\xff", false, "x: cannot decode"),
        (
            b"STEPWBN\0\x03\0\0\0\xff\xff",
            false,
            "x: written by database bundle version 3",
        ),
        (
            b"STEPWDB\0\x02\0\0\0",
            false,
            "x: written by database format version 2",
        ),
        (
            b"STEPWDB\0\x03\0\0\0",
            false,
            "x: written by database format version 3",
        ),
        (b"STEPWDB\0\x04\0\0\0\x05", false, "x: cannot decode"),
        (
            b"(kind: \"stepwise database\", format_version: 7)",
            true,
            "x: written by database bundle version 7",
        ),
        (b"(x: 1)", true, "x: not a stepwise step database"),
        (b"\xff\xfe(", true, "x: cannot decode: not UTF-8 text"),
        (b"(format_version: 3, set: ", true, "x: cannot decode"),
    ];
    assert_eq!(
        composer::database::FORMAT_VERSION,
        4,
        "update the cases above"
    );
    for &(bytes, ron, want) in cases {
        let e = Database::from_bytes(bytes, "x", ron).unwrap_err();
        assert!(e.starts_with(want), "{bytes:?}: {e}");
    }
}
