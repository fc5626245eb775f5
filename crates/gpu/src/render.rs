//! Images on the GPU: the camera frame and its shadow rays traced on the device, shaded by the
//! core crate's shading (the same step the CPU renderer uses), saved as PNG.

use std::ops::Range;
use std::path::Path;

use rayscope_core::geometry::Triangle;
use rayscope_core::output::FileError;
use rayscope_core::render::{Frame, HeatOptions, Mode, Picture, PixelCamera, Sample, shade};

use crate::accel::GpuAccel;
use crate::context::{GpuContext, GpuError};
use crate::query::Timing;

/// Trace `camera`'s frame on the device (with shadow rays for the shaded mode) and shade it.
/// `triangles` is indexed by mesh primitive id; `scale` (the mesh's diagonal) sizes the shadow
/// rays' offset. Returns the picture, the frame, and the time of the primary pass.
pub fn render(
    ctx: &GpuContext,
    accel: &GpuAccel,
    triangles: &[Triangle],
    scale: f32,
    camera: &PixelCamera,
    mode: Mode,
    heat: &HeatOptions,
) -> Result<(Picture, Frame, Timing), GpuError> {
    let (frame, timing) = trace_frame(ctx, accel, triangles, scale, camera, mode.needs_shadows())?;
    Ok((shade(&frame, triangles, mode, heat), frame, timing))
}

/// The frame of [`render`] before shading: camera rays made and traced on the device, and the
/// shadow rays when `shadows` (any hit).
pub fn trace_frame(
    ctx: &GpuContext,
    accel: &GpuAccel,
    triangles: &[Triangle],
    scale: f32,
    camera: &PixelCamera,
    shadows: bool,
) -> Result<(Frame, Timing), GpuError> {
    let (mut frame, timing) = accel.trace_camera(ctx, camera)?;
    if shadows {
        trace_shadows(ctx, accel, triangles, scale, &mut frame, 0..camera.height)?;
    }
    Ok((frame, timing))
}

/// Rows `rows` of `frame` traced on the device, and when `shadows` their shadow rays: the GPU
/// twin of core's `Frame::trace_rows_cpu`, for a frame traced band by band (the viewer). The
/// camera rays are made on the host with the formula the camera kernel repeats. Returns the
/// rays traced, primary and shadow.
pub fn trace_rows(
    ctx: &GpuContext,
    accel: &GpuAccel,
    triangles: &[Triangle],
    scale: f32,
    frame: &mut Frame,
    rows: Range<u32>,
    shadows: bool,
) -> Result<usize, GpuError> {
    let rays = frame.camera.row_rays(rows.clone());
    let traced = accel.trace(ctx, &rays, false)?;
    let first = (rows.start * frame.camera.width) as usize;
    for (slot, (hit, c)) in frame.samples[first..].iter_mut().zip(traced.hits.iter().zip(&traced.counters)) {
        *slot = Sample { hit: *hit, nodes: c.visited, prims: c.tested };
    }
    let shadow = if shadows { trace_shadows(ctx, accel, triangles, scale, frame, rows)? } else { 0 };
    Ok(rays.len() + shadow)
}

/// The shadow rays of rows `rows` traced on the device (any hit) and marked in the frame;
/// returns how many there were.
fn trace_shadows(
    ctx: &GpuContext,
    accel: &GpuAccel,
    triangles: &[Triangle],
    scale: f32,
    frame: &mut Frame,
    rows: Range<u32>,
) -> Result<usize, GpuError> {
    let rays = frame.shadow_rays_in(rows, triangles, scale);
    let plain: Vec<_> = rays.iter().map(|r| r.1).collect();
    let blocked = accel.trace(ctx, &plain, true)?;
    frame.mark_shadows(&rays, blocked.hits.iter().map(|h| h.is_some()));
    Ok(plain.len())
}

/// Write a picture as an 8-bit RGBA PNG, whole or not at all.
pub fn save_png(picture: &Picture, path: &Path) -> Result<(), FileError> {
    save_rgba(path, picture.bytes(), picture.width, picture.height)
}

/// Check that `path` names a PNG (the one format built in), before any work is done.
pub fn image_format(path: &Path) -> Result<image::ImageFormat, FileError> {
    match image::ImageFormat::from_path(path) {
        Ok(image::ImageFormat::Png) => Ok(image::ImageFormat::Png),
        _ => Err(FileError::new(path, "images are written as PNG: name the file .png")),
    }
}

/// Encode 8-bit RGBA pixels as PNG and write them whole (a temporary file renamed into place:
/// `core::output`).
pub fn save_rgba(path: &Path, bytes: &[u8], width: u32, height: u32) -> Result<(), FileError> {
    let format = image_format(path)?;
    let mut encoded = std::io::Cursor::new(Vec::new());
    image::write_buffer_with_format(&mut encoded, bytes, width, height, image::ExtendedColorType::Rgba8, format)
        .map_err(|e| FileError::new(path, format!("cannot encode the image: {e}")))?;
    rayscope_core::output::write_whole(path, |w| w.write_all(encoded.get_ref()))
}

/// Read a PNG into a picture (for golden-image comparisons).
pub fn load_png(path: &Path) -> Result<Picture, FileError> {
    let img = image::open(path).map_err(|e| FileError::new(path, e.to_string()))?.to_rgba8();
    let (width, height) = img.dimensions();
    let pixels = img.pixels().map(|p| p.0).collect();
    Ok(Picture { width, height, pixels })
}
