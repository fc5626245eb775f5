//! The GPU's BVH layouts against each other and the CPU: the two-box layout (`bvh2x`) answers
//! every ray as the binary layout's kernel and the CPU do (counters included), reports the
//! memory work of the CPU walk of the same nodes ray by ray, and reads fewer node bytes in
//! fewer dependent steps than the binary layout. The compressed eight-wide layout (`cwbvh`)
//! answers and counts as its CPU walk, whose nearest hits are the binary tree's, and fetches
//! fewer bytes in fewer steps than both.

use rayscope_core::Primitive;
use rayscope_core::accel::bvh::{CwBvh, GpuWork, TwoBoxBvh};
use rayscope_core::accel::{Hit, QueryStats};
use rayscope_core::geometry::{Ray, UnitFrame};
use rayscope_core::mesh::Mesh;
use rayscope_core::select::{Kind, Structure, StructureOf, TriangleTest};
use rayscope_core::workload;
use rayscope_gpu::{GpuAccel, GpuCounters, GpuLayout};
use rayscope_tests::{bundled, compare_hits, troublesome_rays, troublesome_scenes};

use super::gpu::{compare, context, options};

/// The CPU walk of the two-box nodes of `s` (a BVH): answers as bits, and the work.
fn two_box_walk(s: &Structure, rays: &[Ray]) -> Vec<(Option<(u32, u32)>, GpuWork)> {
    fn walk<P: Primitive>(s: &StructureOf<P>, rays: &[Ray]) -> Vec<(Option<(u32, u32)>, GpuWork)> {
        let StructureOf::Bvh(b) = s else { panic!("a BVH") };
        let tree = TwoBoxBvh::new(b.bvh()).unwrap();
        rays.iter()
            .map(|r| {
                let (hit, work) = b.trace_two_box(&tree, r, false);
                (hit.map(|h| (h.prim, h.t.to_bits())), work)
            })
            .collect()
    }
    match s {
        Structure::MollerTrumbore(s) => walk(s, rays),
        Structure::Watertight(s) => walk(s, rays),
    }
}

/// The CPU walk of the compressed nodes of `s` (a BVH), for closest or any hit.
fn cwbvh_walk(s: &Structure, rays: &[Ray], any: bool) -> Vec<(Option<Hit>, GpuWork)> {
    fn walk<P: Primitive>(s: &StructureOf<P>, rays: &[Ray], any: bool) -> Vec<(Option<Hit>, GpuWork)> {
        let StructureOf::Bvh(b) = s else { panic!("a BVH") };
        let bounds: Vec<_> = b.primitives().iter().map(Primitive::bounds).collect();
        let tree = CwBvh::new(b.bvh(), &bounds).unwrap();
        rays.iter().map(|r| b.trace_cwbvh(&tree, r, any)).collect()
    }
    match s {
        Structure::MollerTrumbore(s) => walk(s, rays, any),
        Structure::Watertight(s) => walk(s, rays, any),
    }
}

fn sum(counters: &[GpuCounters], f: impl Fn(&GpuCounters) -> u32) -> u64 {
    counters.iter().map(|c| f(c) as u64).sum()
}

#[test]
fn gpu_two_box_layout_answers_as_the_binary_layout_with_less_memory_work() {
    let ctx = context();
    for (mesh, full, reduced) in meshes_and_rays() {
        let all = mesh.all_triangles();
        for name in [Kind::BvhSah, Kind::BvhSweep, Kind::BvhMedian, Kind::BvhMidpoint] {
            let rays: &[Ray] = if name == Kind::BvhSah { &full } else { &reduced };
            for test in TriangleTest::ALL {
                let what = format!("{} {name} {} bvh2x", mesh.name, test.name());
                let cpu = Structure::build(&mesh, name, &options(test)).unwrap();
                let two = GpuAccel::with_layout(&ctx, &cpu, UnitFrame::IDENTITY, GpuLayout::Bvh2x).unwrap();
                assert_eq!(two.layout(), GpuLayout::Bvh2x);
                compare(&what, cpu.accel(), &two, &ctx, &all, rays);
                // The kernel's memory work is the CPU walk's, wherever the answers are the same.
                let got = two.trace(&ctx, rays, false).unwrap();
                let walk = two_box_walk(&cpu, rays);
                let mut differ = 0;
                for ((hit, c), (want, work)) in got.hits.iter().zip(&got.counters).zip(&walk) {
                    if hit.map(|h| (h.prim, h.t.to_bits())) == *want {
                        differ += ((c.node_bytes, c.steps) != (work.node_bytes, work.steps)) as usize;
                    }
                }
                assert!(differ * 200 <= rays.len(), "{what}: memory work differs on {differ} rays");
                // The binary layout's kernel loads a 32-byte node per box tested and per node
                // visited (the root's box first), in two steps per visit after the root.
                let binary = GpuAccel::new(&ctx, &cpu).unwrap().trace(&ctx, rays, false).unwrap();
                let counted = cpu.accel().closest_hits_counted(rays);
                let mut differ = 0;
                for ((hit, c), (want, stats)) in binary.hits.iter().zip(&binary.counters).zip(&counted) {
                    if hit.map(|h| (h.prim, h.t.to_bits())) == want.map(|h| (h.prim, h.t.to_bits())) {
                        let (boxes, visited) = (stats.boxes_tested, stats.nodes_visited);
                        let expected = if boxes == 0 { (0, 0) } else { (32 * (boxes + visited), 1 + 2 * visited) };
                        differ += ((c.node_bytes, c.steps) != expected) as usize;
                    }
                }
                assert!(differ * 200 <= rays.len(), "{what}: the binary layout's work differs on {differ} rays");
                // The two-box layout does less of it, on the same rays.
                if cpu.accel().stats().primitives > 0 {
                    let (a, b) = (&got.counters, &binary.counters);
                    assert!(sum(a, |c| c.node_bytes) < sum(b, |c| c.node_bytes), "{what}: node bytes");
                    assert!(sum(a, |c| c.steps) < sum(b, |c| c.steps), "{what}: dependent steps");
                    assert_eq!(sum(a, |c| c.visited), sum(b, |c| c.visited), "{what}: same nodes visited");
                }
            }
        }
    }
}

