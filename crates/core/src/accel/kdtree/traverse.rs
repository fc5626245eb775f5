//! Queries on the k-d tree.
//!
//! Rays: the classic front-to-back walk with a stack of (node, t_near, t_far) (Jansen 1986;
//! pbrt's `KdTreeAggregate`). At an inner node the child on the origin's side of the plane is
//! visited first over `[t_near, min(t_plane, t_far)]` and the other is pushed for
//! `[t_plane, t_far]`. A hit found in a leaf ends the walk when it lies inside the leaf's
//! interval (every earlier stretch of the ray was searched); hits beyond it are kept, so a
//! primitive listed in several leaves is tested once (mailbox). Points: nearest-first by the
//! distance to the child boxes, computed from the split planes on the way down.

use glam::Vec3;

use super::{KdNode, KdSplit, KdTree};
use crate::Primitive;
use crate::accel::candidates::{PointCandidates, RayCandidates};
use crate::accel::{AccelStats, Counter, Cull, Hit, NodeRef, PointHit, Stop, Traversal};
use crate::geometry::{Aabb, Ray};

const STACK: usize = super::TRAVERSAL_STACK;

impl<P: Primitive> KdTree<P> {
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        if self.nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let (mut t_near, mut t_far) = self.bounds.slab_interval(ray.origin, ray.inv_direction, ray.t_min, ray.t_max);
        c.box_test(NodeRef::Kd(0), t_near, t_far);
        if t_near > t_far {
            c.cull(NodeRef::Kd(0), Cull::Missed);
            c.stop(Stop::Exhausted);
            return None;
        }
        let mut found = RayCandidates::new(&self.prims, ray);
        let mut stack = [(0u32, 0.0f32, 0.0f32); STACK];
        let mut sp = 0;
        let mut node: &KdNode = &self.nodes[0];
        let mut index = 0usize;
        loop {
            c.visit(NodeRef::Kd(index as u32), t_near, t_far);
            if !node.is_leaf() {
                let axis = node.axis();
                let (o, d) = (ray.origin[axis], ray.direction[axis]);
                let split = node.split();
                let below_first = o < split || (o == split && d <= 0.0);
                let (first, second) = if below_first { (index + 1, node.above()) } else { (node.above(), index + 1) };
                let here = index as u32;
                if d == 0.0 {
                    // Parallel to the plane: only the origin's side is ever crossed.
                    c.split(here, f32::INFINITY, first as u32, None);
                    index = first;
                } else {
                    let t_plane = (split - o) / d;
                    if t_plane == 0.0 && t_near <= 0.0 {
                        // The ray starts in the plane: it moves into `first`, but primitives
                        // lying in the plane may sit on the other side, touched at t = 0 only.
                        c.split(here, t_plane, second as u32, Some(first as u32));
                        stack[sp] = (first as u32, t_near, t_far);
                        sp += 1;
                        index = second;
                        t_far = t_near;
                    } else if t_plane > t_far || t_plane <= 0.0 {
                        c.split(here, t_plane, first as u32, None);
                        index = first;
                    } else if t_plane < t_near {
                        c.split(here, t_plane, second as u32, None);
                        index = second;
                    } else {
                        c.split(here, t_plane, first as u32, Some(second as u32));
                        stack[sp] = (second as u32, t_plane, t_far);
                        sp += 1;
                        index = first;
                        t_far = t_plane;
                    }
                }
                node = &self.nodes[index];
                continue;
            }
            found.test(self.leaf_primitives(node), ray, ANY, c);
            if found.found() && (ANY || found.best_t <= t_far) {
                c.stop(if ANY { Stop::AnyHit } else { Stop::HitInside { t: found.best_t, exit: t_far } });
                break;
            }
            // Next stretch of the ray.
            loop {
                if sp == 0 {
                    c.stop(Stop::Exhausted);
                    return found.into_hit(&self.ids);
                }
                sp -= 1;
                let (next, near, far) = stack[sp];
                if near <= found.best_t {
                    (index, t_near, t_far) = (next as usize, near, far);
                    break;
                }
                c.cull(NodeRef::Kd(next), Cull::Beyond { enter: near, best: found.best_t });
            }
            node = &self.nodes[index];
        }
        found.into_hit(&self.ids)
    }
}

impl<P: Primitive> Traversal for KdTree<P> {
    fn label(&self) -> &str {
        match self.split {
            KdSplit::Sah => "kd-sah",
            KdSplit::Median => "kd-median",
        }
    }

    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, ANY>(ray, c)
    }

    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        if self.nodes.is_empty() || !p.is_finite() {
            return None;
        }
        let mut found = PointCandidates::new(&self.prims);
        let root_d2 = self.bounds.distance_squared(p);
        c.box_distance(NodeRef::Kd(0), root_d2);
        let mut stack: Vec<(usize, Aabb, f32)> = vec![(0, self.bounds, root_d2)];
        while let Some((index, b, d2)) = stack.pop() {
            if d2 >= found.best_d2 {
                c.cull(NodeRef::Kd(index as u32), Cull::Farther { d2, best: found.best_d2 });
                continue;
            }
            let node = &self.nodes[index];
            c.visit(NodeRef::Kd(index as u32), d2, f32::NAN);
            if node.is_leaf() {
                found.test(self.leaf_primitives(node), p, c);
                continue;
            }
            let (axis, split) = (node.axis(), node.split());
            let (mut below, mut above) = (b, b);
            below.max[axis] = split;
            above.min[axis] = split;
            // The child on the point's side is exactly as far as this node (its term along
            // `axis` is the same, to the bit): only the other child's distance is new.
            let (db, da) =
                if p[axis] <= split { (d2, above.distance_squared(p)) } else { (below.distance_squared(p), d2) };
            debug_assert_eq!((db.to_bits(), da.to_bits()), {
                let (b, a) = (below.distance_squared(p), above.distance_squared(p));
                (b.to_bits(), a.to_bits())
            });
            c.box_distance(NodeRef::Kd(index as u32 + 1), db);
            c.box_distance(NodeRef::Kd(node.above() as u32), da);
            // Push the farther first so the nearer is searched first.
            let children = [(index + 1, below, db), (node.above(), above, da)];
            let (near, far) = if db <= da { (children[0], children[1]) } else { (children[1], children[0]) };
            for child in [far, near] {
                if child.2 < found.best_d2 {
                    stack.push(child);
                } else {
                    c.cull(NodeRef::Kd(child.0 as u32), Cull::Farther { d2: child.2, best: found.best_d2 });
                }
            }
        }
        c.stop(Stop::Exhausted);
        found.into_hit(&self.ids, p)
    }

    fn structure_stats(&self) -> AccelStats {
        let mut s = AccelStats {
            accel: self.label().into(),
            layout: "kd".into(),
            primitives: self.prims.len(),
            nodes: self.nodes.len(),
            depth: self.depth,
            primitive_references: self.refs.len(),
            memory_bytes: self.nodes.len() * size_of::<KdNode>()
                + 4 * self.refs.len()
                + self.prims.len() * (size_of::<P>() + 4),
            sah_cost: Some(self.sah_cost),
            build_ms: self.build_time.as_secs_f64() * 1e3,
            ..Default::default()
        };
        for node in self.nodes.iter().filter(|n| n.is_leaf()) {
            s.add_leaf(node.count());
        }
        if self.stopped_by_budget > 0 {
            s.notes.push(format!(
                "k-d tree: {} nodes left unsplit, the build having listed its budget of {} references per primitive",
                self.stopped_by_budget,
                super::REFS_PER_PRIMITIVE
            ));
        }
        s
    }
}
