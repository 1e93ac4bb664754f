//! `stepwise serve` over real HTTP on loopback: every endpoint, bad bodies,
//! and 16 concurrent compositions checked against the library.
//! The database is `cmu-deepmimic` from the shared captures (skipped with a
//! notice when they are not there), cached in the target's temporary folder.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

mod common;
use common::shared::{example_files, examples_dir};

use composer::compose::{ComposeJob, Composer, Report};
use composer::database::{Database, cached};
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::sync::LazyLock;
use std::time::{Duration, Instant};
use step_db::footprint::FootprintFile;
use stepwise::serve::{MAX_BODY_BYTES, ServeOptions, Server, start};

struct Shared {
    server: Server,
    /// The same database, for direct library calls.
    composer: Composer,
}

static SHARED: LazyLock<Option<Shared>> = LazyLock::new(|| {
    let mocap = common::shared::mocap()?;
    let cache = Path::new(env!("CARGO_TARGET_TMPDIR")).join("composer-serve-cache");
    let (db, _): (Database, bool) = cached(&mocap, "cmu-deepmimic", &cache).unwrap();
    let composer = Composer::new(db.clone()).unwrap();
    let served = Composer::new(db).unwrap();
    let addr: SocketAddr = "127.0.0.1:0".parse().unwrap();
    let server = start(served, addr, &ServeOptions::default()).unwrap();
    Some(Shared { server, composer })
});

fn shared() -> Option<&'static Shared> {
    let s = SHARED.as_ref();
    if s.is_none() {
        eprintln!("skipped: the shared captures are not there");
    }
    s
}

/// One answer: status, lower-case headers, body.
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "status {}: not JSON ({e}): {}",
                self.status,
                common::text(&self.body)
            )
        })
    }
}

/// One HTTP/1.1 request on a new connection (`Connection: close`). The
/// body is written on another thread while the answer is read, so an early
/// answer (413) is not lost.
fn request(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> Answer {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(300)))
        .unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    let mut writer = stream.try_clone().unwrap();
    let payload = [head.as_bytes(), body].concat();
    let sender = std::thread::spawn(move || {
        // The server may answer and close before reading everything.
        let _ = writer.write_all(&payload);
        let _ = writer.flush();
    });
    let mut raw = Vec::new();
    let mut buf = [0u8; 65536];
    loop {
        match stream.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => raw.extend_from_slice(&buf[..n]),
            Err(e) if !raw.is_empty() => {
                eprintln!("read ended with {e} after {} bytes", raw.len());
                break;
            }
            Err(e) => panic!("{method} {path}: {e}"),
        }
    }
    let _ = sender.join();
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no header end in {}", common::text(&raw)));
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    let mut lines = head.split("\r\n");
    let status: u16 = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_owned()))
        .collect();
    let mut body = raw[split + 4..].to_vec();
    let chunked = headers
        .iter()
        .any(|(k, v)| k == "transfer-encoding" && v.contains("chunked"));
    if chunked {
        body = dechunk(&body);
    } else if let Some((_, len)) = headers.iter().find(|(k, _)| k == "content-length") {
        assert_eq!(body.len(), len.parse::<usize>().unwrap(), "{method} {path}");
    }
    Answer {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let end = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let size =
            usize::from_str_radix(std::str::from_utf8(&b[..end]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&b[end + 2..end + 2 + size]);
        b = &b[end + 4 + size..];
    }
}

fn post(addr: SocketAddr, path: &str, body: &Value) -> Answer {
    request(addr, "POST", path, body.to_string().as_bytes())
}

fn example(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(examples_dir().join(name)).unwrap()).unwrap()
}

