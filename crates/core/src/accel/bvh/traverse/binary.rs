//! The three queries on a BVH, one iterative loop each with an explicit stack.
//!
//! Closest hit visits the nearer child first (by the entry distance of its box) and pushes the
//! other with its entry distance; a popped node whose entry lies beyond the best hit so far is
//! skipped. Ordering by entry distance rather than by split axis stays correct when the two
//! child boxes overlap.

use glam::{BVec3A, Vec2, Vec3, Vec3A};

use crate::Primitive;
use crate::accel::bvh::accel::Wide;
use crate::accel::bvh::{BvhAccel, BvhNode, MAX_DEPTH};
use crate::accel::{AccelStats, Counter, Cull, Hit, NodeRef, PointHit, Stop, Traversal};
use crate::geometry::{self, Ray, SLAB_EXIT_WIDEN};

/// Per-ray constants of the SIMD slab test: the same arithmetic as
/// [`crate::geometry::Aabb::slab`], three axes at once. Lanes that come out NaN (an origin in a
/// face with a zero direction component) are dropped by `max`/`min`, which return their second
/// operand for NaN, exactly as the scalar test keeps its bound.
pub(in crate::accel::bvh) struct SlabRay {
    origin: Vec3A,
    inv: Vec3A,
    inv_far: Vec3A,
    negative: BVec3A,
}

/// A box stored elsewhere (a device layout's child) as a binary node, for [`SlabRay::test`].
#[inline(always)]
pub(in crate::accel::bvh) fn boxed(lo: [f32; 3], hi: [f32; 3]) -> BvhNode {
    BvhNode { min: lo, max: hi, ..BvhNode::default() }
}

impl SlabRay {
    pub(in crate::accel::bvh) fn new(ray: &Ray) -> Self {
        let inv = Vec3A::from(ray.inv_direction);
        let negative = BVec3A::new(inv.x.is_sign_negative(), inv.y.is_sign_negative(), inv.z.is_sign_negative());
        Self { origin: ray.origin.into(), inv, inv_far: inv * SLAB_EXIT_WIDEN, negative }
    }

    /// Entry and exit distance of the ray in the node's box, clipped to `[t_min, t_max]`;
    /// the box is missed when entry > exit.
    #[inline(always)]
    pub(in crate::accel::bvh) fn test(&self, node: &BvhNode, t_min: f32, t_max: f32) -> (f32, f32) {
        let lo = Vec3A::from(node.min);
        let hi = Vec3A::from(node.max);
        let near = Vec3A::select(self.negative, hi, lo);
        let far = Vec3A::select(self.negative, lo, hi);
        let t_near = (near - self.origin) * self.inv;
        let t_far = (far - self.origin) * self.inv_far;
        let enter = t_near.max(Vec3A::splat(t_min)).max_element();
        // Finite clip: see `Aabb::slab_interval`.
        let exit = t_far.min(Vec3A::splat(t_max.min(f32::MAX))).min_element();
        (enter, exit)
    }
}

impl<P: Primitive> BvhAccel<P> {
    /// Test the `count` primitives from `first` (a leaf), updating the best hit; true when
    /// `ANY` and a hit was found, to end the query.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(in crate::accel::bvh) fn test_leaf<C: Counter, const ANY: bool>(
        &self,
        first: u32,
        count: u32,
        data: &P::RayData,
        ray: &Ray,
        best_t: &mut f32,
        best: &mut Option<(usize, Vec2)>,
        c: &mut C,
    ) -> bool {
        let first = first as usize;
        for (i, prim) in self.prims[first..first + count as usize].iter().enumerate() {
            let hit = prim.intersect(data, ray, *best_t);
            c.prim((first + i) as u32, hit.map(|h| h.0));
            if let Some((t, uv)) = hit {
                *best_t = t;
                *best = Some((first + i, uv));
                if ANY {
                    return true;
                }
            }
        }
        false
    }

    /// Test the `count` primitives from `first` (a leaf) for the point nearest `p`, updating
    /// the best squared distance and point (every layout's closest-point descent).
    #[inline(always)]
    pub(in crate::accel::bvh) fn closest_in_leaf<C: Counter>(
        &self,
        first: u32,
        count: u32,
        p: Vec3,
        best_d2: &mut f32,
        best: &mut Option<(usize, Vec3)>,
        c: &mut C,
    ) {
        let first = first as usize;
        for (i, prim) in self.prims[first..first + count as usize].iter().enumerate() {
            let q = prim.closest_point(p);
            let d2 = geometry::distance_squared(q, p);
            c.prim_distance((first + i) as u32, d2);
            if d2 < *best_d2 {
                *best_d2 = d2;
                *best = Some((first + i, q));
            }
        }
    }

    /// Shared loop of closest and any hit; `ANY` returns on the first hit.
    #[inline(always)]
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        let nodes = &self.bvh.nodes[..];
        if nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let data = P::prepare(ray);
        let slab = SlabRay::new(ray);
        let t_min = ray.t_min;
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;

        let (t0, t1) = slab.test(&nodes[0], t_min, best_t);
        c.box_test(NodeRef::Bvh(0), t0, t1);
        if t0 > t1 {
            c.cull(NodeRef::Bvh(0), Cull::of_slab(t0, best_t));
            c.stop(Stop::Exhausted);
            return None;
        }
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH];
        let mut sp = 0usize;
        let mut current = 0usize;
        let mut entry = t0;
        'walk: loop {
            let node = &nodes[current];
            c.visit(NodeRef::Bvh(current as u32), entry, f32::NAN);
            if node.is_leaf() {
                if self.test_leaf::<C, ANY>(node.index, node.count, &data, ray, &mut best_t, &mut best, c) {
                    c.stop(Stop::AnyHit);
                    break 'walk;
                }
            } else {
                let (left, right) = (current + 1, node.index as usize);
                let (l0, l1) = slab.test(&nodes[left], t_min, best_t);
                let (r0, r1) = slab.test(&nodes[right], t_min, best_t);
                c.box_test(NodeRef::Bvh(left as u32), l0, l1);
                c.box_test(NodeRef::Bvh(right as u32), r0, r1);
                match (l0 <= l1, r0 <= r1) {
                    (true, true) => {
                        let (near, near_t, far, far_t) =
                            if l0 <= r0 { (left, l0, right, r0) } else { (right, r0, left, l0) };
                        stack[sp] = (far as u32, far_t);
                        sp += 1;
                        (current, entry) = (near, near_t);
                        continue;
                    }
                    (true, false) => {
                        c.cull(NodeRef::Bvh(right as u32), Cull::of_slab(r0, best_t));
                        (current, entry) = (left, l0);
                        continue;
                    }
                    (false, true) => {
                        c.cull(NodeRef::Bvh(left as u32), Cull::of_slab(l0, best_t));
                        (current, entry) = (right, r0);
                        continue;
                    }
                    (false, false) => {
                        c.cull(NodeRef::Bvh(left as u32), Cull::of_slab(l0, best_t));
                        c.cull(NodeRef::Bvh(right as u32), Cull::of_slab(r0, best_t));
                    }
                }
            }
            // Pop the next node whose box starts before the best hit.
            loop {
                if sp == 0 {
                    c.stop(Stop::Exhausted);
                    break 'walk;
                }
                sp -= 1;
                let (node, entry_t) = stack[sp];
                if entry_t <= best_t {
                    (current, entry) = (node as usize, entry_t);
                    continue 'walk;
                }
                c.cull(NodeRef::Bvh(node), Cull::Beyond { enter: entry_t, best: best_t });
            }
        }
        best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv })
    }
}

