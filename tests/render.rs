//! Rendering: the GPU and CPU renderers agree on every structure, the rendered modes match
//! checked-in golden images (tolerance tuned on lavapipe), and heatmaps carry their legend.
//! `UPDATE_GOLDEN=1 cargo test -p rayscope-tests --test render` rewrites the golden images.

use std::path::PathBuf;

use rayscope_core::accel::QueryStats;
use rayscope_core::mesh::Mesh;
use rayscope_core::render::legend::{BAR_MARGIN, BAR_ROWS, LEGEND_BACKGROUND, LEGEND_TEXT};
use rayscope_core::render::{Frame, HeatOptions, LEGEND_HEIGHT, Mode, Picture, PixelCamera, shade};
use rayscope_core::select::{Kind, Structure};
use rayscope_core::workload::Camera;
use rayscope_gpu::render::{load_png, render, save_png};
use rayscope_gpu::{Backend, GpuAccel, GpuContext};
use rayscope_tests::{Test, compare_hits, gpu_twin_options};

fn context() -> GpuContext {
    GpuContext::new(Backend::Auto).unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
}

fn bunny() -> Mesh {
    Mesh::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/models/bunny.ply")).unwrap()
}

fn scale(mesh: &Mesh) -> f32 {
    let b = mesh.vertex_bounds();
    (b.max - b.min).length()
}

/// Pixels whose largest channel difference exceeds `tolerance`.
fn differing(a: &Picture, b: &Picture, tolerance: u8) -> usize {
    assert_eq!((a.width, a.height), (b.width, b.height), "picture sizes differ");
    a.pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > tolerance))
        .count()
}

const MODES: [Mode; 6] = [Mode::Shaded, Mode::Normals, Mode::Depth, Mode::HeatNodes, Mode::HeatPrims, Mode::HeatCost];

#[test]
fn gpu_and_cpu_renders_agree_for_every_structure() {
    let ctx = context();
    let mesh = bunny();
    let all = mesh.all_triangles();
    let camera = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 240, 180);
    let rays = camera.rays();
    let heat = HeatOptions::default();
    for name in Kind::STRUCTURES {
        let cpu = Structure::build(&mesh, name, &gpu_twin_options()).unwrap();
        let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
        let (gpu_pic, gpu_frame, _) = render(&ctx, &gpu, &all, scale(&mesh), &camera, Mode::Shaded, &heat).unwrap();
        let cpu_frame = Frame::trace_cpu_shadowed(cpu.accel(), camera, &all, scale(&mesh), true);
        // Same hits and primitives (ties and proven grazes excepted), same counters.
        let expected: Vec<_> = (cpu_frame.samples.iter())
            .map(|s| (s.hit, QueryStats { nodes_visited: s.nodes, prims_tested: s.prims, ..Default::default() }))
            .collect();
        let got: Vec<_> = gpu_frame.samples.iter().map(|s| (s.hit, [s.nodes, s.prims])).collect();
        compare_hits(&format!("render {name}"), false, Test::Watertight, &all, &rays, &expected, &got);
        let shadow_flips = cpu_frame.shadowed.iter().zip(&gpu_frame.shadowed).filter(|(a, b)| a != b).count();
        assert!(shadow_flips * 1000 <= rays.len(), "{name}: {shadow_flips} shadow rays disagree");
        // The pictures: identical but where the frames differ (rounding of t moves a colour by
        // at most one step; a disagreement above is at most a handful of pixels).
        for mode in MODES {
            let g = if mode == Mode::Shaded { gpu_pic.clone() } else { shade(&gpu_frame, &all, mode, &heat) };
            let c = shade(&cpu_frame, &all, mode, &heat);
            let bad = differing(&g, &c, 1);
            assert!(bad * 500 <= rays.len(), "{name} {mode:?}: {bad} pixels differ between GPU and CPU");
        }
    }
}

