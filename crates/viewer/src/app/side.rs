//! One structure on screen: its build (rebuilt off the UI thread when its name or parameters
//! change), its last frame and the texture showing it. The compare view has two.

use std::sync::Arc;

use egui::{ColorImage, TextureHandle, TextureOptions};
use rayscope_core::mesh::Mesh;
use rayscope_core::render::Picture;
use rayscope_core::select::BuildOptions;
use rayscope_gpu::GpuContext;

use super::render::Rendered;
use super::scene::{Built, Job};

/// A structure's state in the viewer.
#[derive(Default)]
pub struct Side {
    /// The finished build shown.
    pub built: Option<Built>,
    /// The build in flight.
    pub job: Option<Job>,
    /// Why the last build failed.
    pub build_error: Option<String>,
    /// What the last build started was for.
    pub built_for: Option<(String, BuildOptions)>,
    /// The last frame.
    pub rendered: Option<Rendered>,
    /// Its texture.
    pub texture: Option<TextureHandle>,
}

impl Side {
    /// Start a build when `name` or `options` changed since the last one.
    pub fn rebuild_if_needed(
        &mut self,
        mesh: &Arc<Mesh>,
        name: &str,
        options: BuildOptions,
        gpu: Option<Arc<GpuContext>>,
    ) {
        let wanted = (name.to_string(), options);
        if self.built_for.as_ref() != Some(&wanted) {
            self.job = Some(Job::start(mesh.clone(), name, options, gpu));
            self.built_for = Some(wanted);
        }
    }

    /// Collect a finished build; true when a new one arrived.
    pub fn poll(&mut self) -> bool {
        match self.job.as_ref().and_then(Job::poll) {
            Some(result) => {
                self.job = None;
                self.take(result);
                true
            }
            None => false,
        }
    }

    /// Wait for the build in flight; true when one finished.
    pub fn finish(&mut self) -> bool {
        match self.job.take() {
            Some(job) => {
                self.take(job.wait());
                true
            }
            None => false,
        }
    }

    fn take(&mut self, result: Result<Built, String>) {
        match result {
            Ok(built) => {
                self.build_error = None;
                self.built = Some(built);
            }
            Err(e) => self.build_error = Some(e),
        }
    }

    /// Forget the build (a new scene).
    pub fn reset(&mut self) {
        *self = Self { texture: self.texture.take(), ..Self::default() };
    }

    /// Show `rendered`, its picture uploaded to the texture.
    pub fn show(&mut self, ctx: &egui::Context, rendered: Rendered, nearest: bool) {
        let pic: &Picture = &rendered.picture;
        let image = ColorImage::from_rgba_unmultiplied([pic.width as usize, pic.height as usize], pic.bytes());
        let options = if nearest { TextureOptions::NEAREST } else { TextureOptions::LINEAR };
        match &mut self.texture {
            Some(t) => t.set(image, options),
            None => self.texture = Some(ctx.load_texture("ray-cast", image, options)),
        }
        self.rendered = Some(rendered);
    }
}
