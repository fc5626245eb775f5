//! `rayscope view MESH --bench-orbit SECONDS`: the camera orbits the model through the real app
//! loop (real window, real tracer choice, the render worker) as a mouse drag would, then stops;
//! the loop's timings come out as one JSON object and the window closes.
//!
//! - `updates_per_s`: finished images shown per second while orbiting (previews included);
//! - `frame_ms_p50` / `frame_ms_p95`: time between the starts of consecutive UI frames (what
//!   the user sees as the window's frame rate; it includes egui's paint and the present);
//! - `ui_ms_p50`: time spent in the app's own code per frame while orbiting;
//! - `ui_blocked_ms_max`: the longest time the app's code held the UI thread in one frame,
//!   orbit and stop included (where a trace or a build on the UI thread would show);
//! - `frame_ms_max`: the longest time between two UI frames while orbiting (paint and
//!   present included): how long input could wait;
//! - `trace_ms_p50`: trace time of the images shown while orbiting;
//! - `still_frame_ms`: from the camera's stop to its full-resolution frame on screen.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::ViewerApp;

/// Orbit speed: a turn in eight seconds, in the drag pixels `OrbitCamera::orbit` takes.
const DRAG_PX_PER_S: f64 = std::f64::consts::TAU / 8.0 / 0.008;
/// Give up on a still frame after this long (a frame that never arrives is reported, not awaited).
const STILL_TIMEOUT: Duration = Duration::from_secs(120);

enum Phase {
    /// Waiting for the build and the first full frame.
    Warmup,
    /// Orbiting since then.
    Orbit(Instant),
    /// The camera stopped then, when the newest request had this generation.
    Still(Instant, u64),
    Done,
}

/// The measurement in progress; `result` receives the JSON text.
pub struct OrbitBench {
    seconds: f64,
    phase: Phase,
    last_start: Option<Instant>,
    frame_ms: Vec<f64>,
    ui_ms: Vec<f64>,
    frame_ms_max: f64,
    blocked_ms: f64,
    images_at_start: u64,
    trace_ms: Vec<f64>,
    last_shown: u64,
    /// The orbit's figures, once it is over (the stop's are added at the end).
    orbit: serde_json::Value,
    /// What paints the window ("glow" or "wgpu").
    renderer: &'static str,
    /// The JSON object, once measured.
    pub result: Arc<Mutex<Option<String>>>,
}

impl OrbitBench {
    /// Orbit for `seconds`, the window painted by `renderer`.
    pub fn new(seconds: f64, renderer: &'static str) -> Self {
        Self {
            renderer,
            seconds,
            phase: Phase::Warmup,
            last_start: None,
            frame_ms: Vec::new(),
            ui_ms: Vec::new(),
            frame_ms_max: 0.0,
            blocked_ms: 0.0,
            images_at_start: 0,
            trace_ms: Vec::new(),
            last_shown: 0,
            orbit: serde_json::Value::Null,
            result: Arc::new(Mutex::new(None)),
        }
    }

    /// True while the camera is being orbited.
    pub fn orbiting(&self) -> bool {
        matches!(self.phase, Phase::Orbit(_))
    }
}

fn percentile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((p / 100.0 * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1]
}

