//! How a built hierarchy lies in memory: the binary nodes the builders write, and the layouts
//! collapsed or encoded from them (four- and eight-wide SIMD nodes with packed leaves for the
//! CPU; two-box and compressed eight-wide nodes for the GPU).

pub mod cwbvh;
mod cwbvh_encode;
pub mod leaf_packs;
pub(super) mod node;
pub mod two_box;
pub mod wide;
