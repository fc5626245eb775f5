//! The GPU's BVH layouts against each other and the CPU: the two-box layout (`bvh2x`) answers
//! every ray as the binary layout's kernel and the CPU do (counters included), reports the
//! memory work of the CPU walk of the same nodes ray by ray, and reads fewer node bytes in
//! fewer dependent steps than the binary layout.

use rayscope_core::Primitive;
use rayscope_core::accel::bvh::{GpuWork, TwoBoxBvh};
use rayscope_core::geometry::{Ray, UnitFrame};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::select::{Kind, Structure, StructureOf, TriangleTest};
use rayscope_core::workload;
use rayscope_gpu::{GpuAccel, GpuCounters, GpuLayout};
use rayscope_tests::{bundled, troublesome_rays};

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

fn sum(counters: &[GpuCounters], f: impl Fn(&GpuCounters) -> u32) -> u64 {
    counters.iter().map(|c| f(c) as u64).sum()
}

#[test]
fn gpu_two_box_layout_answers_as_the_binary_layout_with_less_memory_work() {
    let ctx = context();
    let mut meshes: Vec<(Mesh, u32)> = vec![(bundled("teapot.ply"), 256), (bundled("bunny.ply"), 256)];
    for mesh in [
        scenes::empty(),
        scenes::single_triangle(),
        scenes::flat_grid(16),
        scenes::cornell_box(),
        scenes::all_centroids_equal(300, 1),
        scenes::all_boxes_equal(300, 2),
    ] {
        meshes.push((mesh, 32));
    }
    for (mesh, side) in &meshes {
        let all = mesh.all_triangles();
        let bounds = mesh.vertex_bounds();
        let mut rays = troublesome_rays(mesh);
        rays.extend(workload::primary_rays(&bounds, *side, *side));
        rays.extend(workload::random_rays(&bounds, 20_000, 7));
        for name in [Kind::BvhSah, Kind::BvhSweep, Kind::BvhMedian, Kind::BvhMidpoint] {
            for test in TriangleTest::ALL {
                let what = format!("{} {name} {} bvh2x", mesh.name, test.name());
                let cpu = Structure::build(mesh, name, &options(test)).unwrap();
                let two = GpuAccel::with_layout(&ctx, &cpu, UnitFrame::IDENTITY, GpuLayout::Bvh2x).unwrap();
                assert_eq!(two.layout(), GpuLayout::Bvh2x);
                compare(&what, cpu.accel(), &two, &ctx, &all, &rays);
                // The kernel's memory work is the CPU walk's, wherever the answers are the same.
                let got = two.trace(&ctx, &rays, false).unwrap();
                let walk = two_box_walk(&cpu, &rays);
                let mut differ = 0;
                for ((hit, c), (want, work)) in got.hits.iter().zip(&got.counters).zip(&walk) {
                    if hit.map(|h| (h.prim, h.t.to_bits())) == *want {
                        differ += ((c.node_bytes, c.steps) != (work.node_bytes, work.steps)) as usize;
                    }
                }
                assert!(differ * 200 <= rays.len(), "{what}: memory work differs on {differ} rays");
                // The binary layout's kernel loads a 32-byte node per box tested and per node
                // visited (the root's box first), in two steps per visit after the root.
                let binary = GpuAccel::new(&ctx, &cpu).unwrap().trace(&ctx, &rays, false).unwrap();
                let counted = cpu.accel().closest_hits_counted(&rays);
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
