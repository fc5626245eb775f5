//! Closest and any hit on the two-box nodes ([`TwoBoxBvh`]), as the GPU's `bvh2x` kernel
//! walks them: the binary traversal's decisions (same slab test, nearer child first, ties to
//! the first child, popped entries beyond the best hit skipped), so the same answers and the
//! same nodes visited and primitives tested, ray by ray. It also counts the memory work the
//! kernel reports, which is what the layout changes.

use glam::Vec2;

use super::binary::{SlabRay, boxed};
use crate::Primitive;
use crate::accel::bvh::two_box::{TwoBoxBvh, TwoBoxChild};
use crate::accel::bvh::{BvhAccel, MAX_DEPTH};
use crate::accel::{Hit, QueryStats};
use crate::geometry::Ray;

/// The work of one query on a GPU layout, as its kernel counts it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuWork {
    /// Nodes visited (inner nodes and leaves), as the binary traversal counts them.
    pub visited: u32,
    /// Primitives tested.
    pub tested: u32,
    /// Bytes of nodes read.
    pub node_bytes: u32,
    /// Fetches that wait on the one before: a node's (or a leaf's triangles') address is known
    /// only once its parent has been read.
    pub steps: u32,
}

impl<P: Primitive> BvhAccel<P> {
    /// Closest (or, with `any`, any) hit on `tree`, encoded from this accel's binary tree,
    /// and the work done.
    pub fn trace_two_box(&self, tree: &TwoBoxBvh, ray: &Ray, any: bool) -> (Option<Hit>, GpuWork) {
        if any { self.walk_two_box::<true>(tree, ray) } else { self.walk_two_box::<false>(tree, ray) }
    }

    fn walk_two_box<const ANY: bool>(&self, tree: &TwoBoxBvh, ray: &Ray) -> (Option<Hit>, GpuWork) {
        let mut work = GpuWork::default();
        if self.bvh.nodes.is_empty() || !ray.is_valid() {
            return (None, work);
        }
        let data = P::prepare(ray);
        let slab = SlabRay::new(ray);
        let t_min = ray.t_min;
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        let (t0, t1) = slab.test(&boxed(tree.bounds.min.into(), tree.bounds.max.into()), t_min, best_t);
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH];
        let mut sp = 0usize;
        let mut current = tree.root;
        let mut walking = t0 <= t1;
        while walking {
            work.visited += 1;
            work.steps += 1;
            match tree.decode(current) {
                TwoBoxChild::Leaf { first, count } => {
                    let mut stats = QueryStats::default();
                    let hit = self.test_leaf::<_, ANY>(first, count, &data, ray, &mut best_t, &mut best, &mut stats);
                    work.tested += stats.prims_tested;
                    if hit {
                        break;
                    }
                }
                TwoBoxChild::Inner(i) => {
                    let n = &tree.nodes[i as usize];
                    work.node_bytes += size_of_val(n) as u32;
                    let (l0, l1) = slab.test(&boxed(n.a_lo, n.a_hi), t_min, best_t);
                    let (r0, r1) = slab.test(&boxed(n.b_lo, n.b_hi), t_min, best_t);
                    match (l0 <= l1, r0 <= r1) {
                        (true, true) => {
                            let (near, far, far_t) =
                                if l0 <= r0 { (n.a_ref, n.b_ref, r0) } else { (n.b_ref, n.a_ref, l0) };
                            stack[sp] = (far, far_t);
                            sp += 1;
                            current = near;
                            continue;
                        }
                        (true, false) => {
                            current = n.a_ref;
                            continue;
                        }
                        (false, true) => {
                            current = n.b_ref;
                            continue;
                        }
                        (false, false) => {}
                    }
                }
            }
            // Pop the next child whose box starts before the best hit.
            walking = false;
            while sp > 0 {
                sp -= 1;
                let (r, t) = stack[sp];
                if t <= best_t {
                    current = r;
                    walking = true;
                    break;
                }
            }
        }
        (best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv }), work)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::accel::bvh::BuildParams;
    use crate::geometry::WatertightTriangle;
    use crate::mesh::scenes;
    use crate::workload;

    /// Same hits, nodes visited and primitives tested as the binary traversal, ray by ray, for
    /// closest and any hit; one fetch of 64 bytes per inner node instead of 32 + 64 in two.
    #[test]
    fn two_box_walk_is_the_binary_traversal() {
        for (mesh, leaf) in
            [(scenes::soup(4000, 0.2, 8), 4), (scenes::all_boxes_equal(200, 3), 8), (scenes::single_triangle(), 4)]
        {
            let (tris, ids) = mesh.triangles();
            let tris: Vec<_> = tris.into_iter().map(WatertightTriangle).collect();
            let accel = BvhAccel::build(&tris, &ids, &BuildParams { max_leaf_size: leaf, ..BuildParams::default() });
            let tree = TwoBoxBvh::new(accel.bvh()).unwrap();
            let rays = workload::random_rays(&mesh.vertex_bounds(), 2000, 4);
            let mut hits = 0;
            for ray in &rays {
                for any in [false, true] {
                    let (hit, work) = accel.trace_two_box(&tree, ray, any);
                    let mut stats = QueryStats::default();
                    let want = if any {
                        accel.any_hit_counted(ray, &mut stats)
                    } else {
                        accel.closest_hit_counted(ray, &mut stats)
                    };
                    assert_eq!(hit, want, "{} {ray:?} any {any}", mesh.name);
                    assert_eq!((work.visited, work.tested), (stats.nodes_visited, stats.prims_tested), "{ray:?}");
                    hits += hit.is_some() as u32;
                }
            }
            assert!(hits > 0, "{}: the rays hit", mesh.name);
        }
    }
}
