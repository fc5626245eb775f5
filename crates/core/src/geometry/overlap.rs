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

/// Bounds of the part of `tri` inside `b`: the triangle clipped against the six planes of the
/// box (Sutherland & Hodgman, "Reentrant Polygon Clipping", CACM 1974), then bounded and
/// intersected with `b` to absorb rounding. Empty when the triangle misses the box.
pub fn clip_triangle_bounds(tri: &Triangle, b: &Aabb) -> Aabb {
    let mut poly: Vec<Vec3> = vec![tri.v0, tri.v1, tri.v2];
    let mut next = Vec::with_capacity(9);
    for axis in 0..3 {
        for (plane, keep_above) in [(b.min[axis], true), (b.max[axis], false)] {
            next.clear();
            let inside = |p: &Vec3| if keep_above { p[axis] >= plane } else { p[axis] <= plane };
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                if inside(&p) {
                    next.push(p);
                }
                if inside(&p) != inside(&q) {
                    let t = (plane - p[axis]) / (q[axis] - p[axis]);
                    let mut x = p + (q - p) * t;
                    x[axis] = plane;
                    next.push(x);
                }
            }
            std::mem::swap(&mut poly, &mut next);
            if poly.is_empty() {
                return Aabb::EMPTY;
            }
        }
    }
    let clipped = Aabb::from_points(poly.iter().copied());
    let clipped = Aabb::new(clipped.min.max(b.min), clipped.max.min(b.max));
    if clipped.is_empty() { Aabb::EMPTY } else { clipped }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn inside_crossing_and_touching_overlap() {
        let inside = Triangle::new(Vec3::splat(0.2), Vec3::new(0.8, 0.2, 0.2), Vec3::new(0.2, 0.8, 0.5));
        assert!(triangle_box_overlap(&inside, &unit()));
        let big = Triangle::new(Vec3::new(-10.0, -10.0, 0.5), Vec3::new(10.0, -10.0, 0.5), Vec3::new(0.0, 10.0, 0.5));
        assert!(triangle_box_overlap(&big, &unit()), "box inside a huge triangle's span");
        let touching = Triangle::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0));
        assert!(triangle_box_overlap(&touching, &unit()));
    }

    #[test]
    fn separated_by_each_kind_of_axis() {
        // A face axis.
        let beside = Triangle::new(Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0));
        assert!(!triangle_box_overlap(&beside, &unit()));
        // The triangle's plane: a tilted plane passing a box corner, bounds overlapping.
        let plane = Triangle::new(Vec3::new(1.2, 1.2, 3.0), Vec3::new(3.0, 1.2, 1.2), Vec3::new(1.2, 3.0, 1.2));
        assert!(triangle_box_overlap(&Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y), &unit()));
        assert!(!triangle_box_overlap(&plane, &unit()));
        // A sliver passing the corner diagonally (bounds overlap on every axis).
        let sliver = Triangle::new(Vec3::new(2.6, -0.5, 0.5), Vec3::new(-0.5, 2.6, 0.5), Vec3::new(-0.5, 2.6, 0.6));
        assert!(!triangle_box_overlap(&sliver, &unit()));
    }

    #[test]
    fn clipping_bounds_the_part_inside() {
        let t = Triangle::new(Vec3::new(-1.0, 0.0, 0.5), Vec3::new(3.0, 0.0, 0.5), Vec3::new(-1.0, 4.0, 0.5));
        let c = clip_triangle_bounds(&t, &unit());
        assert_eq!(c, Aabb::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 1.0, 0.5)));
        // The box [1.6, 3]² lies beyond the hypotenuse x + y = 3: bounds overlap, the triangle does not.
        let far = Aabb::new(Vec3::new(1.6, 1.6, 0.0), Vec3::new(3.0, 3.0, 1.0));
        let c = clip_triangle_bounds(&t, &far);
        assert!(c.is_empty(), "{c:?}");
        let away = Aabb::new(Vec3::splat(5.0), Vec3::splat(6.0));
        assert!(clip_triangle_bounds(&t, &away).is_empty());
    }

    #[test]
    fn agrees_with_sampling_on_random_cases() {
        // Points sampled on the triangle that fall in the box prove overlap; the test must
        // never deny such a case.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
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
