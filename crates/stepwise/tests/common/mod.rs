//! Helpers shared by the integration tests of this crate (`mod common;`):
//! the composer's test helpers (`crates/composer/tests/common`) and the
//! program runner [`stepwise_in`].

// Each test binary uses only some of these helpers.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

#[path = "../../../composer/tests/common/mod.rs"]
mod composer_common;

pub use composer_common::*;
use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

/// A command that runs the `stepwise` binary with `args`.
pub fn stepwise_command<I, S>(args: I) -> Command
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let mut c = Command::new(env!("CARGO_BIN_EXE_stepwise"));
    c.args(args);
    c
}

/// Runs the `stepwise` binary with `args` and returns what it did.
pub fn stepwise<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    stepwise_command(args).output().expect("run stepwise")
}

/// Runs the `stepwise` binary with `args` in `cwd` (where its
/// database cache, `out/cache/`, goes); panics with its stderr unless it
/// succeeds; returns its stderr.
pub fn stepwise_in(args: &[&OsStr], cwd: &Path) -> String {
    let out = stepwise_command(args)
        .current_dir(cwd)
        .output()
        .expect("run stepwise");
    assert!(
        out.status.success(),
        "stepwise {args:?} failed:\n{}",
        text(&out.stderr)
    );
    text(&out.stderr)
}

/// A footprint file's JSON (`{"footprints": [...]}`) with every position
/// times `factor`.
pub fn scale_positions(body: &mut serde_json::Value, factor: f64) {
    for f in body["footprints"].as_array_mut().unwrap() {
        for x in f["position"].as_array_mut().unwrap() {
            *x = serde_json::json!(x.as_f64().unwrap() * factor);
        }
    }
}

/// The behaviour of every footprint of a classification report's JSON.
pub fn behaviours(report: &serde_json::Value) -> Vec<String> {
    report["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["behaviour"].as_str().unwrap().to_owned())
        .collect()
}
