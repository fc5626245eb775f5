//! One structure on screen: its build (rebuilt off the UI thread when its name, parameters or
//! tracer change; one build in flight at a time), its last finished frame and the texture
//! showing it, and the rows of a frame in progress. The compare view has two.

use std::sync::Arc;

use egui::{ColorImage, TextureHandle, TextureOptions};
use rayscope_core::select::{BuildOptions, Kind};
use rayscope_gpu::GpuContext;

use super::render::{Rendered, Tracer};
use super::scene::{Built, Job, Scene};

/// What a build is for: structure name, parameters, and who traces it (a GPU tracer needs the
/// upload, a CPU one does not).
pub type BuildKey = (Kind, BuildOptions, Tracer);

/// A structure's state in the viewer.
#[derive(Default)]
pub struct Side {
    /// The finished build shown.
    pub built: Option<Arc<Built>>,
    /// What `built` was built for.
    pub built_key: Option<BuildKey>,
    /// The build in flight, and what it is for.
    pub job: Option<(Job, BuildKey)>,
    /// Why the last build failed, and what it was for.
    pub build_error: Option<(String, BuildKey)>,
    /// The last finished frame.
    pub rendered: Option<Rendered>,
    /// Its texture.
    pub texture: Option<TextureHandle>,
    /// A frame in progress: its texture (the rows done so far) and the full frame's height.
    pub partial: Option<(TextureHandle, u32)>,
}

impl Side {
    /// Start a build when the key changed since the last one, unless one is in flight (the
    /// newest key is built when it finishes, so dragging a parameter never stacks builds).
    pub fn rebuild_if_needed(&mut self, scene: &Arc<Scene>, wanted: BuildKey, gpu: Option<Arc<GpuContext>>) {
        if self.job.is_some() {
            return;
        }
        if self.built_key.as_ref() != Some(&wanted) && self.last_failed() != Some(&wanted) {
            let (name, options, tracer) = &wanted;
            let device = if *tracer == Tracer::Gpu { gpu } else { None };
            self.job = Some((Job::start(scene.clone(), *name, *options, device), wanted));
        }
    }

    /// The key of a build that failed (not retried until the key changes).
    fn last_failed(&self) -> Option<&BuildKey> {
        self.build_error.as_ref().map(|(_, k)| k)
    }

    /// The build in flight.
    pub fn building(&self) -> Option<&Job> {
        self.job.as_ref().map(|j| &j.0)
    }

    /// Collect a finished build; true when a new one arrived.
    pub fn poll(&mut self) -> bool {
        match self.job.as_ref().and_then(|j| j.0.poll()) {
            Some(result) => {
                let (_, key) = self.job.take().expect("polled above");
                self.take(result, key)
            }
            None => false,
        }
    }

    /// Wait for the build in flight; true when one finished.
    pub fn finish(&mut self) -> bool {
        match self.job.take() {
            Some((job, key)) => self.take(job.wait(), key),
            None => false,
        }
    }

    fn take(&mut self, result: Result<Built, String>, key: BuildKey) -> bool {
        match result {
            Ok(built) => {
                self.build_error = None;
                self.built = Some(Arc::new(built));
                self.built_key = Some(key);
                true
            }
            Err(e) => {
                self.build_error = Some((e, key));
                false
            }
        }
    }

    /// Forget the build and frames (a new scene).
    pub fn reset(&mut self) {
        *self = Self { texture: self.texture.take(), ..Self::default() };
    }

    /// Show a finished frame, its picture uploaded to the texture (once, here). Nearest-pixel
    /// filtering: a preview shows its pixels as blocks, and a full frame is drawn one texel
    /// per screen pixel, where filtering only costs (four fetches per pixel in software).
    pub fn show(&mut self, ctx: &egui::Context, rendered: Rendered) {
        let image = color_image(&rendered.picture, rendered.picture.height);
        let options = TextureOptions::NEAREST;
        match &mut self.texture {
            Some(t) => t.set(image, options),
            None => self.texture = Some(ctx.load_texture("ray-cast", image, options)),
        }
        self.rendered = Some(rendered);
        self.partial = None;
    }

    /// Show the rows done of a frame in progress (`rendered`, their frame) over the last
    /// finished one; the full frame is `height` rows.
    pub fn show_partial(&mut self, ctx: &egui::Context, rendered: &Rendered, height: u32) {
        let image = color_image(&rendered.picture, rendered.frame.camera.height);
        match &mut self.partial {
            Some((t, h)) => {
                t.set(image, TextureOptions::NEAREST);
                *h = height;
            }
            None => self.partial = Some((ctx.load_texture("ray-cast-partial", image, TextureOptions::NEAREST), height)),
        }
    }
}

/// The first `rows` rows of a picture as an egui image.
fn color_image(pic: &rayscope_core::render::Picture, rows: u32) -> ColorImage {
    let rows = rows.min(pic.height);
    let n = (pic.width * rows) as usize;
    ColorImage::from_rgba_unmultiplied([pic.width as usize, rows as usize], &pic.bytes()[..n * 4])
}