/// Asserts a JSON error with `status` naming `footprint` (or none).
fn assert_error(a: &Answer, status: u16, footprint: Option<usize>, what: &str) {
    let v = a.json();
    assert_eq!(a.status, status, "{what}: {v}");
    assert!(
        v["error"].as_str().is_some_and(|e| !e.is_empty()),
        "{what}: no error message: {v}"
    );
    assert_eq!(
        v["footprint"],
        footprint.map_or(Value::Null, |i| json!(i)),
        "{what}: {v}"
    );
    assert_eq!(a.header("content-type"), Some("application/json"), "{what}");
}

#[test]
fn page_is_one_self_contained_document() {
    let Some(s) = shared() else { return };
    let a = request(s.server.addr, "GET", "/", b"");
    assert_eq!(a.status, 200);
    assert!(a.header("content-type").unwrap().starts_with("text/html"));
    let page = common::text(&a.body);
    assert!(
        page.starts_with("<!doctype html>"),
        "{}",
        &page[..100.min(page.len())]
    );
    assert!(page.contains("<script>") && page.contains("<style>"));
    assert!(page.contains("/api/compose") && page.contains("/api/classify"));
    for bad in ["http://", "https://", "<script src", "<link"] {
        assert!(!page.contains(bad), "the page refers to `{bad}`");
    }
    let missing = request(s.server.addr, "GET", "/nothing/here", b"");
    assert_error(&missing, 404, None, "unknown path");
}

#[test]
fn summary_has_the_database_and_the_limits() {
    let Some(s) = shared() else { return };
    let a = request(s.server.addr, "GET", "/api/summary", b"");
    assert_eq!(a.status, 200);
    let v = a.json();
    let db = s.composer.database();
    assert_eq!(v["set"], "cmu-deepmimic");
    assert_eq!(v["steps"], db.steps.steps.len());
    let names = common::joint_names(&db.steps.skeleton);
    assert_eq!(v["joints"], json!(names));
    let walk = db.patterns.global.walk.as_ref().unwrap();
    assert_eq!(v["patterns"]["walk"]["max"].as_f64().unwrap(), walk.max);
    assert!(v["patterns"]["run"]["max"].as_f64().unwrap() > 0.0);
    assert!(v["steps_per_label"]["walk"]["originals"].as_u64().unwrap() > 0);
    assert_eq!(v["limits"]["max_body_bytes"], MAX_BODY_BYTES);
}

#[test]
fn classify_matches_the_library() {
    let Some(s) = shared() else { return };
    for name in ["mixed.json", "walk-run-walk.json", "stair-rise.json"] {
        let body = example(name);
        let a = post(s.server.addr, "/api/classify", &body);
        assert_eq!(a.status, 200, "{name}: {}", common::text(&a.body));
        let v = a.json();
        let file: FootprintFile = serde_json::from_value(body).unwrap();
        let c = composer::classify::classify(
            &file.footprints,
            &s.composer.database().patterns,
            patterns::correct::CorrectionMode::Correct,
            s.composer.lookahead(),
        )
        .unwrap();
        let expected = serde_json::to_value(&c.report).unwrap();
        assert_eq!(v["footprints"], expected["footprints"], "{name}");
        assert_eq!(v["inserted"], expected["inserted"], "{name}");
        assert_eq!(v["origin"], json!(c.corrected.origin), "{name}");
    }
}

