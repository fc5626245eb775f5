//! Closest and any hit on the wide layouts: all child boxes of a node in one SIMD slab test
//! (four lanes with SSE through glam; eight with AVX2 intrinsics where the CPU has them, chosen
//! at run time, else a portable loop with identical answers), hit children visited in the
//! node's precomputed order for the ray's octant (no sort per node: see [`WideNode::order`]),
//! each pushed with its entry distance and skipped when that lies beyond the best hit. Same
//! answers as the binary traversal.

use std::mem::MaybeUninit;

use glam::{Vec2, Vec4};

use crate::accel::bvh::leaf_packs::PackedWide;
use crate::accel::bvh::wide::WideNode;
use crate::accel::bvh::{BvhAccel, MAX_DEPTH};
use crate::accel::{Counter, Cull, Hit, NoCount, NodeRef, Stop};
use crate::geometry::{Ray, SLAB_EXIT_WIDEN};
use crate::{Pack, Primitive};

/// What a node's slab test found: the mask of child boxes entered, and each one's entry and
/// exit distance.
pub(in crate::accel::bvh) type Entered<const N: usize> = (u32, [f32; N], [f32; N]);

/// A ray's slab test against the `N` child boxes of a wide node: the mask of boxes entered and
/// the entry and exit distance of each, clipped to `[t_min, t_max]`. As in the scalar test, NaN
/// lanes (origin in a face, zero direction component) drop out: `max` and `min` keep their
/// second operand for NaN, and a NaN comparison is false.
pub(in crate::accel::bvh) trait WideSlab<const N: usize> {
    /// True where the CPU has AVX2 (the slab exists only then): leaves then test two packs at
    /// once (see [`BvhAccel::test_packs`]).
    const AVX2: bool = false;

    /// Entered mask, entry and exit distances.
    fn test(&self, n: &WideNode<N>, t_min: f32, t_max: f32) -> Entered<N>;

    /// The ray's octant (bit `k`: direction component `k` negative).
    fn octant(&self) -> u32;

    /// Push the children of `n` that `found` (this ray's test of `n`) entered onto `stack`,
    /// in the node's order for the ray's octant reversed, so that the first to visit ends on
    /// top; with their slots (`base + lane`) when `slots`.
    #[inline(always)]
    fn push(&self, n: &WideNode<N>, base: u32, found: &Entered<N>, stack: &mut WideStack, slots: bool) {
        let (mask, enter, _) = found;
        let octant = self.octant();
        for i in (0..N).rev() {
            let k = n.ordered(octant, i);
            if mask >> k & 1 != 0 {
                let slot = if slots { base + k as u32 } else { u32::MAX };
                stack.push(Entry { child: n.child[k], count: n.count(k), key: enter[k], slot });
            }
        }
    }
}

/// Entries a wide traversal's stack holds: up to seven per level, and the unused lanes of
/// an eight-lane store past the top.
const STACK: usize = 7 * MAX_DEPTH + 8;

/// The children still to visit, by field (struct of arrays), so that a node's entered
/// children go on with one vector store per field. Left uninitialised: zeroing kilobytes per
/// ray costs as much as tracing a ray that misses everything.
pub(in crate::accel::bvh) struct WideStack {
    key: [MaybeUninit<f32>; STACK],
    child: [MaybeUninit<u32>; STACK],
    count: [MaybeUninit<u32>; STACK],
    slot: [MaybeUninit<u32>; STACK],
    len: usize,
}

impl WideStack {
    #[inline(always)]
    fn new() -> Self {
        Self {
            key: [const { MaybeUninit::uninit() }; STACK],
            child: [const { MaybeUninit::uninit() }; STACK],
            count: [const { MaybeUninit::uninit() }; STACK],
            slot: [const { MaybeUninit::uninit() }; STACK],
            len: 0,
        }
    }

    #[inline(always)]
    fn push(&mut self, e: Entry) {
        let i = self.len;
        self.key[i].write(e.key);
        self.child[i].write(e.child);
        self.count[i].write(e.count);
        self.slot[i].write(e.slot);
        self.len += 1;
    }

    /// The top entry; its slot only when `slots` (else `u32::MAX`, the root's).
    #[inline(always)]
    fn pop(&mut self, slots: bool) -> Option<Entry> {
        let i = self.len.checked_sub(1)?;
        self.len = i;
        // SAFETY: every entry below `len` was written by `push` or a vector store of as many,
        // and `len` stays within the stack (the pushes check), so no bounds check is needed.
        unsafe {
            std::hint::assert_unchecked(i < STACK);
            let slot = if slots { self.slot[i].assume_init() } else { u32::MAX };
            Some(Entry {
                child: self.child[i].assume_init(),
                count: self.count[i].assume_init(),
                key: self.key[i].assume_init(),
                slot,
            })
        }
    }
}

