//! Latency of `stepwise serve`'s API beside the same work called in
//! process: classification of a 50-footprint walking path
//! (`POST /api/classify` vs `composer::classify::classify`) and composition
//! of a 20-footprint one (`POST /api/compose` vs `ComposeJob::run` plus the
//! motion's forward kinematics). Median and 90th percentile over
//! [`RUNS`] calls each, one HTTP/1.1 connection per request on loopback
//! (connect, request, JSON answer read to the end, parsed).
//!
//! Database: cmu-deepmimic from the shared captures (skipped with a notice
//! when missing); paths from `support::walking_path`.
//! `cargo bench -p stepwise --bench serve` (a few seconds).

#![allow(clippy::unwrap_used, clippy::expect_used)] // bench code

#[allow(dead_code)] // this bench uses only some of the helpers
#[path = "../../composer/benches/support/mod.rs"]
mod support;

use composer::compose::ComposeJob;
use patterns::correct::CorrectionMode;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};
use stepwise::serve::{ServeOptions, start};

/// Calls per measurement.
const RUNS: usize = 30;

fn post(addr: SocketAddr, path: &str, body: &str) -> serde_json::Value {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(
        s,
        "POST {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let at = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    assert!(
        raw.starts_with(b"HTTP/1.1 200"),
        "{}",
        String::from_utf8_lossy(&raw[..at])
    );
    serde_json::from_slice(&raw[at + 4..]).unwrap()
}

/// Median and 90th percentile of `RUNS` calls of `f`.
fn measure(mut f: impl FnMut()) -> (Duration, Duration) {
    f(); // warm up
    let mut t: Vec<Duration> = (0..RUNS)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort();
    (t[RUNS / 2], t[RUNS * 9 / 10])
}

fn ms(d: Duration) -> String {
    format!("{:8.2}", d.as_secs_f64() * 1000.0)
}

fn main() {
    // `cargo test --benches` runs benches with `--bench`-less args: only
    // measure under `cargo bench`.
    if !std::env::args().any(|a| a == "--bench") {
        eprintln!("notice: run with `cargo bench -p stepwise --bench serve`");
        return;
    }
    let Some((composer, _)) = support::composer(Some("cmu-deepmimic")) else {
        return;
    };
    let stride = support::walk_stride(&composer.database().patterns);
    let fifty = support::walking_path(50, stride);
    let twenty = support::walking_path(20, stride);
    let local = composer::compose::Composer::new(composer.database().clone()).unwrap();
    let server = start(
        composer,
        "127.0.0.1:0".parse().unwrap(),
        &ServeOptions::default(),
    )
    .unwrap();
    let addr = server.addr;
    let body =
        |f: &[step_db::footprint::Footprint]| serde_json::json!({ "footprints": f }).to_string();
    let (b50, b20) = (body(&fifty), body(&twenty));
    let patterns = &local.database().patterns;

    let classify_api = measure(|| {
        std::hint::black_box(post(addr, "/api/classify", &b50));
    });
    let classify_lib = measure(|| {
        std::hint::black_box(
            composer::classify::classify(
                &fifty,
                patterns,
                CorrectionMode::Correct,
                local.lookahead(),
            )
            .unwrap(),
        );
    });
    let compose_api = measure(|| {
        std::hint::black_box(post(addr, "/api/compose", &b20));
    });
    let compose_lib = measure(|| {
        let c = ComposeJob::new(&twenty, &local).run().unwrap();
        std::hint::black_box(mocap_io::fk::ClipPositions::compute(&c.clip));
    });
    println!("stepwise serve, {RUNS} calls each (ms)      median      p90");
    for (name, (m, p)) in [
        ("classify 50 footprints, API", classify_api),
        ("classify 50 footprints, in-process", classify_lib),
        ("compose 20 footprints, API", compose_api),
        ("compose 20 footprints, in-process", compose_lib),
    ] {
        println!("{name:<38} {} {}", ms(m), ms(p));
    }
    server.stop().unwrap();
}
