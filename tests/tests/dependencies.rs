//! The architecture invariants that the dependency graph shows
//! (ARCHITECTURE.md, the "Architecture invariant" of each crate in its code
//! map):
//!
//! - the `composer` library pulls in no web server, argument parser or
//!   plotting stack: `cargo tree -p composer -e normal` names none of axum,
//!   tokio, hyper, clap, plotters or image (only the `stepwise` program
//!   does);
//! - dependencies between the workspace's crates flow one way:
//!   `mocap-io ← step-db ← {patterns, transitions, blend}`,
//!   `footskate-ik ← mocap-io`, `composer` on top, the `stepwise` program
//!   above it; no stage crate knows another stage's crate.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn cargo() -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
    c
}

/// The package names in the normal (non-dev, non-build) dependency tree of
/// `package`, itself included.
fn normal_tree(package: &str) -> BTreeSet<String> {
    let out = cargo()
        .args(["tree", "-p", package, "-e", "normal", "--prefix", "none"])
        .output()
        .expect("run cargo tree");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect()
}

/// Only the application may bring these in.
const APPLICATION_ONLY: [&str; 6] = ["axum", "tokio", "hyper", "clap", "plotters", "image"];

#[test]
fn the_composer_library_has_no_server_argument_parser_or_plotting() {
    let tree = normal_tree("composer");
    assert!(
        tree.contains("composer") && tree.contains("blend"),
        "{tree:?}"
    );
    let found: Vec<&str> = APPLICATION_ONLY
        .into_iter()
        .filter(|d| tree.contains(*d))
        .collect();
    assert!(
        found.is_empty(),
        "the composer library depends on {found:?} (cargo tree -p composer -e normal -i NAME says through what)"
    );
    // The application does depend on them: the check is not vacuous.
    let app = normal_tree("stepwise");
    for d in ["axum", "tokio", "clap", "plotters", "image"] {
        assert!(app.contains(d), "stepwise has no {d}: {app:?}");
    }
}

#[test]
fn workspace_crates_depend_one_way() {
    // Each crate and the workspace crates it may depend on (normal
    // dependencies, transitively): the stage crates, in one-way order;
    // the composer on all of them; the program on the composer too.
    const STAGES: [&str; 6] = [
        "mocap-io",
        "step-db",
        "patterns",
        "transitions",
        "blend",
        "footskate-ik",
    ];
    let composer: Vec<&str> = STAGES.iter().copied().chain(["retarget"]).collect();
    let app: Vec<&str> = composer.iter().copied().chain(["composer"]).collect();
    let allowed: [(&str, &[&str]); 9] = [
        ("mocap-io", &[]),
        ("step-db", &STAGES[..1]),
        ("patterns", &STAGES[..2]),
        ("transitions", &STAGES[..2]),
        ("blend", &STAGES[..2]),
        ("footskate-ik", &STAGES[..1]),
        ("retarget", &STAGES[..1]),
        ("composer", &composer),
        ("stepwise", &app),
    ];
    let ours: BTreeSet<&str> = allowed.iter().map(|(c, _)| *c).collect();
    for (krate, may) in allowed {
        let tree = normal_tree(krate);
        let bad: Vec<&str> = ours
            .iter()
            .copied()
            .filter(|c| *c != krate && tree.contains(*c) && !may.contains(c))
            .collect();
        assert!(bad.is_empty(), "{krate} depends on {bad:?}");
    }
}
