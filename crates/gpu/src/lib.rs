//! GPU traversal of rayscope's acceleration structures with wgpu and the WGSL kernels in
//! `shaders/`.
//!
//! Nothing lives here yet: the flattened GPU layouts, the kernels and headless rendering are the
//! next piece of work (see `ARCHITECTURE.md`). The crate exists so the workspace already has its
//! final shape and the viewer can depend on it.
#![warn(missing_docs)]
