//! `rayscope render`: one image of a mesh through a structure, on the GPU (rays made on the
//! device) or, with `--cpu` or when no adapter is usable, with the core crate's queries. Both
//! paths fill the same frame and shade it with the same code.

use std::time::Instant;

use rayscope_core::render::{Frame, HeatOptions, HeatScale, Mode, PixelCamera, parse_camera, shade};
use rayscope_core::workload::Camera;
use serde_json::json;

use super::emit;
use crate::args::{GpuArgs, RenderArgs, RenderMode};
use crate::mesh_source;

/// Run `rayscope render`.
pub fn run(args: &RenderArgs) -> Result<(), String> {
    crate::progress::set_json(args.json);
    args.accel.kind()?;
    rayscope_core::output::check_output(&args.out, &[std::path::Path::new(&args.mesh)])?;
    rayscope_gpu::render::image_format(&args.out)?;
    if args.mesh == SHAPES && !std::path::Path::new(SHAPES).exists() {
        return render_shapes(args);
    }
    let mesh = mesh_source::load(&args.mesh)?;
    let View { camera, mode, heat, scale } = view(args, &mesh.vertex_bounds())?;
    let all = mesh.all_triangles();
    let pool = args.accel.pool()?;
    let start = Instant::now();
    let gpu = if args.cpu { None } else { Some(render_gpu(args, &mesh, &all, scale, &camera, mode, &heat, &pool)) };
    let (picture, frame, device) = match gpu {
        Some(Ok(done)) => done,
        other => {
            if let Some(Err(e)) = other {
                eprintln!("rayscope: warning: {e}; rendering on the CPU instead (--cpu)");
            }
            let (accel, _) = super::build(&mesh, args.accel.kind()?, &args.accel, &pool)?;
            let (frame, picture) = pool.install(|| {
                let frame = Frame::trace_cpu_shadowed(accel.as_ref(), camera, &all, scale, mode.needs_shadows());
                let picture = shade(&frame, &all, mode, &heat);
                (frame, picture)
            });
            (picture, frame, "cpu".to_string())
        }
    };
    report(args, &mesh.name, &camera, &frame, &picture, &device, start)
}

/// The lecture scene of spheres, rectangles and triangles (`rayscope render spheres`): traced
/// through `Primitive` by the CPU structures (the GPU kernels trace triangles only).
const SHAPES: &str = "spheres";

fn render_shapes(args: &RenderArgs) -> Result<(), String> {
    let shapes = rayscope_core::shape::spheres_and_planes();
    let ids: Vec<u32> = (0..shapes.len() as u32).collect();
    let View { camera, mode, heat, scale } = view(args, &rayscope_core::shape::bounds(&shapes))?;
    if !args.cpu {
        eprintln!("rayscope: the GPU kernels trace triangles only: rendering the spheres scene on the CPU");
    }
    let pool = args.accel.pool()?;
    let options = args.accel.options()?;
    let start = Instant::now();
    let (frame, picture) = pool.install(|| -> Result<_, String> {
        let accel = rayscope_core::select::build_over(&shapes, &ids, args.accel.kind()?, &options)
            .map_err(|e| e.to_string())?;
        let frame = Frame::trace_cpu_shadowed(accel.as_ref(), camera, &shapes, scale, mode.needs_shadows());
        let picture = shade(&frame, &shapes, mode, &heat);
        Ok((frame, picture))
    })?;
    report(args, "spheres and planes", &camera, &frame, &picture, "cpu", start)
}

