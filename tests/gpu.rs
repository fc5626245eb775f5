//! The GPU kernels against the CPU: shaders validate, shared layouts match the WGSL, and every
//! structure's kernel answers every ray of the standard workloads (and of the troublesome
//! scenes) as the CPU traversal of the same structure does, counters included. These run on
//! whatever adapter there is, lavapipe in CI; with none they fail with the install hint, never
//! skip.

use std::path::PathBuf;

use rayscope_core::accel::{Accel, QueryStats};
use rayscope_core::geometry::{Ray, Triangle};
use rayscope_core::mesh::scenes;
use rayscope_core::render::{Frame, PixelCamera};
use rayscope_core::select::{BuildOptions, Kind, Structure, TriangleTest};
use rayscope_core::workload::{self, Camera};
use rayscope_gpu::{Backend, GpuAccel, GpuContext, GpuLayout, bindings, layout, shaders};
use rayscope_tests::{Test, bundled, compare_hits, gpu_twin_options, troublesome_rays, troublesome_scenes};

pub(super) fn context() -> GpuContext {
    GpuContext::new(Backend::Auto).unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
}

#[test]
fn every_kernel_validates() {
    let kernels = shaders::kernels();
    // Four structures (the BVH in three layouts) answer rays and camera rays with either triangle
    // test; the binary BVH also closest points (one kernel: they test no ray).
    assert_eq!(kernels.len(), 25);
    for (name, source) in kernels {
        shaders::validate(&name, &source).unwrap_or_else(|e| panic!("{e}"));
    }
    // Every file in shaders/ takes part in some kernel.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shaders");
    for file in std::fs::read_dir(dir).unwrap() {
        let name = file.unwrap().file_name().into_string().unwrap();
        assert!(shaders::FILES.iter().any(|(f, _)| *f == name), "shaders/{name} is not compiled anywhere");
    }
}

