//! Building a database from a capture folder: the one function behind
//! `stepwise build-db` and `cargo xtask build-db`.
//!
//! For every clip of the set (every BVH in `<root>/<set>/` of each capture
//! folder, labelled by the manifest's entries): read it, scale it to metres
//! (unit detected from the leg, or given), resample it to the set's frame
//! rate when it has another ([`BuildOptions::fps`]), find the feet, detect
//! contacts, cut steps, and store each step's record and motion; then do the
//! same for the mirrored clip (same contacts, left and right exchanged), so
//! every step has a twin. A clip that cannot be used (or that the manifest
//! leaves out) is skipped with the reason; a clip that cannot be resampled,
//! or a relative path under two folders, is an error naming it. Output is
//! deterministic: clips are taken in path order and nothing depends on time
//! or hash-map order. Why: docs/decisions/step-db-mixed-frame-rates.md.

use crate::contact::{
    ContactDetector, DetectorSettings, FootContacts, SoleTracks, VelocityHeightDetector,
};
use crate::db::{BuildInfo, FORMAT_VERSION, SkippedClip, SourceFile, StepDatabase};
use crate::manifest::{DataManifest, ManifestClip};
use crate::mirror::MirrorMap;
use crate::steps::{self, ClipKinematics, SegmentSettings, StepLabel, StepRecord, StepSpan};
use mocap_io::data::MocapRoots;
use mocap_io::{Clip, FootJoints, LengthUnit, Skeleton};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// What to build.
#[derive(Debug, Clone)]
pub struct BuildOptions {
    /// The capture folders (e.g. `../shared/mocap` and `../shared/mocap-extra`).
    pub mocap: MocapRoots,
    /// The skeleton set: a subfolder of each capture folder.
    pub set: String,
    /// The frame rate of the database's motions; `None`: the rate of most
    /// clips (ties: the lowest). Clips at another rate are resampled.
    pub fps: Option<f64>,
    /// Labels; `DataManifest::shared()` for the shared data.
    pub manifest: DataManifest,
    /// The contact detector's settings.
    pub detector: DetectorSettings,
    /// The segmentation and labelling settings.
    pub segmentation: SegmentSettings,
    /// The length unit, when it should not be detected.
    pub unit: Option<LengthUnit>,
    /// Show a progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
}

impl BuildOptions {
    /// Defaults for a set of the shared data.
    pub fn new(
        mocap: impl Into<MocapRoots>,
        set: impl Into<String>,
    ) -> Result<BuildOptions, BuildError> {
        Ok(BuildOptions {
            mocap: mocap.into(),
            set: set.into(),
            fps: None,
            manifest: DataManifest::shared().map_err(|e| BuildError::Manifest(e.to_string()))?,
            detector: DetectorSettings::default(),
            segmentation: SegmentSettings::default(),
            unit: None,
            progress: false,
        })
    }
}

/// Why nothing could be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The shared manifest could not be read (the message says why).
    #[error("{0}")]
    Manifest(String),
    /// The set's folders could not be listed, or two hold the same clip
    /// (the message names it).
    #[error("{0}")]
    Folders(String),
    /// A clip could not be resampled to the set's frame rate.
    #[error("{path}: cannot resample from {from} fps to the set's {to} fps: {reason}")]
    Resample {
        /// The clip, relative to its capture folder.
        path: String,
        /// Its frame rate.
        from: f64,
        /// The set's.
        to: f64,
        /// Why.
        reason: String,
    },
    /// The frame rate asked for is not a positive number.
    #[error("bad frame rate {0} for the database (frames per second, > 0)")]
    BadFps(f64),
    /// The set has no manifest entries and its folder no BVH files.
    #[error(
        "set `{set}` has no clips: no .bvh files in a folder `{set}` under {dir} (sets in the manifest: {known})"
    )]
    NoClips {
        /// The set.
        set: String,
        /// The capture folders searched, `:`-separated.
        dir: String,
        /// The manifest's sets, comma-separated.
        known: String,
    },
    /// Every clip of the set was skipped, or its skeleton cannot be used.
    #[error("no clip of set `{set}` could be used: {reasons}")]
    NothingUsable {
        /// The set.
        set: String,
        /// Why, in words.
        reasons: String,
    },
}

