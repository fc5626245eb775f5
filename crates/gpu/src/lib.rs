//! rayscope-gpu: the queries of rayscope's acceleration structures as WGSL compute kernels,
//! run headless through wgpu.
//!
//! - [`context`]: adapter and device selection (a real GPU, else lavapipe on Vulkan; GL only
//!   when asked for, since Mesa's GL miscompiled a traversal loop here), with plain errors.
//! - [`layout`]: the `#[repr(C)]` structs shared with `shaders/`, checked against naga's view
//!   of the WGSL in tests.
//! - [`shaders`]: the kernels' sources, shared parts prepended, and their validation.
//! - [`bvh`]: the flat BVH2 on the GPU: upload and batch closest/any hit with counters.
#![warn(missing_docs)]

pub mod bvh;
pub mod context;
pub mod layout;
pub mod shaders;

pub use bvh::{GpuBvh, GpuTrace};
pub use context::{Backend, GpuContext, GpuError};
