//! One frame of the viewer's image: traced on the GPU when the structure is there, else on the
//! CPU, and shaded by the core crate, exactly as `rayscope render` does.

use std::time::Instant;

use rayscope_core::render::{Frame, HeatOptions, Mode, Picture, PixelCamera, shade};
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
    /// Time to trace and shade, ms.
    pub ms: f64,
}

impl Rendered {
    /// Primary rays per second of this frame, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        self.frame.samples.len() as f64 / (self.ms * 1e-3).max(1e-9) / 1e6
    }
}

/// Trace and shade `camera` through `built`.
pub fn render(
    ctx: Option<&GpuContext>,
    scene: &Scene,
    built: &Built,
    camera: &PixelCamera,
    mode: Mode,
    heat: &HeatOptions,
) -> Rendered {
    let start = Instant::now();
    if let (Some(ctx), Ok(gpu)) = (ctx, &built.gpu)
        && let Ok((picture, frame, _)) =
            rayscope_gpu::render::render(ctx, gpu, &scene.triangles, scene.scale, camera, mode, heat)
    {
        return Rendered { frame, picture, device: "gpu", ms: start.elapsed().as_secs_f64() * 1e3 };
    }
    let accel = built.structure.accel();
    let mut frame = Frame::trace_cpu(accel, *camera);
    if mode.needs_shadows() {
        frame.shade_cpu(accel, &scene.triangles, scene.scale);
    }
    let picture = shade(&frame, &scene.triangles, mode, heat);
    Rendered { frame, picture, device: "cpu", ms: start.elapsed().as_secs_f64() * 1e3 }
}