#[test]
fn shared_structs_match_their_wgsl_twins() {
    let (name, source) =
        shaders::kernel(shaders::Family::Bvh, GpuLayout::Bvh2, shaders::Entry::Camera, TriangleTest::Watertight)
            .unwrap();
    let module = shaders::validate(&name, &source).unwrap();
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

/// The constants and group-0 bindings the kernels share with Rust are declared alike: each of
/// `layout::rust_constants()` has the same value in every kernel that declares it (and some
/// kernel declares it), and each kernel's group-0 variables are exactly its kind's
/// `bindings::group0` (same numbers, names and kinds of buffer, none missing, none extra).
#[test]
fn shared_constants_and_bindings_match_their_wgsl_twins() {
    let modules: Vec<(String, naga::Module)> = (shaders::kernels().into_iter())
        .map(|(name, source)| {
            let module = shaders::validate(&name, &source).unwrap();
            (name, module)
        })
        .collect();
    for (name, want) in layout::rust_constants() {
        let mut seen = 0;
        for (kernel, module) in &modules {
            for (_, c) in module.constants.iter().filter(|(_, c)| c.name.as_deref() == Some(name)) {
                let got = match module.global_expressions[c.init] {
                    naga::Expression::Literal(naga::Literal::U32(v)) => layout::ConstValue::U32(v),
                    naga::Expression::Literal(naga::Literal::F32(v)) => layout::ConstValue::F32(v),
                    ref other => panic!("{kernel}: {name} is {other:?}"),
                };
                let same = match (got, want) {
                    (layout::ConstValue::F32(a), layout::ConstValue::F32(b)) => a.to_bits() == b.to_bits(),
                    (a, b) => a == b,
                };
                assert!(same, "{kernel}: {name} = {got:?} in WGSL, {want:?} in Rust");
                seen += 1;
            }
        }
        assert!(seen > 0, "no kernel declares {name}");
    }
    let mut checked = std::collections::HashSet::new();
    for kind in shaders::STRUCTURES {
        for layout in GpuLayout::ALL {
            for entry in shaders::ENTRIES {
                for test in TriangleTest::ALL {
                    let Some((kernel, source)) = shaders::kernel(kind, layout, entry, test) else { continue };
                    let module = shaders::validate(&kernel, &source).unwrap();
                    let mut declared: Vec<(u32, String, bool)> = (module.global_variables.iter())
                        .filter_map(|(_, var)| {
                            let binding = var.binding.as_ref().filter(|b| b.group == 0)?.binding;
                            let uniform = var.space == naga::AddressSpace::Uniform;
                            Some((binding, var.name.clone().unwrap_or_default(), uniform))
                        })
                        .collect();
                    declared.sort();
                    let rust: Vec<_> = bindings::group0(kind, layout)
                        .iter()
                        .map(|b| (b.binding, b.name.to_string(), b.uniform))
                        .collect();
                    assert_eq!(declared, rust, "{kernel}: group 0 in WGSL and in Rust");
                    checked.insert(kernel);
                }
            }
        }
    }
    let every: std::collections::HashSet<_> = shaders::kernels().into_iter().map(|(name, _)| name).collect();
    assert_eq!(checked, every, "every kernel's group 0 was checked");
}

pub(super) fn compare(what: &str, cpu: &dyn Accel, gpu: &GpuAccel, ctx: &GpuContext, all: &[Triangle], rays: &[Ray]) {
    for any_hit in [false, true] {
        let got = gpu.trace(ctx, rays, any_hit).unwrap();
        let got: Vec<_> = got.hits.into_iter().zip(got.counters.iter().map(|c| [c.visited, c.tested])).collect();
        let expected = if any_hit { cpu.any_hits_counted(rays) } else { cpu.closest_hits_counted(rays) };
        compare_hits(what, any_hit, gpu.test().into(), all, rays, &expected, &got);
    }
}

pub(super) fn options(test: TriangleTest) -> BuildOptions {
    BuildOptions { triangle_test: test, ..gpu_twin_options() }
}

/// One structure of each kernel family on the full standard workloads; the other builders
/// (same kernels, other trees) on a quarter-size image and 100,000 random rays.
const FULL: [Kind; 4] = [Kind::BvhSah, Kind::KdSah, Kind::Grid, Kind::Octree];
const REDUCED: [Kind; 4] = [Kind::BvhSweep, Kind::BvhMedian, Kind::BvhMidpoint, Kind::KdMedian];

#[test]
fn gpu_equals_cpu_for_every_structure_on_the_standard_workloads() {
    let ctx = context();
    eprintln!("adapter: {}", ctx.describe());
    for file in ["teapot.ply", "bunny.ply"] {
        let mesh = bundled(file);
        let all = mesh.all_triangles();
        let bounds = mesh.vertex_bounds();
        // The default (watertight) test on the full workloads; Möller–Trumbore, whose kernels
        // differ only in the triangle test, on the reduced ones.
        let runs = [
            (&FULL, 1024, 1_000_000, TriangleTest::Watertight),
            (&REDUCED, 256, 100_000, TriangleTest::Watertight),
            (&FULL, 256, 100_000, TriangleTest::MollerTrumbore),
        ];
        for (names, side, random, test) in runs {
            let primary = workload::primary_rays(&bounds, side, side);
            let random = workload::random_rays(&bounds, random, workload::RANDOM_SEED);
            for name in names {
                let cpu = Structure::build(&mesh, *name, &options(test)).unwrap();
                let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
                let hits = cpu.accel().closest_hits(&primary);
                let diffuse = workload::diffuse_rays(&primary, &hits, &all, &bounds, workload::DIFFUSE_SEED);
                for (set, rays) in [("primary", &primary), ("diffuse", &diffuse), ("random", &random)] {
                    compare(&format!("{file} {name} {set} {}", test.name()), cpu.accel(), &gpu, &ctx, &all, rays);
                }
            }
        }
    }
}

#[test]
fn gpu_equals_cpu_for_every_structure_on_troublesome_scenes() {
    let ctx = context();
    for mesh in troublesome_scenes() {
        let all = mesh.all_triangles();
        let mut rays = troublesome_rays(&mesh);
        rays.extend(workload::random_rays(&mesh.vertex_bounds(), 2000, 7));
        let runs = FULL.iter().chain(&REDUCED).flat_map(|&k| TriangleTest::ALL.map(|t| (k, t)));
        for (name, test) in runs {
            let cpu = Structure::build(&mesh, name, &options(test)).unwrap();
            let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
            compare(&format!("{} {name} {}", mesh.name, test.name()), cpu.accel(), &gpu, &ctx, &all, &rays);
        }
    }
}

/// Kernels are compiled once per device and structure kind: a second upload of the same kind
/// (a rebuild with other parameters, as the viewer does on every change) compiles nothing.
#[test]
fn kernels_compile_once_per_device_and_kind() {
    let ctx = context();
    let mesh = bundled("teapot.ply");
    let build = |name: Kind, leaf: usize| {
        let mut options = gpu_twin_options();
        options.bvh.max_leaf_size = leaf;
        Structure::build(&mesh, name, &options).unwrap()
    };
    let first = GpuAccel::new(&ctx, &build(Kind::BvhSah, 8)).unwrap();
    let compiled = ctx.kernels_compiled();
    assert_eq!(compiled, 3, "rays, camera and points kernels of the BVH");
    let second = GpuAccel::new(&ctx, &build(Kind::BvhMedian, 2)).unwrap();
    assert_eq!(ctx.kernels_compiled(), compiled, "a second BVH compiled kernels again");
    GpuAccel::new(&ctx, &build(Kind::Grid, 8)).unwrap();
    assert_eq!(ctx.kernels_compiled(), compiled + 2, "the grid's rays and camera kernels, once");
    // The other triangle test is two more ray kernels; closest points are shared.
    let mt = Structure::build(&mesh, Kind::BvhSah, &options(TriangleTest::MollerTrumbore)).unwrap();
    GpuAccel::new(&ctx, &mt).unwrap();
    assert_eq!(ctx.kernels_compiled(), compiled + 4, "Möller–Trumbore's rays and camera kernels of the BVH");
    // Both BVHs still answer with their own buffers through the shared pipelines.
    let rays = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 64, 48).rays();
    for (gpu, name, leaf) in [(&first, Kind::BvhSah, 8), (&second, Kind::BvhMedian, 2)] {
        let cpu = build(name, leaf);
        let want = cpu.accel().closest_hits(&rays);
        let got = gpu.trace(&ctx, &rays, false).unwrap().hits;
        let same = want.iter().zip(&got).filter(|(a, b)| a.map(|h| h.prim) == b.map(|h| h.prim)).count();
        assert!(same * 1000 >= rays.len() * 999, "{name}: {same} of {} rays agree", rays.len());
    }
}

