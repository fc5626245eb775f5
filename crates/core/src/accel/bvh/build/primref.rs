//! The builders' working set: one 32-byte record per primitive (box and id), partitioned in
//! place so that every node's primitives stay contiguous in memory, as in Embree's `PrimRef`.

use glam::{Vec3A, Vec4};

use crate::geometry::Aabb;

/// A primitive's box, with its input index stored in the bits of `lo.w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PrimRef {
    lo: Vec4,
    hi: Vec4,
}

impl PrimRef {
    pub fn new(b: &Aabb, id: u32) -> Self {
        Self { lo: b.min.extend(f32::from_bits(id)), hi: b.max.extend(0.0) }
    }

    #[inline(always)]
    pub fn id(&self) -> u32 {
        self.lo.w.to_bits()
    }

    /// The w lane holds the id's bits (a denormal float, usually): clear it before any
    /// arithmetic, since SIMD lanes with denormals cost a microcode assist per operation.
    #[inline(always)]
    pub fn lo(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo.with_w(0.0))
    }

    #[inline(always)]
    pub fn hi(&self) -> Vec3A {
        Vec3A::from_vec4(self.hi)
    }

    /// Twice the box centre (the builders' split key; the factor 2 cancels everywhere).
    #[inline(always)]
    pub fn center2(&self) -> Vec3A {
        self.lo() + self.hi()
    }
}

/// A box being grown (SIMD lanes), convertible to [`Aabb`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Bounds {
    pub lo: Vec3A,
    pub hi: Vec3A,
}

impl Bounds {
    pub const EMPTY: Self = Self { lo: Vec3A::INFINITY, hi: Vec3A::NEG_INFINITY };

    #[inline(always)]
    pub fn grow_box(&mut self, p: &PrimRef) {
        self.lo = self.lo.min(p.lo());
        self.hi = self.hi.max(p.hi());
    }

    #[inline(always)]
    pub fn grow_point(&mut self, p: Vec3A) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    /// Grow by `p` where `mask` is set (all lanes set or none, in practice).
    #[inline(always)]
    pub fn grow_point_masked(&mut self, p: Vec3A, mask: glam::BVec3A) {
        self.lo = self.lo.min(Vec3A::select(mask, p, Vec3A::INFINITY));
        self.hi = self.hi.max(Vec3A::select(mask, p, Vec3A::NEG_INFINITY));
    }

    #[inline(always)]
    pub fn union(self, o: Self) -> Self {
        Self { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }

    #[inline(always)]
    pub fn extent(&self) -> Vec3A {
        self.hi - self.lo
    }

    /// Surface area, zero when empty (the empty box's extent is -inf on every axis; a grown
    /// box's is never negative). No branch: the sweeps call this in their inner loops.
    #[inline(always)]
    pub fn area(&self) -> f32 {
        let e = self.extent().max(Vec3A::ZERO);
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    pub fn largest_axis(&self) -> usize {
        self.to_aabb().largest_axis()
    }

    pub fn to_aabb(self) -> Aabb {
        Aabb::new(self.lo.into(), self.hi.into())
    }
}

/// A node's box and the box of its primitives' (doubled) centres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct NodeBounds {
    pub boxes: Bounds,
    pub centers: Bounds,
}

impl NodeBounds {
    pub const EMPTY: Self = Self { boxes: Bounds::EMPTY, centers: Bounds::EMPTY };

    /// Grow by a reference whose doubled centre `c` is already known.
    #[inline(always)]
    pub fn add(&mut self, r: &PrimRef, c: Vec3A) {
        self.boxes.grow_box(r);
        self.centers.grow_point(c);
    }

    /// Both boxes of both.
    pub fn union(self, o: Self) -> Self {
        Self { boxes: self.boxes.union(o.boxes), centers: self.centers.union(o.centers) }
    }

    /// Measured over `refs` in one pass.
    pub fn of(refs: &[PrimRef]) -> Self {
        let mut nb = Self::EMPTY;
        for r in refs {
            nb.add(r, r.center2());
        }
        nb
    }
}
