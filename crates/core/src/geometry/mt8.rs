//! Two [`Mt4`] packs tested at once in AVX2's eight lanes: lanes 0..4 from the first pack,
//! 4..8 from the second. Every step is that of [`Mt4::intersect`] in the same order (no fused
//! multiply-add), so each lane answers as the scalar Möller–Trumbore test, bit for bit.

use std::arch::x86_64::*;

use super::Splat8;
use super::mt4::{Mt4, Mt4Ray};
use super::watertight4::Hits;
use super::watertight8::{Hits8, in_range, to_array};

/// The eight lanes of `a` and `b` against the ray `r` was made for, hits kept in
/// `[ray.t_min, t_max]`.
///
/// # Safety
/// The CPU has AVX2 (a safe call from code compiled with it).
#[target_feature(enable = "avx2")]
#[inline]
pub fn mt_intersect_pair(a: &Mt4, b: &Mt4, r: &Mt4Ray, t_max: f32) -> Hits8 {
    let at = |vertex: usize, axis: usize| {
        // SAFETY: each half reads the four floats of one `[f32; 4]`.
        unsafe { _mm256_loadu2_m128(b.0.v[vertex][axis].as_ptr(), a.0.v[vertex][axis].as_ptr()) }
    };
    let (add, sub, mul) = (
        |x: __m256, y: __m256| _mm256_add_ps(x, y),
        |x: __m256, y: __m256| _mm256_sub_ps(x, y),
        |x: __m256, y: __m256| _mm256_mul_ps(x, y),
    );
    let dot = |x: [__m256; 3], y: [__m256; 3]| add(add(mul(x[0], y[0]), mul(x[1], y[1])), mul(x[2], y[2]));
    let cross = |x: [__m256; 3], y: [__m256; 3]| {
        [
            sub(mul(x[1], y[2]), mul(y[1], x[2])),
            sub(mul(x[2], y[0]), mul(y[2], x[0])),
            sub(mul(x[0], y[1]), mul(y[0], x[1])),
        ]
    };
    let v0 = [at(0, 0), at(0, 1), at(0, 2)];
    let e1 = [sub(at(1, 0), v0[0]), sub(at(1, 1), v0[1]), sub(at(1, 2), v0[2])];
    let e2 = [sub(at(2, 0), v0[0]), sub(at(2, 1), v0[1]), sub(at(2, 2), v0[2])];
    let d = r.direction.each_ref().map(Splat8::m256);
    let p = cross(d, e2);
    let det = dot(e1, p);
    let inv_det = _mm256_div_ps(_mm256_set1_ps(1.0), det);
    let o = r.origin.each_ref().map(Splat8::m256);
    let s = [sub(o[0], v0[0]), sub(o[1], v0[1]), sub(o[2], v0[2])];
    let u = mul(dot(s, p), inv_det);
    let q = cross(s, e1);
    let w = mul(dot(d, q), inv_det);
    let t = mul(dot(e2, q), inv_det);
    let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
    let outside_v = _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(w, zero), _mm256_cmp_ps::<_CMP_GT_OQ>(add(u, w), one));
    let inside = _mm256_andnot_ps(
        outside_v,
        _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero),
            _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(u, zero), _mm256_cmp_ps::<_CMP_LE_OQ>(u, one)),
        ),
    );
    let in_range = in_range(t, r.t_min.m256(), t_max);
    Hits {
        mask: _mm256_movemask_ps(_mm256_and_ps(inside, in_range)) as u32,
        t: to_array(t),
        u: to_array(u),
        v: to_array(w),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::watertight8::tests::pair_lanes_match_four;

    /// Each lane of the pair is the four-lane test's lane, bit for bit, in groups of five to
    /// eight (the second pack partly unused, as in a leaf of that size), both range limits.
    #[test]
    fn each_lane_is_the_four_lane_test() {
        pair_lanes_match_four(
            |tris, ray, t_max| Mt4::new(tris).intersect(&Mt4Ray::new(ray), t_max),
            // SAFETY: the checker runs this only where the CPU has AVX2.
            |a, b, ray, t_max| unsafe { mt_intersect_pair(&Mt4::new(a), &Mt4::new(b), &Mt4Ray::new(ray), t_max) },
        );
    }
}