/// Camera rays made on the device are the CPU's [`PixelCamera`] rays: the traced frames agree
/// pixel by pixel as ray batches do.
#[test]
fn gpu_camera_frames_equal_cpu_frames() {
    let ctx = context();
    let mesh = bundled("bunny.ply");
    let all = mesh.all_triangles();
    let camera = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 320, 200);
    let rays = camera.rays();
    for name in FULL {
        let cpu = Structure::build(&mesh, name, &gpu_twin_options()).unwrap();
        let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
        let (frame, _) = gpu.trace_camera(&ctx, &camera).unwrap();
        let expected = Frame::trace_cpu(cpu.accel(), camera);
        let cpu_stats: Vec<_> = expected
            .samples
            .iter()
            .map(|s| (s.hit, QueryStats { nodes_visited: s.nodes, prims_tested: s.prims, ..Default::default() }))
            .collect();
        let got: Vec<_> = frame.samples.iter().map(|s| (s.hit, [s.nodes, s.prims])).collect();
        compare_hits(&format!("camera {name}"), false, Test::Watertight, &all, &rays, &cpu_stats, &got);
        let hits = frame.samples.iter().filter(|s| s.hit.is_some()).count();
        assert!(hits > frame.samples.len() / 20, "the bunny covers {hits} pixels only");
    }
}