/// The planes of a wide node an axis's slab test reads, near first, for the ray's direction.
#[inline(always)]
fn planes<const N: usize>(n: &WideNode<N>, negative: [bool; 3]) -> [(&[f32; N], &[f32; N]); 3] {
    let pick = |lo, hi, neg: bool| if neg { (hi, lo) } else { (lo, hi) };
    [pick(&n.lo_x, &n.hi_x, negative[0]), pick(&n.lo_y, &n.hi_y, negative[1]), pick(&n.lo_z, &n.hi_z, negative[2])]
}

fn negative(ray: &Ray) -> [bool; 3] {
    let inv = ray.inv_direction;
    [inv.x.is_sign_negative(), inv.y.is_sign_negative(), inv.z.is_sign_negative()]
}

/// The octant index of [`WideNode::order`] for the signs `negative`.
fn octant(negative: [bool; 3]) -> u32 {
    negative[0] as u32 | (negative[1] as u32) << 1 | (negative[2] as u32) << 2
}

/// Four boxes at a time, with glam's SSE vectors.
pub(in crate::accel::bvh) struct Slab4 {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
    inv_far: [Vec4; 3],
    negative: [bool; 3],
}

impl Slab4 {
    pub(in crate::accel::bvh) fn new(ray: &Ray) -> Self {
        let axis = |k: usize| Vec4::splat(ray.inv_direction[k]);
        Self {
            origin: [0, 1, 2].map(|k| Vec4::splat(ray.origin[k])),
            inv: [0, 1, 2].map(axis),
            inv_far: [0, 1, 2].map(|k| axis(k) * SLAB_EXIT_WIDEN),
            negative: negative(ray),
        }
    }
}

impl WideSlab<4> for Slab4 {
    #[inline(always)]
    fn test(&self, n: &WideNode<4>, t_min: f32, t_max: f32) -> Entered<4> {
        let mut enter = Vec4::splat(t_min);
        // Finite clip: see `Aabb::slab_interval`.
        let mut exit = Vec4::splat(t_max.min(f32::MAX));
        for (k, (near, far)) in planes(n, self.negative).into_iter().enumerate() {
            let t_near = (Vec4::from_array(*near) - self.origin[k]) * self.inv[k];
            let t_far = (Vec4::from_array(*far) - self.origin[k]) * self.inv_far[k];
            enter = t_near.max(enter);
            exit = t_far.min(exit);
        }
        (enter.cmple(exit).bitmask(), enter.to_array(), exit.to_array())
    }

    fn octant(&self) -> u32 {
        octant(self.negative)
    }
}

/// Eight boxes in a plain loop: the fallback without AVX2, the same arithmetic lane by lane
/// (`if a > b { a } else { b }` is SSE's `max`, NaN handling included).
///
/// A plane's distance is `(o - plane) · (-1/d)`: the value of `(plane - o) · 1/d` bit for bit
/// but for the sign of a zero (rounding to nearest is symmetric under negation), with the
/// plane as the subtrahend, so that the AVX2 test folds its load into the subtraction.
pub(in crate::accel::bvh) struct Slab8 {
    origin: [f32; 3],
    neg_inv: [f32; 3],
    neg_inv_far: [f32; 3],
    negative: [bool; 3],
}

impl Slab8 {
    pub(in crate::accel::bvh) fn new(ray: &Ray) -> Self {
        let neg_inv = (-ray.inv_direction).to_array();
        let neg_inv_far = neg_inv.map(|i| i * SLAB_EXIT_WIDEN);
        Self { origin: ray.origin.to_array(), neg_inv, neg_inv_far, negative: negative(ray) }
    }
}

impl WideSlab<8> for Slab8 {
    #[inline(always)]
    fn test(&self, n: &WideNode<8>, t_min: f32, t_max: f32) -> Entered<8> {
        let mut enter = [t_min; 8];
        let mut exit = [t_max.min(f32::MAX); 8];
        for (k, (near, far)) in planes(n, self.negative).into_iter().enumerate() {
            for lane in 0..8 {
                let t_near = (self.origin[k] - near[lane]) * self.neg_inv[k];
                let t_far = (self.origin[k] - far[lane]) * self.neg_inv_far[k];
                enter[lane] = if t_near > enter[lane] { t_near } else { enter[lane] };
                exit[lane] = if t_far < exit[lane] { t_far } else { exit[lane] };
            }
        }
        let mask = (0..8).fold(0, |m, lane| m | ((enter[lane] <= exit[lane]) as u32) << lane);
        (mask, enter, exit)
    }

