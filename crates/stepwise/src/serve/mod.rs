//! `stepwise serve`: the local web editor. An HTTP/1 server (axum on a
//! tokio runtime) over one [`Composer`] loaded at start, with one page and a
//! small JSON API:
//!
//! - `GET /`: the editor page ([`PAGE`], script and style inline, no
//!   network): place, move, turn, raise and delete footprints on a ground
//!   grid, each coloured by its behaviour; compose and play the result.
//! - `GET /api/summary`: the database set, steps per label, the skeleton's
//!   joint names, the global pattern limits (walk / run / jump stride ranges)
//!   and the behaviour colours.
//! - `POST /api/classify`: a footprint file (`{"footprints": […]}`, plus
//!   optional `"options": {"strict": bool}`) → the rows of
//!   [`composer::classify::Report`], the input index of each row (`origin`)
//!   and the corrections.
//! - `POST /api/compose`: the same with `"options": {"strict", "cleanup"}`
//!   → `{"id", "report", "motion"}`: the composer's report and per frame the
//!   world position of every joint and End Site (`api::Motion`).
//! - `GET /api/result/{id}.bvh`, `.gltf`: one of the last
//!   [`RESULTS_KEPT`] compositions as a file.
//!
//! Errors are `{"error": "…", "footprint": index | null}` with a 4xx status
//! (5xx only if a composition panics, which the server survives). Bodies are
//! limited to [`MAX_BODY_BYTES`], lists to [`MAX_FOOTPRINTS`]; footprints
//! follow the file format's rules (unknown fields refused,
//! `FootprintFile::validate`) and headings and times must be sane. No
//! request names a file: the server reads nothing after start.
//!
//! Compositions and classifications run on tokio's blocking pool
//! (`spawn_blocking`), at most [`ServeOptions::max_compositions`] at once
//! (a semaphore; the others wait), so a long composition never holds up
//! another request.

mod api;

use composer::character::Character;
use composer::compose::Composer;
use mocap_io::Clip;
use std::collections::VecDeque;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use tokio::sync::Semaphore;

/// The editor page.
pub const PAGE: &str = include_str!("page.html");
/// Request bodies larger than this are refused (413).
pub const MAX_BODY_BYTES: usize = 1 << 20;
/// Footprint lists longer than this are refused.
pub const MAX_FOOTPRINTS: usize = 1000;
/// How many compositions stay downloadable.
pub const RESULTS_KEPT: usize = 16;
/// Headings beyond ± this many degrees are refused as absurd.
pub const MAX_HEADING_DEG: f64 = 36_000.0;
/// Times beyond this many seconds are refused as absurd.
pub const MAX_TIME_S: f64 = 1.0e6;

/// Server settings.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Compositions running at once (default: the number of cores).
    pub max_compositions: usize,
    /// Characters a composition may be played by (`options.character`
    /// names one), by their `name`s; default none.
    pub characters: Vec<Character>,
}

impl Default for ServeOptions {
    fn default() -> ServeOptions {
        ServeOptions {
            max_compositions: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(2),
            characters: Vec::new(),
        }
    }
}

/// What the handlers share.
pub struct State {
    pub composer: Composer,
    characters: Vec<Character>,
    summary: String,
    permits: Semaphore,
    results: Mutex<Results>,
}

/// The last compositions, most recent last.
struct Results {
    next_id: u64,
    kept: VecDeque<(u64, Arc<Clip>)>,
}

impl State {
    pub fn new(composer: Composer, options: &ServeOptions) -> State {
        let summary = api::summary(&composer, &options.characters);
        State {
            composer,
            characters: options.characters.clone(),
            summary,
            permits: Semaphore::new(options.max_compositions.max(1)),
            results: Mutex::new(Results {
                next_id: 1,
                kept: VecDeque::new(),
            }),
        }
    }

    /// The character named `name`.
    fn character(&self, name: &str) -> Option<&Character> {
        self.characters.iter().find(|c| c.name == name)
    }

    /// The characters' names, for a message.
    fn character_names(&self) -> String {
        if self.characters.is_empty() {
            return "none".into();
        }
        let names: Vec<String> = self
            .characters
            .iter()
            .map(|c| format!("`{}`", c.name))
            .collect();
        names.join(", ")
    }

    fn keep(&self, clip: Clip) -> u64 {
        let mut r = self.results.lock().unwrap_or_else(|p| p.into_inner());
        let id = r.next_id;
        r.next_id += 1;
        r.kept.push_back((id, Arc::new(clip)));
        while r.kept.len() > RESULTS_KEPT {
            r.kept.pop_front();
        }
        id
    }

    fn result(&self, id: u64) -> Option<Arc<Clip>> {
        let mut r = self.results.lock().unwrap_or_else(|p| p.into_inner());
        let at = r.kept.iter().position(|(i, _)| *i == id)?;
        // Least recently used first: a download keeps a result.
        let item = r.kept.remove(at)?;
        let clip = item.1.clone();
        r.kept.push_back(item);
        Some(clip)
    }
}

/// The router over shared state.
pub fn router(state: Arc<State>) -> axum::Router {
    api::router(state)
}

/// A running server.
pub struct Server {
    /// Where it listens (the actual port when 0 was asked).
    pub addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<std::io::Result<()>>>,
}

impl Server {
    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Blocks until the server stops (it stops only on [`Server::stop`] or
    /// an I/O error).
    pub fn wait(mut self) -> std::io::Result<()> {
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(std::io::Error::other("the server thread panicked")),
            None => Ok(()),
        }
    }

    /// Stops accepting, finishes the requests in flight, and returns.
    pub fn stop(mut self) -> std::io::Result<()> {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        self.wait()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
    }
}

/// Binds `addr` (port 0: any free port) and serves `composer` on a thread
/// of its own; returns once the socket listens.
pub fn start(
    composer: Composer,
    addr: SocketAddr,
    options: &ServeOptions,
) -> std::io::Result<Server> {
    let state = Arc::new(State::new(composer, options));
    let listener = std::net::TcpListener::bind(addr)?;
    listener.set_nonblocking(true)?;
    let addr = listener.local_addr()?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .max_blocking_threads(options.max_compositions.max(1) + 4)
        .build()?;
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let thread = std::thread::Builder::new()
        .name("stepwise-serve".into())
        .spawn(move || {
            runtime.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(listener)?;
                axum::serve(listener, router(state))
                    .with_graceful_shutdown(async move {
                        let _ = rx.await;
                    })
                    .await
            })
        })?;
    Ok(Server {
        addr,
        stop: Some(tx),
        thread: Some(thread),
    })
}