/// The checked-in images of each mode (and of each structure's node heatmap), rendered on the
/// GPU. Tolerance: a channel may differ by 8, on at most 0.5% of pixels (lavapipe renders these
/// bit-exactly; real GPUs round the odd graze differently).
#[test]
fn renders_match_the_golden_images() {
    let ctx = context();
    let mesh = bunny();
    let all = mesh.all_triangles();
    let camera = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 200, 150);
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden");
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    let mut cases: Vec<(Kind, Mode)> = MODES.iter().map(|&m| (Kind::BvhSah, m)).collect();
    cases.extend(Kind::STRUCTURES.iter().skip(1).map(|&n| (n, Mode::HeatNodes)));
    let mut failures = Vec::new();
    for (name, mode) in cases {
        let cpu = Structure::build(&mesh, name, &gpu_twin_options()).unwrap();
        let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
        let (pic, _, _) = render(&ctx, &gpu, &all, scale(&mesh), &camera, mode, &HeatOptions::default()).unwrap();
        let path = dir.join(format!("bunny-{name}-{mode:?}.png").to_lowercase());
        if update {
            save_png(&pic, &path).unwrap();
            continue;
        }
        let golden = load_png(&path).unwrap_or_else(|e| panic!("{e} (UPDATE_GOLDEN=1 writes it)"));
        let bad = differing(&pic, &golden, 8);
        if bad * 200 > pic.pixels.len() {
            let actual = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(path.file_name().unwrap());
            save_png(&pic, &actual).unwrap();
            failures.push(format!("{}: {bad} pixels differ (this render: {})", path.display(), actual.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A heatmap PNG explains itself: the band below the image holds the colour bar (its ends are
/// the colour map's ends) and text (the caption and the scale's numbers).
#[test]
fn heatmap_png_carries_its_legend() {
    let ctx = context();
    let mesh = bunny();
    let all = mesh.all_triangles();
    let camera = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 256, 160);
    let cpu = Structure::build(&mesh, Kind::BvhSah, &gpu_twin_options()).unwrap();
    let gpu = GpuAccel::new(&ctx, &cpu).unwrap();
    let heat = HeatOptions::default();
    let (pic, _, _) = render(&ctx, &gpu, &all, scale(&mesh), &camera, Mode::HeatNodes, &heat).unwrap();
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("legend-test.png");
    save_png(&pic, &path).unwrap();
    let png = load_png(&path).unwrap();
    assert_eq!((png.width, png.height), (256, 160 + LEGEND_HEIGHT));
    let at = |x: u32, y: u32| png.pixels[(y * png.width + x) as usize];
    let bar_y = 160 + BAR_ROWS.start + 2;
    assert_eq!(at(BAR_MARGIN, bar_y), heat.colormap.color(0.0), "bar starts at the map's low end");
    assert_eq!(at(png.width - BAR_MARGIN - 1, bar_y), heat.colormap.color(1.0), "bar ends at the high end");
    let text_in = |rows: std::ops::Range<u32>| {
        rows.flat_map(|y| (0..png.width).map(move |x| (x, y))).filter(|&(x, y)| at(x, y) == LEGEND_TEXT).count()
    };
    assert!(text_in(160 + 4..160 + 12) > 50, "caption text");
    assert!(text_in(160 + 29..160 + 37) > 20, "scale numbers");
    assert_eq!(at(2, 160 + 1), LEGEND_BACKGROUND);
    // Without the legend band nothing is hidden: the image above is the frame itself.
    let plain = shade(&Frame::trace_cpu(cpu.accel(), camera), &all, Mode::HeatNodes, &heat);
    assert_eq!(differing(&plain, &png, 1), 0);
}

/// A frame traced band by band (as the viewer's render worker does) is the frame traced whole,
/// shadow rays included, and its first rows are a frame of their own.
#[test]
fn frames_traced_in_bands_equal_whole_frames() {
    let mesh = bunny();
    let all = mesh.all_triangles();
    let s = scale(&mesh);
    let camera = PixelCamera::new(&Camera::standard(&mesh.vertex_bounds()), 97, 61);
    for name in [Kind::BvhSah, Kind::Grid, Kind::KdSah] {
        let cpu = Structure::build(&mesh, name, &gpu_twin_options()).unwrap();
        let whole = Frame::trace_cpu_shadowed(cpu.accel(), camera, &all, s, true);
        let mut banded = Frame::untraced(camera);
        let (mut y, mut rays) = (0, 0);
        for band in [1, 7, 13, 40] {
            rays += banded.trace_rows_cpu(cpu.accel(), y..y + band, &all, s, true);
            y += band;
        }
        assert_eq!(y, camera.height);
        assert!(banded == whole, "{name}: the banded frame differs");
        assert_eq!(rays, 97 * 61 + whole.shadow_rays(&all, s).len(), "{name}: primary and shadow rays counted");
        let top = banded.top_rows(20);
        assert_eq!(top.camera.height, 20);
        assert_eq!(top.samples[..], whole.samples[..20 * 97]);
        assert_eq!(top.camera.ray(5, 19).direction, camera.ray(5, 19).direction, "same rays");
    }
}
