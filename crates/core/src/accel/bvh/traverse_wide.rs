//! Closest and any hit on the four-wide layout: all four child boxes of a node in one SIMD
//! slab test, hit children visited nearest first, each pushed with its entry distance and
//! skipped when that lies beyond the best hit. Same answers as the binary traversal.

use std::mem::MaybeUninit;

use glam::{Vec2, Vec4};

use super::wide::{Bvh4, Bvh4Node};
use super::{BvhAccel, MAX_DEPTH};
use crate::Primitive;
use crate::accel::{Counter, Cull, Hit, NodeRef, Stop};
use crate::geometry::{Ray, SLAB_EXIT_WIDEN};

/// Per-ray constants, splatted for four boxes at a time.
struct Slab4 {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
    inv_far: [Vec4; 3],
    negative: [bool; 3],
}

impl Slab4 {
    fn new(ray: &Ray) -> Self {
        let axis = |k: usize| Vec4::splat(ray.inv_direction[k]);
        Self {
            origin: [0, 1, 2].map(|k| Vec4::splat(ray.origin[k])),
            inv: [0, 1, 2].map(axis),
            inv_far: [0, 1, 2].map(|k| axis(k) * SLAB_EXIT_WIDEN),
            negative: [0, 1, 2].map(|k| ray.inv_direction[k].is_sign_negative()),
        }
    }

    /// Entry and exit distances of the four child boxes, clipped to `[t_min, t_max]`. As in the
    /// scalar test, NaN lanes (origin in a face, zero direction component) drop out: `max` and
    /// `min` return their second operand for NaN.
    #[inline(always)]
    fn test(&self, n: &Bvh4Node, t_min: f32, t_max: f32) -> (Vec4, Vec4) {
        let planes = [(&n.lo_x, &n.hi_x), (&n.lo_y, &n.hi_y), (&n.lo_z, &n.hi_z)];
        let mut enter = Vec4::splat(t_min);
        // Finite clip: see `Aabb::slab_interval`.
        let mut exit = Vec4::splat(t_max.min(f32::MAX));
        for (k, (lo, hi)) in planes.into_iter().enumerate() {
            let (near, far) = if self.negative[k] { (hi, lo) } else { (lo, hi) };
            let t_near = (Vec4::from_array(*near) - self.origin[k]) * self.inv[k];
            let t_far = (Vec4::from_array(*far) - self.origin[k]) * self.inv_far[k];
            enter = t_near.max(enter);
            exit = t_far.min(exit);
        }
        (enter, exit)
    }
}

/// A child to visit: an inner node (`count == 0`) or a leaf range, with its entry distance
/// and the slot it came from (`4 · node + lane`; `u32::MAX` for the root), which names it.
#[derive(Clone, Copy, Default)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
    slot: u32,
}

impl Entry {
    #[inline(always)]
    fn node_ref(&self) -> NodeRef {
        slot_ref(self.slot)
    }
}

#[inline(always)]
fn slot_ref(slot: u32) -> NodeRef {
    if slot == u32::MAX { NodeRef::Bvh4Root } else { NodeRef::Bvh4Slot { node: slot / 4, lane: (slot % 4) as u8 } }
}

impl<P: Primitive> BvhAccel<P> {
    /// The shared loop of closest and any hit on `wide`; `ANY` returns on the first hit.
    #[inline(always)]
    pub(super) fn trace_wide<C: Counter, const ANY: bool>(&self, wide: &Bvh4, ray: &Ray, c: &mut C) -> Option<Hit> {
        let nodes = &wide.nodes[..];
        if nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        let data = P::prepare(ray);
        let slab = Slab4::new(ray);
        let t_min = ray.t_min;
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        // Up to three entries per level. Left uninitialised: zeroing 2 KiB per ray costs as much
        // as tracing a ray that misses everything.
        let mut stack = [MaybeUninit::<Entry>::uninit(); 3 * MAX_DEPTH + 1];
        let mut sp = 0usize;
        let mut current = Entry { child: 0, count: 0, t: t_min, slot: u32::MAX };
        'walk: loop {
            c.visit(current.node_ref(), current.t, f32::NAN);
            if current.count > 0 {
                if self.test_leaf::<C, ANY>(current.child, current.count, &data, ray, &mut best_t, &mut best, c) {
                    c.stop(Stop::AnyHit);
                    break 'walk;
                }
            } else {
                let node = &nodes[current.child as usize];
                let (enter, exit) = slab.test(node, t_min, best_t);
                let mut mask = enter.cmple(exit).bitmask();
                let base = 4 * current.child;
                for lane in 0..4 {
                    let node = NodeRef::Bvh4Slot { node: current.child, lane: lane as u8 };
                    c.box_test(node, enter[lane], exit[lane]);
                    if C::RECORDS && mask & (1 << lane) == 0 {
                        c.cull(node, Cull::of_slab(enter[lane], best_t));
                    }
                }
                if mask != 0 {
                    // Order the hit children nearest first (at most four: insertion sort).
                    let enter = enter.to_array();
                    let mut hits = [Entry::default(); 4];
                    let mut n = 0;
                    while mask != 0 {
                        let k = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        let e =
                            Entry { child: node.child[k], count: node.count[k], t: enter[k], slot: base + k as u32 };
                        let mut j = n;
                        while j > 0 && hits[j - 1].t > e.t {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = e;
                        n += 1;
                    }
                    for e in hits[1..n].iter().rev() {
                        stack[sp].write(*e);
                        sp += 1;
                    }
                    current = hits[0];
                    continue;
                }
            }
            // Pop the next child whose box starts before the best hit.
            loop {
                if sp == 0 {
                    c.stop(Stop::Exhausted);
                    break 'walk;
                }
                sp -= 1;
                // SAFETY: entries below `sp` were all written by the push above.
                let entry = unsafe { stack[sp].assume_init() };
                if entry.t <= best_t {
                    current = entry;
                    continue 'walk;
                }
                c.cull(entry.node_ref(), Cull::Beyond { enter: entry.t, best: best_t });
            }
        }
        best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv })
    }
}
