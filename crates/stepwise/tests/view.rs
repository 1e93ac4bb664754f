#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

//! `stepwise view`: the offline HTML viewer opened in headless Chromium, and
//! the plots (`--plots DIR`).
//!
//! Each page is opened from disk (`file://`) twice: `--dump-dom` after 3 s of
//! virtual time, to read the status line the page writes (`<pre
//! id="status">`: frames, current frame, frames played, script errors, the
//! share of the canvas that is not background, footprints planted now), and
//! `--screenshot`, decoded to check it is not blank. Screenshots are kept
//! under `target/tmp/view-artefacts/` (the path is printed; run with
//! `--nocapture`). Without Chromium the browser checks print a notice and
//! pass, except under CI (`CI` set), where they fail: `.ci/run` installs
//! Debian's `chromium`. Without the shared captures every test prints a
//! notice and passes.

mod common;

use common::{in_ci, text, workspace_root};
use serde_json::Value;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use stepwise::plots::composition::Plot;

/// Window size of the headless browser.
const WINDOW: (u32, u32) = (1200, 800);
/// Chromium gets this long per page before the test gives up on it.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(120);

fn stepwise<I, S>(args: I, cwd: Option<&Path>) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let mut c = Command::new(env!("CARGO_BIN_EXE_stepwise"));
    c.args(args);
    if let Some(dir) = cwd {
        c.current_dir(dir);
    }
    if let Ok(dir) = mocap_io::data::mocap_dir(None) {
        c.env(mocap_io::data::ENV_VAR, std::fs::canonicalize(dir).unwrap());
    }
    let out = c.output().expect("run stepwise");
    assert!(
        out.status.success(),
        "stepwise failed ({}):\n{}",
        out.status,
        text(&out.stderr)
    );
    out
}

fn mocap() -> Option<PathBuf> {
    match mocap_io::data::mocap_dir(None) {
        Ok(d) => Some(std::fs::canonicalize(d).unwrap()),
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

fn artefacts() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("view-artefacts");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The Chromium program (`$STEPWISE_CHROMIUM`, else `chromium`), or `None`
/// after a notice; under CI a missing browser is a failure.
fn chromium() -> Option<OsString> {
    let candidates: Vec<OsString> = match std::env::var_os("STEPWISE_CHROMIUM") {
        Some(p) => vec![p],
        None => vec!["chromium".into(), "chromium-browser".into()],
    };
    for c in &candidates {
        let ok = Command::new(c)
            .arg("--version")
            .stdin(Stdio::null())
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(c.clone());
        }
    }
    let msg = "Chromium cannot be run (`chromium --version`): install it \
               (`apt-get install -y chromium`, as .ci/run does) to open the viewer in a browser";
    assert!(!in_ci(), "CI is set: {msg}");
    eprintln!("skipped: {msg}");
    None
}

/// Runs headless Chromium on `page` (with `fragment` after `#`) with the
/// extra `args`; kills it after [`BROWSER_TIMEOUT`].
fn headless(browser: &OsStr, page: &Path, fragment: &str, args: &[OsString]) -> Output {
    let profile = tempfile::Builder::new()
        .prefix("stepwise-chromium-")
        .tempdir()
        .unwrap();
    let url = format!(
        "file://{}{}",
        std::fs::canonicalize(page).unwrap().display(),
        if fragment.is_empty() {
            String::new()
        } else {
            format!("#{fragment}")
        }
    );
    let mut profile_arg = OsString::from("--user-data-dir=");
    profile_arg.push(profile.path());
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-quic",
            "--no-first-run",
            "--hide-scrollbars",
        ])
        .arg(profile_arg)
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg("--virtual-time-budget=3000")
        .args(args)
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    // Read the pipes on threads so a large DOM cannot block the browser.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out_pipe, &mut v).ok();
        v
    });
    let err_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err_pipe, &mut v).ok();
        v
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > BROWSER_TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            panic!("chromium did not finish {url} within {BROWSER_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Output {
        status,
        stdout: out_reader.join().unwrap(),
        stderr: err_reader.join().unwrap(),
    }
}

