//! Where a traversal reports its work: one set of hooks, each naming the node, primitive or
//! cell it concerns and the numbers it decided on (slab interval, distance, cull reason).
//! [`QueryStats`] keeps counts, [`NoCount`] nothing (its empty inline hooks compile away, so a
//! query with counters off pays nothing), and [`super::Recorder`] every step in order.

use serde::Serialize;

use super::grid::CellVisit;

/// A node of a structure, named with its layout, so a list of steps reads on its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeRef {
    /// Node `i` of a binary BVH (depth-first order).
    Bvh(u32),
    /// The root of a wide (four- or eight-wide) BVH layout (no slot holds it).
    WideRoot,
    /// The child held in slot `lane` of wide node `node`: its box lives in that node.
    WideSlot {
        /// The wide node.
        node: u32,
        /// Which of its slots.
        lane: u8,
    },
    /// Node `i` of a k-d tree.
    Kd(u32),
    /// Node `i` of an octree.
    Octree(u32),
    /// A grid cell (point queries search cells like nodes).
    Cell([u32; 3]),
}

impl std::fmt::Display for NodeRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            NodeRef::Bvh(i) => write!(f, "node {i}"),
            NodeRef::WideRoot => write!(f, "root"),
            NodeRef::WideSlot { node, lane } => write!(f, "node {node} slot {lane}"),
            NodeRef::Kd(i) => write!(f, "k-d node {i}"),
            NodeRef::Octree(i) => write!(f, "octree node {i}"),
            NodeRef::Cell([x, y, z]) => write!(f, "cell ({x}, {y}, {z})"),
        }
    }
}

/// Why a node was not entered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cull {
    /// The ray misses its box (it leaves one slab before it enters another).
    Missed,
    /// The ray enters its box at `enter`, beyond the best hit so far (`best`): pruned.
    Beyond {
        /// Entry distance of the box.
        enter: f32,
        /// Best hit when the node came up.
        best: f32,
    },
    /// Point query: its box is `d2` away (squared), no nearer than the best point so far.
    Farther {
        /// Squared distance to the box.
        d2: f32,
        /// Best squared distance when the node came up.
        best: f32,
    },
}

impl Cull {
    /// The reason a slab test clipped to `[t_min, best]` failed (`enter > exit`): entered beyond
    /// the best hit, else a plain miss.
    #[inline(always)]
    pub fn of_slab(enter: f32, best: f32) -> Self {
        if enter > best { Cull::Beyond { enter, best } } else { Cull::Missed }
    }
}

/// Why a query ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// Any-hit query: the first hit found ends it.
    AnyHit,
    /// The hit at `t` lies inside the leaf or cell just searched (`t ≤ exit`), and every
    /// earlier stretch of the ray was searched: nothing left can be nearer.
    HitInside {
        /// The hit.
        t: f32,
        /// Exit distance of the leaf or cell.
        exit: f32,
    },
    /// Nothing left to visit.
    Exhausted,
}

/// The hooks a traversal calls. Every hook names what it concerns; [`QueryStats`] counts
/// nodes, boxes, primitives, cells and repeats from them.
pub trait Counter {
    /// True for counters that keep steps: traversals skip per-lane bookkeeping otherwise.
    const RECORDS: bool = false;
    /// A ray's slab test of `node`'s box, clipped to `[t_min, best hit]`: inside over
    /// `[enter, exit]`, a miss when `enter > exit`.
    fn box_test(&mut self, node: NodeRef, enter: f32, exit: f32);
    /// A point query measured `node`'s box: squared distance `d2`.
    fn box_distance(&mut self, node: NodeRef, d2: f32);
    /// `node` was entered: its children or primitives are examined next. `[enter, exit]` is the
    /// stretch of the ray searched in it where the traversal tracks one (k-d tree: both;
    /// BVH and octree: the entry, exit NaN); for point queries `enter` is the squared
    /// distance to its box. A grid cell entered by a point query counts as a cell.
    fn visit(&mut self, node: NodeRef, enter: f32, exit: f32);
    /// k-d tree inner node `node`: the plane is crossed at `t_plane`; child `near` is searched
    /// first, `far` is pushed for later (`None`: the ray's stretch never reaches it).
    fn split(&mut self, node: u32, t_plane: f32, near: u32, far: Option<u32>);
    /// `node` came up and was not entered.
    fn cull(&mut self, node: NodeRef, why: Cull);
    /// The ray was tested against the primitive in `slot` of the structure's own array:
    /// `t` is the hit when it is nearer than the best so far.
    fn prim(&mut self, slot: u32, t: Option<f32>);
    /// A point query measured the primitive in `slot`: squared distance `d2`.
    fn prim_distance(&mut self, slot: u32, d2: f32);
    /// The primitive in `slot` was already tested by this query (mailbox): skipped.
    fn repeat(&mut self, slot: u32);
    /// The grid walk entered a cell.
    fn cell(&mut self, visit: &CellVisit);
    /// The query ended.
    fn stop(&mut self, why: Stop);
}

