//! The eight-wide node test and push with AVX2 intrinsics: one register per plane of eight
//! child boxes, and the entered children stored to the stack eight lanes at a time. Built
//! only where the CPU has AVX2 (see [`super::has_avx2`]); answers are those of the portable
//! [`super::Slab8`], bit for bit (tested in the parent module).

use std::arch::x86_64::*;
use std::mem::offset_of;

use super::{Entered, Ray, SLAB_EXIT_WIDEN, STACK, WideNode, WideSlab, WideStack, negative, octant};
use crate::accel::bvh::wide::COUNT_SHIFT;

/// For each mask of the positions (in visiting order) of entered children: those
/// positions, last first, one per byte (the rest 0), to gather them with one permute.
const LAST_FIRST: [u64; 256] = {
    let mut table = [0u64; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut i, mut byte) = (8, 0);
        while i > 0 {
            i -= 1;
            if mask >> i & 1 == 1 {
                table[mask] |= (i as u64) << (8 * byte);
                byte += 1;
            }
        }
        mask += 1;
    }
    table
};

/// Eight boxes in one AVX register per plane. Made only where the CPU has AVX2 (the
/// traversal that builds it is entered after the check).
pub(in crate::accel::bvh) struct Slab8Avx2 {
    origin: [__m256; 3],
    /// `-1/d` and `-1/d` widened: see [`super::Slab8`] for why negated.
    neg_inv: [__m256; 3],
    neg_inv_far: [__m256; 3],
    /// Byte offsets in a node of the near and far plane of x, then y, then z, for the ray's
    /// octant, so that a node's loads need no choice per axis.
    planes: &'static [usize; 6],
    octant: u32,
}

/// [`Slab8Avx2::planes`] of each octant (bit `k`: direction component `k` negative, whose
/// near plane is then the box maximum).
const PLANES: [[usize; 6]; 8] = {
    let lo = [offset_of!(WideNode<8>, lo_x), offset_of!(WideNode<8>, lo_y), offset_of!(WideNode<8>, lo_z)];
    let hi = [offset_of!(WideNode<8>, hi_x), offset_of!(WideNode<8>, hi_y), offset_of!(WideNode<8>, hi_z)];
    let mut table = [[0; 6]; 8];
    let mut octant = 0;
    while octant < 8 {
        let mut k = 0;
        while k < 3 {
            let negative = octant >> k & 1 == 1;
            table[octant][2 * k] = if negative { hi[k] } else { lo[k] };
            table[octant][2 * k + 1] = if negative { lo[k] } else { hi[k] };
            k += 1;
        }
        octant += 1;
    }
    table
};

impl Slab8Avx2 {
    #[target_feature(enable = "avx2")]
    pub(in crate::accel::bvh) fn new(ray: &Ray) -> Self {
        // Component by component: indexing a Vec3 by a closure's argument stayed a match.
        let (o, neg_inv) = (ray.origin, -ray.inv_direction);
        let far = neg_inv * SLAB_EXIT_WIDEN;
        let octant = octant(negative(ray));
        Self {
            origin: [_mm256_set1_ps(o.x), _mm256_set1_ps(o.y), _mm256_set1_ps(o.z)],
            neg_inv: [_mm256_set1_ps(neg_inv.x), _mm256_set1_ps(neg_inv.y), _mm256_set1_ps(neg_inv.z)],
            neg_inv_far: [_mm256_set1_ps(far.x), _mm256_set1_ps(far.y), _mm256_set1_ps(far.z)],
            planes: &PLANES[octant as usize],
            octant,
        }
    }

