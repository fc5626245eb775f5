//! Triangle–box overlap by the separating axis theorem: Akenine-Möller, "Fast 3D Triangle-Box
//! Overlap Testing" (JGT 2001). Thirteen candidate axes: the box's three face normals, the
//! triangle's normal, and the nine cross products of box and triangle edges.

use glam::Vec3;

use super::{Aabb, Triangle};

/// True when the triangle and the box share a point (touching counts).
pub fn triangle_box_overlap(tri: &Triangle, b: &Aabb) -> bool {
    let center = b.centroid();
    let half = 0.5 * b.extent();
    // Work in the box's frame.
    let v = [tri.v0 - center, tri.v1 - center, tri.v2 - center];

    // Box face normals: the triangle's bounds against the box.
    let lo = v[0].min(v[1]).min(v[2]);
    let hi = v[0].max(v[1]).max(v[2]);
    if lo.cmpgt(half).any() || hi.cmplt(-half).any() {
        return false;
    }

    // Nine axes: box edge directions crossed with triangle edges.
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    for e in edges {
        for axis in [Vec3::X.cross(e), Vec3::Y.cross(e), Vec3::Z.cross(e)] {
            let p = [axis.dot(v[0]), axis.dot(v[1]), axis.dot(v[2])];
            let radius = half.dot(axis.abs());
            let (min, max) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            if min > radius || max < -radius {
                return false;
            }
        }
    }

    // The triangle's plane against the box.
    let normal = edges[0].cross(edges[1]);
    let distance = normal.dot(v[0]);
    let radius = half.dot(normal.abs());
    distance.abs() <= radius
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn inside_crossing_and_touching_overlap() {
        let inside = Triangle::new(
            Vec3::splat(0.2),
            Vec3::new(0.8, 0.2, 0.2),
            Vec3::new(0.2, 0.8, 0.5),
        );
        assert!(triangle_box_overlap(&inside, &unit()));
        let big = Triangle::new(
            Vec3::new(-10.0, -10.0, 0.5),
            Vec3::new(10.0, -10.0, 0.5),
            Vec3::new(0.0, 10.0, 0.5),
        );
        assert!(
            triangle_box_overlap(&big, &unit()),
            "box inside a huge triangle's span"
        );
        let touching = Triangle::new(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        );
        assert!(triangle_box_overlap(&touching, &unit()));
    }

    #[test]
    fn separated_by_each_kind_of_axis() {
        // A face axis.
        let beside = Triangle::new(
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
        );
        assert!(!triangle_box_overlap(&beside, &unit()));
        // The triangle's plane: a tilted plane passing a box corner, bounds overlapping.
        let plane = Triangle::new(
            Vec3::new(1.2, 1.2, 3.0),
            Vec3::new(3.0, 1.2, 1.2),
            Vec3::new(1.2, 3.0, 1.2),
        );
        assert!(triangle_box_overlap(
            &Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y),
            &unit()
        ));
        assert!(!triangle_box_overlap(&plane, &unit()));
        // A sliver passing the corner diagonally (bounds overlap on every axis).
        let sliver = Triangle::new(
            Vec3::new(2.6, -0.5, 0.5),
            Vec3::new(-0.5, 2.6, 0.5),
            Vec3::new(-0.5, 2.6, 0.6),
        );
        assert!(!triangle_box_overlap(&sliver, &unit()));
    }

    #[test]
    fn agrees_with_sampling_on_random_cases() {
        // Points sampled on the triangle that fall in the box prove overlap; the test must
        // never deny such a case.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) * 3.0 - 1.0
        };
        for _ in 0..2000 {
            let t = Triangle::new(
                Vec3::new(rnd(), rnd(), rnd()),
                Vec3::new(rnd(), rnd(), rnd()),
                Vec3::new(rnd(), rnd(), rnd()),
            );
            let sampled = (0..=20).any(|i| {
                (0..=20 - i).any(|j| {
                    let (u, v) = (i as f32 / 20.0, j as f32 / 20.0);
                    unit().contains(t.v0 + u * (t.v1 - t.v0) + v * (t.v2 - t.v0))
                })
            });
            if sampled {
                assert!(triangle_box_overlap(&t, &unit()), "{t:?}");
            }
        }
    }
}
