//! Walking each layout: the binary tree, the SIMD wide layouts (and closest points on them),
//! and CPU walks of the GPU's two-box and compressed nodes, byte for byte as the kernels do.

mod binary;
mod closest_wide;
mod cwbvh;
mod two_box;
mod wide;

pub use cwbvh::octant;
pub use two_box::GpuWork;
