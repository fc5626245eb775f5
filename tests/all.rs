//! Every workspace-level integration test, one module per file, in one test binary (built and
//! linked once). `cargo test -p rayscope-tests -- gpu::` runs one file's tests.

mod agreement;
mod bvh;
mod gpu;
mod gpu_layouts;
mod loaders;
mod render;
mod troublesome;
mod watertight;