#[test]
fn compose_then_download() {
    let Some(s) = shared() else { return };
    let addr = s.server.addr;
    let mut body = example("straight-walk.json");
    body["options"] = json!({"cleanup": true, "strict": false});
    let a = post(addr, "/api/compose", &body);
    assert_eq!(a.status, 200, "{}", common::text(&a.body));
    let v = a.json();
    let frames = v["report"]["frames"].as_u64().unwrap() as usize;
    let m = &v["motion"];
    let joints = m["joints"].as_array().unwrap().len();
    assert_eq!(m["frames"], frames);
    assert_eq!(m["parents"].as_array().unwrap().len(), joints);
    assert_eq!(
        m["positions"].as_array().unwrap().len(),
        frames * joints * 3
    );
    assert!(m["frame_time"].as_f64().unwrap() > 0.0);
    let id = v["id"].as_u64().unwrap();

    let bvh = request(addr, "GET", &format!("/api/result/{id}.bvh"), b"");
    assert_eq!(bvh.status, 200);
    assert!(bvh.header("content-disposition").unwrap().contains(".bvh"));
    let clip = mocap_io::bvh::read_bytes(&bvh.body).unwrap().clip;
    assert_eq!(clip.frame_count(), frames);
    let gltf = request(addr, "GET", &format!("/api/result/{id}.gltf"), b"");
    assert_eq!(gltf.status, 200);
    let g = gltf.json();
    assert_eq!(g["asset"]["version"], "2.0");
    assert_eq!(g["animations"].as_array().unwrap().len(), 1);

    for bad in [
        "/api/result/999999.bvh",
        "/api/result/1.fbx",
        "/api/result/x.bvh",
        "/api/result/..%2F..%2Fetc%2Fpasswd",
    ] {
        assert_error(&request(addr, "GET", bad, b""), 404, None, bad);
    }
}

/// A footprint its foot cannot be put on comes back as a report note (the
/// page lists the notes under the composition), or in strict mode as a
/// 422 naming it.
#[test]
fn a_footprint_the_foot_cannot_reach_is_a_note_or_a_strict_error() {
    let Some(s) = shared() else { return };
    let addr = s.server.addr;
    let mut body: Value = serde_json::from_str(common::UNPLACED).unwrap();
    let a = post(addr, "/api/compose", &body);
    assert_eq!(a.status, 200, "{}", common::text(&a.body));
    let report: Report = serde_json::from_value(a.json()["report"].clone()).unwrap();
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.starts_with("footprint 0 (left foot) cannot be reached")),
        "{:?}",
        report.notes
    );
    body["options"] = json!({"strict": true});
    assert_error(
        &post(addr, "/api/compose", &body),
        422,
        Some(0),
        "strict, unreached",
    );
}

#[test]
fn bad_bodies_are_refused_with_json_errors() {
    let Some(s) = shared() else { return };
    let addr = s.server.addr;
    let walk = example("straight-walk.json");
    for path in ["/api/classify", "/api/compose"] {
        let raw = |b: &[u8]| request(addr, "POST", path, b);
        assert_error(&raw(b"{\"footprints\": ["), 400, None, "malformed");
        assert_error(&raw(b""), 400, None, "empty");
        assert_error(&raw(b"[1, 2]"), 400, None, "not an object");
        assert_error(&raw(b"{\"footprints\": [{\"foot\": \"left\", \"position\": [NaN, 0, 0], \"heading_deg\": 0}]}"), 400, None, "NaN");
        assert_error(&raw(b"{\"footprints\": [{\"foot\": \"left\", \"position\": [1e400, 0, 0], \"heading_deg\": 0}]}"), 400, None, "1e400");
        let big = vec![b' '; MAX_BODY_BYTES + 10];
        assert_error(&raw(&big), 413, None, "too large");

        let mut unknown_top = walk.clone();
        unknown_top["extra"] = json!(1);
        assert_error(
            &post(addr, path, &unknown_top),
            400,
            None,
            "unknown top field",
        );
        let mut unknown_option = walk.clone();
        unknown_option["options"] = json!({"fast": true});
        assert_error(
            &post(addr, path, &unknown_option),
            400,
            None,
            "unknown option",
        );
        let mut unknown = walk.clone();
        unknown["footprints"][2]["colour"] = json!("red");
        assert_error(
            &post(addr, path, &unknown),
            400,
            Some(2),
            "unknown footprint field",
        );
        let mut wrong_type = walk.clone();
        wrong_type["footprints"][1]["foot"] = json!("middle");
        assert_error(&post(addr, path, &wrong_type), 400, Some(1), "bad foot");
        let mut far = walk.clone();
        far["footprints"][3]["position"][0] = json!(1.0e9);
        assert_error(&post(addr, path, &far), 422, Some(3), "absurd coordinate");
        let mut turned = walk.clone();
        turned["footprints"][4]["heading_deg"] = json!(1.0e300);
        assert_error(&post(addr, path, &turned), 422, Some(4), "absurd heading");
        let mut timed = walk.clone();
        timed["footprints"][0]["time"] = json!(-1.0);
        assert_error(&post(addr, path, &timed), 422, Some(0), "negative time");
        let one = json!({"footprints": [walk["footprints"][0]]});
        assert_error(&post(addr, path, &one), 422, None, "too few");
        assert_error(
            &post(addr, path, &json!({"footprints": []})),
            422,
            None,
            "none",
        );
        let mut same = walk.clone();
        same["footprints"][3]["position"] = same["footprints"][2]["position"].clone();
        same["footprints"][3]["position"][0] =
            json!(same["footprints"][2]["position"][0].as_f64().unwrap() + 0.001);
        assert_error(&post(addr, path, &same), 422, Some(3), "same place");
        let mut leap = walk.clone();
        leap["footprints"][5]["position"][2] =
            json!(walk["footprints"][5]["position"][2].as_f64().unwrap() + 6.0);
        leap["options"] = json!({"strict": true});
        let a = post(addr, path, &leap);
        assert_eq!(a.status, 422, "strict: {}", common::text(&a.body));
        assert!(a.json()["footprint"].is_u64(), "strict: {}", a.json());
    }
    // The server is still there.
    assert_eq!(request(addr, "GET", "/api/summary", b"").status, 200);
}

