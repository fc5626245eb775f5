//! Two [`Watertight4`] packs tested at once in AVX2's eight lanes: lanes 0..4 from the first
//! pack, 4..8 from the second. Every step is that of [`Watertight4::intersect`], the same
//! operations in the same order (no fused multiply-add), so each lane's answer is the
//! four-lane test's, and so the scalar test's, bit for bit. The eight-wide BVH tests leaves of
//! five to eight triangles this way: one test instead of two.

use std::arch::x86_64::*;

use super::Splat8;
use super::watertight4::{Hits, LANES, Watertight4, Watertight4Ray, exact_lanes};

/// What a test of two packs found (lane `k` of the second pack is lane `4 + k`).
pub type Hits8 = Hits<{ 2 * LANES }>;

/// Each axis's coordinate of one vertex of `a` (lanes 0..4) and `b` (4..8), relative to the
/// ray origin, in the ray's permuted axes.
#[target_feature(enable = "avx2")]
fn relative(a: &Watertight4, b: &Watertight4, r: &Watertight4Ray, vertex: usize) -> [__m256; 3] {
    let (pa, pb) = (&a.v[vertex], &b.v[vertex]);
    let [kx, ky, kz] = r.axes;
    let load = |axis: usize, origin: &Splat8| {
        // SAFETY: each half reads the four floats of one `[f32; 4]`.
        let lanes = unsafe { _mm256_loadu2_m128(pb[axis].as_ptr(), pa[axis].as_ptr()) };
        _mm256_sub_ps(lanes, origin.m256())
    };
    [load(kx as usize, &r.origin[0]), load(ky as usize, &r.origin[1]), load(kz as usize, &r.origin[2])]
}

/// The eight lanes of `a` and `b` against the ray `r` was made for, hits kept in
/// `[ray.t_min, t_max]`.
///
/// # Safety
/// The CPU has AVX2 (a safe call from code compiled with it).
///
/// Inlined into the eight-wide traversal: out of line, the call clobbers every vector
/// register, and inlining it was 5-10% faster on primary and diffuse rays (dragon, Zen 3).
#[target_feature(enable = "avx2")]
#[inline]
pub fn intersect_pair(a: &Watertight4, b: &Watertight4, r: &Watertight4Ray, t_max: f32) -> Hits8 {
    let (pa, pb, pc) = (relative(a, b, r, 0), relative(a, b, r, 1), relative(a, b, r, 2));
    let [sx, sy, sz] = r.shear.each_ref().map(Splat8::m256);
    let shear = |p: &[__m256; 3], s: __m256, axis: usize| _mm256_sub_ps(p[axis], _mm256_mul_ps(s, p[2]));
    let (ax, ay) = (shear(&pa, sx, 0), shear(&pa, sy, 1));
    let (bx, by) = (shear(&pb, sx, 0), shear(&pb, sy, 1));
    let (cx, cy) = (shear(&pc, sx, 0), shear(&pc, sy, 1));
    let cross = |p: __m256, q: __m256, r: __m256, s: __m256| _mm256_sub_ps(_mm256_mul_ps(p, q), _mm256_mul_ps(r, s));
    let mut u = cross(cx, by, cy, bx);
    let mut v = cross(ax, cy, ay, cx);
    let mut w = cross(bx, ay, by, ax);
    let zero = _mm256_setzero_ps();
    let is_zero = |x: __m256| _mm256_cmp_ps::<_CMP_EQ_OQ>(x, zero);
    let rounded_to_zero = _mm256_movemask_ps(_mm256_or_ps(_mm256_or_ps(is_zero(u), is_zero(v)), is_zero(w))) as u32;
    if rounded_to_zero != 0 {
        let edges = [ax, ay, bx, by, cx, cy].map(to_array);
        [u, v, w] = exact_lanes(rounded_to_zero, edges, [u, v, w].map(to_array)).map(from_array);
    }
    let below = |x: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(x, zero);
    let above = |x: __m256| _mm256_cmp_ps::<_CMP_GT_OQ>(x, zero);
    let negative = _mm256_or_ps(_mm256_or_ps(below(u), below(v)), below(w));
    let positive = _mm256_or_ps(_mm256_or_ps(above(u), above(v)), above(w));
    let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
    let (az, bz, cz) = (_mm256_mul_ps(sz, pa[2]), _mm256_mul_ps(sz, pb[2]), _mm256_mul_ps(sz, pc[2]));
    let t_scaled = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(u, az), _mm256_mul_ps(v, bz)), _mm256_mul_ps(w, cz));
    let inv_det = _mm256_div_ps(_mm256_set1_ps(1.0), det);
    let t = _mm256_mul_ps(t_scaled, inv_det);
    // Vec4's `cmpne` is the unordered compare: NaN counts as "not equal" there too.
    let inside = _mm256_andnot_ps(_mm256_and_ps(negative, positive), _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero));
    let in_range = in_range(t, r.t_min.m256(), t_max);
    Hits {
        mask: _mm256_movemask_ps(_mm256_and_ps(inside, in_range)) as u32,
        t: to_array(t),
        u: to_array(_mm256_mul_ps(v, inv_det)),
        v: to_array(_mm256_mul_ps(w, inv_det)),
    }
}

