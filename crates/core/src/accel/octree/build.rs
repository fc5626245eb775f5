use std::time::Instant;

use glam::Vec3;

use super::{OctNode, Octree, OctreeParams};
use crate::Primitive;
use crate::geometry::Aabb;

/// The box of octant `k` of `b` (bit 0: upper x, bit 1: upper y, bit 2: upper z).
pub(super) fn octant(b: &Aabb, k: usize) -> Aabb {
    let c = b.centroid();
    let pick = |bit: usize, lo: f32, mid: f32, hi: f32| if k & bit != 0 { (mid, hi) } else { (lo, mid) };
    let (x0, x1) = pick(1, b.min.x, c.x, b.max.x);
    let (y0, y1) = pick(2, b.min.y, c.y, b.max.y);
    let (z0, z1) = pick(4, b.min.z, c.z, b.max.z);
    Aabb::new(Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1))
}

/// A box grown by a millionth of its size: primitives on a boundary go to both sides, so the
/// traversal's rounding cannot slip between cells.
fn padded(b: &Aabb) -> Aabb {
    let pad = b.extent() * 1e-6 + Vec3::splat(f32::MIN_POSITIVE);
    Aabb::new(b.min - pad, b.max + pad)
}

impl<P: Primitive> Octree<P> {
    /// Build over `prims`, reported with the ids `ids` (same length).
    ///
    /// Besides the leaf size and depth limit, a node stays a leaf when splitting would leave two
    /// or more children with all of its primitives (no separation: many triangles crossing one
    /// point, or identical boxes), which keeps such inputs from multiplying references.
    pub fn build(prims: &[P], ids: &[u32], params: &OctreeParams) -> Self {
        assert_eq!(prims.len(), ids.len(), "one id per primitive");
        let start = Instant::now();
        let n = prims.len();
        let max_depth = params
            .max_depth
            .unwrap_or_else(|| (8.0 + 1.3 * (n.max(1) as f64).log2()).round() as usize)
            .min(super::MAX_DEPTH);
        let mut tree = Octree {
            nodes: Vec::new(),
            refs: Vec::new(),
            prims: prims.to_vec(),
            ids: ids.to_vec(),
            depth: 0,
            build_time: Default::default(),
            duplicates: 0,
            stopped_by_budget: 0,
        };
        if n > 0 {
            let bounds = prims.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bounds()));
            tree.nodes.push(OctNode::default());
            let all: Vec<u32> = (0..n as u32).collect();
            tree.build_node(0, bounds, all, 0, params.leaf_size.max(1), max_depth);
        }
        tree.build_time = start.elapsed();
        tree
    }

    fn build_node(
        &mut self,
        at: usize,
        bounds: Aabb,
        items: Vec<u32>,
        depth: usize,
        leaf_size: usize,
        max_depth: usize,
    ) {
        self.depth = self.depth.max(depth);
        let node = &mut self.nodes[at];
        node.min = bounds.min.to_array();
        node.max = bounds.max.to_array();
        let splittable = items.len() > leaf_size && depth < max_depth;
        let budget = super::REFS_PER_PRIMITIVE * self.prims.len() as u64 + super::REF_SLACK;
        if splittable && self.duplicates > budget {
            self.stopped_by_budget += 1;
        }
        let children: Option<Vec<Vec<u32>>> = (splittable && self.duplicates <= budget).then(|| {
            (0..8)
                .map(|k| {
                    let b = padded(&octant(&bounds, k));
                    items.iter().copied().filter(|&i| self.prims[i as usize].overlaps(&b)).collect()
                })
                .collect()
        });
        match children {
            // Two children with every primitive means the split only duplicates (triangles
            // crossing one point, identical boxes): stop. One such child is progress, since
            // its box is an eighth of this one (a cluster inside one octant).
            Some(children) if children.iter().filter(|c| c.len() == items.len()).count() < 2 => {
                self.duplicates += children.iter().map(Vec::len).sum::<usize>().saturating_sub(items.len()) as u64;
                let first = self.nodes.len();
                self.nodes.extend([OctNode::default(); 8]);
                let node = &mut self.nodes[at];
                node.index = first as u32;
                node.count = OctNode::INNER;
                for (k, child) in children.into_iter().enumerate() {
                    self.build_node(first + k, octant(&bounds, k), child, depth + 1, leaf_size, max_depth);
                }
            }
            _ => {
                let node = &mut self.nodes[at];
                node.index = self.refs.len() as u32;
                node.count = items.len() as u32;
                self.refs.extend(items);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::accel::brute::BruteForce;
    use crate::geometry::Ray;
    use crate::mesh::scenes;

    #[test]
    fn large_crossing_triangles_stay_within_the_reference_budget() {
        // 4,000 triangles as large as the scene, all crossing each other: every split lists
        // most of them in most octants.
        let big = scenes::soup(4000, 1.0, 21);
        let (tris, ids) = big.triangles();
        let n = tris.len() as u64;
        let tree = Octree::build(&tris, &ids, &OctreeParams::default());
        let stats = tree.stats();
        // The last split before the budget can add at most 7 copies of its node's primitives.
        assert!(
            stats.primitive_references as u64
                <= (crate::accel::octree::REFS_PER_PRIMITIVE + 8) * n + crate::accel::octree::REF_SLACK
        );
        assert!(tree.stopped_by_budget > 0 && stats.notes[0].contains("budget"), "{:?}", stats.notes);
        let brute = BruteForce::new(tris.clone(), ids.clone());
        for k in 0..200 {
            let f = k as f32 / 200.0;
            let origin = glam::Vec3::new(-1.0, 0.3 + f, 2.0);
            let ray = Ray::new(origin, glam::Vec3::new(0.5 + f, (f * 5.0).fract(), 0.5) - origin);
            assert_eq!(tree.closest_hit(&ray).map(|h| h.t), brute.closest_hit(&ray).map(|h| h.t), "ray {k}");
        }
        let soup = scenes::soup(2000, 0.05, 22);
        let (tris, ids) = soup.triangles();
        assert_eq!(Octree::build(&tris, &ids, &OctreeParams::default()).stopped_by_budget, 0);
    }
}
