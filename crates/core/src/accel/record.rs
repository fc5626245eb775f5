//! Recording one query step by step, for showing what it did (the viewer's ray inspector and
//! its explanations in `explain.rs`).

use super::counter::{Counter, Cull, NodeRef, QueryStats, Stop};
use super::grid::CellVisit;

/// One step of a recorded query, in the order the traversal took it; the fields are those of
/// the [`Counter`] hook that made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// [`Counter::box_test`].
    Box {
        /// The node whose box was tested.
        node: NodeRef,
        /// Entry distance, clipped to the ray's `t_min`.
        enter: f32,
        /// Exit distance, clipped to the best hit so far.
        exit: f32,
    },
    /// [`Counter::box_distance`].
    BoxDistance {
        /// The node whose box was measured.
        node: NodeRef,
        /// Squared distance from the query point.
        d2: f32,
    },
    /// [`Counter::visit`].
    Visit {
        /// The node entered.
        node: NodeRef,
        /// Entry distance (squared distance for points).
        enter: f32,
        /// Exit distance, NaN where the traversal does not track it.
        exit: f32,
    },
    /// [`Counter::split`].
    Split {
        /// The k-d inner node.
        node: u32,
        /// Where the ray crosses its plane.
        t_plane: f32,
        /// The child searched first.
        near: u32,
        /// The child pushed for later, if the ray reaches it.
        far: Option<u32>,
    },
    /// [`Counter::cull`].
    Cull {
        /// The node not entered.
        node: NodeRef,
        /// Why.
        why: Cull,
    },
    /// [`Counter::prim`].
    Prim {
        /// Slot in the structure's primitive array.
        slot: u32,
        /// The hit, when nearer than the best so far.
        t: Option<f32>,
    },
    /// [`Counter::prim_distance`].
    PrimDistance {
        /// Slot in the structure's primitive array.
        slot: u32,
        /// Squared distance from the query point.
        d2: f32,
    },
    /// [`Counter::repeat`].
    Repeat {
        /// Slot of the primitive skipped.
        slot: u32,
    },
    /// [`Counter::cell`].
    Cell(CellVisit),
    /// [`Counter::stop`].
    Stop(Stop),
}

/// A counter that records every step. Its counts equal those of [`QueryStats`] for the same
/// query (it counts through the same hooks).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    /// The counts.
    pub stats: QueryStats,
    /// The steps, in order.
    pub steps: Vec<Step>,
}

impl Counter for Recorder {
    const RECORDS: bool = true;
    fn box_test(&mut self, node: NodeRef, enter: f32, exit: f32) {
        self.stats.box_test(node, enter, exit);
        self.steps.push(Step::Box { node, enter, exit });
    }
    fn box_distance(&mut self, node: NodeRef, d2: f32) {
        self.stats.box_distance(node, d2);
        self.steps.push(Step::BoxDistance { node, d2 });
    }
    fn visit(&mut self, node: NodeRef, enter: f32, exit: f32) {
        self.stats.visit(node, enter, exit);
        self.steps.push(Step::Visit { node, enter, exit });
    }
    fn split(&mut self, node: u32, t_plane: f32, near: u32, far: Option<u32>) {
        self.steps.push(Step::Split { node, t_plane, near, far });
    }
    fn cull(&mut self, node: NodeRef, why: Cull) {
        self.steps.push(Step::Cull { node, why });
    }
    fn prim(&mut self, slot: u32, t: Option<f32>) {
        self.stats.prim(slot, t);
        self.steps.push(Step::Prim { slot, t });
    }
    fn prim_distance(&mut self, slot: u32, d2: f32) {
        self.stats.prim_distance(slot, d2);
        self.steps.push(Step::PrimDistance { slot, d2 });
    }
    fn repeat(&mut self, slot: u32) {
        self.stats.repeat(slot);
        self.steps.push(Step::Repeat { slot });
    }
    fn cell(&mut self, visit: &CellVisit) {
        self.stats.cell(visit);
        self.steps.push(Step::Cell(*visit));
    }
    fn stop(&mut self, why: Stop) {
        self.steps.push(Step::Stop(why));
    }
}