/// Lanes whose `t` lies in `[t_min, t_max]` and is finite (the scalar tests' range check).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn in_range(t: __m256, t_min: __m256, t_max: f32) -> __m256 {
    let abs_t = _mm256_and_ps(t, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX)));
    let bounded =
        _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(t, t_min), _mm256_cmp_ps::<_CMP_LE_OQ>(t, _mm256_set1_ps(t_max)));
    _mm256_and_ps(bounded, _mm256_cmp_ps::<_CMP_LT_OQ>(abs_t, _mm256_set1_ps(f32::INFINITY)))
}

/// The lane of `mask` (non-empty) that [`Hits::nearest`] picks, without its branches (it
/// mispredicted on closest-hit rays): the lanes outside `mask` set to +∞, their minimum spread
/// to every lane, then the last lane at it (a lane hit has a finite `t`).
///
/// # Safety
/// The CPU has AVX2 (a safe call from code compiled with it).
#[target_feature(enable = "avx2")]
#[inline]
pub fn nearest8(t: &[f32; 8], mask: u32) -> usize {
    let bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let hit = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(mask as i32), bit), bit);
    // SAFETY: eight f32.
    let t = unsafe { _mm256_loadu_ps(t.as_ptr()) };
    let t = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), t, _mm256_castsi256_ps(hit));
    let m = _mm256_min_ps(t, _mm256_permute2f128_ps::<1>(t, t));
    let m = _mm256_min_ps(m, _mm256_shuffle_ps::<0b01_00_11_10>(m, m));
    let m = _mm256_min_ps(m, _mm256_shuffle_ps::<0b10_11_00_01>(m, m));
    let at = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(t, m)) as u32 & mask;
    (u32::BITS - 1 - at.leading_zeros()) as usize
}

/// The lanes of `x` (a reinterpretation: the same 32 bytes).
#[inline(always)]
pub(super) fn to_array(x: __m256) -> [f32; 8] {
    // SAFETY: `__m256` is eight floats.
    unsafe { std::mem::transmute(x) }
}

/// Eight floats as a vector (a reinterpretation: the same 32 bytes).
#[inline(always)]
fn from_array(x: [f32; 8]) -> __m256 {
    // SAFETY: as in `to_array`.
    unsafe { std::mem::transmute(x) }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::geometry::{Ray, Triangle};

    /// Each lane of `pair` (a test of five to eight triangles: four, then the rest) is lane
    /// of `four` on its pack, bit for bit, on the four-lane test's hard cases, both range
    /// limits. Skipped (with a line) where the CPU has no AVX2, which the pair tests need.
    pub(in crate::geometry) fn pair_lanes_match_four(
        four: impl Fn(&[Triangle], &Ray, f32) -> Hits<LANES>,
        pair: impl Fn(&[Triangle], &[Triangle], &Ray, f32) -> Hits8,
    ) {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the pair test is never used here");
            return;
        }
        let (tris, rays) = crate::geometry::watertight4::tests::hard_cases();
        let mut hits = 0;
        for (j, ray) in rays.iter().enumerate() {
            for (i, group) in tris.chunks(5 + j % 4).filter(|g| g.len() > LANES).enumerate() {
                let t_max = if i % 3 == 0 { 0.5 } else { f32::INFINITY };
                let (a, b) = (&group[..LANES], &group[LANES..]);
                let both = pair(a, b, ray, t_max);
                for (k, one) in [four(a, ray, t_max), four(b, ray, t_max)].iter().enumerate() {
                    assert_eq!((both.mask >> (LANES * k)) & 0xf, one.mask, "{group:?} {ray:?}");
                    for lane in (0..LANES).filter(|l| one.mask & (1 << l) != 0) {
                        hits += 1;
                        let l8 = LANES * k + lane;
                        let bits = |h: [f32; 3]| h.map(f32::to_bits);
                        assert_eq!(
                            bits([both.t[l8], both.u[l8], both.v[l8]]),
                            bits([one.t[lane], one.u[lane], one.v[lane]])
                        );
                    }
                }
            }
        }
        assert!(hits > 500, "the rays hit something ({hits})");
    }

    /// The branch-free pick is the scalar loop's, ties (last of equal) included.
    #[test]
    fn nearest8_is_the_scalar_pick() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the pair test is never used here");
            return;
        }
        let values = [0.5, 0.25, 1.0, 0.25, 3.0, 0.5, 0.25, 2.0];
        for rotate in 0..8 {
            let mut t = values;
            t.rotate_left(rotate);
            let hits = Hits8 { mask: 0, t, u: [0.0; 8], v: [0.0; 8] };
            for mask in 1..256 {
                assert_eq!(unsafe { nearest8(&t, mask) }, hits.nearest(mask), "{t:?} {mask:#b}");
            }
        }
    }

    #[test]
    fn each_lane_is_the_four_lane_test() {
        pair_lanes_match_four(
            |tris, ray, t_max| Watertight4::new(tris).intersect(&Watertight4Ray::new(ray), t_max),
            // SAFETY: the checker runs this only where the CPU has AVX2.
            |a, b, ray, t_max| unsafe {
                intersect_pair(&Watertight4::new(a), &Watertight4::new(b), &Watertight4Ray::new(ray), t_max)
            },
        );
    }
}
