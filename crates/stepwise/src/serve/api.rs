//! Handlers of `stepwise serve` (see the module docs of [`super`]).

use super::{MAX_BODY_BYTES, MAX_FOOTPRINTS, MAX_HEADING_DEG, MAX_TIME_S, PAGE, State};
use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path, State as Shared};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use composer::character::Character;
use composer::compose::{ComposeError, ComposeJob, ComposeOptions, Composer, Report};
use mocap_io::Clip;
use mocap_io::fk::ClipPositions;
use patterns::correct::{Correction, CorrectionMode};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::sync::Arc;
use step_db::footprint::{Footprint, FootprintError, FootprintFile};

pub(super) fn router(state: Arc<State>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/api/summary", get(summary_handler))
        .route("/api/classify", post(classify_handler))
        .route("/api/compose", post(compose_handler))
        .route("/api/result/{file}", get(result_handler))
        .fallback(|| async { ApiError::new(StatusCode::NOT_FOUND, "no such page or endpoint") })
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(state)
}

/// An error answer: `{"error", "footprint"}`.
#[derive(Debug)]
pub(super) struct ApiError {
    status: StatusCode,
    message: String,
    footprint: Option<usize>,
}

impl ApiError {
    fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            message: message.into(),
            footprint: None,
        }
    }

    fn at(mut self, footprint: Option<usize>) -> ApiError {
        self.footprint = footprint;
        self
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = json!({"error": self.message, "footprint": self.footprint});
        (self.status, json_body(body.to_string())).into_response()
    }
}

fn json_body(text: String) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], text).into_response()
}

async fn page() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        PAGE,
    )
        .into_response()
}

// ---------------------------------------------------------------- summary

/// `GET /api/summary`, computed once at start.
pub(super) fn summary(composer: &Composer, characters: &[Character]) -> String {
    let db = composer.database();
    let steps = &db.steps;
    let counts: serde_json::Map<String, Value> = steps
        .label_counts()
        .into_iter()
        .map(|(l, (o, m))| (l.name().to_owned(), json!({"originals": o, "mirrored": m})))
        .collect();
    let range = |r: &Option<patterns::learn::DistanceRange>| {
        r.as_ref().map(|r| {
            json!({"count": r.count, "min": r.min, "max": r.max, "p05": r.p05,
                   "p95": r.p95, "mean": r.mean})
        })
    };
    let g = &db.patterns.global;
    let skeleton = &steps.skeleton;
    let mut names: Vec<&str> = step_db::steps::StepLabel::ALL
        .iter()
        .map(|l| l.name())
        .collect();
    names.extend(["jump", "stairs"]);
    let colours: serde_json::Map<String, Value> = names
        .into_iter()
        .map(|n| {
            let c = crate::view::hex(crate::view::behaviour_colour(Some(n)));
            (n.to_owned(), Value::String(c))
        })
        .collect();
    json!({
        "set": steps.set,
        "steps": steps.steps.len(),
        "steps_per_label": counts,
        "joints": skeleton.joints().iter().map(|j| j.name.as_str()).collect::<Vec<_>>(),
        "parents": skeleton.joints().iter().map(|j| j.parent).collect::<Vec<_>>(),
        "patterns": {
            "walk": range(&g.walk),
            "run": range(&g.run),
            "jump": range(&g.jump),
            "walk_run_overlap": g.walk_run_overlap,
            "run_jump_overlap": g.run_jump_overlap,
        },
        "colours": colours,
        "characters": characters.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
        "limits": {
            "max_body_bytes": MAX_BODY_BYTES,
            "max_footprints": MAX_FOOTPRINTS,
            "results_kept": super::RESULTS_KEPT,
        },
    })
    .to_string()
}

async fn summary_handler(Shared(state): Shared<Arc<State>>) -> Response {
    json_body(state.summary.clone())
}

// ---------------------------------------------------------------- requests

/// `options` of a request.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RequestOptions {
    #[serde(default)]
    strict: bool,
    #[serde(default = "yes")]
    cleanup: bool,
    /// The name of one of the server's characters (`summary.characters`)
    /// to compose onto; none: the database's skeleton.
    #[serde(default)]
    character: Option<String>,
}

fn yes() -> bool {
    true
}

/// A parsed, validated request: the footprints and the options.
struct Request {
    footprints: Vec<Footprint>,
    options: RequestOptions,
}

impl Request {
    fn mode(&self) -> CorrectionMode {
        if self.options.strict {
            CorrectionMode::Strict
        } else {
            CorrectionMode::Correct
        }
    }
}

fn bad(message: impl Into<String>) -> ApiError {
    ApiError::new(StatusCode::BAD_REQUEST, message)
}

