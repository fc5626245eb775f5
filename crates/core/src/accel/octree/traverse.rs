//! Ray and point queries on the octree.
//!
//! Rays: at an inner node the eight children are slab-tested and the ones hit are visited
//! nearest entry first, each pushed with its entry distance; a node entered beyond the best hit
//! is skipped. Children do not overlap (but for the empty half of a folded axis), so once a
//! leaf yields a hit inside it every remaining node starts beyond it and the walk ends: the
//! "hit inside the node" rule, without discarding hits that lie in later cells. Points:
//! nearest-first by box distance.
//!
//! Empty leaves are neither tested nor visited, by rays or points: a surface leaves most
//! octants of a fine level empty (the bunny's primary rays visited 5.8 nodes each with them,
//! 3.9 without).

use glam::Vec3;

use super::{OctNode, Octree};
use crate::Primitive;
use crate::accel::candidates::{PointCandidates, RayCandidates};
use crate::accel::{AccelStats, Counter, Cull, Hit, NodeRef, PointHit, Stop, Traversal};
use crate::geometry::Ray;

const STACK: usize = super::TRAVERSAL_STACK;

/// Push the children with a key (entry distance, or squared distance for points) onto the
/// stack, largest key first, so that the smallest is popped next.
#[inline(always)]
fn push_nearest_last(stack: &mut [(u32, f32); STACK], sp: &mut usize, children: impl Iterator<Item = (u32, f32)>) {
    let mut sorted = [(0u32, 0.0f32); 8];
    let mut n = 0;
    for (child, key) in children {
        let mut j = n;
        while j > 0 && sorted[j - 1].1 < key {
            sorted[j] = sorted[j - 1];
            j -= 1;
        }
        sorted[j] = (child, key);
        n += 1;
    }
    stack[*sp..*sp + n].copy_from_slice(&sorted[..n]);
    *sp += n;
}

impl<P: Primitive> Octree<P> {
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        if self.nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let mut found = RayCandidates::new(&self.prims, ray);
        let (t0, t1) = self.nodes[0].bounds().slab_interval(ray.origin, ray.inv_direction, ray.t_min, ray.t_max);
        c.box_test(NodeRef::Octree(0), t0, t1);
        if t0 > t1 {
            c.cull(NodeRef::Octree(0), Cull::Missed);
            c.stop(Stop::Exhausted);
            return None;
        }
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, t0);
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (index, t_enter) = stack[sp];
            if t_enter > found.best_t {
                c.cull(NodeRef::Octree(index), Cull::Beyond { enter: t_enter, best: found.best_t });
                continue;
            }
            let node = &self.nodes[index as usize];
            c.visit(NodeRef::Octree(index), t_enter, f32::NAN);
            if node.is_leaf() {
                found.test(self.leaf_primitives(node), ray, ANY, c);
                if ANY && found.found() {
                    c.stop(Stop::AnyHit);
                    return found.into_hit(&self.ids);
                }
                continue;
            }
            // Slab-test the children; visit those hit nearest entry first.
            let best_t = found.best_t;
            let hits = (node.index..node.index + 8).filter_map(|child| {
                let n = &self.nodes[child as usize];
                if n.is_empty() {
                    return None; // nothing to find there
                }
                let b = n.bounds();
                let (enter, exit) = b.slab_interval(ray.origin, ray.inv_direction, ray.t_min, best_t);
                c.box_test(NodeRef::Octree(child), enter, exit);
                if enter > exit {
                    c.cull(NodeRef::Octree(child), Cull::of_slab(enter, best_t));
                }
                (enter <= exit).then_some((child, enter))
            });
            push_nearest_last(&mut stack, &mut sp, hits);
        }
        c.stop(Stop::Exhausted);
        found.into_hit(&self.ids)
    }
}

