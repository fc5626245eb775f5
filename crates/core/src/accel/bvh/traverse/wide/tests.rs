//! The wide traversals against each other: AVX2 and portable, batches and single rays.

use glam::Vec3;

use super::*;
use crate::accel::QueryStats;
use crate::accel::bvh::{BuildParams, Layout};
use crate::geometry::WatertightTriangle;
use crate::mesh::scenes;
use crate::workload;

/// Rays of every awkward kind: random, along each axis with ±0.0 in the others, from
/// inside and from box corners (origins on faces).
fn rays(bounds: &crate::geometry::Aabb) -> Vec<Ray> {
    let mut rays = workload::random_rays(bounds, 4000, 5);
    for o in [bounds.min, bounds.max, bounds.centroid(), Vec3::new(bounds.min.x, 0.0, bounds.max.z)] {
        for axis in 0..3 {
            for (sign, zero) in [(1.0, 0.0), (-1.0, -0.0), (1.0, -0.0), (-1.0, 0.0)] {
                let mut d = Vec3::splat(zero);
                d[axis] = sign;
                rays.push(Ray::new(o, d));
            }
        }
    }
    rays
}

/// The AVX2 slab test and the portable loop agree bit for bit, node by node and ray by
/// ray (answers and counters), so the machine never changes an answer: with leaves packed for
/// either triangle test, and with spheres, which are tested one at a time.
#[test]
fn avx2_and_portable_eight_wide_traversals_agree() {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        let (tris, ids) = scenes::soup(3000, 0.3, 4).triangles();
        let watertight: Vec<_> = tris.iter().map(|&t| WatertightTriangle(t)).collect();
        assert!(avx2_agrees_with_portable(&watertight, &ids), "watertight leaves are packed");
        assert!(avx2_agrees_with_portable(&tris, &ids), "Möller–Trumbore leaves are packed");
        let spheres: Vec<_> = tris.iter().map(|t| crate::geometry::Sphere::new(t.v0, 0.01)).collect();
        assert!(!avx2_agrees_with_portable(&spheres, &ids), "sphere leaves are not");
        return;
    }
    eprintln!("no AVX2 on this CPU: only the portable eight-wide traversal runs here");
}

/// A batch answers as its rays one at a time, on either CPU path, for both triangle tests
/// and both queries.
#[test]
fn batches_answer_as_single_rays() {
    let (tris, ids) = scenes::soup(3000, 0.3, 4).triangles();
    let watertight: Vec<_> = tris.iter().map(|&t| WatertightTriangle(t)).collect();
    batch_agrees(&watertight, &ids);
    batch_agrees(&tris, &ids);
}

fn batch_agrees<P: Primitive>(prims: &[P], ids: &[u32]) {
    let bvh = BvhAccel::build(prims, ids, &BuildParams::default()).with_layout(Layout::Bvh8);
    let wide = bvh.wide8().unwrap();
    let rays = rays(&bvh.bvh().nodes[0].bounds());
    let (mut closest, mut any) = (vec![None; rays.len()], vec![None; rays.len()]);
    bvh.trace_wide8_batch::<false>(wide, &rays, &mut closest);
    bvh.trace_wide8_batch::<true>(wide, &rays, &mut any);
    let mut hits = 0;
    for (i, ray) in rays.iter().enumerate() {
        assert_eq!(closest[i], bvh.trace_wide8::<_, false>(wide, ray, &mut NoCount), "{ray:?}");
        assert_eq!(any[i], bvh.trace_wide8::<_, true>(wide, ray, &mut NoCount), "{ray:?}");
        assert_eq!(closest[i], bvh.trace_wide_with::<_, false, 8, _>(wide, ray, Slab8::new(ray), &mut NoCount));
        hits += closest[i].is_some() as usize;
    }
    assert!(hits > 500, "the rays hit ({hits})");
    // Through the public batch methods too (par_answers' chunks).
    assert_eq!(crate::accel::Accel::closest_hits(&bvh, &rays), closest);
}

/// Check the AVX2 and portable eight-wide traversals on `prims`; true when leaves are packed.
#[cfg(target_arch = "x86_64")]
fn avx2_agrees_with_portable<P: Primitive>(prims: &[P], ids: &[u32]) -> bool {
    let bvh = BvhAccel::build(prims, ids, &BuildParams::default()).with_layout(Layout::Bvh8);
    let wide = bvh.wide8().unwrap();
    let bounds = bvh.bvh().nodes[0].bounds();
    for ray in rays(&bounds) {
        // SAFETY: the caller checked AVX2.
        let fast = unsafe { avx2::Slab8Avx2::new(&ray) };
        let slow = Slab8::new(&ray);
        for node in &wide.tree.nodes {
            let (a, b) = (fast.test(node, ray.t_min, 7.5), slow.test(node, ray.t_min, 7.5));
            assert_eq!(a.0, b.0, "{ray:?}");
            assert_eq!(a.1.map(f32::to_bits), b.1.map(f32::to_bits), "{ray:?}");
            assert_eq!(a.2.map(f32::to_bits), b.2.map(f32::to_bits), "{ray:?}");
        }
        for any in [false, true] {
            let (mut c1, mut c2) = (QueryStats::default(), QueryStats::default());
            // SAFETY: the caller checked AVX2.
            let h1 = unsafe {
                if any {
                    bvh.trace_wide8_avx2::<_, true>(wide, &ray, &mut c1)
                } else {
                    bvh.trace_wide8_avx2::<_, false>(wide, &ray, &mut c1)
                }
            };
            let h2 = if any {
                bvh.trace_wide_with::<_, true, 8, _>(wide, &ray, Slab8::new(&ray), &mut c2)
            } else {
                bvh.trace_wide_with::<_, false, 8, _>(wide, &ray, Slab8::new(&ray), &mut c2)
            };
            assert_eq!(h1, h2, "{ray:?}");
            assert_eq!(c1, c2, "{ray:?}");
        }
    }
    !wide.packs.is_empty()
}
