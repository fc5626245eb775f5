//! A 2×2 determinant with an exact sign in `f32` alone: the fallback of the watertight triangle
//! test, which recomputes edge functions that round to zero. The paper uses `f64`; WGSL has
//! no `f64` and no guaranteed fused multiply-add, so this uses error-free transformations that
//! need only correctly rounded `+ − ×` (which WGSL guarantees), and the GPU kernel
//! (`shaders/triangle_watertight.wgsl`) mirrors it operation for operation.
//!
//! Dekker, "A floating-point technique for extending the available precision" (1971): the exact
//! product of two floats as a sum of two; Knuth's two-sum (TAOCP vol. 2, §4.2.2); Shewchuk,
//! "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates" (1997):
//! the exact difference of two such sums as a non-overlapping expansion of four floats.

/// `a = hi + lo` with `hi` holding the upper 12 bits of the significand (Veltkamp's split).
#[inline(always)]
fn split(a: f32) -> (f32, f32) {
    let c = 4097.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a·b = x + y` exactly (Dekker), barring overflow and underflow.
#[inline(always)]
fn two_product(a: f32, b: f32) -> (f32, f32) {
    let x = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let err = ((x - ah * bh) - al * bh) - ah * bl;
    (x, al * bl - err)
}

/// `a + b = x + y` exactly (Knuth).
#[inline(always)]
fn two_sum(a: f32, b: f32) -> (f32, f32) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    (x, (a - av) + (b - bv))
}

/// `a − b = x + y` exactly.
#[inline(always)]
fn two_diff(a: f32, b: f32) -> (f32, f32) {
    let x = a - b;
    let bv = a - x;
    let av = x + bv;
    (x, (a - av) + (bv - b))
}

/// `px·qy − py·qx`, rounded, with the sign of the exact value (zero only when it is exactly
/// zero), for inputs whose products neither overflow nor underflow `f32`.
pub fn cross_exact(px: f32, py: f32, qx: f32, qy: f32) -> f32 {
    let (a1, a0) = two_product(px, qy);
    let (b1, b0) = two_product(py, qx);
    // Shewchuk's Two_Two_Diff: (a1 + a0) − (b1 + b0) = x3 + x2 + x1 + x0, smallest first.
    let (i, x0) = two_diff(a0, b0);
    let (j, z) = two_sum(a1, i);
    let (k, x1) = two_diff(z, b1);
    let (x3, x2) = two_sum(j, k);
    // Summed smallest first, the total keeps the sign of the largest non-zero component; it
    // can only round to zero when that component is a power of two, which then stands in.
    let sum = ((x0 + x1) + x2) + x3;
    if sum != 0.0 {
        return sum;
    }
    if x3 != 0.0 {
        x3
    } else if x2 != 0.0 {
        x2
    } else if x1 != 0.0 {
        x1
    } else {
        x0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The products of two f32 are exact in f64 and one f64 subtraction rounds once, so this
    /// has the exact sign and is within an f32 rounding of the exact value.
    fn reference(px: f32, py: f32, qx: f32, qy: f32) -> f64 {
        px as f64 * qy as f64 - py as f64 * qx as f64
    }

    fn check(px: f32, py: f32, qx: f32, qy: f32) {
        let got = cross_exact(px, py, qx, qy);
        let want = reference(px, py, qx, qy);
        let sign = |x: f64| {
            if x > 0.0 {
                1
            } else if x < 0.0 {
                -1
            } else {
                0
            }
        };
        assert_eq!(sign(got as f64), sign(want), "sign of {px}·{qy} − {py}·{qx}: {got} vs {want}");
        assert!((got as f64 - want).abs() <= want.abs() * 2.0 * f32::EPSILON as f64, "{got} vs {want}");
    }

    #[test]
    fn sign_is_exact_where_the_plain_difference_cancels() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for _ in 0..200_000 {
            let px: f32 = rng.random_range(-4.0..4.0);
            let qy: f32 = rng.random_range(-4.0..4.0);
            let qx: f32 = rng.random_range(-4.0..4.0);
            // py chosen so that py·qx is as close to px·qy as f32 allows, then nudged by ulps.
            let py = (px as f64 * qy as f64 / qx as f64) as f32;
            let nudge = rng.random_range(-2i32..=2);
            let py = f32::from_bits((py.to_bits() as i32 + nudge) as u32);
            check(px, py, qx, qy);
            check(px, qx, py, qy);
        }
    }

    #[test]
    fn zero_only_when_exactly_zero() {
        assert_eq!(cross_exact(3.0, 6.0, 1.0, 2.0), 0.0);
        assert_eq!(cross_exact(0.0, 0.0, 5.0, 7.0), 0.0);
        // 1·(1 + 2^-23)·(1 − 2^-23)... products differing only below f32's precision.
        let e = f32::EPSILON;
        check(1.0 + e, 1.0, 1.0, 1.0 - e);
        check(1.0 + e, 1.0 - e, 1.0, 1.0);
        check(3.0, 1.0 + e, 3.0, 1.0 + 2.0 * e);
    }
}