/// One manifest/data disagreement.
#[derive(Debug, Clone, PartialEq)]
pub struct Disagreement {
    /// Source clip, relative to the capture folder.
    pub clip: String,
    /// The step's frames of the source clip (inclusive).
    pub frames: crate::contact::Interval,
    /// The label derived from the data.
    pub data: StepLabel,
    /// The manifest's segment label.
    pub manifest: String,
}

/// What the build did, beyond the database itself.
#[derive(Debug, Clone, Default)]
pub struct BuildReport {
    /// Steps per data label: (originals, mirrored).
    pub per_label: BTreeMap<StepLabel, (usize, usize)>,
    /// Original steps per manifest segment label.
    pub per_manifest_label: BTreeMap<String, usize>,
    /// Original steps whose data label the manifest label does not agree with.
    pub disagreements: Vec<Disagreement>,
    /// Touch-downs that could not become a step (no support plant: e.g. a
    /// hop whose take-off is before the clip's first frame).
    pub partial_steps: usize,
    /// Original steps whose action foot was in the air at the clip's first
    /// frame (`p_start: None`).
    pub open_steps: usize,
    /// Reader warnings, as "file: message".
    pub warnings: Vec<String>,
    /// Manifest entries of the set that no capture folder holds.
    pub absent: Vec<String>,
    /// Largest bone-length difference between mirrored partners, metres.
    pub mirror_asymmetry_m: f64,
}

impl BuildReport {
    /// The summary table printed after a build.
    pub fn table(&self, db: &StepDatabase) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{:<20} {:>9} {:>9} {:>7}",
            "label (from data)", "original", "mirrored", "total"
        );
        let (mut a, mut b) = (0, 0);
        for (label, (x, y)) in &self.per_label {
            let _ = writeln!(o, "{:<20} {:>9} {:>9} {:>7}", label.name(), x, y, x + y);
            a += x;
            b += y;
        }
        let _ = writeln!(o, "{:<20} {:>9} {:>9} {:>7}", "all", a, b, a + b);
        if !self.per_manifest_label.is_empty() {
            let _ = writeln!(o, "\n{:<20} {:>9}", "manifest label", "steps");
            for (label, n) in &self.per_manifest_label {
                let _ = writeln!(o, "{label:<20} {n:>9}");
            }
        }
        let _ = writeln!(
            o,
            "\nclips used: {}, left out: {}; open steps (action foot airborne at the clip's start, no p_start): {}; touch-downs that are no step (no support plant): {}",
            db.build.sources.len(),
            db.build.skipped.len(),
            self.open_steps,
            self.partial_steps
        );
        let _ = writeln!(
            o,
            "frame rate: {} fps ({})",
            db.build.fps, db.build.fps_rule
        );
        for root in &db.build.roots {
            let used: Vec<_> = db
                .build
                .sources
                .iter()
                .filter(|s| &s.root == root)
                .collect();
            let resampled = used.iter().filter(|s| s.fps != db.build.fps).count();
            let _ = writeln!(
                o,
                "  {root}: {} clips used ({resampled} resampled), {} steps",
                used.len(),
                used.iter().map(|s| s.steps).sum::<usize>()
            );
        }
        for s in &db.build.skipped {
            let _ = writeln!(o, "  left out {}: {}", s.path, s.reason);
        }
        if !self.absent.is_empty() {
            let _ = writeln!(
                o,
                "  in the manifest but in no capture folder: {}",
                self.absent.join(", ")
            );
        }
        if !self.disagreements.is_empty() {
            let _ = writeln!(
                o,
                "manifest and data disagree on {} steps:",
                self.disagreements.len()
            );
            let mut pairs: BTreeMap<(String, StepLabel), usize> = BTreeMap::new();
            for d in &self.disagreements {
                *pairs.entry((d.manifest.clone(), d.data)).or_default() += 1;
            }
            for ((m, d), n) in pairs {
                let _ = writeln!(o, "  manifest {m} → data {} : {n}", d.name());
            }
        }
        let _ = writeln!(
            o,
            "mirror: largest bone-length difference between partners {:.4} m",
            self.mirror_asymmetry_m
        );
        o
    }
}

