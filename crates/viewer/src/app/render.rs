//! What a frame on screen is made of and how its rows are traced: the tracer (the GPU
//! kernels or the CPU structures), the keys that say when a frame must be traced again or only
//! shaded again, and one band of rows traced by either tracer. The render worker
//! (`worker.rs`) drives these off the UI thread.

use std::ops::Range;
use std::sync::Arc;

use rayscope_core::render::{Frame, HeatOptions, Mode, Picture, PixelCamera};
use rayscope_gpu::GpuContext;

use super::scene::{Built, Scene};

/// Who the user asked to trace.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TracerChoice {
    /// The GPU kernels on a real GPU, the CPU structures on a software adapter (lavapipe traces
    /// ~18x slower than the CPU structures on the same cores) or without an adapter.
    #[default]
    Auto,
    /// The GPU kernels (the CPU when there is no adapter).
    Gpu,
    /// The CPU structures, on every core.
    Cpu,
}

/// Who traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tracer {
    /// The WGSL kernels on the device.
    Gpu,
    /// The CPU structures (rayon, all cores).
    Cpu,
}

impl TracerChoice {
    /// The tracer this choice means on `gpu`.
    pub fn resolve(self, gpu: Option<&GpuContext>) -> Tracer {
        match (self, gpu) {
            (_, None) | (TracerChoice::Cpu, _) => Tracer::Cpu,
            (TracerChoice::Gpu, Some(_)) => Tracer::Gpu,
            (TracerChoice::Auto, Some(ctx)) if ctx.is_software() => Tracer::Cpu,
            (TracerChoice::Auto, Some(_)) => Tracer::Gpu,
        }
    }
}

/// Everything a traced frame depends on: a frame is traced again only when this changes.
/// Colour maps, heat scales and overlays are not in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceKey {
    /// The camera at the traced resolution.
    pub camera: PixelCamera,
    /// The builds traced (their serial numbers: main, then the compared one or 0).
    pub builds: [u64; 2],
    /// Shadow rays traced too (the shaded mode).
    pub shadows: bool,
    /// Who traced.
    pub tracer: Tracer,
}

impl TraceKey {
    /// True when a frame traced for `self` can be shown for `wanted` after shading again:
    /// same rays and structures, and shadows if `wanted` needs them.
    pub fn serves(&self, wanted: &TraceKey) -> bool {
        self.camera == wanted.camera
            && self.builds == wanted.builds
            && self.tracer == wanted.tracer
            && (self.shadows || !wanted.shadows)
    }
}

/// Everything shading depends on: changing it shades the kept frame again, without tracing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadeKey {
    /// The image mode.
    pub mode: Mode,
    /// Colour map, scale and cost weights of the heatmaps.
    pub heat: HeatOptions,
}

/// A traced and shaded frame with how it was made.
pub struct Rendered {
    /// Per-pixel hits and counters.
    pub frame: Arc<Frame>,
    /// The shaded image (heatmaps include the legend band).
    pub picture: Picture,
    /// "gpu" or "cpu".
    pub device: &'static str,
    /// Time to trace (primary and shadow rays), ms.
    pub ms: f64,
    /// Rays traced: primary and shadow.
    pub rays: usize,
    /// What it was traced for.
    pub key: TraceKey,
}

impl Rendered {
    /// Rays (primary and shadow) per second of this frame, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        self.rays as f64 / (self.ms * 1e-3).max(1e-9) / 1e6
    }
}

/// Trace rows `rows` of `frame` through `built` with `tracer` (falling back to the CPU where
/// the device cannot), with shadow rays when `shadows`. Returns the rays traced and the device
/// that traced them.
pub fn trace_rows(
    tracer: Tracer,
    gpu: Option<&GpuContext>,
    built: &Built,
    scene: &Scene,
    frame: &mut Frame,
    rows: Range<u32>,
    shadows: bool,
) -> (usize, &'static str) {
    if tracer == Tracer::Gpu
        && let (Some(ctx), Ok(accel)) = (gpu, &built.gpu)
        && let Ok(rays) =
            rayscope_gpu::render::trace_rows(ctx, accel, scene.triangles(), scene.scale, frame, rows.clone(), shadows)
    {
        return (rays, "gpu");
    }
    let accel = built.structure.accel();
    (frame.trace_rows_cpu(accel, rows, scene.surfaces(), scene.scale, shadows), "cpu")
}
