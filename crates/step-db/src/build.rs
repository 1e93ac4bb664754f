//! Building a database from a capture folder: the one function behind
//! `stepwise build-db` and `cargo xtask build-db`.
//!
//! For every clip of the set (the manifest's entries for it, or every BVH in
//! `<mocap>/<set>/` when the manifest has none): read it, scale it to metres
//! (unit detected from the leg, or given), find the feet, detect contacts,
//! cut steps, and store each step's record and motion; then do the same for
//! the mirrored clip (same contacts, left and right exchanged), so every step
//! has a twin. A clip that cannot be used is skipped with the reason, never
//! fatal. Output is deterministic: clips are taken in path order and nothing
//! depends on time or hash-map order.

use crate::contact::{
    ContactDetector, DetectorSettings, FootContacts, SoleTracks, VelocityHeightDetector,
};
use crate::db::{BuildInfo, FORMAT_VERSION, SkippedClip, SourceFile, StepDatabase};
use crate::manifest::{DataManifest, ManifestClip};
use crate::mirror::MirrorMap;
use crate::steps::{self, ClipKinematics, SegmentSettings, StepLabel, StepRecord, StepSpan};
use mocap_io::{Clip, FootJoints, LengthUnit, Skeleton};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What to build.
#[derive(Debug, Clone)]
pub struct BuildOptions {
    /// The capture folder (e.g. `../shared/mocap`).
    pub mocap_dir: PathBuf,
    /// The skeleton set: a subfolder of the capture folder.
    pub set: String,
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
        mocap_dir: impl Into<PathBuf>,
        set: impl Into<String>,
    ) -> Result<BuildOptions, BuildError> {
        Ok(BuildOptions {
            mocap_dir: mocap_dir.into(),
            set: set.into(),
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
    /// The set's folder could not be listed.
    #[error("{path}: {source}")]
    Io {
        /// The folder.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The set has no manifest entries and its folder no BVH files.
    #[error(
        "set `{set}` has no clips: no manifest entries and no .bvh files in {dir} (sets in the manifest: {known})"
    )]
    NoClips {
        /// The set.
        set: String,
        /// The folder that was searched.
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
            "\nclips used: {}, skipped: {}; open steps (action foot airborne at the clip's start, no p_start): {}; touch-downs that are no step (no support plant): {}",
            db.build.sources.len(),
            db.build.skipped.len(),
            self.open_steps,
            self.partial_steps
        );
        for s in &db.build.skipped {
            let _ = writeln!(o, "  skipped {}: {}", s.path, s.reason);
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

/// The clips of a set, relative paths in sorted order, with their manifest
/// entries when there are any.
fn clips_of_set(opts: &BuildOptions) -> Result<Vec<(String, Option<ManifestClip>)>, BuildError> {
    let mut entries: Vec<(String, Option<ManifestClip>)> = opts
        .manifest
        .clips
        .iter()
        .filter(|c| c.set == opts.set)
        .map(|c| (c.file.clone(), Some(c.clone())))
        .collect();
    if entries.is_empty() {
        let dir = opts.mocap_dir.join(&opts.set);
        if dir.is_dir() {
            let files = mocap_io::data::bvh_files(&dir).map_err(|source| BuildError::Io {
                path: dir.display().to_string(),
                source,
            })?;
            entries = files
                .iter()
                .filter_map(|p| p.strip_prefix(&opts.mocap_dir).ok())
                .map(|p| (p.to_string_lossy().replace('\\', "/"), None))
                .collect();
        }
    }
    if entries.is_empty() {
        return Err(BuildError::NoClips {
            set: opts.set.clone(),
            dir: opts.mocap_dir.join(&opts.set).display().to_string(),
            known: opts.manifest.sets().join(", "),
        });
    }
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(entries)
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

fn prepare(opts: &BuildOptions, rel: &str, report: &mut BuildReport) -> Result<Prepared, String> {
    let path = opts.mocap_dir.join(rel);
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
fn manifest_label(entry: Option<&ManifestClip>, span: &StepSpan) -> Option<String> {
    let entry = entry?;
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
                && seg.start > span.frames.start
                && seg.end < span.frames.end
        })
        .max_by_key(|seg| seg.end)
    {
        return Some(seg.label.clone());
    }
    entry.label_at(span.p_end.frames.start).map(str::to_owned)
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
    let clips = clips_of_set(opts)?;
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
    let mut report = BuildReport::default();
    let mut skipped = Vec::new();
    let mut sources = Vec::new();
    let mut prepared: Vec<(Prepared, Option<ManifestClip>)> = Vec::new();
    let mut reference: Option<Skeleton> = None;
    for (rel, entry) in &clips {
        progress.set_message(rel.clone());
        match prepare(opts, rel, &mut report) {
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
            let label = manifest_label(entry.as_ref(), span);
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