/// A clip of the set: its root, relative path and manifest entry.
struct SetEntry {
    root: usize,
    rel: String,
    entry: Option<ManifestClip>,
}

/// The clips of a set under every root, in relative-path order, with their
/// manifest entries; also the manifest entries no root holds.
fn clips_of_set(opts: &BuildOptions) -> Result<(Vec<SetEntry>, Vec<String>), BuildError> {
    let files = opts
        .mocap
        .set_clips(&opts.set)
        .map_err(BuildError::Folders)?;
    if files.is_empty() {
        return Err(BuildError::NoClips {
            set: opts.set.clone(),
            dir: opts.mocap.describe(),
            known: opts.manifest.sets().join(", "),
        });
    }
    let entries: Vec<SetEntry> = files
        .into_iter()
        .map(|c| SetEntry {
            entry: opts.manifest.clip(&c.rel).cloned(),
            root: c.root,
            rel: c.rel,
        })
        .collect();
    let absent = opts
        .manifest
        .clips
        .iter()
        .filter(|c| c.set == opts.set && !entries.iter().any(|e| e.rel == c.file))
        .map(|c| c.file.clone())
        .collect();
    Ok((entries, absent))
}

/// The set's frame rate: `fps` when given, else the nominal rate of most
/// clips (ties: the lowest), with the rule in words.
fn set_fps(fps: Option<f64>, rates: &[f64]) -> Result<(f64, String), BuildError> {
    if let Some(f) = fps {
        if !(f.is_finite() && f > 0.0) {
            return Err(BuildError::BadFps(f));
        }
        return Ok((f, "given".to_owned()));
    }
    let mut counts: Vec<(f64, usize)> = Vec::new();
    for &r in rates {
        match counts.iter_mut().find(|(x, _)| *x == r) {
            Some(c) => c.1 += 1,
            None => counts.push((r, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.total_cmp(&b.0)));
    let (rate, n) = counts.first().copied().unwrap_or((30.0, 0));
    let others: Vec<String> = counts
        .iter()
        .skip(1)
        .map(|(r, k)| format!("{k} at {r} fps"))
        .collect();
    let rule = if others.is_empty() {
        format!("the rate of all {n} clips")
    } else {
        format!(
            "the rate of most clips: {n} at {rate} fps, {}; the others resampled",
            others.join(", ")
        )
    };
    Ok((rate, rule))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Same joints, parents and channel layouts (offsets may differ).
fn same_structure(a: &Skeleton, b: &Skeleton) -> bool {
    a.joint_count() == b.joint_count()
        && a.joints()
            .iter()
            .zip(b.joints())
            .all(|(x, y)| x.name == y.name && x.parent == y.parent && x.channels == y.channels)
        && a.end_sites().len() == b.end_sites().len()
}

/// A clip read, in metres, with everything segmentation needs.
struct Prepared {
    path: String,
    clip: Clip,
    source: SourceFile,
}

fn prepare(
    opts: &BuildOptions,
    root: usize,
    rel: &str,
    report: &mut BuildReport,
) -> Result<Prepared, String> {
    let root = &opts.mocap.roots()[root];
    let path = root.join(rel);
    let bytes = std::fs::read(&path).map_err(|e| format!("cannot read: {e}"))?;
    let loaded = mocap_io::bvh::read_bytes(&bytes).map_err(|e| e.to_string())?;
    for w in &loaded.warnings {
        report.warnings.push(format!("{rel}: {w}"));
    }
    let mut clip = loaded.clip;
    // Only what the build needs of `mocap_io::summary` (which also computes
    // speeds and percentiles for `stepwise inspect`).
    let feet = FootJoints::detect(clip.skeleton()).map_err(|e| format!("feet not found: {e}"))?;
    let unit = match opts.unit {
        Some(u) => u,
        None => mocap_io::units::leg_length(clip.skeleton(), &feet)
            .and_then(LengthUnit::from_leg_length)
            .ok_or("cannot tell the length unit from the leg; pass one explicitly")?,
    };
    match mocap_io::units::detect_up_axis(&clip, &feet) {
        Some(up) if up.axis == mocap_io::Axis::Y && up.positive => {}
        other => {
            return Err(format!(
                "up axis is {}, the database needs +Y (convert the clip first)",
                other.map_or("unknown".to_owned(), |u| u.to_string())
            ));
        }
    }
    clip.scale_lengths(unit.metres_per_unit())
        .map_err(|e| e.to_string())?;
    if clip.frame_count() < 3 {
        return Err(format!("only {} frames", clip.frame_count()));
    }
    Ok(Prepared {
        path: rel.to_owned(),
        source: SourceFile {
            path: rel.to_owned(),
            root: root.display().to_string(),
            sha256: hex(&Sha256::digest(&bytes)),
            frames: clip.frame_count(),
            fps: clip.nominal_fps(),
            unit,
            steps: 0,
        },
        clip,
    })
}

/// The manifest label of a step: a jump segment it contains, else the
/// segment at the action foot's touch-down.
/// `source_per_frame`: the clip's source frames per database frame (4 for a
/// 120 fps clip in a 30 fps set): the manifest's segments are in source frames.
fn manifest_label(
    entry: Option<&ManifestClip>,
    span: &StepSpan,
    source_per_frame: f64,
) -> Option<String> {
    let entry = entry?;
    let src = |f: usize| (f as f64 * source_per_frame).round() as usize;
    if entry.segments.is_empty() {
        return None;
    }
    // The last jump segment inside the step: the airborne phase that ends
    // at its touch-down (earlier ones belong to earlier steps' preroll).
    let jumps = ["jump-two-feet", "jump-one-foot", "hop-one-foot", "leap"];
    if let Some(seg) = entry
        .segments
        .iter()
        .filter(|seg| {
            jumps.contains(&seg.label.as_str())
                && seg.start > src(span.frames.start)
                && seg.end < src(span.frames.end)
        })
        .max_by_key(|seg| seg.end)
    {
        return Some(seg.label.clone());
    }
    entry
        .label_at(src(span.p_end.frames.start))
        .map(str::to_owned)
}

/// `clip` at `fps` frames per second: itself when its nominal rate is
/// `fps`, else resampled (translations linear, rotations slerp, at the
/// target times: for an integer ratio such as 120 → 30 fps, every fourth
/// frame as captured) with frame time `frame_time` when given (the set's
/// other clips', within 1e-6 s of 1/fps). Why:
/// docs/decisions/step-db-mixed-frame-rates.md.
pub fn at_rate(clip: &Clip, fps: f64, frame_time: Option<f64>) -> Result<Clip, String> {
    if clip.nominal_fps() == fps {
        return Ok(clip.clone());
    }
    let resampled = clip.resample(fps).map_err(|e| e.to_string())?;
    if resampled.frame_count() < 3 {
        return Err(format!(
            "only {} frames would be left",
            resampled.frame_count()
        ));
    }
    match frame_time {
        Some(ft) => with_frame_time(&resampled, ft),
        None => Ok(resampled),
    }
}

/// The same poses with another frame time (within 1e-6 s of its own).
fn with_frame_time(clip: &Clip, frame_time: f64) -> Result<Clip, String> {
    if (clip.frame_time() - frame_time).abs() > 1e-6 {
        return Err(format!(
            "frame time {} s is not {frame_time} s",
            clip.frame_time()
        ));
    }
    let n = clip.frame_count();
    let mut translations = Vec::with_capacity(n * clip.skeleton().joint_count());
    let mut rotations = Vec::with_capacity(translations.capacity());
    for f in 0..n {
        translations.extend_from_slice(clip.frame_translations(f));
        rotations.extend_from_slice(clip.frame_rotations(f));
    }
    Clip::from_poses(
        clip.skeleton().clone(),
        frame_time,
        n,
        translations,
        rotations,
    )
    .map_err(|e| e.to_string())
}

fn nothing_usable(set: &str, skipped: &[SkippedClip]) -> BuildError {
    BuildError::NothingUsable {
        set: set.to_owned(),
        reasons: skipped
            .iter()
            .map(|s| format!("{}: {}", s.path, s.reason))
            .collect::<Vec<_>>()
            .join("; "),
    }
}

/// Builds the database of one set.
pub fn build_database(opts: &BuildOptions) -> Result<(StepDatabase, BuildReport), BuildError> {
    build_database_with(
        opts,
        &VelocityHeightDetector {
            settings: opts.detector,
        },
    )
}

/// Builds the database with another contact detector.
pub fn build_database_with(
    opts: &BuildOptions,
    detector: &dyn ContactDetector,
) -> Result<(StepDatabase, BuildReport), BuildError> {
    let (clips, absent) = clips_of_set(opts)?;
    let progress = if opts.progress {
        indicatif::ProgressBar::new(clips.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    progress.set_prefix(format!("building {}", opts.set));
    let mut report = BuildReport {
        absent,
        ..BuildReport::default()
    };
    let mut skipped = Vec::new();
    let mut sources = Vec::new();
    let mut prepared: Vec<(Prepared, Option<ManifestClip>)> = Vec::new();
    let mut reference: Option<Skeleton> = None;
    for SetEntry { root, rel, entry } in &clips {
        progress.set_message(rel.clone());
        if let Some(why) = entry.as_ref().and_then(|e| e.left_out.as_ref()) {
            skipped.push(SkippedClip {
                path: rel.clone(),
                reason: format!("left out by the manifest: {why}"),
            });
            progress.inc(1);
            continue;
        }
        match prepare(opts, *root, rel, &mut report) {
            Ok(p) => match &reference {
                Some(r) if !same_structure(r, p.clip.skeleton()) => skipped.push(SkippedClip {
                    path: rel.clone(),
                    reason: format!(
                        "its skeleton differs from the set's first clip {}",
                        prepared.first().map_or("", |(f, _)| f.path.as_str())
                    ),
                }),
                _ => {
                    if reference.is_none() {
                        reference = Some(p.clip.skeleton().clone());
                    }
                    prepared.push((p, entry.clone()));
                }
            },
            Err(reason) => skipped.push(SkippedClip {
                path: rel.clone(),
                reason,
            }),
        }
        progress.inc(1);
    }
    let Some(skeleton) = reference else {
        return Err(nothing_usable(&opts.set, &skipped));
    };
    // One frame rate for every motion: resample the clips at another.
    let rates: Vec<f64> = prepared.iter().map(|(p, _)| p.source.fps).collect();
    let (fps, fps_rule) = set_fps(opts.fps, &rates)?;
    // The frame time of the clips already at that rate (as their files say
    // it: `0.0333333`), so that every motion has one frame time exactly.
    let frame_time = prepared
        .iter()
        .find(|(p, _)| p.source.fps == fps)
        .map_or(1.0 / fps, |(p, _)| p.clip.frame_time());
    for (p, _) in &mut prepared {
        if p.source.fps != fps {
            p.clip =
                at_rate(&p.clip, fps, Some(frame_time)).map_err(|reason| BuildError::Resample {
                    path: p.path.clone(),
                    from: p.source.fps,
                    to: fps,
                    reason,
                })?;
        }
    }
    let feet = FootJoints::detect(&skeleton).map_err(|e| BuildError::NothingUsable {
        set: opts.set.clone(),
        reasons: e.to_string(),
    })?;
    let mirror = MirrorMap::new(&skeleton).map_err(|e| BuildError::NothingUsable {
        set: opts.set.clone(),
        reasons: format!("cannot mirror the skeleton: {e}"),
    })?;
    report.mirror_asymmetry_m = mirror.asymmetry(&skeleton);
    // Joints (besides the root) whose translation is animated in any clip.
    let translated_joints: Vec<usize> = (1..skeleton.joint_count())
        .filter(|&j| {
            prepared.iter().any(|(p, _)| {
                let offset = p.clip.skeleton().joints()[j].offset;
                skeleton.joints()[j].has_position_channels()
                    && (0..p.clip.frame_count())
                        .any(|f| (p.clip.frame_translations(f)[j] - offset).length() > 1e-6)
            })
        })
        .collect();
    // Each frame's largest joint acceleration (m/s²) over the clips used.
    let mut frame_peaks: Vec<f64> = Vec::new();
    let mut originals: Vec<StepRecord> = Vec::new();
    let mut twins: Vec<StepRecord> = Vec::new();
    for (p, entry) in &prepared {
        let clip = &p.clip;
        let k = ClipKinematics::new(clip, feet);
        let soles = SoleTracks::from_positions(clip, &feet, &k.positions);
        let contacts = detector.detect(&soles);
        let sites = [
            steps::sole_end_sites(clip.skeleton(), feet.left.ankle),
            steps::sole_end_sites(clip.skeleton(), feet.right.ankle),
        ];
        let plants = steps::plants(&k, &contacts, [&sites[0], &sites[1]]);
        let (spans, partial) = steps::segment(&k, &contacts, &plants, &opts.segmentation);
        report.partial_steps += partial;
        // The mirrored clip, cut with the same contacts (sides exchanged).
        let mirrored = match mirror.mirror_clip(clip) {
            Ok(m) => m,
            Err(e) => {
                skipped.push(SkippedClip {
                    path: p.path.clone(),
                    reason: format!("cannot mirror: {e}"),
                });
                continue;
            }
        };
        let mk = ClipKinematics::new(&mirrored, feet);
        let mcontacts: FootContacts = contacts.swapped();
        let mplants = steps::plants(&mk, &mcontacts, [&sites[0], &sites[1]]);
        let Some(mspans) = spans
            .iter()
            .map(|s| s.mirrored(&mplants))
            .collect::<Option<Vec<StepSpan>>>()
        else {
            skipped.push(SkippedClip {
                path: p.path.clone(),
                reason: "the mirrored clip's plants do not match the original's".into(),
            });
            continue;
        };
        let mut source = p.source.clone();
        source.steps = spans.len();
        sources.push(source);
        let per_s2 = 1.0 / (k.frame_time * k.frame_time);
        frame_peaks.extend(k.positions.peak_accelerations().iter().map(|a| a * per_s2));
        report.open_steps += spans.iter().filter(|s| s.p_start.is_none()).count();
        for (span, mspan) in spans.iter().zip(&mspans) {
            let label = manifest_label(entry.as_ref(), span, p.source.fps / fps);
            if let Some(l) = &label {
                *report.per_manifest_label.entry(l.clone()).or_default() += 1;
                if !span.label.agrees_with(l) {
                    report.disagreements.push(Disagreement {
                        clip: p.path.clone(),
                        frames: span.frames,
                        data: span.label,
                        manifest: l.clone(),
                    });
                }
            }
            originals.push(steps::record(
                0,
                &p.path,
                clip,
                &k,
                &contacts,
                span,
                false,
                &translated_joints,
                label.clone(),
            ));
            twins.push(steps::record(
                0,
                &p.path,
                &mirrored,
                &mk,
                &mcontacts,
                mspan,
                true,
                &translated_joints,
                label,
            ));
        }
    }
    progress.finish_and_clear();
    if sources.is_empty() {
        return Err(nothing_usable(&opts.set, &skipped));
    }
    let n = originals.len();
    let mut all = originals;
    all.extend(twins);
    for (i, s) in all.iter_mut().enumerate() {
        s.id = i;
        s.twin = if i < n { i + n } else { i - n };
    }
    skipped.sort_by(|a, b| a.path.cmp(&b.path));
    let db = StepDatabase {
        format_version: FORMAT_VERSION,
        set: opts.set.clone(),
        skeleton,
        feet,
        mirror,
        translated_joints,
        build: BuildInfo {
            tool: format!("step-db {}", env!("CARGO_PKG_VERSION")),
            sources,
            skipped,
            roots: opts
                .mocap
                .roots()
                .iter()
                .map(|r| r.display().to_string())
                .collect(),
            fps,
            fps_rule,
            detector: opts.detector,
            segmentation: opts.segmentation,
        },
        frame_accel_p99: mocap_io::summary::percentile(&frame_peaks, 0.99),
        steps: all,
    };
    report.per_label = db.label_counts();
    Ok((db, report))
}

/// Builds and saves a database; returns it with the report.
pub fn build_and_save(
    opts: &BuildOptions,
    out: &Path,
) -> Result<(StepDatabase, BuildReport), String> {
    let (db, report) = build_database(opts).map_err(|e| e.to_string())?;
    db.save(out).map_err(|e| e.to_string())?;
    Ok((db, report))
}