/// Closest points on the GPU BVH: the same distance (1e-5 relative) as the CPU BVH, on the
/// standard 1,000,000 points, and the same primitive unless tied.
#[test]
fn gpu_closest_points_equal_cpu() {
    let ctx = context();
    for file in ["teapot.ply", "bunny.ply"] {
        let mesh = bundled(file);
        let all = mesh.all_triangles();
        let points = workload::random_points(&mesh.vertex_bounds(), 1_000_000, workload::POINTS_SEED);
        let cpu = Structure::build(&mesh, Kind::BvhSah, &gpu_twin_options()).unwrap();
        let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
        let got = gpu.closest_points(&ctx, &points).unwrap();
        let expected = cpu.accel().closest_points_counted(&points);
        let mut counter_mismatches = 0;
        for (i, ((e, stats), (g, c))) in expected.iter().zip(got.hits.iter().zip(&got.counters)).enumerate() {
            let (e, g) = (e.unwrap(), g.unwrap());
            let what = || format!("{file} point {i} {:?}: cpu {e:?} gpu {g:?}", points[i]);
            assert!((e.distance - g.distance).abs() <= 1e-5 * e.distance.max(1e-6), "{}", what());
            if e.prim != g.prim {
                let d = all[g.prim as usize].closest_point(points[i]).distance(points[i]);
                assert!((d - e.distance).abs() <= 1e-5 * e.distance.max(1e-6), "{}", what());
            }
            counter_mismatches += (c.visited != stats.nodes_visited || c.tested != stats.prims_tested) as usize;
        }
        assert!(counter_mismatches * 200 <= points.len(), "{file}: counters differ on {counter_mismatches} points");
    }
    // Other structures say plainly that they have no GPU closest-point kernel.
    let mesh = scenes::cornell_box();
    let grid = GpuAccel::new(&ctx, &Structure::build(&mesh, Kind::Grid, &gpu_twin_options()).unwrap()).unwrap();
    let err = grid.closest_points(&ctx, &[glam::Vec3::ZERO]).unwrap_err();
    assert!(err.to_string().contains("BVH"), "{err}");
}

/// A structure larger than the device binds is refused with the mesh size, the limit and what
/// to do (here with the limit lowered, as a small adapter would report it).
#[test]
fn buffers_over_the_device_limit_are_refused_plainly() {
    let mut ctx = context();
    ctx.limits.max_storage_buffer_binding_size = 64 * 1024;
    let mesh = bundled("bunny.ply");
    let cpu = Structure::build(&mesh, Kind::BvhSah, &gpu_twin_options()).unwrap();
    let err = GpuAccel::new(&ctx, &cpu).err().expect("the bunny's BVH exceeds 64 KiB").to_string();
    for part in ["3674 triangles", "bvh-sah", "65536", "CPU path"] {
        assert!(err.contains(part), "{err}");
    }
    // Ray batches are split to the limit instead: 10,000 rays of 32 bytes need five parts.
    ctx.limits.max_storage_buffer_binding_size = 1 << 20;
    let small = scenes::cornell_box();
    let cpu = Structure::build(&small, Kind::BvhSah, &gpu_twin_options()).unwrap();
    let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
    ctx.limits.max_storage_buffer_binding_size = 64 * 1024;
    let rays = workload::random_rays(&small.vertex_bounds(), 10_000, 5);
    compare("split batches", cpu.accel(), &gpu, &ctx, &small.all_triangles(), &rays);
}

