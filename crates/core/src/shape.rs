//! The primitives of a lecture in one type: triangles, spheres and axis-aligned rectangles
//! (a plane bounded to a box), so that every structure traces mixed scenes through
//! [`Primitive`] and the ray–sphere and ray–plane tests are queried like triangles.

use glam::{Vec2, Vec3};

use crate::Primitive;
use crate::geometry::{Aabb, Plane, Ray, Sphere, Triangle, UnitFrame, clip_triangle_bounds, triangle_box_overlap};

/// An axis-aligned rectangle: the plane `p[axis] = offset` within `bounds` on the other two
/// axes (a floor, a wall). Its box is flat on `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// The plane's normal axis.
    pub axis: usize,
    /// Its box: `min[axis] == max[axis]`, the plane's offset.
    pub bounds: Aabb,
}

impl Rect {
    /// The rectangle on the plane `p[axis] = offset` spanning `lo..hi` on the other axes
    /// (the `axis` components of `lo` and `hi` are ignored).
    pub fn new(axis: usize, offset: f32, lo: Vec3, hi: Vec3) -> Self {
        let (mut lo, mut hi) = (lo.min(hi), lo.max(hi));
        lo[axis] = offset;
        hi[axis] = offset;
        Self { axis, bounds: Aabb::new(lo, hi) }
    }

    /// The plane it lies in.
    pub fn plane(&self) -> Plane {
        let mut n = Vec3::ZERO;
        n[self.axis] = 1.0;
        Plane { normal: n, offset: self.bounds.min[self.axis] }
    }

    /// The ray–plane test, then the hit point inside the rectangle; uv across it.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let t = self.plane().intersect(ray, t_max)?;
        let p = ray.at(t);
        let (u, v) = ((self.axis + 1) % 3, (self.axis + 2) % 3);
        let (b, e) = (self.bounds.min, self.bounds.max);
        let inside = (b[u]..=e[u]).contains(&p[u]) && (b[v]..=e[v]).contains(&p[v]);
        let uv = |k: usize| if e[k] > b[k] { (p[k] - b[k]) / (e[k] - b[k]) } else { 0.0 };
        inside.then(|| (t, Vec2::new(uv(u), uv(v))))
    }
}

/// One primitive of a mixed scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A triangle (Möller–Trumbore).
    Triangle(Triangle),
    /// A sphere (the stable quadratic).
    Sphere(Sphere),
    /// An axis-aligned rectangle (ray–plane, then inside the bounds).
    Rect(Rect),
}

impl Shape {
    /// The unit surface normal at `p` on the shape (not flipped toward any viewer).
    pub fn normal_at(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Triangle(t) => (t.v1 - t.v0).cross(t.v2 - t.v0).normalize_or_zero(),
            Shape::Sphere(s) => (p - s.center).normalize_or_zero(),
            Shape::Rect(r) => r.plane().normal,
        }
    }

    /// A short name of its kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Triangle(_) => "triangle",
            Shape::Sphere(_) => "sphere",
            Shape::Rect(_) => "rectangle",
        }
    }
}

