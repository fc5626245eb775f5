//! Ray and point queries on the octree.
//!
//! Rays: at an inner node the eight children are slab-tested and the ones hit are visited
//! nearest entry first, each pushed with its entry distance; a node entered beyond the best hit
//! is skipped. Children do not overlap, so once a leaf yields a hit inside it every remaining
//! node starts beyond it and the walk ends: the "hit inside the node" rule, without discarding
//! hits that lie in later cells. Points: nearest-first by box distance.

use glam::{Vec2, Vec3};

use super::{OctNode, Octree};
use crate::Primitive;
use crate::accel::mailbox::Mailbox;
use crate::accel::{AccelStats, Counter, Hit, PointHit, Traversal};
use crate::geometry::Ray;

/// Eight children per level, at most seven waiting per level, 16 levels.
const STACK: usize = 7 * 17 + 1;

impl<P: Primitive> Octree<P> {
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        if self.nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let data = P::prepare(ray);
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        let mut mailbox = Mailbox::new();
        c.boxes(1);
        let (t0, _) = self.nodes[0].bounds().slab(ray, best_t)?;
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, t0);
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (index, t_enter) = stack[sp];
            if t_enter > best_t {
                continue;
            }
            let node = &self.nodes[index as usize];
            c.node();
            if node.is_leaf() {
                for &p in self.leaf_primitives(node) {
                    if mailbox.seen(p) {
                        c.duplicate();
                        continue;
                    }
                    c.prim();
                    if let Some((t, uv)) = self.prims[p as usize].intersect(&data, ray, best_t) {
                        best_t = t;
                        best = Some((p as usize, uv));
                        if ANY {
                            return best.map(|(i, uv)| Hit { t, prim: self.ids[i], uv });
                        }
                    }
                }
                continue;
            }
            // Slab-test the children; push the ones hit, farthest first.
            let mut hits = [(0u32, 0.0f32); 8];
            let mut n = 0;
            c.boxes(8);
            for k in 0..8 {
                let child = node.index + k;
                if let Some((enter, _)) = self.nodes[child as usize].bounds().slab(ray, best_t) {
                    let mut j = n;
                    while j > 0 && hits[j - 1].1 < enter {
                        hits[j] = hits[j - 1];
                        j -= 1;
                    }
                    hits[j] = (child, enter);
                    n += 1;
                }
            }
            stack[sp..sp + n].copy_from_slice(&hits[..n]);
            sp += n;
        }
        best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv })
    }
}

impl<P: Primitive> Traversal for Octree<P> {
    fn label(&self) -> &str {
        "octree"
    }

    fn closest_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, false>(ray, c)
    }

    fn any_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, true>(ray, c)
    }

    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        if self.nodes.is_empty() || !p.is_finite() {
            return None;
        }
        let mut best_d2 = f32::INFINITY;
        let mut best: Option<(u32, Vec3)> = None;
        let mut mailbox = Mailbox::new();
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, self.nodes[0].bounds().distance_squared(p));
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (index, d2) = stack[sp];
            if d2 >= best_d2 {
                continue;
            }
            let node = &self.nodes[index as usize];
            c.node();
            if node.is_leaf() {
                for &i in self.leaf_primitives(node) {
                    if mailbox.seen(i) {
                        c.duplicate();
                        continue;
                    }
                    c.prim();
                    let q = self.prims[i as usize].closest_point(p);
                    let d2 = q.distance_squared(p);
                    if d2 < best_d2 {
                        best_d2 = d2;
                        best = Some((i, q));
                    }
                }
                continue;
            }
            let mut near = [(0u32, 0.0f32); 8];
            let mut n = 0;
            c.boxes(8);
            for k in 0..8 {
                let child = node.index + k;
                let d2 = self.nodes[child as usize].bounds().distance_squared(p);
                if d2 < best_d2 {
                    let mut j = n;
                    while j > 0 && near[j - 1].1 < d2 {
                        near[j] = near[j - 1];
                        j -= 1;
                    }
                    near[j] = (child, d2);
                    n += 1;
                }
            }
            stack[sp..sp + n].copy_from_slice(&near[..n]);
            sp += n;
        }
        best.map(|(i, point)| PointHit { point, distance: point.distance(p), prim: self.ids[i as usize] })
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
            let count = node.count as usize;
            s.leaves += 1;
            s.empty_leaves += (count == 0) as usize;
            if s.leaf_size_histogram.len() <= count {
                s.leaf_size_histogram.resize(count + 1, 0);
            }
            s.leaf_size_histogram[count] += 1;
        }
        s
    }
}
