//! Images of a mesh through a structure, without a GPU: the pinhole camera both renderers
//! use, the traced frame (hits and per-pixel work), shading into pixels (shaded, normals,
//! depth, cost heatmaps; depth and the heatmaps with a legend band). The GPU crate fills the
//! same [`Frame`] on the device.
//!
//! - [`camera`]: [`PixelCamera`], the f32 ray formula shared with the GPU kernel.
//! - [`frame`]: [`Frame`], tracing on the CPU, shadow rays.
//! - [`shade`](mod@shade): modes, colour maps, scales.
//! - [`legend`]: the legend band of heatmaps and depth images, and its bitmap text.

pub mod camera;
pub mod frame;
pub mod legend;
pub mod shade;

pub use camera::{PixelCamera, parse_camera};
pub use frame::{Frame, Sample, Surfaces, facing_normal, light_direction};
pub use legend::LEGEND_HEIGHT;
pub use shade::{Colormap, HeatOptions, HeatScale, Mode, shade};

/// An RGBA8 image, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row after row.
    pub pixels: Vec<[u8; 4]>,
}

impl Picture {
    /// A black picture.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, pixels: vec![[0, 0, 0, 255]; (width * height) as usize] }
    }

    /// Set a pixel; outside the picture, nothing happens.
    pub fn set(&mut self, x: u32, y: u32, c: [u8; 4]) {
        if x < self.width && y < self.height {
            self.pixels[(y * self.width + x) as usize] = c;
        }
    }

    /// The pixels as one byte slice (RGBA, row after row).
    pub fn bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.pixels)
    }
}
