//! rayscope-gpu: the queries of rayscope's acceleration structures as WGSL compute kernels,
//! run headless through wgpu.
//!
//! - [`context`]: adapter and device selection (a real GPU, else lavapipe; Vulkan only, since
//!   Mesa's GL miscompiled a traversal loop here), with plain errors.
//! - [`layout`]: the `#[repr(C)]` structs shared with `shaders/`, checked against naga's view
//!   of the WGSL in tests.
//! - [`shaders`]: the kernels' sources (shared parts, structure, entry point) and validation.
//! - [`structure`]: each CPU structure flattened into the buffers the kernels bind, listed
//!   per kind in [`bindings`].
//! - [`GpuAccel`]: a structure on the device with its pipelines; its batches (rays, camera
//!   images, closest points) are in `query.rs`, buffer helpers in `buffers.rs`.
//! - [`render`]: images on the GPU: camera frame, shadow rays, shading, PNG.
#![warn(missing_docs)]

mod accel;
pub mod bindings;
mod buffers;
pub mod context;
#[cfg(test)]
mod exact_tests;
mod kernels;
pub mod layout;
mod query;
pub mod render;
pub mod shaders;
pub mod structure;

pub use accel::GpuAccel;
pub use context::{Backend, GpuContext, GpuError};
pub use layout::GpuCounters;
pub use query::{GpuPoints, GpuTrace, Timing};
pub use shaders::GpuLayout;
