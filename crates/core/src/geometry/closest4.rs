//! The closest point on four triangles at once: Ericson's Voronoi-region method
//! ([`Triangle::closest_point`]) on the vertices a [`Watertight4`] pack stores lane by lane.
//! The scalar code returns from the first region that contains the point; here every region's
//! answer is computed on all lanes and the first matching one selected, with the scalar code's
//! operations in its order, so each lane is bit for bit the scalar answer (and no lane pays a
//! mispredicted branch). The wide BVH layouts answer point queries this way.

use glam::{BVec4A, Vec3, Vec4};

use super::watertight4::{LANES, Watertight4};

/// What a closest-point test of `L` lanes found, lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct Closest<const L: usize> {
    /// Squared distance from the query point to each lane's closest point (saturated at
    /// `f32::MAX`, as [`super::distance_squared`]; meaningless in unused lanes).
    pub d2: [f32; L],
    /// The closest points, coordinate by coordinate: `point[axis][lane]`.
    pub point: [[f32; L]; 3],
}

/// What [`Watertight4::closest_points`] found.
pub type Closest4 = Closest<LANES>;

impl<const L: usize> Closest<L> {
    /// Lane `lane`'s closest point.
    #[inline(always)]
    pub fn point(&self, lane: usize) -> Vec3 {
        Vec3::new(self.point[0][lane], self.point[1][lane], self.point[2][lane])
    }
}

/// Three coordinates of four lanes.
#[derive(Clone, Copy)]
struct V3x4([Vec4; 3]);

impl V3x4 {
    fn splat(p: Vec3) -> Self {
        Self(p.to_array().map(Vec4::splat))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    /// `self + d * s`, per component (the scalar `a + ab * s`).
    #[inline(always)]
    fn add_scaled(self, d: Self, s: Vec4) -> Self {
        Self([self.0[0] + d.0[0] * s, self.0[1] + d.0[1] * s, self.0[2] + d.0[2] * s])
    }
    /// glam's `Vec3::dot` order: `(x·x' + y·y') + z·z'`.
    #[inline(always)]
    fn dot(self, o: Self) -> Vec4 {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    /// `if m { a } else { self }`, lane by lane.
    #[inline(always)]
    fn select(self, m: BVec4A, a: Self) -> Self {
        Self([
            Vec4::select(m, a.0[0], self.0[0]),
            Vec4::select(m, a.0[1], self.0[1]),
            Vec4::select(m, a.0[2], self.0[2]),
        ])
    }
}

impl Watertight4 {
    /// Vertex `vertex` of every lane.
    #[inline(always)]
    fn vertex(&self, vertex: usize) -> V3x4 {
        V3x4(self.v[vertex].map(Vec4::from_array))
    }

    /// The closest point of each lane's triangle to `p`, and its squared distance.
    #[inline(always)]
    pub fn closest_points(&self, p: Vec3) -> Closest4 {
        let (a, b, c, p) = (self.vertex(0), self.vertex(1), self.vertex(2), V3x4::splat(p));
        let zero = Vec4::ZERO;
        let ab = b.sub(a);
        let ac = c.sub(a);
        let ap = p.sub(a);
        let (d1, d2) = (ab.dot(ap), ac.dot(ap));
        let bp = p.sub(b);
        let (d3, d4) = (ab.dot(bp), ac.dot(bp));
        let cp = p.sub(c);
        let (d5, d6) = (ab.dot(cp), ac.dot(cp));
        let vc = d1 * d4 - d3 * d2;
        let vb = d5 * d2 - d1 * d6;
        let va = d3 * d6 - d5 * d4;
        let (e43, e56) = (d4 - d3, d5 - d6);
        // From the last region the scalar code tests to the first, so the first match wins.
        let denom = Vec4::ONE / (va + vb + vc);
        let mut q = a.add_scaled(ab, vb * denom).add_scaled(ac, vc * denom);
        let in_bc = va.cmple(zero) & e43.cmpge(zero) & e56.cmpge(zero);
        q = q.select(in_bc, b.add_scaled(c.sub(b), e43 / (e43 + e56)));
        let in_ac = vb.cmple(zero) & d2.cmpge(zero) & d6.cmple(zero);
        q = q.select(in_ac, a.add_scaled(ac, d2 / (d2 - d6)));
        q = q.select(d6.cmpge(zero) & d5.cmple(d6), c);
        let in_ab = vc.cmple(zero) & d1.cmpge(zero) & d3.cmple(zero);
        q = q.select(in_ab, a.add_scaled(ab, d1 / (d1 - d3)));
        q = q.select(d3.cmpge(zero) & d4.cmple(d3), b);
        q = q.select(d1.cmple(zero) & d2.cmple(zero), a);
        let d = q.sub(p);
        Closest4 { d2: d.dot(d).min(Vec4::splat(f32::MAX)).to_array(), point: q.0.map(|x| x.to_array()) }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::geometry::{Triangle, distance_squared};

    /// Random triangles and points (all seven regions occur), integer grids (ties at region
    /// boundaries), zero-area triangles (a segment, a point), points on vertices and edges.
    pub(in crate::geometry) fn cases() -> (Vec<Triangle>, Vec<Vec3>) {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut f = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32 * 4.0 - 2.0
        };
        // Random, or with small integer coordinates (the regions' boundary comparisons then
        // meet equality often).
        let mut v = |grid: bool| {
            let x = Vec3::new(f(), f(), f());
            if grid { x.round() } else { x }
        };
        let mut tris: Vec<Triangle> = (0..2000).map(|_| Triangle::new(v(false), v(false), v(false))).collect();
        tris.push(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0));
        tris.push(Triangle::new(Vec3::ONE, Vec3::ONE, Vec3::ONE));
        tris.push(Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::Y));
        tris.extend((0..2000).map(|_| Triangle::new(v(true), v(true), v(true))));
        let mut points: Vec<Vec3> = (0..150).map(|_| v(false)).collect();
        points.extend((0..150).map(|_| v(true) * 0.5));
        points.extend([Vec3::ZERO, Vec3::X, Vec3::ONE, Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.25, 0.25, 0.0)]);
        (tris, points)
    }

    /// Every lane is the scalar answer, bit for bit, on [`cases`].
    #[test]
    fn each_lane_is_the_scalar_closest_point() {
        let (tris, points) = cases();
        let mut regions = std::collections::HashSet::new();
        for p in &points {
            for group in tris.chunks(LANES) {
                let got = Watertight4::new(group).closest_points(*p);
                for (lane, tri) in group.iter().enumerate() {
                    let want = tri.closest_point(*p);
                    assert_eq!(got.point(lane).to_array().map(f32::to_bits), want.to_array().map(f32::to_bits));
                    assert_eq!(got.d2[lane].to_bits(), distance_squared(want, *p).to_bits(), "{tri:?} {p:?}");
                    // Which vertex or edge the answer lies on (or none: the face).
                    let on = [tri.v0, tri.v1, tri.v2].map(|x| x == want);
                    regions.insert(on);
                }
            }
        }
        assert!(regions.len() >= 4, "vertex and face regions all occur: {regions:?}");
    }
}
