//! The WGSL kernels of `shaders/`, assembled and validated.
//!
//! WGSL has no `#include`: each kernel is its shared parts followed by its own file.

/// Layouts, slab test and triangle test, shared by every kernel.
pub const COMMON: &str = include_str!("../../../shaders/common.wgsl");
/// BVH2 closest and any hit with counters.
pub const BVH_TRACE: &str = include_str!("../../../shaders/bvh_trace.wgsl");

/// Every kernel, by file name, as compiled (shared parts prepended).
pub fn kernels() -> Vec<(&'static str, String)> {
    vec![("bvh_trace.wgsl", format!("{COMMON}\n{BVH_TRACE}"))]
}

/// Parse and validate WGSL with naga, returning the module or an annotated error.
pub fn validate(name: &str, source: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string_with_path(source, name))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    Ok(module)
}
