//! The render worker: frames are traced and shaded on a thread of their own, so the UI thread
//! never waits for a ray. Each request carries a generation number; the worker takes only the
//! newest request queued, abandons a frame in progress once a newer one is wanted, and the UI
//! shows an update only if it is newer than what is on screen.
//!
//! A frame is traced in bands of rows sized to about [`BAND_MS`] each, so a slow frame (a
//! troublesome scene at full resolution) shows its finished rows as it goes and stops at the
//! next band boundary when the camera moves again.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rayscope_core::render::shade::{heat_max, heat_values};
use rayscope_core::render::{Frame, HeatScale, Picture, Sample, shade};
use rayscope_gpu::GpuContext;

use super::render::{Rendered, ShadeKey, TraceKey, trace_rows};

/// How a frame was made: trace time (ms), rays traced (primary and shadow), device.
pub type Made = (f64, usize, &'static str);
use super::scene::{Built, Scene};

/// Target time of one band of rows: the longest a frame in progress makes a newer request wait.
pub const BAND_MS: f64 = 40.0;
/// How often a frame in progress is shown, from its start: a frame faster than this shows
/// only when finished (each showing costs a shading, an upload and a repaint).
const PUBLISH_EVERY: Duration = Duration::from_millis(250);
/// A preview (a downscaled frame while the camera moves) is finished even when a newer request
/// waits, unless it has run this long: under a camera that never stops, each preview would
/// otherwise be abandoned for the next and none would reach the screen.
const PREVIEW_GRACE: Duration = Duration::from_millis(150);

/// What to draw: the frames of one or two structures (compare mode), traced, or only shaded
/// again from frames already traced.
pub struct Request {
    /// The structures, main first.
    pub sides: Vec<Arc<Built>>,
    /// The mesh (triangles for shading and shadow rays).
    pub scene: Arc<Scene>,
    /// What to trace.
    pub key: TraceKey,
    /// How to shade.
    pub shade: ShadeKey,
    /// The device, for the GPU tracer.
    pub gpu: Option<Arc<GpuContext>>,
    /// Shade these frames (one per side, with how they were made) instead of tracing.
    pub reshade: Option<Vec<(Arc<Frame>, Made)>>,
    /// A downscaled frame while the camera moves.
    pub preview: bool,
    /// The UI to wake when there is something to show (the one that asked).
    pub wake: egui::Context,
}

/// A frame from the worker: finished, or the rows done so far.
pub struct Update {
    /// The request's generation.
    pub generation: u64,
    /// One per side.
    pub sides: Vec<Rendered>,
    /// True when the whole frame is done.
    pub complete: bool,
    /// A downscaled frame while the camera moves.
    pub preview: bool,
}

/// Buffers handed back: a few frames' worth at most.
type Spare = Arc<Mutex<Vec<Vec<Sample>>>>;
const SPARE_BUFFERS: usize = 4;

impl Update {
    /// Rows traced so far: the height of its frames (the whole frame's when complete).
    #[cfg(test)]
    pub fn rows_done(&self) -> u32 {
        self.sides.first().map_or(0, |r| r.frame.camera.height)
    }
}

/// The handle the UI keeps.
pub struct Worker {
    requests: Sender<(u64, Request)>,
    updates: Receiver<Update>,
    /// The newest generation requested.
    wanted: Arc<AtomicU64>,
    /// Held by tests to stall the worker between bands (a slow frame on demand).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(super) gate: Arc<Mutex<()>>,
    /// Sample buffers of frames no longer shown, for the worker to trace into again.
    spare: Spare,
    /// Frames traced and shadings done on request (tests count them).
    pub traces: u64,
    /// Frames shaded again without tracing.
    pub reshades: u64,
}

impl Worker {
    /// Start the worker thread; it wakes the asking request's context whenever it has
    /// something to show.
    pub fn start() -> Self {
        let (requests, rx) = channel::<(u64, Request)>();
        let (tx, updates) = channel();
        let wanted = Arc::new(AtomicU64::new(0));
        let gate = Arc::new(Mutex::new(()));
        let spare = Spare::default();
        let (w, g, sp) = (wanted.clone(), gate.clone(), spare.clone());
        std::thread::Builder::new()
            .name("render".into())
            .spawn(move || {
                while let Ok(mut job) = rx.recv() {
                    while let Ok(newer) = rx.try_recv() {
                        job = newer;
                    }
                    let ctx = &job.1.wake;
                    let publish = |u: Update| {
                        let sent = tx.send(u).is_ok();
                        ctx.request_repaint();
                        sent
                    };
                    if !run(job.0, &job.1, &w, &g, &sp, publish) {
                        break;
                    }
                }
            })
            .expect("spawn the render thread");
        Self { requests, updates, wanted, gate, spare, traces: 0, reshades: 0 }
    }

    /// Hand back a frame that left the screen: if nothing else holds it, its sample buffer
    /// is traced into again (a fresh one would be faulted in page by page).
    pub fn recycle(&self, frame: Arc<Frame>) {
        if let Ok(frame) = Arc::try_unwrap(frame)
            && let Ok(mut spare) = self.spare.lock()
            && spare.len() < SPARE_BUFFERS
        {
            spare.push(frame.samples);
        }
    }

    /// Queue `request`; returns its generation, which supersedes every earlier one.
    pub fn submit(&mut self, request: Request) -> u64 {
        if request.reshade.is_some() {
            self.reshades += 1;
        } else {
            self.traces += 1;
        }
        let generation = self.wanted.fetch_add(1, Ordering::SeqCst) + 1;
        // A closed channel means the worker panicked; the UI keeps its last frame.
        let _ = self.requests.send((generation, request));
        generation
    }

    /// The newest generation requested.
    pub fn wanted(&self) -> u64 {
        self.wanted.load(Ordering::SeqCst)
    }

    /// The updates that arrived, oldest first.
    pub fn poll(&self) -> Vec<Update> {
        self.updates.try_iter().collect()
    }

    /// Wait up to `timeout` for the next update.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn wait(&self, timeout: Duration) -> Option<Update> {
        self.updates.recv_timeout(timeout).ok()
    }
}