/// The GPU path answers in world units for meshes far from unit size: the bunny at 2^-100 and
/// 2^100 (where f32 products overflow or underflow without the frame) gives the rays' hits,
/// camera frames and closest points of the CPU at the same scale, which the scale tests tie to
/// scale 1 bit for bit.
#[test]
fn gpu_answers_do_not_depend_on_the_unit() {
    let ctx = context();
    let bunny = bundled("bunny.ply");
    for k in [-100, 100] {
        let mesh = rayscope_tests::scaled(&bunny, 2f64.powi(k));
        let bounds = mesh.vertex_bounds();
        let all = mesh.all_triangles();
        let (structure, frame) = Structure::build_in_frame(&mesh, Kind::BvhSah, &gpu_twin_options()).unwrap();
        assert!(frame.exponent.abs() > 90, "2^{k}: {frame:?}");
        let gpu = GpuAccel::new_in(&ctx, &structure, frame).unwrap();
        let cpu = rayscope_core::select::build(&mesh, Kind::BvhSah, &gpu_twin_options()).unwrap();
        let mut rays = workload::primary_rays(&bounds, 64, 48);
        rays.extend(workload::random_rays(&bounds, 2000, 8));
        compare(&format!("2^{k}"), cpu.as_ref(), &gpu, &ctx, &all, &rays);
        let hits = cpu.closest_hits(&rays).iter().filter(|h| h.is_some()).count();
        assert!(hits > 500, "2^{k}: {hits} hits");

        let camera = PixelCamera::new(&Camera::standard(&bounds), 64, 48);
        let (frame, _) = gpu.trace_camera(&ctx, &camera).unwrap();
        let expected = Frame::trace_cpu(cpu.as_ref(), camera);
        let expected: Vec<_> = expected.samples.iter().map(|s| (s.hit, QueryStats::default())).collect();
        let got: Vec<_> = frame.samples.iter().map(|s| (s.hit, [0, 0])).collect();
        compare_hits(&format!("camera 2^{k}"), false, Test::Watertight, &all, &camera.rays(), &expected, &got);

        let points = workload::random_points(&bounds, 2000, 9);
        let got = gpu.closest_points(&ctx, &points).unwrap().hits;
        for (i, (g, e)) in got.iter().zip(cpu.closest_points(&points)).enumerate() {
            let (g, e) = (g.unwrap(), e.unwrap());
            assert!((g.distance - e.distance).abs() <= 1e-5 * e.distance, "2^{k} point {i}: {g:?} vs {e:?}");
        }
    }
    // Points too far away to square in f32 still find a triangle, as on the CPU.
    let structure = Structure::build(&bunny, Kind::BvhSah, &gpu_twin_options()).unwrap();
    let gpu = GpuAccel::new(&ctx, &structure).unwrap();
    let far = [glam::Vec3::new(2e19, 0.0, 0.0), glam::Vec3::new(0.0, -1e30, 0.0)];
    let got = gpu.closest_points(&ctx, &far).unwrap().hits;
    for (p, h) in far.iter().zip(got) {
        let h = h.unwrap_or_else(|| panic!("no closest point to {p}"));
        assert_eq!(h.distance, h.point.as_dvec3().distance(p.as_dvec3()) as f32);
    }
}

/// The watertight kernels let no ray out of the closed sphere (also those aimed exactly at its
/// vertices and edges, where the exact-sign fallback decides), for every kernel family, and
/// answer as the CPU does (on a software adapter, bit for bit).
#[test]
fn gpu_watertight_kernels_let_no_ray_out_of_a_closed_sphere() {
    let ctx = context();
    let mesh = rayscope_tests::closed_sphere();
    let all = mesh.all_triangles();
    let rays = rayscope_tests::closed_sphere_rays(&mesh);
    for name in FULL {
        let cpu = Structure::build(&mesh, name, &options(TriangleTest::Watertight)).unwrap();
        let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
        let got = gpu.trace(&ctx, &rays, false).unwrap().hits;
        let escaped = got.iter().filter(|h| h.is_none()).count();
        assert_eq!(escaped, 0, "{name}: {escaped} of {} rays escaped on the GPU", rays.len());
        let cpu_hits = cpu.accel().closest_hits(&rays);
        let bits = |h: &Option<rayscope_core::accel::Hit>| {
            h.map(|h| (h.prim, h.t.to_bits(), h.uv.to_array().map(f32::to_bits)))
        };
        let same = got.iter().zip(&cpu_hits).filter(|(g, c)| bits(g) == bits(c)).count();
        // lavapipe runs the kernel's arithmetic exactly as the CPU does (real GPUs may fuse
        // multiply-adds, which WGSL allows): there every answer is the CPU's, bit for bit.
        if ctx.is_software() {
            assert_eq!(same, rays.len(), "{name}: answers differ from the CPU's in their bits");
        }
        compare(&format!("sphere {name}"), cpu.accel(), &gpu, &ctx, &all, &rays);
    }
}