impl<P: Primitive> Traversal for BvhAccel<P> {
    fn label(&self) -> &str {
        self.bvh.params.builder.label()
    }

    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        match &self.wide {
            Wide::Four(wide) => self.trace_wide4::<C, ANY>(wide, ray, c),
            Wide::Eight(wide) => self.trace_wide8::<C, ANY>(wide, ray, c),
            Wide::None => self.trace::<C, ANY>(ray, c),
        }
    }

    fn ray_batch<const ANY: bool>(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        match &self.wide {
            Wide::Eight(wide) => self.trace_wide8_batch::<ANY>(wide, rays, out),
            _ => crate::accel::query::ray_by_ray::<_, ANY>(self, rays, out),
        }
    }

    /// Nearest-first descent by squared distance to the child boxes, pruned by the best
    /// squared distance found so far.
    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        match &self.wide {
            Wide::Four(wide) => return self.closest_point_wide(wide, p, false, c),
            Wide::Eight(wide) => return self.closest_point_wide8(wide, p, c),
            Wide::None => {}
        }
        let nodes = &self.bvh.nodes[..];
        if nodes.is_empty() || !p.is_finite() {
            return None;
        }
        let mut best_d2 = f32::INFINITY;
        let mut best: Option<(usize, Vec3)> = None;
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH];
        let mut sp = 0usize;
        let mut current = 0usize;
        let mut current_d2 = nodes[0].bounds().distance_squared(p);
        c.box_distance(NodeRef::Bvh(0), current_d2);
        'walk: loop {
            let node = &nodes[current];
            c.visit(NodeRef::Bvh(current as u32), current_d2, f32::NAN);
            if node.is_leaf() {
                self.closest_in_leaf(node.index, node.count, p, &mut best_d2, &mut best, c);
            } else {
                let (left, right) = (current + 1, node.index as usize);
                let dl = nodes[left].bounds().distance_squared(p);
                let dr = nodes[right].bounds().distance_squared(p);
                c.box_distance(NodeRef::Bvh(left as u32), dl);
                c.box_distance(NodeRef::Bvh(right as u32), dr);
                let (near, near_d, far, far_d) = if dl <= dr { (left, dl, right, dr) } else { (right, dr, left, dl) };
                if far_d < best_d2 {
                    stack[sp] = (far as u32, far_d);
                    sp += 1;
                } else {
                    c.cull(NodeRef::Bvh(far as u32), Cull::Farther { d2: far_d, best: best_d2 });
                }
                if near_d < best_d2 {
                    (current, current_d2) = (near, near_d);
                    continue;
                }
                c.cull(NodeRef::Bvh(near as u32), Cull::Farther { d2: near_d, best: best_d2 });
            }
            loop {
                if sp == 0 {
                    c.stop(Stop::Exhausted);
                    break 'walk;
                }
                sp -= 1;
                let (node, d2) = stack[sp];
                if d2 < best_d2 {
                    (current, current_d2) = (node as usize, d2);
                    continue 'walk;
                }
                c.cull(NodeRef::Bvh(node), Cull::Farther { d2, best: best_d2 });
            }
        }
        best.map(|(i, point)| PointHit { point, distance: geometry::distance(point, p), prim: self.ids[i] })
    }

    fn structure_stats(&self) -> AccelStats {
        let mut s = self.bvh.stats(self.prims.len(), size_of::<P>());
        s.layout = self.layout().name().into();
        s.memory_bytes += match &self.wide {
            Wide::None => 0,
            Wide::Four(w) => w.memory_bytes(),
            Wide::Eight(w) => w.memory_bytes(),
        };
        s
    }
}
