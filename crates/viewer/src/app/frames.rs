//! Frames between the UI and the render worker: what to ask for (a new trace only when the
//! traced frame would differ, a new shading only when its look would), and what to do with
//! what comes back (show it if it is newer than the frame on screen, drop it if not).

use std::sync::Arc;
use std::time::{Duration, Instant};

use rayscope_core::render::{Frame, PixelCamera};

use super::ViewerApp;
use super::render::{ShadeKey, TraceKey};
use super::worker::{Made, Request, Update};

impl ViewerApp {
    /// Ask for the frame of the current camera and settings at `size` (pixels of the image
    /// area), unless it is the one last asked for; the worker wakes `ctx` as rows arrive. A
    /// changed camera, size, structure or tracer traces; a changed mode or heat option only
    /// shades the frames on screen again.
    pub(super) fn request_frames(&mut self, ctx: &egui::Context, size: [u32; 2]) {
        let Some(main) = self.main.built.clone() else { return };
        let other = match (self.applied.compare, self.other.built.clone()) {
            (false, _) => None,
            (true, Some(b)) => Some(b),
            (true, None) => return,
        };
        let scale = if self.moving { self.applied.moving_downscale.max(1) } else { 1 };
        let px = [(size[0] / scale).max(1), (size[1] / scale).max(1)];
        let key = TraceKey {
            camera: PixelCamera::new(&self.camera.camera(), px[0], px[1]),
            builds: [main.serial, other.as_ref().map_or(0, |b| b.serial)],
            shadows: self.applied.mode.needs_shadows(),
            tracer: self.tracer(),
        };
        let shade = ShadeKey { mode: self.applied.mode, heat: self.applied.heat };
        if self.requested.as_ref().is_some_and(|(k, s, _)| *k == key && *s == shade) {
            return;
        }
        let sides: Vec<_> = [Some(main), other].into_iter().flatten().collect();
        let reshade = self.frames_serving(&key);
        // Frames shaded again keep the key they were traced for (shadows included).
        let traced_for = match (&reshade, &self.main.rendered) {
            (Some(_), Some(r)) => r.key,
            _ => key,
        };
        let request = Request {
            sides,
            scene: self.scene.clone(),
            key: traced_for,
            shade,
            gpu: self.gpu.clone(),
            reshade,
            preview: scale > 1,
            wake: ctx.clone(),
        };
        let generation = self.worker.submit(request);
        self.requested = Some((key, shade, generation));
    }

    /// The finished frames on screen, if they were traced for what `key` asks (they can then be
    /// shaded again instead of traced).
    fn frames_serving(&self, key: &TraceKey) -> Option<Vec<(Arc<Frame>, Made)>> {
        self.sides()
            .into_iter()
            .map(|s| {
                let r = s.rendered.as_ref().filter(|r| r.key.serves(key))?;
                Some((r.frame.clone(), (r.ms, r.rays, r.device)))
            })
            .collect()
    }

    /// Show what the worker sent: a finished frame newer than the one on screen replaces it;
    /// rows of the frame in progress are drawn over it; anything older is dropped.
    pub(super) fn receive_frames(&mut self, ctx: &egui::Context) {
        for update in self.worker.poll() {
            self.take_update(ctx, update);
        }
    }

    pub(super) fn take_update(&mut self, ctx: &egui::Context, update: Update) {
        if update.generation <= self.shown {
            return;
        }
        let preview = update.preview;
        let sides = [&mut self.main, &mut self.other];
        if update.complete {
            self.shown = update.generation;
            self.shown_preview = preview;
            self.images_shown += 1;
            for (r, side) in update.sides.into_iter().zip(sides) {
                if let Some(old) = side.rendered.take() {
                    self.worker.recycle(old.frame);
                }
                side.show(ctx, r);
            }
        } else if update.generation == self.worker.wanted() {
            // Rows of a frame in progress, unless a newer frame was asked for since.
            for (r, side) in update.sides.iter().zip(sides) {
                side.show_partial(ctx, r, r.key.camera.height);
            }
        }
    }

    /// True when the frames on screen are the finished frames of the last request.
    pub fn frames_current(&self) -> bool {
        self.requested.as_ref().is_none_or(|(_, _, g)| *g == self.shown)
    }

    /// Wait until the last request's frames are on screen (tests and screenshots; the UI
    /// itself never waits). Gives up after `timeout`.
    pub fn finish_render(&mut self, ctx: &egui::Context, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        while !self.frames_current() {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.worker.wait(left) {
                Some(update) => self.take_update(ctx, update),
                None => return,
            }
        }
    }
}
