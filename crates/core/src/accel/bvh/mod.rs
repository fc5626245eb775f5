//! Bounding volume hierarchy: a binary tree of boxes over the primitives, flattened into 32-byte
//! nodes in depth-first order.
//!
//! Layouts (`layout/`: the binary `node.rs`, the wide and GPU layouts), builders (`build/`),
//! traversal (`traverse/`, one file per layout) and the maintenance tools
//! (`refit.rs`, `stats.rs`, `validate.rs`) live apart; `inspect.rs` looks inside a built tree
//! (topology, SAH terms, the bucket plot). Builders see only primitive boxes and
//! return a [`Bvh`] (topology plus primitive order); [`BvhAccel`] pairs it with the
//! primitives, reordered once into leaf order.

mod accel;
mod buckets;
pub mod build;
pub mod inspect;
mod inspect_nodes;
mod layout;
mod refit;
mod stats;
mod traverse;
mod validate;

pub use layout::{cwbvh, leaf_packs, two_box, wide};

pub use accel::{BvhAccel, Layout};
pub use build::{BuildParams, Builder, MAX_BINS, MAX_LEAF, PACKED_C_TRAV};
pub use cwbvh::{CW_LEAF_MAX, CW_STACK, CwBvh, CwBvhTooDeep, CwChild, CwNode};
pub use layout::node::BvhNode;
pub use leaf_packs::{LeafPack, PackedWide};
pub use traverse::{GpuWork, octant};
pub use two_box::{TWO_BOX_LEAF, TwoBoxBvh, TwoBoxChild, TwoBoxNode, TwoBoxTooLarge};
pub use wide::{Bvh4, Bvh4Node, Bvh8, Bvh8Node, WideBvh, WideNode};

use std::time::Duration;

/// The most entries a traversal stack needs: builders keep every tree at most this deep
/// (see [`build::SAH_DEPTH_LIMIT`]).
pub const MAX_DEPTH: usize = 64;

/// A built hierarchy: flat nodes and the order in which leaves reference the input primitives.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    /// Nodes in depth-first order; node 0 is the root; empty for zero primitives.
    pub nodes: Vec<BvhNode>,
    /// `prim_order[k]` = index into the builder's input of the k-th primitive in leaf order.
    pub prim_order: Vec<u32>,
    /// The parameters it was built with (the SAH cost constants are reused by its statistics).
    pub params: BuildParams,
    /// Time the build took (for a [`BvhAccel`]: from primitive boxes to reordered primitives).
    pub build_time: Duration,
}