impl Primitive for Shape {
    type RayData = ();
    type Pack = crate::primitive::Unpacked;
    fn prepare(_: &Ray) {}
    fn bounds(&self) -> Aabb {
        match self {
            Shape::Triangle(t) => t.bounds(),
            Shape::Sphere(s) => s.bounds(),
            Shape::Rect(r) => r.bounds,
        }
    }
    fn intersect(&self, _: &(), ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        match self {
            Shape::Triangle(t) => t.intersect(ray, t_max),
            Shape::Sphere(s) => s.intersect(ray, t_max),
            Shape::Rect(r) => r.intersect(ray, t_max),
        }
    }
    fn closest_point(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Triangle(t) => t.closest_point(p),
            Shape::Sphere(s) => s.closest_point(p),
            // Clamped into the box, which is flat on the normal axis: exact.
            Shape::Rect(r) => p.clamp(r.bounds.min, r.bounds.max),
        }
    }
    fn in_frame(&self, f: &UnitFrame) -> Self {
        match self {
            Shape::Triangle(t) => Shape::Triangle(t.in_frame(f)),
            Shape::Sphere(s) => Shape::Sphere(s.in_frame(f)),
            Shape::Rect(r) => Shape::Rect(Rect { axis: r.axis, bounds: f.box_in(&r.bounds) }),
        }
    }
    fn overlaps(&self, b: &Aabb) -> bool {
        match self {
            Shape::Triangle(t) => triangle_box_overlap(t, b),
            Shape::Sphere(s) => b.distance_squared(s.center) <= s.radius * s.radius,
            Shape::Rect(r) => r.bounds.min.cmple(b.max).all() && r.bounds.max.cmpge(b.min).all(),
        }
    }
    fn clipped_bounds(&self, b: &Aabb) -> Aabb {
        match self {
            Shape::Triangle(t) => clip_triangle_bounds(t, b),
            _ => {
                let own = self.bounds();
                let c = Aabb::new(own.min.max(b.min), own.max.min(b.max));
                if c.is_empty() { Aabb::EMPTY } else { c }
            }
        }
    }
}

/// The box around every shape.
pub fn bounds(shapes: &[Shape]) -> Aabb {
    shapes.iter().fold(Aabb::EMPTY, |a, s| a.union(s.bounds()))
}

/// A lecture scene: a floor rectangle, a back wall, spheres of several sizes (one half sunk in
/// the floor, two overlapping, a row of small ones) and a ring of triangles standing on the
/// floor.
pub fn spheres_and_planes() -> Vec<Shape> {
    let mut out = vec![
        Shape::Rect(Rect::new(1, 0.0, Vec3::new(-4.0, 0.0, -4.0), Vec3::new(4.0, 0.0, 4.0))),
        Shape::Rect(Rect::new(2, -4.0, Vec3::new(-4.0, 0.0, -4.0), Vec3::new(4.0, 3.0, -4.0))),
        Shape::Sphere(Sphere::new(Vec3::new(0.0, 1.0, 0.0), 1.0)),
        Shape::Sphere(Sphere::new(Vec3::new(-2.2, 0.0, 1.0), 0.8)),
        Shape::Sphere(Sphere::new(Vec3::new(2.0, 0.6, -1.0), 0.6)),
        Shape::Sphere(Sphere::new(Vec3::new(2.5, 0.6, -0.6), 0.5)),
    ];
    for k in 0..12 {
        let a = k as f32 * std::f32::consts::TAU / 12.0;
        let c = Vec3::new(3.0 * a.cos(), 0.0, 3.0 * a.sin());
        let side = Vec3::new(-a.sin(), 0.0, a.cos()) * 0.25;
        out.push(Shape::Triangle(Triangle { v0: c - side, v1: c + side, v2: c + Vec3::Y * 0.7 }));
    }
    for k in 0..20 {
        let f = k as f32;
        out.push(Shape::Sphere(Sphere::new(Vec3::new(-3.0 + 0.3 * f, 0.15, -3.2 + 0.1 * (f * 1.7).sin()), 0.12)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_are_hit_inside_and_missed_outside() {
        let r = Rect::new(1, 0.0, Vec3::new(-1.0, 5.0, -1.0), Vec3::new(1.0, -5.0, 1.0));
        let down = |x: f32| Ray::new(Vec3::new(x, 2.0, 0.0), -Vec3::Y);
        assert_eq!(r.intersect(&down(0.5), f32::INFINITY).map(|h| h.0), Some(2.0));
        assert_eq!(r.intersect(&down(1.5), f32::INFINITY), None);
        assert_eq!(r.intersect(&Ray::new(Vec3::new(0.0, 2.0, 0.0), Vec3::X), f32::INFINITY), None);
        assert_eq!(Shape::Rect(r).closest_point(Vec3::new(3.0, 2.0, 0.5)), Vec3::new(1.0, 0.0, 0.5));
    }
}