    #[target_feature(enable = "avx2")]
    fn slab(&self, n: &WideNode<8>, t_min: f32, t_max: f32) -> Entered<8> {
        let mut enter = _mm256_set1_ps(t_min);
        let mut exit = _mm256_set1_ps(t_max.min(f32::MAX));
        let node = (n as *const WideNode<8>).cast::<u8>();
        for k in 0..3 {
            let (near, far) = (self.planes[2 * k], self.planes[2 * k + 1]);
            // SAFETY: the offsets are those of two `[f32; 8]` fields of the node.
            let (near, far) =
                unsafe { (_mm256_loadu_ps(node.add(near).cast()), _mm256_loadu_ps(node.add(far).cast())) };
            let t_near = _mm256_mul_ps(_mm256_sub_ps(self.origin[k], near), self.neg_inv[k]);
            let t_far = _mm256_mul_ps(_mm256_sub_ps(self.origin[k], far), self.neg_inv_far[k]);
            // maxps/minps keep the second operand for NaN, as glam's Vec4 does.
            enter = _mm256_max_ps(t_near, enter);
            exit = _mm256_min_ps(t_far, exit);
        }
        let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(enter, exit)) as u32;
        let (mut e, mut x) = ([0.0f32; 8], [0.0f32; 8]);
        // SAFETY: eight f32 each.
        unsafe {
            _mm256_storeu_ps(e.as_mut_ptr(), enter);
            _mm256_storeu_ps(x.as_mut_ptr(), exit);
        }
        (mask, e, x)
    }

    /// The portable `push`, with permutes: the node's fields put in visiting order by its
    /// `order`, the entered ones among them (the slab's compare, in that order) picked
    /// last first through [`LAST_FIRST`], and stored eight lanes at a time. The order
    /// permutes do not wait for the compare, so only one permute lies between the
    /// table lookup and the stores the next pop reads.
    #[target_feature(enable = "avx2")]
    fn push_avx2(&self, n: &WideNode<8>, base: u32, found: &Entered<8>, stack: &mut WideStack, slots: bool) {
        let (mask, enter, exit) = found;
        let at = stack.len;
        assert!(at + 8 <= STACK, "the stack holds seven entries per level");
        // SAFETY: the loads read eight values of the node or of `enter` and `exit`; the
        // stores write eight entries from `at`, within the stack (checked above).
        unsafe {
            let order = _mm256_loadu_si256(n.order.as_ptr().cast());
            let lanes = _mm256_and_si256(
                _mm256_srlv_epi32(order, _mm256_set1_epi32(3 * self.octant as i32)),
                _mm256_set1_epi32(7),
            );
            let enter = _mm256_loadu_ps(enter.as_ptr());
            // Lane i: the child visited i-th was entered (the slab's own compare).
            let entered = _mm256_cmp_ps::<_CMP_LE_OQ>(enter, _mm256_loadu_ps(exit.as_ptr()));
            let positions = _mm256_movemask_ps(_mm256_permutevar8x32_ps(entered, lanes)) as usize;
            let key = _mm256_permutevar8x32_ps(enter, lanes);
            let child = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(n.child.as_ptr().cast()), lanes);
            let count = _mm256_permutevar8x32_epi32(_mm256_srli_epi32::<{ COUNT_SHIFT as i32 }>(order), lanes);
            let pick = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(LAST_FIRST[positions] as i64));
            _mm256_storeu_ps(stack.key.as_mut_ptr().add(at).cast(), _mm256_permutevar8x32_ps(key, pick));
            _mm256_storeu_si256(stack.child.as_mut_ptr().add(at).cast(), _mm256_permutevar8x32_epi32(child, pick));
            _mm256_storeu_si256(stack.count.as_mut_ptr().add(at).cast(), _mm256_permutevar8x32_epi32(count, pick));
            if slots {
                let slot = _mm256_add_epi32(_mm256_set1_epi32(base as i32), _mm256_permutevar8x32_epi32(lanes, pick));
                _mm256_storeu_si256(stack.slot.as_mut_ptr().add(at).cast(), slot);
            }
        }
        stack.len = at + mask.count_ones() as usize;
    }
}

impl WideSlab<8> for Slab8Avx2 {
    const AVX2: bool = true;

    #[inline(always)]
    fn test(&self, n: &WideNode<8>, t_min: f32, t_max: f32) -> Entered<8> {
        // SAFETY: a Slab8Avx2 exists only where the CPU has AVX2 (`new` needs it).
        unsafe { self.slab(n, t_min, t_max) }
    }

    fn octant(&self) -> u32 {
        self.octant
    }

    #[inline(always)]
    fn push(&self, n: &WideNode<8>, base: u32, found: &Entered<8>, stack: &mut WideStack, slots: bool) {
        // SAFETY: as in `test`.
        unsafe { self.push_avx2(n, base, found, stack, slots) }
    }
}