impl<P: Primitive> Traversal for Octree<P> {
    fn label(&self) -> &str {
        "octree"
    }

    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, ANY>(ray, c)
    }

    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        if self.nodes.is_empty() || !p.is_finite() {
            return None;
        }
        let mut found = PointCandidates::new(&self.prims);
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, self.nodes[0].bounds().distance_squared(p));
        c.box_distance(NodeRef::Octree(0), stack[0].1);
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (index, d2) = stack[sp];
            if d2 >= found.best_d2 {
                c.cull(NodeRef::Octree(index), Cull::Farther { d2, best: found.best_d2 });
                continue;
            }
            let node = &self.nodes[index as usize];
            c.visit(NodeRef::Octree(index), d2, f32::NAN);
            if node.is_leaf() {
                found.test(self.leaf_primitives(node), p, c);
                continue;
            }
            let best_d2 = found.best_d2;
            let near = (node.index..node.index + 8).filter_map(|child| {
                let n = &self.nodes[child as usize];
                if n.is_empty() {
                    return None;
                }
                let d2 = n.bounds().distance_squared(p);
                c.box_distance(NodeRef::Octree(child), d2);
                if d2 >= best_d2 {
                    c.cull(NodeRef::Octree(child), Cull::Farther { d2, best: best_d2 });
                }
                (d2 < best_d2).then_some((child, d2))
            });
            push_nearest_last(&mut stack, &mut sp, near);
        }
        c.stop(Stop::Exhausted);
        found.into_hit(&self.ids, p)
    }

    fn structure_stats(&self) -> AccelStats {
        let mut s = AccelStats {
            accel: "octree".into(),
            layout: "octree".into(),
            primitives: self.prims.len(),
            nodes: self.nodes.len(),
            depth: self.depth,
            primitive_references: self.refs.len(),
            memory_bytes: self.nodes.len() * size_of::<OctNode>()
                + 4 * self.refs.len()
                + self.prims.len() * (size_of::<P>() + 4),
            build_ms: self.build_time.as_secs_f64() * 1e3,
            ..Default::default()
        };
        for node in self.nodes.iter().filter(|n| n.is_leaf()) {
            s.add_leaf(node.count as usize);
        }
        if self.stopped_by_budget > 0 {
            s.notes.push(format!(
                "octree: {} nodes left unsplit, the build having listed its budget of {} references per primitive",
                self.stopped_by_budget,
                super::REFS_PER_PRIMITIVE
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::accel::brute::BruteForce;
    use crate::accel::octree::OctreeParams;
    use crate::accel::{Accel, Recorder, Step};
    use crate::mesh::scenes;

    /// No query tests, measures or visits an empty leaf, and the answers are brute force's:
    /// a surface leaves most octants around it empty.
    #[test]
    fn empty_leaves_are_never_touched() {
        let (tris, ids) = scenes::sphere(24, 48, 1.0, 0.1, 5).triangles();
        let tree = Octree::build(&tris, &ids, &OctreeParams::default());
        let empty = |node: &NodeRef| matches!(node, NodeRef::Octree(i) if tree.nodes[*i as usize].is_empty());
        assert!(tree.nodes.iter().filter(|n| n.is_empty()).count() > 100, "the scene must have empty leaves");
        let brute = BruteForce::new(tris.clone(), ids.clone());
        let (mut hits, mut steps) = (0, 0);
        for k in 0..300 {
            let f = k as f32 / 300.0;
            let origin = Vec3::new(-2.0, (f * 7.0).fract() * 2.0 - 1.0, (f * 3.0).fract() * 2.0 - 1.0);
            let ray = Ray::new(origin, Vec3::new(1.0, f - 0.5, (f * 11.0).fract() - 0.5));
            let mut rec = Recorder::default();
            let hit = tree.ray_query::<_, false>(&ray, &mut rec);
            assert_eq!(hit.map(|h| h.t), brute.closest_hit(&ray).map(|h| h.t), "ray {k}");
            hits += hit.is_some() as usize;
            let p = origin + 1.5 * Vec3::X;
            let mut points = Recorder::default();
            let near = tree.closest_point_with(p, &mut points);
            assert_eq!(near.map(|h| h.distance), brute.closest_point(p).map(|h| h.distance), "point {k}");
            for step in rec.steps.iter().chain(&points.steps) {
                steps += 1;
                if let Step::Box { node, .. } | Step::BoxDistance { node, .. } | Step::Visit { node, .. } = step {
                    assert!(!empty(node), "ray {k} touched an empty leaf: {step:?}");
                }
            }
        }
        assert!(hits > 30 && steps > 10_000, "{hits} hits, {steps} steps");
    }
}
