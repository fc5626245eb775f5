//! Acceleration structures and the query interface they share.
//!
//! Every structure implements [`Traversal`] (generic over the [`Counter`]); [`Accel`] — the
//! object-safe interface the CLI and viewer use — follows for free. [`brute::BruteForce`] is the
//! reference the tests compare against.

pub mod brute;
pub mod bvh;
mod candidates;
pub mod grid;
pub mod kdtree;
pub mod octree;
mod query;
mod stats;

pub use query::{Accel, Counter, Hit, NoCount, PointHit, QueryStats, Recorder, Step, Traversal, WorkTotals};
pub use stats::AccelStats;
