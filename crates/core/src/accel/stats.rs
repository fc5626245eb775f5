use serde::Serialize;

/// Statistics of a built structure, the same fields for every kind (those that do not apply
/// stay zero or `None`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AccelStats {
    /// Short name (`bvh-sah`, …).
    pub accel: String,
    /// Memory layout queries traverse (`bvh2`, `bvh4`, or the structure's own).
    pub layout: String,
    /// Primitives held.
    pub primitives: usize,
    /// All nodes (or cells), leaves included.
    pub nodes: usize,
    /// Leaves (or non-empty cells).
    pub leaves: usize,
    /// Leaves (or cells) holding no primitive.
    pub empty_leaves: usize,
    /// Longest root-to-leaf path, counted in edges (a single leaf has depth 0).
    pub depth: usize,
    /// Primitive references stored in leaves (more than `primitives` when they are duplicated).
    pub primitive_references: usize,
    /// Bytes of the structure's arrays (nodes, index lists, primitives).
    pub memory_bytes: usize,
    /// Surface-area-heuristic cost of the tree (MacDonald & Booth 1990), where it applies.
    pub sah_cost: Option<f64>,
    /// `leaf_size_histogram[k]` = number of leaves holding `k` primitives.
    pub leaf_size_histogram: Vec<usize>,
    /// Wall time of the build in milliseconds.
    pub build_ms: f64,
    /// What the build changed from what was asked, and why (a budget met), in sentences.
    pub notes: Vec<String>,
}

impl AccelStats {
    /// Count a leaf (or cell) holding `count` primitives: leaves, empty leaves and the
    /// leaf-size histogram.
    pub fn add_leaf(&mut self, count: usize) {
        self.leaves += 1;
        self.empty_leaves += (count == 0) as usize;
        if self.leaf_size_histogram.len() <= count {
            self.leaf_size_histogram.resize(count + 1, 0);
        }
        self.leaf_size_histogram[count] += 1;
    }
}