/// Both layout tests' meshes and rays: the bundled meshes' primary and random rays, and the
/// troublesome scenes with their troublesome rays; in full for the SAH tree, and with a
/// quarter of the primary and random rays (the troublesome ones all kept) for the other
/// builders, whose trees the same kernels walk.
fn meshes_and_rays() -> Vec<(Mesh, Vec<Ray>, Vec<Ray>)> {
    let mut meshes: Vec<(Mesh, u32)> = vec![(bundled("teapot.ply"), 256), (bundled("bunny.ply"), 256)];
    meshes.extend(troublesome_scenes().into_iter().map(|m| (m, 32)));
    (meshes.into_iter())
        .map(|(mesh, side)| {
            let bounds = mesh.vertex_bounds();
            let rays = |side: u32, random: usize| {
                let mut rays = troublesome_rays(&mesh);
                rays.extend(workload::primary_rays(&bounds, side, side));
                rays.extend(workload::random_rays(&bounds, random, 7));
                rays
            };
            let (full, reduced) = (rays(side, 20_000), rays(side / 2, 5_000));
            (mesh, full, reduced)
        })
        .collect()
}

#[test]
fn gpu_compressed_wide_layout_answers_as_its_cpu_walk_with_the_least_memory_work() {
    let ctx = context();
    for (mesh, full, reduced) in meshes_and_rays() {
        let all = mesh.all_triangles();
        for name in [Kind::BvhSah, Kind::BvhSweep, Kind::BvhMedian, Kind::BvhMidpoint] {
            let rays: &[Ray] = if name == Kind::BvhSah { &full } else { &reduced };
            for test in TriangleTest::ALL {
                let what = format!("{} {name} {} cwbvh", mesh.name, test.name());
                let cpu = Structure::build(&mesh, name, &options(test)).unwrap();
                let cw = GpuAccel::with_layout(&ctx, &cpu, UnitFrame::IDENTITY, GpuLayout::Cwbvh).unwrap();
                assert_eq!(cw.layout(), GpuLayout::Cwbvh);
                let mut closest = Vec::new();
                for any in [false, true] {
                    let walk = cwbvh_walk(&cpu, rays, any);
                    let got = cw.trace(&ctx, rays, any).unwrap();
                    // Answers (ties and grazes excused) and nodes and triangles as the CPU walk.
                    let expected: Vec<_> = (walk.iter())
                        .map(|&(h, w)| {
                            (h, QueryStats { nodes_visited: w.visited, prims_tested: w.tested, ..Default::default() })
                        })
                        .collect();
                    let counted: Vec<_> =
                        got.hits.iter().copied().zip(got.counters.iter().map(|c| [c.visited, c.tested])).collect();
                    compare_hits(&what, any, test.into(), &all, rays, &expected, &counted);
                    // And the memory work, wherever the answers are the same bits.
                    let mut differ = 0;
                    for ((hit, c), (want, work)) in got.hits.iter().zip(&got.counters).zip(&walk) {
                        if hit.map(|h| (h.prim, h.t.to_bits())) == want.map(|h| (h.prim, h.t.to_bits())) {
                            differ += ((c.node_bytes, c.steps) != (work.node_bytes, work.steps)) as usize;
                        }
                    }
                    assert!(differ * 200 <= rays.len(), "{what} any={any}: memory work differs on {differ} rays");
                    if !any {
                        closest = got.counters;
                    }
                    // The walk's nearest hits are the binary tree's, within 1e-4 relative: a
                    // triangle's computed t can fall an ulp or more outside its own box, which
                    // the quantized (larger) box may still enter and the exact one not.
                    let binary = if any { cpu.accel().any_hits(rays) } else { cpu.accel().closest_hits(rays) };
                    for ((h, _), b) in walk.iter().zip(&binary) {
                        assert_eq!(h.is_some(), b.is_some(), "{what} any={any}");
                        if !any {
                            let (h, b) = (h.map_or(0.0, |h| h.t), b.map_or(0.0, |b| b.t));
                            assert!((h - b).abs() <= 1e-4 * b.abs(), "{what}: {h} vs {b}");
                        }
                    }
                }
                // Fewer node bytes in fewer steps than both other layouts, on the same rays.
                if cpu.accel().stats().primitives > 1 {
                    for layout in [GpuLayout::Bvh2, GpuLayout::Bvh2x] {
                        let other = GpuAccel::with_layout(&ctx, &cpu, UnitFrame::IDENTITY, layout).unwrap();
                        let other = other.trace(&ctx, rays, false).unwrap().counters;
                        let l = layout.name();
                        assert!(
                            sum(&closest, |c| c.node_bytes) < sum(&other, |c| c.node_bytes),
                            "{what}: bytes vs {l}: {} vs {}, steps {} vs {}",
                            sum(&closest, |c| c.node_bytes),
                            sum(&other, |c| c.node_bytes),
                            sum(&closest, |c| c.steps),
                            sum(&other, |c| c.steps)
                        );
                        assert!(sum(&closest, |c| c.steps) < sum(&other, |c| c.steps), "{what}: steps vs {l}");
                    }
                }
            }
        }
    }
}