/// Write the picture (whole or not at all) and say what was rendered.
fn report(
    args: &RenderArgs,
    name: &str,
    camera: &PixelCamera,
    frame: &Frame,
    picture: &rayscope_core::render::Picture,
    device: &str,
    start: Instant,
) -> Result<(), String> {
    let ms = start.elapsed().as_secs_f64() * 1e3;
    rayscope_gpu::render::save_png(picture, &args.out)?;
    let hits = frame.samples.iter().filter(|s| s.hit.is_some()).count();
    let n = frame.samples.len().max(1) as f64;
    let mean =
        |f: fn(&rayscope_core::render::Sample) -> u32| frame.samples.iter().map(|s| f(s) as f64).sum::<f64>() / n;
    let (nodes, prims) = (mean(|s| s.nodes), mean(|s| s.prims));
    if args.json {
        let out = json!({
            "mesh": name, "accel": args.accel.kind()?.name(), "mode": format!("{:?}", args.mode),
            "width": picture.width, "height": picture.height, "image_height": camera.height, "device": device, "out": args.out,
            "ms": ms, "hits": hits, "nodes_per_pixel": nodes, "prims_per_pixel": prims,
        });
        emit(&(serde_json::to_string_pretty(&out).map_err(|e| e.to_string())? + "\n"))
    } else {
        // The file's size: a heatmap's legend band adds rows below the image.
        let legend = match picture.height - camera.height {
            0 => String::new(),
            rows => format!(" (with a {rows}-pixel legend below the {}x{} image)", camera.width, camera.height),
        };
        emit(&format!(
            "{}: {}x{}{legend} {:?} of {} with {} on {device} in {ms:.0} ms ({hits} pixels hit, {nodes:.1} nodes and {prims:.1} prims per pixel)\n",
            args.out.display(),
            picture.width,
            picture.height,
            args.mode,
            name,
            args.accel.kind()?
        ))
    }
}

/// What the arguments ask to see of a scene with these bounds.
struct View {
    camera: PixelCamera,
    mode: Mode,
    heat: HeatOptions,
    /// The scene's size (shadow rays start `1e-4 · scale` off the surface).
    scale: f32,
}

fn view(args: &RenderArgs, bounds: &rayscope_core::geometry::Aabb) -> Result<View, String> {
    let camera = match &args.camera {
        Some(text) => parse_camera(text)?,
        None => Camera::standard(bounds),
    };
    Ok(View {
        camera: PixelCamera::new(&camera, args.size.0, args.size.1),
        mode: render_mode(args),
        heat: heat_options(args)?,
        scale: (bounds.max - bounds.min).length().max(f32::MIN_POSITIVE),
    })
}

fn render_mode(args: &RenderArgs) -> Mode {
    match args.mode {
        RenderMode::Shaded => Mode::Shaded,
        RenderMode::Normals => Mode::Normals,
        RenderMode::Depth => Mode::Depth,
        RenderMode::HeatNodes => Mode::HeatNodes,
        RenderMode::HeatPrims => Mode::HeatPrims,
        RenderMode::HeatCost => Mode::HeatCost,
    }
}

fn heat_options(args: &RenderArgs) -> Result<HeatOptions, String> {
    let scale = match args.heat_max {
        Some(m) if m > 0.0 && m.is_finite() => HeatScale::Fixed(m),
        Some(m) => return Err(format!("--heat-max must be a positive number, got {m}")),
        None if args.percentile > 0.0 && args.percentile <= 100.0 => HeatScale::Percentile(args.percentile),
        None => return Err(format!("--percentile must be in (0, 100], got {}", args.percentile)),
    };
    if !(args.cost_trav >= 0.0 && args.cost_isect >= 0.0) {
        return Err("--cost-trav and --cost-isect must be >= 0".into());
    }
    Ok(HeatOptions { colormap: args.colormap.into(), scale, c_trav: args.cost_trav, c_isect: args.cost_isect })
}

type Rendered = (rayscope_core::render::Picture, Frame, String);

#[allow(clippy::too_many_arguments)]
fn render_gpu(
    args: &RenderArgs,
    mesh: &rayscope_core::mesh::Mesh,
    all: &[rayscope_core::geometry::Triangle],
    scale: f32,
    camera: &PixelCamera,
    mode: Mode,
    heat: &HeatOptions,
    pool: &rayon::ThreadPool,
) -> Result<Rendered, String> {
    let device =
        GpuArgs { gpu: true, backend: args.gpu.backend, gpu_layout: args.gpu.gpu_layout, verbose: args.gpu.verbose };
    let ctx = super::gpu::context(&device).map_err(|e| e.to_string())?;
    let scene = super::gpu::upload(ctx, mesh, &args.accel, &device, args.accel.kind()?, pool)?;
    let (picture, frame, _) = rayscope_gpu::render::render(&scene.ctx, &scene.accel, all, scale, camera, mode, heat)
        .map_err(|e| e.to_string())?;
    Ok((picture, frame, scene.ctx.describe()))
}