fn unprocessable(message: impl Into<String>) -> ApiError {
    ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, message)
}

/// Parses a body: `{"footprints": [...], "options": {...}}`, each
/// footprint by the file format's rules (so an error names its index).
fn parse(body: Result<Bytes, BytesRejection>) -> Result<Request, ApiError> {
    let bytes = body.map_err(|e| {
        let status = e.status();
        let message = if status == StatusCode::PAYLOAD_TOO_LARGE {
            format!("the body is larger than {MAX_BODY_BYTES} bytes")
        } else {
            e.body_text()
        };
        ApiError::new(status, message)
    })?;
    let value: Value =
        serde_json::from_slice(&bytes).map_err(|e| bad(format!("malformed JSON: {e}")))?;
    let Value::Object(mut top) = value else {
        return Err(bad("the body must be an object {\"footprints\": [...]}"));
    };
    let options = match top.remove("options") {
        None | Some(Value::Null) => RequestOptions {
            strict: false,
            cleanup: true,
            character: None,
        },
        Some(v) => RequestOptions::deserialize(v).map_err(|e| bad(format!("options: {e}")))?,
    };
    let list = match top.remove("footprints") {
        Some(Value::Array(list)) => list,
        Some(_) => return Err(bad("`footprints` must be an array")),
        None => return Err(bad("missing field `footprints`")),
    };
    if let Some(k) = top.keys().next() {
        return Err(bad(format!(
            "unknown field `{k}`, expected `footprints` or `options`"
        )));
    }
    if list.len() > MAX_FOOTPRINTS {
        return Err(ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("{} footprints; at most {MAX_FOOTPRINTS}", list.len()),
        ));
    }
    let mut footprints = Vec::with_capacity(list.len());
    for (i, v) in list.into_iter().enumerate() {
        let f = Footprint::deserialize(v)
            .map_err(|e| bad(format!("footprint {i}: {e}")).at(Some(i)))?;
        if f.heading_deg.abs() > MAX_HEADING_DEG {
            return Err(unprocessable(format!(
                "footprint {i}: heading_deg = {} is outside ±{MAX_HEADING_DEG}",
                f.heading_deg
            ))
            .at(Some(i)));
        }
        if f.time.is_some_and(|t| t > MAX_TIME_S) {
            return Err(
                unprocessable(format!("footprint {i}: time is beyond {MAX_TIME_S} s")).at(Some(i)),
            );
        }
        footprints.push(f);
    }
    let file = FootprintFile { footprints };
    file.validate("request").map_err(|e| match e {
        FootprintError::Invalid { index, message, .. } => {
            unprocessable(format!("footprint {index}: {message}")).at(Some(index))
        }
        other => unprocessable(other.to_string()),
    })?;
    if file.footprints.len() < 2 {
        return Err(unprocessable(format!(
            "at least two footprints are needed, got {}",
            file.footprints.len()
        )));
    }
    Ok(Request {
        footprints: file.footprints,
        options,
    })
}

/// Runs `work` on the blocking pool; a panic becomes a 500.
async fn blocking<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(work).await.map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("the work failed: {e}"),
        )
    })?
}

// ---------------------------------------------------------------- classify

#[derive(Serialize)]
struct ClassifyAnswer {
    #[serde(flatten)]
    report: composer::classify::Report,
    /// Input index of each row (`null`: inserted).
    origin: Vec<Option<usize>>,
    corrections: Vec<Correction>,
}

async fn classify_handler(
    Shared(state): Shared<Arc<State>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let request = parse(body)?;
    blocking(move || {
        let patterns = &state.composer.database().patterns;
        let mode = request.mode();
        // For a character, at its proportions (as composing onto it does).
        let scale = match &request.options.character {
            None => 1.0,
            Some(name) => state
                .character(name)
                .ok_or_else(|| {
                    unprocessable(format!(
                        "no character `{name}`: the server has {}",
                        state.character_names()
                    ))
                })?
                .scale_for(&state.composer)
                .map_err(unprocessable)?,
        };
        let c = composer::classify::classify_scaled(
            &request.footprints,
            patterns,
            mode,
            state.composer.lookahead(),
            scale,
        )
        .map_err(|e| unprocessable(e.to_string()).at(e.footprint))?;
        let answer = ClassifyAnswer {
            report: c.report,
            origin: c.corrected.origin,
            corrections: c.corrected.corrections,
        };
        let text = serde_json::to_string(&answer)
            .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
        Ok(json_body(text))
    })
    .await
}

// ---------------------------------------------------------------- compose