/// The page's status line (JSON) and title from the DOM Chromium printed.
fn status(dom: &str) -> (Value, String) {
    let unescape = |s: &str| {
        s.replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&amp;", "&")
    };
    let between = |open: &str, close: &str| -> Option<String> {
        let a = dom.find(open)?;
        let start = a + dom[a..].find('>')? + 1;
        let end = start + dom[start..].find(close)?;
        Some(unescape(&dom[start..end]))
    };
    let line = between("<pre id=\"status\"", "</pre>")
        .unwrap_or_else(|| panic!("no status element in the DOM:\n{dom:.2000}"));
    let title = between("<title", "</title>").unwrap_or_default();
    let value = serde_json::from_str(&line)
        .unwrap_or_else(|e| panic!("the status is not JSON ({e}): {line}"));
    (value, title)
}

/// Opens `page` and returns its status after 3 s of (virtual) time.
fn page_status(browser: &OsStr, page: &Path, fragment: &str) -> Value {
    let out = headless(browser, page, fragment, &["--dump-dom".into()]);
    let dom = text(&out.stdout);
    assert!(
        out.status.success(),
        "chromium --dump-dom failed ({}):\n{}",
        out.status,
        text(&out.stderr)
    );
    let (s, title) = status(&dom);
    assert_eq!(s["errors"], serde_json::json!([]), "script errors: {s}");
    assert!(title.ends_with("— ok"), "title `{title}`; status {s}");
    s
}

/// Takes a screenshot of `page`, checks it is not blank, keeps it as
/// `target/tmp/view-artefacts/NAME.png` and returns that path.
fn screenshot(browser: &OsStr, page: &Path, fragment: &str, name: &str) -> PathBuf {
    let path = artefacts().join(format!("{name}.png"));
    std::fs::remove_file(&path).ok();
    let mut arg = OsString::from("--screenshot=");
    arg.push(&path);
    let out = headless(browser, page, fragment, &[arg]);
    assert!(
        out.status.success() && path.is_file(),
        "chromium --screenshot failed ({}):\n{}",
        out.status,
        text(&out.stderr)
    );
    let img = image::open(&path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), WINDOW, "screenshot size");
    // Not blank: many colours and real contrast.
    let mut colours = std::collections::HashSet::new();
    let (mut sum, mut sum2, mut n) = (0.0f64, 0.0f64, 0.0f64);
    for p in img.pixels() {
        colours.insert(p.0);
        let l = 0.299 * f64::from(p.0[0]) + 0.587 * f64::from(p.0[1]) + 0.114 * f64::from(p.0[2]);
        sum += l;
        sum2 += l * l;
        n += 1.0;
    }
    let sd = (sum2 / n - (sum / n).powi(2)).max(0.0).sqrt();
    assert!(
        colours.len() > 200 && sd > 8.0,
        "{}: looks blank ({} colours, luminance sd {sd:.1})",
        path.display(),
        colours.len()
    );
    println!(
        "screenshot: {} ({} colours, luminance sd {sd:.1})",
        path.display(),
        colours.len()
    );
    path
}

/// The motion data embedded in a page.
fn embedded(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).unwrap();
    let tag = "id=\"motion\">";
    let start = html.find(tag).unwrap() + tag.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// Every plot of `--plots DIR`: SVGs parse as XML with the picture's size,
/// PNGs decode to it.
fn check_plots(dir: &Path) {
    for plot in Plot::ALL {
        let (w, h) = plot.size();
        let svg_path = dir.join(format!("{}.svg", plot.stem()));
        let svg = std::fs::read_to_string(&svg_path)
            .unwrap_or_else(|e| panic!("{}: {e}", svg_path.display()));
        let doc = roxmltree::Document::parse(&svg)
            .unwrap_or_else(|e| panic!("{} does not parse: {e}", svg_path.display()));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg", "{}", svg_path.display());
        assert_eq!(root.attribute("width"), Some(w.to_string().as_str()));
        assert_eq!(root.attribute("height"), Some(h.to_string().as_str()));
        assert!(
            doc.descendants().filter(|n| n.is_element()).count() > 50,
            "{}: almost empty",
            svg_path.display()
        );
        let png_path = dir.join(format!("{}.png", plot.stem()));
        let img = image::open(&png_path)
            .unwrap_or_else(|e| panic!("{}: {e}", png_path.display()))
            .to_rgb8();
        assert_eq!(img.dimensions(), (w, h), "{}", png_path.display());
        let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(
            non_white > (w * h / 50) as usize,
            "{}: almost blank",
            png_path.display()
        );
    }
}

