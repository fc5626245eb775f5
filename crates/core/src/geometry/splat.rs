//! A per-ray constant of the packed leaf tests, held in memory as eight equal lanes: the
//! four-lane tests read half of it, the eight-lane AVX2 tests load it whole as an operand.
//! Held as four lanes, the eight-lane tests widened it on entry to every leaf, and the
//! compiler kept the widened copies on the stack: some twenty instructions per leaf visited.

use glam::Vec4;

/// One `f32` in eight lanes, aligned for a single load.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Splat8([f32; 8]);

impl Splat8 {
    /// `x` in every lane.
    pub fn new(x: f32) -> Self {
        Self([x; 8])
    }

    /// Four of the lanes.
    #[inline(always)]
    pub fn v4(&self) -> Vec4 {
        Vec4::new(self.0[0], self.0[1], self.0[2], self.0[3])
    }

    /// All eight lanes in an AVX register.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub fn m256(&self) -> std::arch::x86_64::__m256 {
        // SAFETY: eight f32 and an __m256 have the same size, and every bit pattern is valid.
        unsafe { std::mem::transmute::<[f32; 8], std::arch::x86_64::__m256>(self.0) }
    }
}