impl ViewerApp {
    /// At the start of a UI frame: move the camera, change phase, finish.
    pub(super) fn bench_step(&mut self, ctx: &egui::Context) {
        let Some(b) = &mut self.bench else { return };
        let now = Instant::now();
        let dt = b.last_start.map_or(0.0, |t| (now - t).as_secs_f64());
        if matches!(b.phase, Phase::Orbit(_)) {
            b.frame_ms.push(dt * 1e3);
            b.frame_ms_max = b.frame_ms_max.max(dt * 1e3);
        }
        b.last_start = Some(now);
        if !matches!(b.phase, Phase::Still(..)) {
            // Once stopped, frames come as the worker wakes the UI, as for a user.
            ctx.request_repaint();
        }
        match b.phase {
            Phase::Warmup => {
                let ready = self.main.building().is_none() && self.main.rendered.is_some();
                if ready && self.requested.as_ref().is_some_and(|r| r.2 == self.shown) {
                    b.phase = Phase::Orbit(now);
                    b.images_at_start = self.images_shown;
                    b.last_shown = self.shown;
                    b.frame_ms.clear();
                }
            }
            Phase::Orbit(start) => {
                self.camera.orbit((dt * DRAG_PX_PER_S) as f32, 0.0);
                if (now - start).as_secs_f64() >= b.seconds {
                    let images = self.images_shown - b.images_at_start;
                    b.phase = Phase::Still(now, self.worker.wanted());
                    self.bench_orbit_done(images, (now - start).as_secs_f64());
                }
            }
            Phase::Still(stopped, generation) => {
                // The full-resolution frame asked for after the stop is on screen.
                let still = self.shown > generation && self.frames_current() && !self.shown_preview;
                let elapsed = now - stopped;
                if still || elapsed > STILL_TIMEOUT {
                    self.bench_finish(ctx, still.then_some(elapsed.as_secs_f64() * 1e3));
                }
            }
            Phase::Done => {}
        }
    }

    /// At the end of a UI frame: its own cost, and the trace time of a new image.
    pub(super) fn bench_record(&mut self, started: Instant) {
        let shown = self.shown;
        let ms = self.main.rendered.as_ref().map(|r| r.ms);
        let Some(b) = &mut self.bench else { return };
        let ui_ms = started.elapsed().as_secs_f64() * 1e3;
        if matches!(b.phase, Phase::Orbit(_) | Phase::Still(..)) {
            b.blocked_ms = b.blocked_ms.max(ui_ms);
        }
        if b.orbiting() {
            b.ui_ms.push(ui_ms);
            if shown != b.last_shown {
                b.last_shown = shown;
                b.trace_ms.extend(ms);
            }
        }
    }

    fn bench_orbit_done(&mut self, images: u64, seconds: f64) {
        let Some(b) = &mut self.bench else { return };
        b.orbit = serde_json::json!({
            "updates_per_s": images as f64 / seconds,
            "images": images,
            "orbit_s": seconds,
            "frames": b.frame_ms.len(),
            "frame_ms_p50": percentile(&b.frame_ms, 50.0),
            "frame_ms_p95": percentile(&b.frame_ms, 95.0),
            "ui_ms_p50": percentile(&b.ui_ms, 50.0),
            "trace_ms_p50": percentile(&b.trace_ms, 50.0),
        });
    }

    fn bench_finish(&mut self, ctx: &egui::Context, still_ms: Option<f64>) {
        let tracer = match self.tracer() {
            super::render::Tracer::Cpu => "cpu".to_string(),
            super::render::Tracer::Gpu => self.gpu.as_ref().map_or("cpu".into(), |g| g.adapter_info.name.clone()),
        };
        let full = self.main.rendered.as_ref().map(|r| [r.frame.camera.width, r.frame.camera.height]);
        let still_trace = self.main.rendered.as_ref().map(|r| r.ms);
        let built = self.main.built.as_ref().map(|b| (b.name, b.stats.primitives));
        let Some(b) = &mut self.bench else { return };
        let json = &mut b.orbit;
        json["ui_blocked_ms_max"] = b.blocked_ms.into();
        json["frame_ms_max"] = b.frame_ms_max.into();
        json["still_frame_ms"] = still_ms.into();
        json["still_trace_ms"] = still_trace.into();
        json["tracer"] = tracer.into();
        json["renderer"] = b.renderer.into();
        json["threads"] = rayon::current_num_threads().into();
        json["image"] = full.into();
        json["structure"] = built.as_ref().map(|b| b.0.name()).into();
        json["triangles"] = built.map(|b| b.1).into();
        json["mesh"] = self.scene_name.clone().into();
        *b.result.lock().expect("bench result") = Some(json.to_string());
        b.phase = Phase::Done;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}
