//! Closest and any hit on the compressed wide BVH ([`CwBvh`]), as the GPU's `cwbvh` kernel
//! walks it (Ylitie et al. 2017, Algorithm 1 without triangle postponing): a node group is a
//! node's inner children not yet visited (a bit each, in the top byte) and a triangle group
//! its leaves' triangles hit by the ray (a bit each, low 24 bits). Children are taken in
//! octant order, not sorted by distance, and a group on the stack is not culled again when
//! popped: its nodes are fetched and their children tested against the best hit then. Same
//! answers as every BVH traversal; the counters are this walk's own, and the kernel's.

use glam::Vec2;

use super::binary::{SlabRay, boxed};
use super::two_box::GpuWork;
use crate::Primitive;
use crate::accel::Hit;
use crate::accel::bvh::BvhAccel;
use crate::accel::bvh::cwbvh::{CW_STACK, CwBvh};
use crate::geometry::Ray;

/// The ray's octant as the slots are ordered: bit 2 for a negative x direction, 1 y, 0 z.
pub fn octant(ray: &Ray) -> u32 {
    let d = ray.direction;
    (u32::from(d.x < 0.0) << 2) | (u32::from(d.y < 0.0) << 1) | u32::from(d.z < 0.0)
}

impl<P: Primitive> BvhAccel<P> {
    /// Closest (or, with `any`, any) hit on `tree`, encoded from this accel's eight-wide
    /// collapse, and the work done.
    pub fn trace_cwbvh(&self, tree: &CwBvh, ray: &Ray, any: bool) -> (Option<Hit>, GpuWork) {
        if any { self.walk_cwbvh::<true>(tree, ray) } else { self.walk_cwbvh::<false>(tree, ray) }
    }

    fn walk_cwbvh<const ANY: bool>(&self, tree: &CwBvh, ray: &Ray) -> (Option<Hit>, GpuWork) {
        let mut work = GpuWork::default();
        if tree.nodes.is_empty() || !ray.is_valid() {
            return (None, work);
        }
        let data = P::prepare(ray);
        let slab = SlabRay::new(ray);
        let inv_octant = 7 - octant(ray);
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        let (t0, t1) = slab.test(&boxed(tree.bounds.min.into(), tree.bounds.max.into()), ray.t_min, best_t);
        if t0 > t1 {
            return (None, work);
        }
        let mut stack = [(0u32, 0u32); CW_STACK];
        let mut sp = 0usize;
        // (first node, hit bits << 24 | imask): the root alone, as slot 7 of a group.
        let mut group = (0u32, 0x8000_0000u32);
        loop {
            let mut triangles = (0u32, 0u32);
            if group.1 & 0xff00_0000 != 0 {
                let bit = 31 - group.1.leading_zeros();
                group.1 &= !(1 << bit);
                let slot = (bit - 24) ^ inv_octant;
                let index = group.0 + (group.1 & 0xff & ((1 << slot) - 1)).count_ones();
                if group.1 & 0xff00_0000 != 0 {
                    stack[sp] = group;
                    sp += 1;
                }
                let node = &tree.nodes[index as usize];
                work.visited += 1;
                work.steps += 1;
                work.node_bytes += size_of_val(node) as u32;
                let (mut inner, mut leaves) = (0u32, 0u32);
                for s in 0..8 {
                    let meta = node.meta[s] as u32;
                    if meta == 0 {
                        continue;
                    }
                    let (lo, hi) = node.child_box(s);
                    let (t0, t1) = slab.test(&boxed(lo, hi), ray.t_min, best_t);
                    if t0 > t1 {
                        continue;
                    }
                    if node.imask & (1 << s) != 0 {
                        inner |= 1 << (24 + (s as u32 ^ inv_octant));
                    } else {
                        leaves |= (meta >> 5) << (meta & 31);
                    }
                }
                group = (node.child_base, inner | node.imask as u32);
                triangles = (node.tri_base, leaves);
            }
            while triangles.1 != 0 {
                let k = triangles.0 + triangles.1.trailing_zeros();
                triangles.1 &= triangles.1 - 1;
                let slot = tree.order[k as usize] as usize;
                work.tested += 1;
                if let Some((t, uv)) = self.prims[slot].intersect(&data, ray, best_t) {
                    best_t = t;
                    best = Some((slot, uv));
                    if ANY {
                        return (Some(Hit { t, prim: self.ids[slot], uv }), work);
                    }
                }
            }
            if group.1 & 0xff00_0000 == 0 {
                if sp == 0 {
                    break;
                }
                sp -= 1;
                group = stack[sp];
            }
        }
        (best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv }), work)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::BuildParams;
    use crate::accel::{Accel, QueryStats};
    use crate::geometry::WatertightTriangle;
    use crate::mesh::scenes;
    use crate::workload;

    /// Same answers as the binary traversal (same t; the same primitive but for ties), and
    /// fewer node fetches (but on one triangle: one fetch each way), with leaves that fit a
    /// slot or are cut to fit.
    #[test]
    fn cwbvh_walk_answers_as_the_binary_traversal() {
        for (mesh, leaf) in [
            (scenes::soup(4000, 0.2, 8), 4),
            (scenes::soup(3000, 0.5, 9), 16),
            (scenes::all_boxes_equal(200, 3), 8),
            (scenes::single_triangle(), 4),
        ] {
            let (tris, ids) = mesh.triangles();
            let tris: Vec<_> = tris.into_iter().map(WatertightTriangle).collect();
            let accel = BvhAccel::build(&tris, &ids, &BuildParams { max_leaf_size: leaf, ..BuildParams::default() });
            let bounds: Vec<_> = accel.primitives().iter().map(Primitive::bounds).collect();
            let tree = CwBvh::new(accel.bvh(), &bounds).unwrap();
            let mut sorted = tree.order.clone();
            sorted.sort_unstable();
            assert!(sorted.iter().copied().eq(0..tris.len() as u32), "{}: each triangle once", mesh.name);
            let rays = workload::random_rays(&mesh.vertex_bounds(), 2000, 4);
            let (mut hits, mut fetched, mut binary) = (0, 0, 0);
            for ray in &rays {
                for any in [false, true] {
                    let (hit, work) = accel.trace_cwbvh(&tree, ray, any);
                    let mut stats = QueryStats::default();
                    let want = if any {
                        accel.any_hit_counted(ray, &mut stats)
                    } else {
                        accel.closest_hit_counted(ray, &mut stats)
                    };
                    assert_eq!(hit.is_some(), want.is_some(), "{} {ray:?} any {any}", mesh.name);
                    if let (Some(h), Some(w), false) = (hit, want, any) {
                        assert_eq!(h.t, w.t, "{} {ray:?}", mesh.name);
                    }
                    hits += hit.is_some() as u32;
                    fetched += work.visited;
                    binary += stats.nodes_visited;
                }
            }
            assert!(hits > 0, "{}: the rays hit", mesh.name);
            assert!(fetched < binary || tris.len() == 1, "{}: {fetched} cwbvh nodes vs {binary} binary", mesh.name);
        }
    }
}
