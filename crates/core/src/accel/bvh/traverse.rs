//! The three queries on a BVH, one iterative loop each with an explicit stack.
//!
//! Closest hit visits the nearer child first (by the entry distance of its box) and pushes the
//! other with its entry distance; a popped node whose entry lies beyond the best hit so far is
//! skipped. Ordering by entry distance rather than by split axis stays correct when the two
//! child boxes overlap.

use glam::{Vec2, Vec3};

use super::{BvhAccel, MAX_DEPTH};
use crate::Primitive;
use crate::accel::{AccelStats, Counter, Hit, PointHit, Traversal};
use crate::geometry::Ray;

impl<P: Primitive> BvhAccel<P> {
    /// Shared loop of closest and any hit; `ANY` returns on the first hit.
    #[inline(always)]
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        let nodes = &self.bvh.nodes[..];
        if nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let data = P::prepare(ray);
        let (o, inv, t_min) = (ray.origin, ray.inv_direction, ray.t_min);
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;

        c.boxes(1);
        let (t0, t1) = nodes[0].bounds().slab_interval(o, inv, t_min, best_t);
        if t0 > t1 {
            return None;
        }
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH];
        let mut sp = 0usize;
        let mut current = 0usize;
        'walk: loop {
            let node = &nodes[current];
            c.node();
            if node.is_leaf() {
                let first = node.index as usize;
                for (i, prim) in self.prims[first..first + node.count as usize]
                    .iter()
                    .enumerate()
                {
                    c.prim();
                    if let Some((t, uv)) = prim.intersect(&data, ray, best_t) {
                        best_t = t;
                        best = Some((first + i, uv));
                        if ANY {
                            break 'walk;
                        }
                    }
                }
            } else {
                let (left, right) = (current + 1, node.index as usize);
                c.boxes(2);
                let (l0, l1) = nodes[left].bounds().slab_interval(o, inv, t_min, best_t);
                let (r0, r1) = nodes[right].bounds().slab_interval(o, inv, t_min, best_t);
                match (l0 <= l1, r0 <= r1) {
                    (true, true) => {
                        let (near, far, far_t) = if l0 <= r0 {
                            (left, right, r0)
                        } else {
                            (right, left, l0)
                        };
                        stack[sp] = (far as u32, far_t);
                        sp += 1;
                        current = near;
                        continue;
                    }
                    (true, false) => {
                        current = left;
                        continue;
                    }
                    (false, true) => {
                        current = right;
                        continue;
                    }
                    (false, false) => {}
                }
            }
            // Pop the next node whose box starts before the best hit.
            loop {
                if sp == 0 {
                    break 'walk;
                }
                sp -= 1;
                let (node, entry_t) = stack[sp];
                if entry_t <= best_t {
                    current = node as usize;
                    continue 'walk;
                }
            }
        }
        best.map(|(i, uv)| Hit {
            t: best_t,
            prim: self.ids[i],
            uv,
        })
    }
}

impl<P: Primitive> Traversal for BvhAccel<P> {
    fn label(&self) -> &str {
        self.bvh.params.builder.label()
    }

    fn closest_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, false>(ray, c)
    }

    fn any_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, true>(ray, c)
    }

    /// Nearest-first descent by squared distance to the child boxes, pruned by the best
    /// squared distance found so far.
    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        let nodes = &self.bvh.nodes[..];
        if nodes.is_empty() || !p.is_finite() {
            return None;
        }
        let mut best_d2 = f32::INFINITY;
        let mut best: Option<(usize, Vec3)> = None;
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH];
        let mut sp = 0usize;
        let mut current = 0usize;
        c.boxes(1);
        'walk: loop {
            let node = &nodes[current];
            c.node();
            if node.is_leaf() {
                let first = node.index as usize;
                for (i, prim) in self.prims[first..first + node.count as usize]
                    .iter()
                    .enumerate()
                {
                    c.prim();
                    let q = prim.closest_point(p);
                    let d2 = q.distance_squared(p);
                    if d2 < best_d2 {
                        best_d2 = d2;
                        best = Some((first + i, q));
                    }
                }
            } else {
                let (left, right) = (current + 1, node.index as usize);
                c.boxes(2);
                let dl = nodes[left].bounds().distance_squared(p);
                let dr = nodes[right].bounds().distance_squared(p);
                let (near, near_d, far, far_d) = if dl <= dr {
                    (left, dl, right, dr)
                } else {
                    (right, dr, left, dl)
                };
                if far_d < best_d2 {
                    stack[sp] = (far as u32, far_d);
                    sp += 1;
                }
                if near_d < best_d2 {
                    current = near;
                    continue;
                }
            }
            loop {
                if sp == 0 {
                    break 'walk;
                }
                sp -= 1;
                let (node, d2) = stack[sp];
                if d2 < best_d2 {
                    current = node as usize;
                    continue 'walk;
                }
            }
        }
        best.map(|(i, point)| PointHit {
            point,
            distance: point.distance(p),
            prim: self.ids[i],
        })
    }

    fn structure_stats(&self) -> AccelStats {
        self.bvh.stats(self.prims.len(), size_of::<P>())
    }
}
