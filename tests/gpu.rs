//! The GPU kernels against the CPU: shaders validate, shared layouts match the WGSL, and the
//! BVH kernel answers every ray of the standard workloads (and of the troublesome scenes) as
//! the CPU traversal does. These run on whatever adapter there is, lavapipe in CI; with none
//! they fail with the install hint, never skip.

use std::path::PathBuf;

use rayscope_core::accel::Accel;
use rayscope_core::accel::bvh::{BuildParams, BvhAccel};
use rayscope_core::geometry::{Ray, Triangle};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::workload;
use rayscope_gpu::{Backend, GpuBvh, GpuContext, layout, shaders};
use rayscope_tests::{grazes, troublesome_rays};

fn context() -> GpuContext {
    GpuContext::new(Backend::Auto).unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
}

#[test]
fn every_kernel_validates() {
    for (name, source) in shaders::kernels() {
        shaders::validate(name, &source).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn shared_structs_match_their_wgsl_twins() {
    let (_, source) = shaders::kernels().remove(0);
    let module = shaders::validate("bvh_trace.wgsl", &source).unwrap();
    for (name, size, fields) in layout::rust_layouts() {
        let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).map(|(_, t)| t);
        let ty = ty.unwrap_or_else(|| panic!("WGSL has no struct {name}"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("{name} is not a struct") };
        assert_eq!(*span as usize, size, "{name}: WGSL size {span}, Rust {size}");
        for (field, offset) in fields {
            let m =
                members.iter().find(|m| m.name.as_deref() == Some(field)).unwrap_or_else(|| panic!("{name}.{field}"));
            assert_eq!(m.offset as usize, offset, "{name}.{field}");
        }
    }
}

/// Compare GPU and CPU answers ray by ray: the same hit mask and primitive (a tie or a ray
/// grazing an edge excepted, proven in f64), t within 1e-4 relative, and the same counters
/// wherever the answers are identical, but for at most 0.5% of rays (f32 rounding on the device
/// may decide a graze differently on the way, which changes the pruning).
fn compare(what: &str, cpu: &BvhAccel<Triangle>, gpu: &GpuBvh, ctx: &GpuContext, all: &[Triangle], rays: &[Ray]) {
    for any_hit in [false, true] {
        let got = gpu.trace(ctx, rays, any_hit).unwrap();
        assert_eq!(got.hits.len(), rays.len());
        let expected = if any_hit { cpu.any_hits_counted(rays) } else { cpu.closest_hits_counted(rays) };
        let mut counter_mismatches = 0;
        for (i, ((e, stats), (g, counters))) in expected.iter().zip(got.hits.iter().zip(&got.counters)).enumerate() {
            let ray = &rays[i];
            let ctx = || format!("{what} any={any_hit} ray {i} {ray:?}: cpu {e:?} gpu {g:?}");
            match (e, g) {
                (None, None) => {}
                (Some(e), Some(g)) if !any_hit => {
                    if (e.t - g.t).abs() <= 1e-4 * e.t.abs().max(1e-30) {
                        if e.prim != g.prim {
                            let t = all[g.prim as usize].intersect(ray, f32::INFINITY).map(|h| h.0);
                            let tied = t.is_some_and(|t| (t - e.t).abs() <= 1e-4 * e.t.abs());
                            assert!(tied || grazes(&all[e.prim as usize], ray), "{}", ctx());
                        }
                    } else {
                        // One side saw a nearer hit the other did not: it must be a graze.
                        let nearer = if e.t < g.t { e.prim } else { g.prim };
                        assert!(grazes(&all[nearer as usize], ray), "{}", ctx());
                    }
                }
                (Some(_), Some(_)) => {}
                (Some(h), None) | (None, Some(h)) => assert!(grazes(&all[h.prim as usize], ray), "{}", ctx()),
            }
            // Same answer, same work: the traversal is the CPU's step for step. (A graze decided
            // differently on the way can still change the pruning, hence the small allowance.)
            if e.map(|h| (h.prim, h.t.to_bits())) == g.map(|h| (h.prim, h.t.to_bits())) {
                counter_mismatches +=
                    (counters[0] != stats.nodes_visited || counters[1] != stats.prims_tested) as usize;
            }
        }
        assert!(
            counter_mismatches * 200 <= rays.len(),
            "{what} any={any_hit}: counters differ on {counter_mismatches} rays"
        );
    }
}

fn model(name: &str) -> Mesh {
    Mesh::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/models").join(name)).unwrap()
}

#[test]
fn gpu_bvh_equals_cpu_on_the_standard_workloads() {
    let ctx = context();
    eprintln!("adapter: {}", ctx.describe());
    for file in ["teapot.ply", "bunny.ply"] {
        let mesh = model(file);
        let (tris, ids) = mesh.triangles();
        let all = mesh.all_triangles();
        let cpu = BvhAccel::build(&tris, &ids, &BuildParams::default());
        let gpu = GpuBvh::new(&ctx, &cpu).unwrap();
        let bounds = mesh.vertex_bounds();
        let primary = workload::primary_rays(&bounds, 1024, 1024);
        let diffuse =
            workload::diffuse_rays(&primary, &cpu.closest_hits(&primary), &all, &bounds, workload::DIFFUSE_SEED);
        let random = workload::random_rays(&bounds, 1_000_000, workload::RANDOM_SEED);
        for (set, rays) in [("primary", &primary), ("diffuse", &diffuse), ("random", &random)] {
            compare(&format!("{file} {set}"), &cpu, &gpu, &ctx, &all, rays);
        }
    }
}

#[test]
fn gpu_bvh_equals_cpu_on_troublesome_scenes() {
    let ctx = context();
    for mesh in [
        scenes::empty(),
        scenes::single_triangle(),
        scenes::flat_grid(16),
        scenes::cornell_box(),
        scenes::all_centroids_equal(300, 1),
        scenes::all_boxes_equal(300, 2),
        scenes::dense_cluster(3000, 3),
    ] {
        let (tris, ids) = mesh.triangles();
        let all = mesh.all_triangles();
        let cpu = BvhAccel::build(&tris, &ids, &BuildParams::default());
        let gpu = GpuBvh::new(&ctx, &cpu).unwrap();
        let mut rays = troublesome_rays(&mesh);
        rays.extend(workload::random_rays(&mesh.vertex_bounds(), 2000, 7));
        compare(&mesh.name, &cpu, &gpu, &ctx, &all, &rays);
    }
}
