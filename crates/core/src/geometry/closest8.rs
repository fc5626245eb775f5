//! The closest points on two [`Watertight4`] packs at once in AVX2's eight lanes: lanes 0..4
//! from the first pack, 4..8 from the second. Every step is that of
//! [`Watertight4::closest_points`] (Ericson's regions, all computed, the first match
//! selected), the same operations in the same order and no fused multiply-add, so each lane is
//! the four-lane answer, and so the scalar one, bit for bit. The eight-wide BVH answers point
//! queries on leaves of five to eight triangles this way.

use std::arch::x86_64::*;

use glam::Vec3;

use super::closest4::Closest;
use super::watertight4::{LANES, Watertight4};
use super::watertight8::to_array;

/// What a closest-point test of two packs found (lane `k` of the second pack is lane `4 + k`).
pub type Closest8 = Closest<{ 2 * LANES }>;

/// Three coordinates of eight lanes.
type V3 = [__m256; 3];

/// Vertex `vertex` of `a` (lanes 0..4) and `b` (4..8).
#[target_feature(enable = "avx2")]
fn vertex(a: &Watertight4, b: &Watertight4, vertex: usize) -> V3 {
    let (pa, pb) = (&a.v[vertex], &b.v[vertex]);
    // SAFETY: each half reads the four floats of one `[f32; 4]`.
    std::array::from_fn(|axis| unsafe { _mm256_loadu2_m128(pb[axis].as_ptr(), pa[axis].as_ptr()) })
}

#[target_feature(enable = "avx2")]
fn sub(x: V3, y: V3) -> V3 {
    [_mm256_sub_ps(x[0], y[0]), _mm256_sub_ps(x[1], y[1]), _mm256_sub_ps(x[2], y[2])]
}

/// `x + d * s`, per component.
#[target_feature(enable = "avx2")]
fn add_scaled(x: V3, d: V3, s: __m256) -> V3 {
    let f = |k: usize| _mm256_add_ps(x[k], _mm256_mul_ps(d[k], s));
    [f(0), f(1), f(2)]
}

/// `(x·x' + y·y') + z·z'`, the four-lane order.
#[target_feature(enable = "avx2")]
fn dot(x: V3, y: V3) -> __m256 {
    let xy = _mm256_add_ps(_mm256_mul_ps(x[0], y[0]), _mm256_mul_ps(x[1], y[1]));
    _mm256_add_ps(xy, _mm256_mul_ps(x[2], y[2]))
}

/// `if m { t } else { f }`, lane by lane (masks are all ones or all zeros).
#[target_feature(enable = "avx2")]
fn select(m: __m256, t: V3, f: V3) -> V3 {
    [_mm256_blendv_ps(f[0], t[0], m), _mm256_blendv_ps(f[1], t[1], m), _mm256_blendv_ps(f[2], t[2], m)]
}

#[target_feature(enable = "avx2")]
fn le(x: __m256, y: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_LE_OQ>(x, y)
}

#[target_feature(enable = "avx2")]
fn and3(x: __m256, y: __m256, z: __m256) -> __m256 {
    _mm256_and_ps(_mm256_and_ps(x, y), z)
}

/// The closest point of each lane's triangle of `a` and `b` to `p`, and its squared distance.
///
/// # Safety
/// The CPU has AVX2 (a safe call from code compiled with it).
#[target_feature(enable = "avx2")]
pub fn closest_points_pair(a: &Watertight4, b: &Watertight4, p: Vec3) -> Closest8 {
    let (va_, vb_, vc_) = (vertex(a, b, 0), vertex(a, b, 1), vertex(a, b, 2));
    let p = [_mm256_set1_ps(p.x), _mm256_set1_ps(p.y), _mm256_set1_ps(p.z)];
    let zero = _mm256_setzero_ps();
    let (ab, ac, ap) = (sub(vb_, va_), sub(vc_, va_), sub(p, va_));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    let bp = sub(p, vb_);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    let cp = sub(p, vc_);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    let cross = |x: __m256, y: __m256, z: __m256, w: __m256| _mm256_sub_ps(_mm256_mul_ps(x, y), _mm256_mul_ps(z, w));
    let vc = cross(d1, d4, d3, d2);
    let vb = cross(d5, d2, d1, d6);
    let va = cross(d3, d6, d5, d4);
    let (e43, e56) = (_mm256_sub_ps(d4, d3), _mm256_sub_ps(d5, d6));
    // From the last region the scalar code tests to the first, so the first match wins.
    let denom = _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_add_ps(_mm256_add_ps(va, vb), vc));
    let mut q = add_scaled(add_scaled(va_, ab, _mm256_mul_ps(vb, denom)), ac, _mm256_mul_ps(vc, denom));
    let in_bc = and3(le(va, zero), le(zero, e43), le(zero, e56));
    let bc = add_scaled(vb_, sub(vc_, vb_), _mm256_div_ps(e43, _mm256_add_ps(e43, e56)));
    q = select(in_bc, bc, q);
    let in_ac = and3(le(vb, zero), le(zero, d2), le(d6, zero));
    q = select(in_ac, add_scaled(va_, ac, _mm256_div_ps(d2, _mm256_sub_ps(d2, d6))), q);
    q = select(_mm256_and_ps(le(zero, d6), le(d5, d6)), vc_, q);
    let in_ab = and3(le(vc, zero), le(zero, d1), le(d3, zero));
    q = select(in_ab, add_scaled(va_, ab, _mm256_div_ps(d1, _mm256_sub_ps(d1, d3))), q);
    q = select(_mm256_and_ps(le(zero, d3), le(d4, d3)), vb_, q);
    q = select(_mm256_and_ps(le(d1, zero), le(d2, zero)), va_, q);
    let d = sub(q, p);
    Closest {
        d2: to_array(_mm256_min_ps(dot(d, d), _mm256_set1_ps(f32::MAX))),
        point: [to_array(q[0]), to_array(q[1]), to_array(q[2])],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane is the four-lane test's answer, bit for bit, on that test's cases (all seven
    /// regions, ties at their boundaries, zero-area triangles), with the packs in either order.
    #[test]
    fn each_lane_is_the_four_lane_answer() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the pair test is not used here");
            return;
        }
        let (tris, points) = super::super::closest4::tests::cases();
        let packs: Vec<Watertight4> =
            tris.chunks(LANES).map(|g| Watertight4::from_triangles(g.iter().copied())).collect();
        for p in &points {
            for pair in packs.windows(2) {
                // SAFETY: AVX2 was checked above.
                let got = unsafe { closest_points_pair(&pair[0], &pair[1], *p) };
                for (half, pack) in pair.iter().enumerate() {
                    let want = pack.closest_points(*p);
                    for lane in 0..LANES {
                        let k = half * LANES + lane;
                        assert_eq!(got.d2[k].to_bits(), want.d2[lane].to_bits(), "{p:?} lane {k}");
                        for axis in 0..3 {
                            assert_eq!(got.point[axis][k].to_bits(), want.point[axis][lane].to_bits(), "{p:?}");
                        }
                    }
                }
            }
        }
    }
}