    fn octant(&self) -> u32 {
        octant(self.negative)
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2;

/// A child of a wide node to visit: an inner node (`count == 0`) or a leaf range, with its key
/// (entry distance for rays, squared distance for points) and the slot it came from
/// (`N · node + lane`; `u32::MAX` for the root), which names it.
#[derive(Clone, Copy, Default)]
pub(in crate::accel::bvh) struct Entry {
    pub child: u32,
    pub count: u32,
    pub key: f32,
    pub slot: u32,
}

/// Ask for the cache lines of the `bytes` from `p` ahead of use (a hint: never faults,
/// whatever the address).
#[inline(always)]
fn prefetch(p: *const u8, bytes: usize) {
    #[cfg(target_arch = "x86_64")]
    for line in (0..bytes).step_by(64) {
        // SAFETY: a prefetch is a hint and never faults; SSE is part of x86-64.
        unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.wrapping_add(line).cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, bytes);
}

/// The packed test's per-ray constants, kept out of line: inlined, the compiler computes
/// part of them before the traversal starts, for every ray, though most primary rays never
/// reach a leaf.
#[inline(never)]
fn prepare_pack<P: Primitive>(ray: &Ray) -> <P::Pack as Pack<P>>::RayData {
    <P::Pack as Pack<P>>::prepare(ray)
}

/// The node a wide slot names.
#[inline(always)]
pub(in crate::accel::bvh) fn slot_ref<const N: usize>(slot: u32) -> NodeRef {
    if slot == u32::MAX {
        NodeRef::WideRoot
    } else {
        NodeRef::WideSlot { node: slot / N as u32, lane: (slot % N as u32) as u8 }
    }
}

/// Whether the CPU runs the AVX2 traversal: AVX2, and the POPCNT and BMI1 instructions that
/// every AVX2 CPU has (without them, LLVM counts a node's entered children with a chain of
/// multiplies and shifts).
#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::is_x86_feature_detected!("avx2")
        && std::is_x86_feature_detected!("popcnt")
        && std::is_x86_feature_detected!("bmi1")
}

impl<P: Primitive> BvhAccel<P> {
    /// Closest or any hit on the eight-wide layout, with AVX2 where the CPU has it.
    pub(in crate::accel::bvh) fn trace_wide8<C: Counter, const ANY: bool>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        ray: &Ray,
        c: &mut C,
    ) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has the features, checked just now.
            return unsafe { self.trace_wide8_avx2::<C, ANY>(wide, ray, c) };
        }
        self.trace_wide_with::<C, ANY, 8, _>(wide, ray, Slab8::new(ray), c)
    }

    /// The eight-wide loop compiled with AVX2 (the leaf tests inline into it too).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    fn trace_wide8_avx2<C: Counter, const ANY: bool>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        ray: &Ray,
        c: &mut C,
    ) -> Option<Hit> {
        self.trace_wide_with::<C, ANY, 8, _>(wide, ray, avx2::Slab8Avx2::new(ray), c)
    }

    /// [`Self::trace_wide8`], uncounted, of every ray of a batch: the AVX2 check, the call and
    /// the loop's prologue (a stack probe, six saved registers) once per batch, not per ray.
    pub(in crate::accel::bvh) fn trace_wide8_batch<const ANY: bool>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        rays: &[Ray],
        out: &mut [Option<Hit>],
    ) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has the features, checked just now.
            return unsafe { self.trace_wide8_batch_avx2::<ANY>(wide, rays, out) };
        }
        for (ray, o) in rays.iter().zip(out) {
            *o = self.trace_wide8::<_, ANY>(wide, ray, &mut NoCount);
        }
    }

    /// The batch loop compiled with AVX2, each ray's walk inlined into it.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    fn trace_wide8_batch_avx2<const ANY: bool>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        rays: &[Ray],
        out: &mut [Option<Hit>],
    ) {
        for (ray, o) in rays.iter().zip(out) {
            *o = self.trace_wide_with::<NoCount, ANY, 8, _>(wide, ray, avx2::Slab8Avx2::new(ray), &mut NoCount);
        }
    }

    /// Closest or any hit on the four-wide layout.
    #[inline(always)]
    pub(in crate::accel::bvh) fn trace_wide4<C: Counter, const ANY: bool>(
        &self,
        wide: &PackedWide<4, P::Pack>,
        ray: &Ray,
        c: &mut C,
    ) -> Option<Hit> {
        self.trace_wide_with::<C, ANY, 4, _>(wide, ray, Slab4::new(ray), c)
    }

    /// The shared loop of closest and any hit on an `N`-wide layout; `ANY` returns on the
    /// first hit.
    #[inline(always)]
    fn trace_wide_with<C: Counter, const ANY: bool, const N: usize, S: WideSlab<N>>(
        &self,
        wide: &PackedWide<N, P::Pack>,
        ray: &Ray,
        slab: S,
        c: &mut C,
    ) -> Option<Hit> {
        let nodes = &wide.tree.nodes[..];
        if nodes.is_empty() || !ray.is_valid() {
            return None;
        }
        // Per-ray constants of the leaf test in use (packed or one primitive at a time), made
        // at the first leaf: most primary rays miss the mesh and never reach one.
        let (mut data, mut pack_data) = (None, None);
        let t_min = ray.t_min;
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        let mut stack = WideStack::new();
        let mut current = Entry { child: 0, count: 0, key: t_min, slot: u32::MAX };
        'walk: loop {
            c.visit(slot_ref::<N>(current.slot), current.key, f32::NAN);
            if current.count > 0 {
                let (first, count) = (current.child, current.count);
                let hit = if <P::Pack as Pack<P>>::PACKED {
                    let d = pack_data.get_or_insert_with(|| prepare_pack::<P>(ray));
                    self.test_packs::<C, ANY>(&wide.packs, first, count, d, S::AVX2, &mut best_t, &mut best, c)
                } else {
                    let d = data.get_or_insert_with(|| P::prepare(ray));
                    self.test_leaf::<C, ANY>(first, count, d, ray, &mut best_t, &mut best, c)
                };
                if hit {
                    c.stop(Stop::AnyHit);
                    break 'walk;
                }
            } else {
                let node = &nodes[current.child as usize];
                let found = slab.test(node, t_min, best_t);
                let (mask, enter, exit) = found;
                let base = N as u32 * current.child;
                for lane in 0..N {
                    let node = NodeRef::WideSlot { node: current.child, lane: lane as u8 };
                    c.box_test(node, enter[lane], exit[lane]);
                    if C::RECORDS && mask & (1 << lane) == 0 {
                        c.cull(node, Cull::of_slab(enter[lane], best_t));
                    }
                }
                if mask != 0 && mask & (mask - 1) == 0 {
                    // One child entered: descend without touching the stack.
                    let k = mask.trailing_zeros() as usize;
                    let slot = if C::RECORDS { base + k as u32 } else { u32::MAX };
                    current = Entry { child: node.child[k], count: node.count(k), key: enter[k], slot };
                    continue;
                }
                if mask != 0 {
                    // Several: push them in the octant's order, the first to visit on top,
                    // descend into the first and prefetch the second, now on top. Only that
                    // one, and its node or pack picked without a branch: a loop over all
                    // those pushed mispredicted its count and its leaf test, one and a half
                    // times per diffuse ray (callgrind), more than tinybvh's whole walk.
                    slab.push(node, base, &found, &mut stack, C::RECORDS);
                    current = stack.pop(C::RECORDS).expect("pushed just now");
                    // SAFETY: written by the push just now (it pushed two or more).
                    let (child, count) = unsafe {
                        let next = stack.len - 1;
                        (stack.child[next].assume_init(), stack.count[next].assume_init())
                    };
                    let node_at = nodes.as_ptr().wrapping_add(child as usize).cast::<u8>();
                    let pack_at = wide.packs.as_ptr().wrapping_add(child as usize).cast::<u8>();
                    let leaf = count > 0 && <P::Pack as Pack<P>>::PACKED;
                    prefetch(std::hint::select_unpredictable(leaf, pack_at, node_at), size_of::<WideNode<N>>());
                    continue;
                }
            }
            // Pop the next child whose box starts before the best hit (for any hit, every
            // entry's does: the best hit moves only to end the walk, and a child is pushed
            // only where its box starts before it).
            loop {
                match stack.pop(C::RECORDS) {
                    Some(e) if ANY || e.key <= best_t => {
                        current = e;
                        break;
                    }
                    Some(e) => c.cull(slot_ref::<N>(e.slot), Cull::Beyond { enter: e.key, best: best_t }),
                    None => {
                        c.stop(Stop::Exhausted);
                        break 'walk;
                    }
                }
            }
        }
        best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv })
    }
}

#[cfg(test)]
mod tests;