/// Trace (or shade) one request, publishing partial frames as bands finish. Returns false when
/// the UI is gone.
fn run(
    generation: u64,
    req: &Request,
    wanted: &AtomicU64,
    gate: &Mutex<()>,
    spare: &Mutex<Vec<Vec<Sample>>>,
    mut publish: impl FnMut(Update) -> bool,
) -> bool {
    let start = Instant::now();
    if let Some(traced) = &req.reshade {
        let sides = shade_all(req, traced.iter().map(|t| t.0.clone()).collect(), traced.iter().map(|t| t.1).collect());
        return publish(Update { generation, sides, complete: true, preview: req.preview });
    }
    let camera = req.key.camera;
    let n = camera.width as usize * camera.height as usize;
    let buffer = || {
        let mut spare = spare.lock().ok()?;
        // One that fits and is not much larger: previews leave the full frame's buffer be.
        let fits = spare.iter().enumerate().filter(|(_, b)| (n..=4 * n.max(1024)).contains(&b.capacity()));
        let k = fits.min_by_key(|(_, b)| b.capacity())?.0;
        Some(spare.swap_remove(k))
    };
    let mut frames: Vec<Frame> =
        req.sides.iter().map(|_| Frame::untraced_in(camera, buffer().unwrap_or_default())).collect();
    let mut done: Vec<Made> = req.sides.iter().map(|_| (0.0, 0, "cpu")).collect();
    let (h, mut y, mut band) = (camera.height, 0u32, 4u32);
    let mut last_publish = start;
    while y < h {
        {
            let _stall = gate.lock();
        }
        let superseded = wanted.load(Ordering::SeqCst) != generation;
        if superseded && (!req.preview || start.elapsed() > PREVIEW_GRACE) {
            return true;
        }
        let rows = y..(y + band).min(h);
        let mut ms = 0.0;
        for ((frame, built), d) in frames.iter_mut().zip(&req.sides).zip(&mut done) {
            let t = Instant::now();
            let (rays, device) =
                trace_rows(req.key.tracer, req.gpu.as_deref(), built, &req.scene, frame, rows.clone(), req.key.shadows);
            let side_ms = t.elapsed().as_secs_f64() * 1e3;
            *d = (d.0 + side_ms, d.1 + rays, device);
            ms += side_ms;
        }
        let per_row = ms / rows.len() as f64;
        // Aim at BAND_MS, growing at most twofold: empty sky above a slow model must not
        // make one band of the whole frame (the worker looks for newer requests between bands).
        band = ((BAND_MS / per_row.max(1e-3)) as u32).clamp(1, (2 * band).max(4)).min(h);
        y = rows.end;
        if y < h && last_publish.elapsed() >= PUBLISH_EVERY {
            last_publish = Instant::now();
            let partial = frames.iter().map(|f| Arc::new(f.top_rows(y))).collect();
            let sides = shade_all(req, partial, done.clone());
            if !publish(Update { generation, sides, complete: false, preview: req.preview }) {
                return false;
            }
        }
    }
    let sides = shade_all(req, frames.into_iter().map(Arc::new).collect(), done);
    publish(Update { generation, sides, complete: true, preview: req.preview })
}

/// Shade each side's frame; in compare mode a heatmap's scale is computed over both frames,
/// so equal colours mean equal cost.
fn shade_all(req: &Request, frames: Vec<Arc<Frame>>, made: Vec<Made>) -> Vec<Rendered> {
    let ShadeKey { mode, mut heat } = req.shade;
    if frames.len() > 1
        && let Some(values) = frames.iter().map(|f| heat_values(f, mode, &heat)).collect::<Option<Vec<_>>>()
    {
        heat.scale = HeatScale::Shared(heat_max(&values.concat(), heat.scale));
    }
    let key = req.key;
    frames
        .into_iter()
        .zip(made)
        .map(|(frame, (ms, rays, device))| {
            let picture: Picture = shade(&frame, req.scene.surfaces(), mode, &heat);
            Rendered { frame, picture, device, ms, rays, key }
        })
        .collect()
}