#[test]
fn sixteen_concurrent_compositions_are_not_mixed_up() {
    let Some(s) = shared() else { return };
    let addr = s.server.addr;
    // Every example, then some of them moved and turned: 16 distinct lists.
    let mut lists: Vec<(String, Value)> = Vec::new();
    let files = example_files();
    assert!(files.len() >= 8, "{files:?}");
    for k in 0..16 {
        let path = &files[k % files.len()];
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let shift = (k / files.len()) as f64 * 3.5;
        for f in v["footprints"].as_array_mut().unwrap() {
            let x = f["position"][0].as_f64().unwrap();
            f["position"][0] = json!(x + shift);
        }
        let name = format!("{}+{shift}", path.file_name().unwrap().to_string_lossy());
        lists.push((name, v));
    }
    let t = Instant::now();
    let answers: Vec<(String, Value, Answer)> = std::thread::scope(|scope| {
        let handles: Vec<_> = lists
            .iter()
            .map(|(name, v)| {
                scope.spawn(move || (name.clone(), v.clone(), post(addr, "/api/compose", v)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    eprintln!(
        "16 concurrent compositions answered in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let mut ids = Vec::new();
    for (name, body, a) in &answers {
        let file: FootprintFile = serde_json::from_value(body.clone()).unwrap();
        let direct = ComposeJob::new(&file.footprints, &s.composer).run();
        let v = a.json();
        match direct {
            Err(e) => {
                assert_eq!(a.status, 422, "{name}: the library failed ({e}) but: {v}");
                assert_eq!(v["error"], e.to_string(), "{name}");
            }
            Ok(c) => {
                assert_eq!(a.status, 200, "{name}: {v}");
                // The answer's report is the composer's typed report, read
                // back without loss.
                let r: Report = serde_json::from_value(v["report"].clone()).unwrap();
                assert_eq!(serde_json::to_value(&r).unwrap(), v["report"], "{name}");
                assert_eq!(r.frames, c.report.frames, "{name}");
                assert_eq!(v["motion"]["frames"], c.clip.frame_count(), "{name}");
                assert_eq!(r.footprints.len(), c.report.footprints.len(), "{name}");
                for (got, want) in r.footprints.iter().zip(&c.report.footprints) {
                    for (g, w) in got.position.iter().zip(want.position) {
                        assert!(
                            (g - w).abs() < 1e-9,
                            "{name}: {:?} vs {:?}",
                            got.position,
                            want.position
                        );
                    }
                    assert_eq!(got.behaviour, want.behaviour, "{name}");
                }
                ids.push(v["id"].as_u64().unwrap());
            }
        }
    }
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(
        ids.len(),
        answers.iter().filter(|(_, _, a)| a.status == 200).count(),
        "ids reused"
    );
}

/// `node` with a WebSocket (`--experimental-websocket` before node 22), or
/// `None` after a notice; under CI (`CI` set) a missing node or Chromium is
/// a failure (`.ci/run` installs both).
fn node_with_websocket() -> Option<Vec<String>> {
    for flags in [vec![], vec!["--experimental-websocket".to_owned()]] {
        let ok = std::process::Command::new("node")
            .args(&flags)
            .args([
                "-e",
                "process.exit(typeof WebSocket === 'function' ? 0 : 1)",
            ])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(flags);
        }
    }
    let msg = "node (with WebSocket) cannot be run: the browser check of the editor needs it";
    assert!(!common::in_ci(), "CI is set: {msg}");
    eprintln!("skipped: {msg}");
    None
}

fn chromium_runs() -> bool {
    let browser = std::env::var("STEPWISE_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let ok = std::process::Command::new(&browser)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        let msg = format!("`{browser} --version` fails: install chromium (as .ci/run does)");
        assert!(!common::in_ci(), "CI is set: {msg}");
        eprintln!("skipped: {msg}");
    }
    ok
}

/// The page in headless Chromium (scripts/serve-browser/check.mjs over the
/// DevTools protocol): ten footprints placed by clicking, one turned with
/// the wheel, classified, composed, played; no script or console error; a
/// screenshot in the target's temporary folder.
#[test]
fn the_page_places_footprints_composes_and_plays_in_chromium() {
    let Some(s) = shared() else { return };
    let Some(flags) = node_with_websocket() else {
        return;
    };
    if !chromium_runs() {
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("serve-artefacts");
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("editor.png");
    let script = common::workspace_root().join("scripts/serve-browser/check.mjs");
    let mut cmd = std::process::Command::new("node");
    cmd.args(&flags).arg(&script).arg(s.server.url()).arg(&shot);
    if let Ok(b) = std::env::var("STEPWISE_CHROMIUM") {
        cmd.env("CHROMIUM", b);
    }
    let t = Instant::now();
    let out = cmd.output().unwrap();
    let stdout = common::text(&out.stdout);
    assert!(
        out.status.success(),
        "the browser check failed ({}):\n{stdout}\n{}",
        out.status,
        common::text(&out.stderr)
    );
    let v: Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["placed"], 10, "{v}");
    assert!(v["played"].as_u64().unwrap() > 0, "{v}");
    assert!(shot.metadata().unwrap().len() > 1000);
    eprintln!(
        "browser check in {:.2} s; screenshot {}",
        t.elapsed().as_secs_f64(),
        shot.display()
    );
}

/// The program: `stepwise serve --db DB --port 0` prints the URL of a
/// server on 127.0.0.1 that answers; a bad `--host` is refused.
#[test]
fn the_program_prints_its_url_and_serves() {
    let Some(s) = shared() else { return };
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("db.stepdb");
    s.composer.database().save(&db).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(["serve", "--port", "0", "--db"])
        .arg(&db)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut url = None;
    for line in std::io::BufReader::new(stdout).lines() {
        let line = line.unwrap();
        if let Some(rest) = line.strip_prefix("http://") {
            url = Some(rest.trim_end_matches('/').to_owned());
            break;
        }
    }
    let url = url.expect("no URL printed");
    assert!(url.starts_with("127.0.0.1:"), "{url}");
    let addr: SocketAddr = url.parse().unwrap();
    let a = request(addr, "GET", "/api/summary", b"");
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(a.status, 200);
    assert_eq!(a.json()["set"], "cmu-deepmimic");

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(["serve", "--port", "0", "--host", "not-an-address", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    assert!(!out.status.success());
}

/// A server given a character (`ServeOptions::characters`, `stepwise serve
/// --character`) lists it in the summary, composes onto it when a request
/// names it (the motion has its joints, every footprint stood on), and a
/// request naming another is a 422 saying which characters there are.
#[test]
fn a_composition_onto_one_of_the_servers_characters() {
    let Some(s) = shared() else { return };
    let Some([path]) = common::shared::shared_clips(["cmu-hahne/01_01.bvh"]) else {
        return;
    };
    let mut character = composer::character::Character::from_file(&path, None).unwrap();
    character.name = "cmu".into();
    let server = serving(s, character);
    let addr = server.addr;
    let summary = request(addr, "GET", "/api/summary", b"").json();
    assert_eq!(summary["characters"], json!(["cmu"]));
    let mut body = example("straight-walk.json");
    body["options"] = json!({"character": "cmu"});
    let a = post(addr, "/api/compose", &body);
    assert_eq!(a.status, 200, "{}", common::text(&a.body));
    let v = a.json();
    assert_eq!(v["motion"]["joints"].as_array().unwrap().len(), 31);
    for fp in v["report"]["footprints"].as_array().unwrap() {
        assert!(
            fp["max_placement_error_m"].as_f64().unwrap() <= 1e-3,
            "{fp}"
        );
    }
    body["options"] = json!({"character": "mixamo"});
    let e = post(addr, "/api/compose", &body);
    assert_error(&e, 422, None, "an unknown character");
    assert!(e.json()["error"].as_str().unwrap().contains("`cmu`"));
}

/// Classifying for a character (`options.character`) classifies at its
/// proportions, as composing onto it does: a walk, run and walk scaled by
/// 0.8 is the same walk, run and walk for a character 0.8 times the
/// database's (all walking for the database's own), and the answer's
/// positions are the character's.
#[test]
fn classifying_for_a_character_scales_by_its_legs() {
    let Some(s) = shared() else { return };
    let rig = &s.composer.candidates().rig().skeleton;
    let legs = retarget::bones::leg_length(rig, &retarget::Roles::guess(rig).unwrap());
    let mut small = composer::character::Character::scaled(rig, 0.8 * legs).unwrap();
    small.name = "small".into();
    let server = serving(s, small);
    let labels = common::behaviours;
    let body = example("walk-run-walk.json");
    let full = post(server.addr, "/api/classify", &body).json();
    let mut scaled = body.clone();
    common::scale_positions(&mut scaled, 0.8);
    let database = post(server.addr, "/api/classify", &scaled).json();
    scaled["options"] = json!({"character": "small"});
    let a = post(server.addr, "/api/classify", &scaled);
    assert_eq!(a.status, 200, "{}", common::text(&a.body));
    let for_small = a.json();
    assert_eq!(labels(&for_small), labels(&full));
    assert_ne!(
        labels(&database),
        labels(&full),
        "0.8× footprints on the database's legs"
    );
    // Nothing was corrected: every position is the input's (JSON's decimal
    // numbers may be parsed a bit off), none marked as corrected.
    for (row, input) in for_small["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .zip(scaled["footprints"].as_array().unwrap())
    {
        for k in 0..3 {
            let (a, b) = (row["position"][k].as_f64(), input["position"][k].as_f64());
            assert!((a.unwrap() - b.unwrap()).abs() < 1e-12, "{row} vs {input}");
        }
        assert!(row["corrected_from"].is_null(), "{row}");
    }
}

/// A server of the shared database with `character` to compose onto.
fn serving(s: &Shared, character: composer::character::Character) -> Server {
    let options = ServeOptions {
        characters: vec![character],
        ..ServeOptions::default()
    };
    let db = s.composer.database().clone();
    start(
        Composer::new(db).unwrap(),
        "127.0.0.1:0".parse().unwrap(),
        &options,
    )
    .unwrap()
}