/// The motion as the page plays it.
#[derive(Debug, Serialize)]
pub struct Motion {
    pub frame_time: f64,
    pub frames: usize,
    pub joints: Vec<String>,
    /// Parent of each joint (`null` for the root).
    pub parents: Vec<Option<usize>>,
    /// The joint of each End Site.
    pub end_site_parents: Vec<usize>,
    /// Per frame, per joint: x, y, z (metres, 0.1 mm).
    pub positions: Vec<f64>,
    /// Per frame, per End Site: x, y, z.
    pub end_sites: Vec<f64>,
}

fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

impl Motion {
    pub fn of(clip: &Clip) -> Motion {
        let p = ClipPositions::compute(clip);
        let s = clip.skeleton();
        let flat = |v: &[glam::DVec3]| {
            v.iter()
                .flat_map(|q| [round(q.x), round(q.y), round(q.z)])
                .collect()
        };
        Motion {
            frame_time: clip.frame_time(),
            frames: clip.frame_count(),
            joints: s.joints().iter().map(|j| j.name.clone()).collect(),
            parents: s.joints().iter().map(|j| j.parent).collect(),
            end_site_parents: s.end_sites().iter().map(|e| e.parent).collect(),
            positions: flat(&p.positions),
            end_sites: flat(&p.end_sites),
        }
    }
}

#[derive(Serialize)]
struct ComposeAnswer<'a> {
    id: u64,
    report: &'a Report,
    motion: Motion,
}

/// The input footprint a composition error is about.
fn compose_error(e: &ComposeError) -> ApiError {
    let footprint = match e {
        ComposeError::Footprints { index, .. } => *index,
        ComposeError::Correction(c) => {
            composer::classify::Error::Correction(c.clone()).footprint(None)
        }
        // Only returned in strict mode, where nothing is corrected: the
        // index is the input's.
        ComposeError::Unreached { index, .. } => Some(*index),
        // Indices of the corrected sequence: said in the message only.
        ComposeError::Blend { .. } | ComposeError::Stage { .. } => None,
    };
    unprocessable(e.to_string()).at(footprint)
}

async fn compose_handler(
    Shared(state): Shared<Arc<State>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let request = parse(body)?;
    let permit =
        state.permits.acquire().await.map_err(|_| {
            ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is stopping")
        })?;
    let shared = state.clone();
    let answer = blocking(move || {
        let state = shared;
        let mut options = ComposeOptions {
            correction: request.mode(),
            ..ComposeOptions::default()
        };
        options.cleanup.enabled = request.options.cleanup;
        let character = match &request.options.character {
            None => None,
            Some(name) => Some(state.character(name).ok_or_else(|| {
                unprocessable(format!(
                    "no character `{name}`: the server has {}",
                    state.character_names()
                ))
            })?),
        };
        let mut job = ComposeJob::new(&request.footprints, &state.composer);
        job.options = options;
        job.character = character;
        let c = job.run().map_err(|e| compose_error(&e))?;
        let motion = Motion::of(&c.clip);
        let id = state.keep(c.clip);
        let text = serde_json::to_string(&ComposeAnswer {
            id,
            report: &c.report,
            motion,
        })
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
        Ok(json_body(text))
    })
    .await;
    drop(permit);
    answer
}

// ---------------------------------------------------------------- results

async fn result_handler(
    Shared(state): Shared<Arc<State>>,
    Path(file): Path<String>,
) -> Result<Response, ApiError> {
    let not_found = || {
        ApiError::new(
            StatusCode::NOT_FOUND,
            format!(
                "no result `{file}`: expected ID.bvh or ID.gltf of one of the last {} compositions",
                super::RESULTS_KEPT
            ),
        )
    };
    let (id, ext) = file.rsplit_once('.').ok_or_else(not_found)?;
    let id: u64 = id.parse().map_err(|_| not_found())?;
    if ext != "bvh" && ext != "gltf" {
        return Err(not_found());
    }
    let clip = state.result(id).ok_or_else(not_found)?;
    let gltf = ext == "gltf";
    let bytes = blocking(move || {
        if gltf {
            let options = mocap_io::gltf::GltfOptions {
                animation_name: "stepwise".into(),
                ..Default::default()
            };
            mocap_io::gltf::to_bytes(&clip, mocap_io::gltf::Container::Gltf, &options)
                .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))
        } else {
            Ok(mocap_io::bvh::to_string(&clip).into_bytes())
        }
    })
    .await?;
    let (mime, name) = if gltf {
        ("model/gltf+json", format!("stepwise-{id}.gltf"))
    } else {
        ("text/plain; charset=utf-8", format!("stepwise-{id}.bvh"))
    };
    Ok((
        [
            (header::CONTENT_TYPE, mime.to_owned()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        Body::from(bytes),
    )
        .into_response())
}
