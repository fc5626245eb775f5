//! The ray–sphere and ray–rectangle tests written out term by term, for teaching: every
//! intermediate value of [`Sphere::intersect`] and [`Rect::intersect`] and the test that
//! decided, computed with the same arithmetic in the same order (tests check they agree to the
//! bit), as [`crate::geometry::MtTerms`] does for triangles.

use glam::Vec3;

use crate::geometry::{Ray, Sphere};
use crate::shape::Rect;

/// Why a ray–sphere test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SphereVerdict {
    /// `Δ < 0`: the line passes farther than the radius from the centre.
    Misses,
    /// Both roots lie outside the ray's `[t_min, t_max]`.
    OutOfRange,
    /// The near root `t0` is the hit (the origin is outside the sphere).
    NearRoot,
    /// The near root lies behind the origin, the far root `t1` is the hit (the origin is
    /// inside the sphere).
    FarRoot,
}

/// The terms of one ray–sphere test: `|o + t·d - c|² = r²`, i.e. `a·t² + 2·b'·t + c' = 0`
/// solved by the stable quadratic. Roots are NaN when `Δ < 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereTerms {
    /// `oc = o - centre`.
    pub oc: Vec3,
    /// `a = d · d`.
    pub a: f32,
    /// `b' = oc · d` (half the linear coefficient): negative when the centre lies ahead.
    pub half_b: f32,
    /// `c' = oc · oc - r²`: negative when the origin is inside the sphere.
    pub c: f32,
    /// `Δ/4 = a·(r² - |oc - (b'/a)·d|²)`: the discriminant, from the distance of the centre to
    /// the line (Ray Tracing Gems §7.2), not from `b'² - a·c'`, which cancels badly.
    pub disc: f32,
    /// The near root.
    pub t0: f32,
    /// The far root.
    pub t1: f32,
    /// The distance of the centre from the line, `|oc - (b'/a)·d|`.
    pub miss_distance: f32,
    /// What decided.
    pub verdict: SphereVerdict,
}

impl SphereTerms {
    /// The test of `ray` against `s` up to `t_max`.
    pub fn of(s: &Sphere, ray: &Ray, t_max: f32) -> Self {
        let oc = ray.origin - s.center;
        let a = ray.direction.length_squared();
        let half_b = oc.dot(ray.direction);
        let perp = oc - ray.direction * (half_b / a);
        let disc = a * (s.radius * s.radius - perp.length_squared());
        let c = oc.length_squared() - s.radius * s.radius;
        let mut terms = Self {
            oc,
            a,
            half_b,
            c,
            disc,
            t0: f32::NAN,
            t1: f32::NAN,
            miss_distance: perp.length(),
            verdict: SphereVerdict::Misses,
        };
        if disc < 0.0 {
            return terms;
        }
        let q = -(half_b + disc.sqrt().copysign(half_b));
        let (mut t0, mut t1) = (c / q, q / a);
        if q == 0.0 {
            (t0, t1) = (0.0, 0.0);
        }
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        (terms.t0, terms.t1) = (t0, t1);
        let near = t0 >= ray.t_min;
        let t = if near { t0 } else { t1 };
        terms.verdict = match (t >= ray.t_min && t <= t_max, near) {
            (false, _) => SphereVerdict::OutOfRange,
            (true, true) => SphereVerdict::NearRoot,
            (true, false) => SphereVerdict::FarRoot,
        };
        terms
    }

    /// The hit distance, if the test hit.
    pub fn t(&self) -> Option<f32> {
        match self.verdict {
            SphereVerdict::NearRoot => Some(self.t0),
            SphereVerdict::FarRoot => Some(self.t1),
            _ => None,
        }
    }

    /// One sentence: what decided, with its numbers.
    pub fn sentence(&self) -> String {
        match self.verdict {
            SphereVerdict::Misses => format!(
                "Δ/4 = {:.4} < 0: the line passes {:.4} from the centre, farther than the radius: miss",
                self.disc, self.miss_distance
            ),
            SphereVerdict::OutOfRange => {
                format!("roots t0 = {:.4}, t1 = {:.4} both outside the ray's range: miss", self.t0, self.t1)
            }
            SphereVerdict::NearRoot => format!("hit at the near root t0 = {:.4} (the ray enters the sphere)", self.t0),
            SphereVerdict::FarRoot => format!(
                "t0 = {:.4} is behind the origin (c' = {:.4} < 0: inside), hit at the far root t1 = {:.4}",
                self.t0, self.c, self.t1
            ),
        }
    }
}

/// Why a ray–rectangle test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RectVerdict {
    /// `n · d = 0`: the ray runs parallel to the plane.
    Parallel,
    /// The plane is met outside the ray's `[t_min, t_max]` (behind the origin, say).
    OutOfRange,
    /// The plane is met at `t`, but outside the rectangle's bounds.
    Outside,
    /// A hit at `t`, inside the rectangle.
    Hit,
}