/// Work done by one query (or summed over many).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct QueryStats {
    /// Nodes (BVH, k-d tree, octree) whose contents were examined.
    pub nodes_visited: u32,
    /// Bounding boxes tested against the ray (or measured against the point).
    pub boxes_tested: u32,
    /// Primitive intersection (or closest-point) tests.
    pub prims_tested: u32,
    /// Grid cells walked.
    pub cells_walked: u32,
    /// Primitive tests skipped because the primitive was already tested (mailboxing).
    pub duplicates_skipped: u32,
}

impl std::ops::AddAssign for QueryStats {
    fn add_assign(&mut self, o: Self) {
        self.nodes_visited += o.nodes_visited;
        self.boxes_tested += o.boxes_tested;
        self.prims_tested += o.prims_tested;
        self.cells_walked += o.cells_walked;
        self.duplicates_skipped += o.duplicates_skipped;
    }
}

impl Counter for QueryStats {
    #[inline(always)]
    fn box_test(&mut self, _: NodeRef, _: f32, _: f32) {
        self.boxes_tested += 1;
    }
    #[inline(always)]
    fn box_distance(&mut self, _: NodeRef, _: f32) {
        self.boxes_tested += 1;
    }
    #[inline(always)]
    fn visit(&mut self, node: NodeRef, _: f32, _: f32) {
        match node {
            NodeRef::Cell(_) => self.cells_walked += 1,
            _ => self.nodes_visited += 1,
        }
    }
    #[inline(always)]
    fn split(&mut self, _: u32, _: f32, _: u32, _: Option<u32>) {}
    #[inline(always)]
    fn cull(&mut self, _: NodeRef, _: Cull) {}
    #[inline(always)]
    fn prim(&mut self, _: u32, _: Option<f32>) {
        self.prims_tested += 1;
    }
    #[inline(always)]
    fn prim_distance(&mut self, _: u32, _: f32) {
        self.prims_tested += 1;
    }
    #[inline(always)]
    fn repeat(&mut self, _: u32) {
        self.duplicates_skipped += 1;
    }
    #[inline(always)]
    fn cell(&mut self, _: &CellVisit) {
        self.cells_walked += 1;
    }
    #[inline(always)]
    fn stop(&mut self, _: Stop) {}
}

/// The counter that counts nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoCount;

impl Counter for NoCount {
    #[inline(always)]
    fn box_test(&mut self, _: NodeRef, _: f32, _: f32) {}
    #[inline(always)]
    fn box_distance(&mut self, _: NodeRef, _: f32) {}
    #[inline(always)]
    fn visit(&mut self, _: NodeRef, _: f32, _: f32) {}
    #[inline(always)]
    fn split(&mut self, _: u32, _: f32, _: u32, _: Option<u32>) {}
    #[inline(always)]
    fn cull(&mut self, _: NodeRef, _: Cull) {}
    #[inline(always)]
    fn prim(&mut self, _: u32, _: Option<f32>) {}
    #[inline(always)]
    fn prim_distance(&mut self, _: u32, _: f32) {}
    #[inline(always)]
    fn repeat(&mut self, _: u32) {}
    #[inline(always)]
    fn cell(&mut self, _: &CellVisit) {}
    #[inline(always)]
    fn stop(&mut self, _: Stop) {}
}

/// More queries added to the totals (how [`WorkTotals::of`] sums, and how a caller adds a
/// batch at a time).
impl<'a> Extend<&'a QueryStats> for WorkTotals {
    fn extend<I: IntoIterator<Item = &'a QueryStats>>(&mut self, stats: I) {
        for s in stats {
            self.queries += 1;
            self.nodes_visited += s.nodes_visited as u64;
            self.boxes_tested += s.boxes_tested as u64;
            self.prims_tested += s.prims_tested as u64;
            self.cells_walked += s.cells_walked as u64;
            self.duplicates_skipped += s.duplicates_skipped as u64;
        }
    }
}

/// Work summed over many queries, in 64 bits (per-query counts are 32-bit; a million
/// brute-force queries on a large mesh overflow that).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct WorkTotals {
    /// Queries summed.
    pub queries: u64,
    /// Nodes visited.
    pub nodes_visited: u64,
    /// Boxes tested.
    pub boxes_tested: u64,
    /// Primitives tested.
    pub prims_tested: u64,
    /// Cells walked.
    pub cells_walked: u64,
    /// Repeated tests skipped.
    pub duplicates_skipped: u64,
}

impl WorkTotals {
    /// Totals of these per-query counts.
    pub fn of<'a>(stats: impl IntoIterator<Item = &'a QueryStats>) -> Self {
        let mut t = Self::default();
        t.extend(stats);
        t
    }

    /// Every counted step: nodes, boxes, primitives, cells and skipped repeats.
    pub fn steps(&self) -> u64 {
        self.nodes_visited + self.boxes_tested + self.prims_tested + self.cells_walked + self.duplicates_skipped
    }

    /// `total / queries` (0 for no queries).
    pub fn mean(&self, total: u64) -> f64 {
        if self.queries == 0 { 0.0 } else { total as f64 / self.queries as f64 }
    }
}
