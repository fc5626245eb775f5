//! Acceleration structures and the query interface they share.
//!
//! Every structure implements [`Traversal`] (generic over the [`Counter`]); [`Accel`] — the
//! object-safe interface the CLI and viewer use — follows for free. [`brute::BruteForce`] is the
//! reference the tests compare against.

pub mod brute;
pub mod bvh;
mod candidates;
mod counter;
pub mod explain;
mod framed;
pub mod grid;
mod inspect;
pub mod kdtree;
pub mod octree;
mod query;
mod record;
mod stats;

pub use counter::{Counter, Cull, NoCount, NodeRef, QueryStats, Stop, WorkTotals};
pub use framed::Framed;
pub use inspect::{AsShape, Inspect, NodeKind};
pub use query::{Accel, Hit, PointHit, Traversal};
pub use record::{Recorder, Step};
pub use stats::AccelStats;