/// The terms of one ray–rectangle test: the ray–plane test `t = (offset - n·o) / (n·d)`, then
/// the hit point against the rectangle's bounds on its two other axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectTerms {
    /// `n · d`: zero for a ray parallel to the plane.
    pub denom: f32,
    /// `n · o`.
    pub n_dot_o: f32,
    /// The plane's offset.
    pub offset: f32,
    /// `t = (offset - n·o) / (n·d)` (NaN when parallel).
    pub t: f32,
    /// The point where the ray meets the plane (NaN when parallel).
    pub point: Vec3,
    /// For the two in-plane axes `(axis, inside its bounds)`.
    pub inside: [(usize, bool); 2],
    /// What decided.
    pub verdict: RectVerdict,
}

impl RectTerms {
    /// The test of `ray` against `r` up to `t_max`.
    pub fn of(r: &Rect, ray: &Ray, t_max: f32) -> Self {
        let plane = r.plane();
        let denom = plane.normal.dot(ray.direction);
        let n_dot_o = plane.normal.dot(ray.origin);
        let (u, v) = ((r.axis + 1) % 3, (r.axis + 2) % 3);
        let mut terms = Self {
            denom,
            n_dot_o,
            offset: plane.offset,
            t: f32::NAN,
            point: Vec3::NAN,
            inside: [(u, false), (v, false)],
            verdict: RectVerdict::Parallel,
        };
        if denom == 0.0 {
            return terms;
        }
        terms.t = (plane.offset - n_dot_o) / denom;
        terms.point = ray.at(terms.t);
        let (b, e, p) = (r.bounds.min, r.bounds.max, terms.point);
        terms.inside = [(u, (b[u]..=e[u]).contains(&p[u])), (v, (b[v]..=e[v]).contains(&p[v]))];
        terms.verdict = if !(terms.t >= ray.t_min && terms.t <= t_max) {
            RectVerdict::OutOfRange
        } else if terms.inside.iter().all(|&(_, ok)| ok) {
            RectVerdict::Hit
        } else {
            RectVerdict::Outside
        };
        terms
    }

    /// One sentence: what decided, with its numbers.
    pub fn sentence(&self) -> String {
        const AXES: [char; 3] = ['x', 'y', 'z'];
        match self.verdict {
            RectVerdict::Parallel => "n·d = 0: the ray runs parallel to the plane: miss".into(),
            RectVerdict::OutOfRange => format!("the plane is met at t = {:.4}, outside the ray's range: miss", self.t),
            RectVerdict::Outside => {
                let out: Vec<String> =
                    self.inside.iter().filter(|(_, ok)| !ok).map(|&(k, _)| AXES[k].to_string()).collect();
                format!("the plane is met at t = {:.4}, outside the rectangle on {}: miss", self.t, out.join(" and "))
            }
            RectVerdict::Hit => format!("the plane is met at t = {:.4}, inside the rectangle: hit", self.t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Shape, spheres_and_planes};

    /// Rays from a grid of origins toward every shape's centre and beside it, from outside and
    /// inside, with a range that cuts some hits off.
    fn rays() -> Vec<(Ray, f32)> {
        let mut out = Vec::new();
        for i in 0..9 {
            for j in 0..9 {
                let o = Vec3::new(-5.0 + 1.25 * i as f32, 0.5 + 0.4 * j as f32, 5.0 - 1.1 * j as f32);
                for target in [Vec3::new(0.0, 1.0, 0.0), Vec3::new(-2.2, 0.1, 1.0), Vec3::new(2.3, 0.6, -0.8)] {
                    let d = target - o + Vec3::new(0.05 * i as f32, -0.3, 0.02 * j as f32);
                    out.push((Ray::new(o, d), f32::INFINITY));
                    out.push((Ray::new(o, d), 0.5)); // d reaches the target at t = 1
                }
            }
        }
        out.push((Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::X), f32::INFINITY)); // inside a sphere
        out.push((Ray::new(Vec3::new(0.0, 2.0, 0.0), Vec3::X), f32::INFINITY)); // parallel to the floor
        out
    }

    #[test]
    fn terms_agree_with_the_tests_to_the_bit() {
        let (mut hits, mut kinds) = (0, [0usize; 8]);
        for shape in spheres_and_planes() {
            for (ray, t_max) in rays() {
                match shape {
                    Shape::Sphere(s) => {
                        let terms = SphereTerms::of(&s, &ray, t_max);
                        let want = s.intersect(&ray, t_max).map(|h| h.0.to_bits());
                        assert_eq!(terms.t().map(f32::to_bits), want, "{s:?} {ray:?}");
                        kinds[terms.verdict as usize] += 1;
                        hits += want.is_some() as usize;
                        assert!(!terms.sentence().is_empty());
                    }
                    Shape::Rect(r) => {
                        let terms = RectTerms::of(&r, &ray, t_max);
                        let want = r.intersect(&ray, t_max).map(|h| h.0.to_bits());
                        let got = (terms.verdict == RectVerdict::Hit).then(|| terms.t.to_bits());
                        assert_eq!(got, want, "{r:?} {ray:?}");
                        kinds[4 + terms.verdict as usize] += 1;
                        assert!(!terms.sentence().is_empty());
                    }
                    Shape::Triangle(_) => {}
                }
            }
        }
        assert!(hits > 50, "{hits}");
        // Every verdict of both tests happens on these rays.
        assert!(kinds.iter().all(|&k| k > 0), "{kinds:?}");
    }
}