/// A frame in the middle of footprint `i`'s plant.
fn planted_frame(data: &Value, i: usize) -> Option<u64> {
    let pf = data["footprints"][i]["planted_frames"].as_array()?;
    Some((pf[0].as_u64()? + pf[1].as_u64()?) / 2)
}

#[test]
fn a_capture_with_its_footprints_plays_in_chromium() {
    let Some(mocap) = mocap() else { return };
    let t0 = Instant::now();
    let dir = tempfile::Builder::new()
        .prefix("stepwise-view-")
        .tempdir()
        .unwrap();
    let (bvh, fps, page, plots) = (
        dir.path().join("127_04.bvh"),
        dir.path().join("127_04.json"),
        dir.path().join("127_04.html"),
        dir.path().join("plots"),
    );
    let src = mocap.join("cmu-deepmimic/127_04.bvh");
    stepwise(
        [
            OsStr::new("convert"),
            src.as_os_str(),
            OsStr::new("--out"),
            bvh.as_os_str(),
            OsStr::new("--metres"),
        ],
        None,
    );
    stepwise(
        [
            OsStr::new("footprints"),
            bvh.as_os_str(),
            OsStr::new("--out"),
            fps.as_os_str(),
        ],
        None,
    );
    let out = stepwise(
        [
            OsStr::new("view"),
            bvh.as_os_str(),
            OsStr::new("--footprints"),
            fps.as_os_str(),
            OsStr::new("--out"),
            page.as_os_str(),
            OsStr::new("--plots"),
            plots.as_os_str(),
        ],
        None,
    );
    assert!(
        text(&out.stderr).contains("wrote 6 plots"),
        "{}",
        text(&out.stderr)
    );
    check_plots(&plots);
    let clip = mocap_io::bvh::read_file(&bvh).unwrap().clip;
    let data = embedded(&page);
    assert_eq!(data["frames"], clip.frame_count());
    assert_eq!(data["source"], "footprints");
    let n_fp = data["footprints"].as_array().unwrap().len();
    assert!(n_fp >= 6, "{n_fp} footprints");
    // The clip's own plants are found again for (nearly) every footprint.
    let estimated = data["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["planted_estimated"] == true)
        .count();
    assert!(
        estimated * 10 >= n_fp * 8,
        "{estimated} of {n_fp} plants estimated"
    );
    println!("127_04: page and plots in {:.2?}", t0.elapsed());

    let Some(browser) = chromium() else { return };
    let t1 = Instant::now();
    let s = page_status(&browser, &page, "");
    assert_eq!(s["frames"], clip.frame_count(), "{s}");
    assert_eq!(s["playing"], true, "{s}");
    assert!(
        s["frame"].as_u64().unwrap() > 0,
        "playback did not advance: {s}"
    );
    assert!(s["played"].as_u64().unwrap() > 0, "{s}");
    assert!(s["painted"].as_f64().unwrap() > 0.01, "canvas blank: {s}");
    let bones = clip.skeleton().joint_count() - 1 + clip.skeleton().end_sites().len();
    assert_eq!(s["bones"], bones, "not every bone is drawn: {s}");
    // Paused in the middle of a plant: that footprint is highlighted.
    let f = planted_frame(&data, 2).unwrap();
    let s = page_status(&browser, &page, &format!("frame={f}&paused"));
    assert_eq!(s["frame"], f, "{s}");
    assert_eq!(s["playing"], false, "{s}");
    assert!(s["planted"].as_u64().unwrap() >= 1, "{s}");
    screenshot(&browser, &page, "", "capture-127_04");
    println!("127_04: chromium checks in {:.2?}", t1.elapsed());
}

#[test]
fn the_demo_and_a_corrected_path_play_in_chromium_with_their_reports() {
    if mocap().is_none() {
        return;
    }
    let t0 = Instant::now();
    let cwd = tempfile::Builder::new()
        .prefix("stepwise-view-demo-")
        .tempdir()
        .unwrap();
    let out_dir = cwd.path().join("demo-out");
    stepwise(
        [
            OsStr::new("demo"),
            OsStr::new("--out-dir"),
            out_dir.as_os_str(),
        ],
        Some(cwd.path()),
    );
    let (demo_bvh, demo_report) = (out_dir.join("demo.bvh"), out_dir.join("demo.report.json"));
    let demo_page = out_dir.join("demo.html");
    let demo_plots = out_dir.join("plots");
    let mixed = workspace_root().join("examples/mixed.json");
    stepwise(
        [
            OsStr::new("view"),
            demo_bvh.as_os_str(),
            OsStr::new("--report"),
            demo_report.as_os_str(),
            OsStr::new("--footprints"),
            mixed.as_os_str(),
            OsStr::new("--out"),
            demo_page.as_os_str(),
            OsStr::new("--plots"),
            demo_plots.as_os_str(),
        ],
        None,
    );
    check_plots(&demo_plots);
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(&demo_report).unwrap()).unwrap();
    let data = embedded(&demo_page);
    assert_eq!(data["source"], "report");
    assert_eq!(data["frames"], report["frames"]);
    assert_eq!(
        data["footprints"].as_array().unwrap().len(),
        report["footprints"].as_array().unwrap().len()
    );
    for (f, r) in data["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .zip(report["footprints"].as_array().unwrap())
    {
        assert_eq!(f["behaviour"], r["behaviour"]);
        assert_eq!(f["planted_frames"], r["planted_frames"]);
        assert_eq!(f["planted_estimated"], false);
    }
    let legend: Vec<&str> = data["legend"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    for b in ["walk", "run", "stair-up"] {
        assert!(legend.contains(&b), "legend {legend:?}");
    }

    // A straight walk with a 6 m gap: correction spreads the excess over the
    // footprints before it, so the report has original positions.
    let far = cwd.path().join("far.json");
    let mut file: Value = serde_json::from_str(
        &std::fs::read_to_string(workspace_root().join("examples/straight-walk.json")).unwrap(),
    )
    .unwrap();
    for f in file["footprints"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .skip(8)
    {
        let z = f["position"][2].as_f64().unwrap();
        f["position"][2] = (z + 6.0).into();
    }
    std::fs::write(&far, file.to_string()).unwrap();
    let db = cwd.path().join("out/cache/cmu-deepmimic.stepdb");
    let (far_bvh, far_report, far_page) = (
        cwd.path().join("far.bvh"),
        cwd.path().join("far.report.json"),
        cwd.path().join("far.html"),
    );
    stepwise(
        [
            OsStr::new("compose"),
            far.as_os_str(),
            OsStr::new("--db"),
            db.as_os_str(),
            OsStr::new("--out"),
            far_bvh.as_os_str(),
            OsStr::new("--report"),
            far_report.as_os_str(),
        ],
        None,
    );
    stepwise(
        [
            OsStr::new("view"),
            far_bvh.as_os_str(),
            OsStr::new("--report"),
            far_report.as_os_str(),
            OsStr::new("--out"),
            far_page.as_os_str(),
        ],
        None,
    );
    let far_data = embedded(&far_page);
    let corrected = far_data["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["corrected_from"].is_array())
        .count();
    assert!(
        corrected > 0,
        "no corrected footprints in {}",
        far_report.display()
    );
    println!(
        "demo and corrected path: composed, pages and plots in {:.2?}",
        t0.elapsed()
    );

    let Some(browser) = chromium() else { return };
    let t1 = Instant::now();
    let s = page_status(&browser, &demo_page, "");
    assert_eq!(s["frames"], report["frames"], "{s}");
    assert!(
        s["frame"].as_u64().unwrap() > 0 && s["played"].as_u64().unwrap() > 0,
        "{s}"
    );
    assert!(s["painted"].as_f64().unwrap() > 0.01, "canvas blank: {s}");
    let f = planted_frame(&data, 10).unwrap();
    let s = page_status(&browser, &demo_page, &format!("frame={f}&paused"));
    assert_eq!(s["frame"], f, "{s}");
    assert!(s["planted"].as_u64().unwrap() >= 1, "{s}");
    screenshot(&browser, &demo_page, "", "demo");
    // The run, paused, from further away.
    let run = data["footprints"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f["behaviour"] == "run")
        .unwrap();
    let f = planted_frame(&data, run + 2).unwrap();
    screenshot(
        &browser,
        &demo_page,
        &format!("frame={f}&paused&dist=7"),
        "demo-run",
    );
    let s = page_status(&browser, &far_page, "fit");
    assert!(s["painted"].as_f64().unwrap() > 0.01, "canvas blank: {s}");
    screenshot(&browser, &far_page, "fit&frame=0&paused", "corrected-path");
    println!(
        "demo and corrected path: chromium checks in {:.2?}",
        t1.elapsed()
    );
}
