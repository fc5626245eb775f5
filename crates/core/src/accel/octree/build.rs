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

/// Fold the axes along which a split separates nothing: for axis bit `a`, when every octant
/// `k` without `a` lists exactly what its partner `k | a` lists, `k` takes both halves' box and
/// all of them, and `k | a` stays empty (it keeps its octant's box). Returns the folded bits.
///
/// Without this a flat mesh (every triangle on the midplane of its normal axis) lists each
/// triangle in both halves at every level: references and the walk of a ray in the plane grow
/// as 2^depth (a 16x16 quad grid: 389 references per triangle, 2,700 nodes per ray).
fn fold_inseparable_axes(lists: &mut [Vec<u32>; 8], boxes: &mut [Aabb; 8]) -> u8 {
    let mut folded = 0u8;
    for bit in [1usize, 2, 4] {
        if (0..8).filter(|k| k & bit == 0).all(|k| lists[k] == lists[k | bit]) {
            for k in (0..8).filter(|k| k & bit == 0) {
                if !lists[k].is_empty() {
                    lists[k | bit].clear();
                    boxes[k] = boxes[k].union(boxes[k | bit]);
                }
            }
            folded |= bit as u8;
        }
    }
    folded
}

impl<P: Primitive> Octree<P> {
    /// Build over `prims`, reported with the ids `ids` (same length).
    ///
    /// Besides the leaf size and depth limit, a node stays a leaf when splitting would leave two
    /// or more children with all of its primitives (no separation: many triangles crossing one
    /// point, or identical boxes), which keeps such inputs from multiplying references. An axis
    /// along which the split separates nothing (a flat mesh's normal axis) is folded, see
    /// `fold_inseparable_axes`.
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
        let children = (splittable && self.duplicates <= budget).then(|| {
            let mut lists: [Vec<u32>; 8] = Default::default();
            let mut boxes = [Aabb::EMPTY; 8];
            for (k, (list, b)) in lists.iter_mut().zip(&mut boxes).enumerate() {
                *b = octant(&bounds, k);
                let test = padded(b);
                list.extend(items.iter().copied().filter(|&i| self.prims[i as usize].overlaps(&test)));
            }
            let folded = fold_inseparable_axes(&mut lists, &mut boxes);
            (lists, boxes, folded)
        });
        match children {
            // Two children with every primitive means the split only duplicates (triangles
            // crossing one point, identical boxes): stop, as when no axis separates anything.
            // One such child is progress, since its box is at most half of this one (a cluster
            // inside one octant, or a flat mesh's node folded along its normal).
            Some((lists, boxes, folded))
                if folded != 0b111 && lists.iter().filter(|c| c.len() == items.len()).count() < 2 =>
            {
                self.duplicates += lists.iter().map(Vec::len).sum::<usize>().saturating_sub(items.len()) as u64;
                let first = self.nodes.len();
                self.nodes.extend([OctNode::default(); 8]);
                let node = &mut self.nodes[at];
                node.index = first as u32;
                node.count = OctNode::INNER;
                for (k, (child, b)) in lists.into_iter().zip(boxes).enumerate() {
                    self.build_node(first + k, b, child, depth + 1, leaf_size, max_depth);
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

    #[test]
    fn a_flat_mesh_is_not_split_along_its_normal() {
        // 512 triangles in the plane y = 0: splitting y separates nothing, so it is folded and
        // each triangle is listed in a dozen leaves (its grid-aligned edges lie on the cut
        // planes), not in 389 as when every level doubled them.
        let flat = scenes::flat_grid(16);
        let (tris, ids) = flat.triangles();
        let tree = Octree::build(&tris, &ids, &OctreeParams::default());
        let stats = tree.stats();
        assert!(stats.primitive_references <= 16 * tris.len(), "{} references", stats.primitive_references);
        let brute = BruteForce::new(tris.clone(), ids.clone());
        let c = flat.vertex_bounds().centroid();
        for d in [glam::Vec3::X, glam::Vec3::NEG_Z, glam::Vec3::new(1.0, 0.0, 0.3), glam::Vec3::new(0.3, 1.0, 0.2)] {
            let ray = Ray::new(c - 10.0 * d, d);
            let (hit, work) = tree.closest_hits_counted(std::slice::from_ref(&ray)).remove(0);
            assert_eq!(hit.map(|h| h.t), brute.closest_hit(&ray).map(|h| h.t), "{d}");
            // A ray in the plane (here along a grid line, touching the cells on both sides)
            // walked 2,729 nodes before the fold, 249 after.
            assert!(work.nodes_visited < 400, "{d}: {work:?}");
        }
    }
}
