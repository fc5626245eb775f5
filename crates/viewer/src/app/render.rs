//! One frame of the viewer's image: traced on the GPU when the structure is there, else on the
//! CPU; shaded by the core crate (by the caller, so that two frames can share a heat scale).

use std::time::Instant;

use rayscope_core::render::{Frame, Picture, PixelCamera};
use rayscope_gpu::GpuContext;

use super::scene::{Built, Scene};

/// A traced and shaded frame with how it was made.
pub struct Rendered {
    /// Per-pixel hits and counters.
    pub frame: Frame,
    /// The shaded image (heatmaps include the legend band).
    pub picture: Picture,
    /// "gpu" or "cpu".
    pub device: &'static str,
    /// Time to trace (primary and shadow rays), ms.
    pub ms: f64,
}

impl Rendered {
    /// Primary rays per second of this frame, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        self.frame.samples.len() as f64 / (self.ms * 1e-3).max(1e-9) / 1e6
    }
}

/// Trace `camera` through `built` (with shadow rays when `shadows`): the frame, the device
/// and the time in ms.
pub fn trace(
    ctx: Option<&GpuContext>,
    scene: &Scene,
    built: &Built,
    camera: &PixelCamera,
    shadows: bool,
) -> (Frame, &'static str, f64) {
    let start = Instant::now();
    let ms = || start.elapsed().as_secs_f64() * 1e3;
    if let (Some(ctx), Ok(gpu)) = (ctx, &built.gpu)
        && let Ok((frame, _)) =
            rayscope_gpu::render::trace_frame(ctx, gpu, &scene.triangles, scene.scale, camera, shadows)
    {
        return (frame, "gpu", ms());
    }
    let accel = built.structure.accel();
    (Frame::trace_cpu_shadowed(accel, *camera, &scene.triangles, scene.scale, shadows), "cpu", ms())
}
