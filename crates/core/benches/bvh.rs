//! Criterion benchmarks on the bundled bunny: builds of the BVH family and closest-hit
//! traversal of the standard primary rays (256 × 256, single thread, so numbers are per core).
//! `rayscope bench` reports the full workloads with all threads. Run with
//! `cargo bench -p rayscope-core --features bench`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rayscope_core::accel::Accel;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel};
use rayscope_core::mesh::Mesh;
use rayscope_core::workload;

fn bunny() -> Mesh {
    Mesh::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/models/bunny.ply")).expect("bundled bunny")
}

fn build(c: &mut Criterion) {
    let mesh = bunny();
    let (tris, ids) = mesh.triangles();
    let mut group = c.benchmark_group("build/bunny");
    group.throughput(Throughput::Elements(tris.len() as u64));
    for builder in Builder::ALL {
        let params = BuildParams { builder, parallel: false, ..BuildParams::default() };
        group.bench_function(BenchmarkId::from_parameter(builder.label()), |b| {
            b.iter(|| BvhAccel::build(black_box(&tris), &ids, &params))
        });
    }
    group.finish();
}

fn closest_hit(c: &mut Criterion) {
    let mesh = bunny();
    let (tris, ids) = mesh.triangles();
    let rays = workload::primary_rays(&mesh.vertex_bounds(), 256, 256);
    let mut group = c.benchmark_group("closest_hit/bunny/primary-256");
    group.throughput(Throughput::Elements(rays.len() as u64));
    for builder in Builder::ALL {
        let bvh = BvhAccel::build(&tris, &ids, &BuildParams::with_builder(builder));
        group.bench_function(BenchmarkId::from_parameter(builder.label()), |b| {
            b.iter(|| rays.iter().filter(|r| bvh.closest_hit(black_box(r)).is_some()).count())
        });
    }
    group.finish();
}

criterion_group!(benches, build, closest_hit);
criterion_main!(benches);
