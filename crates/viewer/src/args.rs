//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use rayscope_core::accel::bvh::{BuildParams, Layout as BvhLayout};
use rayscope_core::accel::grid::{GridParams, MAX_CELLS};
use rayscope_core::accel::kdtree::KdParams;
use rayscope_core::accel::octree::OctreeParams;
use rayscope_core::select::{BuildOptions, Kind, TriangleTest};

/// Build, traverse and inspect ray-tracing acceleration structures.
#[derive(Parser, Debug)]
#[command(name = "rayscope", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build a structure and print its statistics.
    Stats(StatsArgs),
    /// Trace rays from a file and write hits (formats of docs/workloads.md).
    Trace(TraceArgs),
    /// Answer closest-point queries from a file and write the results.
    Closest(ClosestArgs),
    /// Time the build and the standard workloads.
    Bench(BenchArgs),
    /// Render an image (shaded, normals, depth or a traversal-cost heatmap) to PNG.
    Render(RenderArgs),
    /// Open the interactive viewer (the default with no subcommand).
    View(ViewArgs),
}

/// Structure choice and build parameters, shared by every subcommand.
#[derive(Args, Debug, Clone)]
pub struct AccelArgs {
    /// Structure: bvh-sah, bvh-sweep, bvh-median, bvh-midpoint, kd-sah, kd-median, grid, octree, brute (stats and bench also take `all`: every one but brute).
    #[arg(long, default_value = "bvh-sah", value_parser = parse_accel)]
    pub accel: AccelChoice,
    /// Buckets per axis of the binned SAH builder (2 to 64).
    #[arg(long, default_value_t = 16)]
    pub bins: usize,
    /// Binned SAH: bin only the axis of largest centre extent (faster build, slightly worse tree).
    #[arg(long)]
    pub longest_axis_only: bool,
    /// SAH cost of an interior node visit (default 2 for bvh4/bvh8, whose leaves are tested four triangles at a time; 1 for bvh2).
    #[arg(long)]
    pub c_trav: Option<f32>,
    /// SAH cost of a primitive test.
    #[arg(long, default_value_t = 1.0)]
    pub c_isect: f32,
    /// Largest leaf (1 to 255 primitives).
    #[arg(long, default_value_t = 8)]
    pub max_leaf: usize,
    /// Triangle test: watertight (Woop et al. 2013: no ray slips between triangles that share an edge) or mt (Möller–Trumbore 1997, the textbook test).
    #[arg(long, value_enum, default_value = "watertight")]
    pub triangle: TriangleArg,
    /// Uniform grid: cells per primitive (λ; about λ·N cells shaped to the box).
    #[arg(long, default_value_t = 2.0)]
    pub grid_density: f32,
    /// Uniform grid: explicit cells per axis, `X,Y,Z` (overrides --grid-density).
    #[arg(long, value_parser = parse_resolution)]
    pub grid_res: Option<[u32; 3]>,
    /// k-d tree: SAH cost of a traversal step.
    #[arg(long, default_value_t = 1.0)]
    pub kd_c_trav: f32,
    /// k-d tree: SAH cost of a primitive test.
    #[arg(long, default_value_t = 1.5)]
    pub kd_c_isect: f32,
    /// k-d tree: deepest level (default 8 + 1.3·log2 N, at most 48).
    #[arg(long, value_parser = clap::value_parser!(u8).range(0..=48))]
    pub kd_depth: Option<u8>,
    /// Octree: largest leaf that is not split further.
    #[arg(long, default_value_t = 8)]
    pub octree_leaf: usize,
    /// Octree: deepest level (default 8 + 1.3·log2 N, at most 16).
    #[arg(long, value_parser = clap::value_parser!(u8).range(0..=16))]
    pub octree_depth: Option<u8>,
    /// Memory layout BVH rays traverse on the CPU: the binary tree, or its four- or eight-wide collapse (the default; leaves tested four triangles at a time).
    #[arg(long, value_enum, default_value = "bvh8")]
    pub layout: Layout,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// What `--accel` names: one structure, or `all` of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelChoice {
    /// One structure (or brute force).
    One(Kind),
    /// Every structure but brute force (`stats` and `bench`).
    All,
}

fn parse_accel(name: &str) -> Result<AccelChoice, String> {
    if name == "all" { Ok(AccelChoice::All) } else { name.parse().map(AccelChoice::One) }
}

impl AccelArgs {
    /// The one structure a command traces with; `all` is refused, saying where it works.
    pub fn kind(&self) -> Result<Kind, String> {
        match self.accel {
            AccelChoice::One(k) => Ok(k),
            AccelChoice::All => {
                Err(format!("--accel all is for stats and bench; this command uses one structure: {}", Kind::names()))
            }
        }
    }

    /// Every structure `--accel` names.
    pub fn kinds(&self) -> Vec<Kind> {
        match self.accel {
            AccelChoice::One(k) => vec![k],
            AccelChoice::All => Kind::STRUCTURES.to_vec(),
        }
    }

    /// The build options these arguments describe, checked by core's ranges.
    pub fn options(&self) -> Result<BuildOptions, String> {
        let layout = match self.layout {
            Layout::Bvh2 => BvhLayout::Bvh2,
            Layout::Bvh4 => BvhLayout::Bvh4,
            Layout::Bvh8 => BvhLayout::Bvh8,
        };
        let triangle_test = match self.triangle {
            TriangleArg::Mt => TriangleTest::MollerTrumbore,
            TriangleArg::Watertight => TriangleTest::Watertight,
        };
        let bvh = BuildParams {
            bins: self.bins,
            c_trav: self.c_trav.unwrap_or(BuildOptions::default_c_trav(layout)),
            c_isect: self.c_isect,
            max_leaf_size: self.max_leaf,
            all_axes: !self.longest_axis_only,
            ..BuildParams::default()
        };
        let grid = GridParams { density: self.grid_density, resolution: self.grid_res };
        let octree = OctreeParams { leaf_size: self.octree_leaf, max_depth: self.octree_depth.map(usize::from) };
        let kd = KdParams {
            c_trav: self.kd_c_trav,
            c_isect: self.kd_c_isect,
            max_depth: self.kd_depth.map(usize::from),
            ..KdParams::default()
        };
        let options = BuildOptions { bvh, triangle_test, grid, octree, kd, layout };
        options.validate().map_err(|e| format!("--{}: {e}", e.option()))?;
        Ok(options)
    }

    /// The rayon pool of `--threads` (the global pool's size when not given).
    pub fn pool(&self) -> Result<rayon::ThreadPool, String> {
        let n = self.threads.unwrap_or_else(rayon::current_num_threads);
        if n == 0 {
            return Err("--threads must be at least 1".into());
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| e.to_string())
    }
}

/// Parse an image size, `N` (square) or `WxH`.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|&n| (1..=16384).contains(&n));
    let size = match s.split_once(['x', 'X']) {
        Some((w, h)) => parse(w).zip(parse(h)),
        None => parse(s).map(|n| (n, n)),
    };
    let (w, h) = size.ok_or_else(|| format!("{s}: expected N or WxH, each between 1 and 16384"))?;
    if w as u64 * h as u64 > MAX_PIXELS {
        return Err(format!(
            "{s}: {} pixels is more than the {MAX_PIXELS} (7680x4320) an image may have (a frame keeps ~40 bytes per pixel)",
            w as u64 * h as u64
        ));
    }
    Ok((w, h))
}

/// Most pixels of an image (8K UHD): the frame, its heat values and the picture take ~40 bytes
/// per pixel, so about 1.3 GB at most.
const MAX_PIXELS: u64 = 7680 * 4320;

/// Parse `X,Y,Z` cells per axis.
fn parse_resolution(s: &str) -> Result<[u32; 3], String> {
    let parts: Vec<u32> =
        s.split(',').map(|p| p.trim().parse::<u32>()).collect::<Result<_, _>>().map_err(|e| format!("{s}: {e}"))?;
    match parts[..] {
        [x, y, z] if x > 0 && y > 0 && z > 0 && (x as u64 * y as u64 * z as u64) <= MAX_CELLS => Ok([x, y, z]),
        [_, _, _] => Err(format!("{s}: each count must be at least 1 and the product at most {MAX_CELLS}")),
        _ => Err(format!("{s}: expected three counts, X,Y,Z")),
    }
}

/// Triangle tests (core's `TriangleTest`, as the CLI spells them).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriangleArg {
    /// Woop, Benthin & Wald 2013: watertight on shared edges (the default).
    Watertight,
    /// Möller–Trumbore 1997.
    Mt,
}

/// BVH traversal layouts.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// 32-byte binary nodes, depth-first.
    Bvh2,
    /// 128-byte four-wide nodes (SoA boxes), one SIMD test per node.
    Bvh4,
    /// 256-byte eight-wide nodes (SoA boxes), one AVX2 test per node (a portable loop without AVX2).
    Bvh8,
}

#[derive(Args, Debug)]
pub struct StatsArgs {
    /// Mesh file (.gltf, .glb, .ply, .obj); `bunny` or `teapot` for the bundled models.
    pub mesh: String,
    #[command(flatten)]
    pub accel: AccelArgs,
    /// Print JSON (an array for --accel all).
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct TraceArgs {
    /// Mesh file, or `bunny` / `teapot`.
    pub mesh: String,
    /// Rays: 6 × f32 per ray (origin, direction), little-endian.
    #[arg(long)]
    pub rays: PathBuf,
    /// Hits: t, primitive, u, v (4 × 4 bytes per ray).
    #[arg(long)]
    pub out: PathBuf,
    /// Report any hit instead of the closest.
    #[arg(long)]
    pub any_hit: bool,
    #[command(flatten)]
    pub accel: AccelArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Running queries on the GPU.
#[derive(Args, Debug, Clone)]
pub struct GpuArgs {
    /// Run the queries on the GPU through wgpu (closest points: BVH structures only).
    #[arg(long)]
    pub gpu: bool,
    /// Graphics API for --gpu: vulkan (lavapipe without a GPU).
    #[arg(long, value_enum, default_value = "vulkan", requires = "gpu")]
    pub backend: GpuBackend,
    /// How a BVH lies in device memory for --gpu: bvh2 (32-byte binary nodes, the default),
    /// bvh2x (64-byte nodes holding both children's boxes: one fetch per step) or cwbvh
    /// (80-byte eight-wide nodes with 8-bit child boxes); bvh2x and cwbvh trace rays only.
    #[arg(long, value_enum, default_value = "bvh2", requires = "gpu")]
    pub gpu_layout: GpuLayoutArg,
    /// Print the adapter chosen.
    #[arg(short, long)]
    pub verbose: bool,
}

/// `--gpu-layout` values.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GpuLayoutArg {
    Bvh2,
    Bvh2x,
    Cwbvh,
}

impl From<GpuLayoutArg> for rayscope_gpu::GpuLayout {
    fn from(l: GpuLayoutArg) -> Self {
        match l {
            GpuLayoutArg::Bvh2 => Self::Bvh2,
            GpuLayoutArg::Bvh2x => Self::Bvh2x,
            GpuLayoutArg::Cwbvh => Self::Cwbvh,
        }
    }
}

/// `--backend` values. Vulkan only: wgpu's OpenGL backend is not built (Mesa's GL driver
/// miscompiled a traversal loop in a trial, and the backend cost every cold build ~25 s).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GpuBackend {
    Vulkan,
}

#[derive(Args, Debug)]
pub struct ClosestArgs {
    /// Mesh file, or `bunny` / `teapot`.
    pub mesh: String,
    /// Points: 3 × f32 per point, little-endian.
    #[arg(long)]
    pub points: PathBuf,
    /// Closest points: x, y, z, distance, primitive (5 × 4 bytes per point).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub accel: AccelArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Workload {
    Primary,
    Diffuse,
    Random,
    Points,
    All,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Mesh file, or `bunny` / `teapot`.
    pub mesh: String,
    #[command(flatten)]
    pub accel: AccelArgs,
    /// Which standard workload(s).
    #[arg(long, value_enum, default_value = "all")]
    pub workload: Workload,
    /// Timed runs per measurement (the median is reported), after one warm-up run.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Image size of the primary workload, `N` or `WxH` (the standard is 1024).
    #[arg(long, default_value = "1024", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Rays (and points) of the random and points workloads (the standard is 1,000,000).
    #[arg(long, default_value_t = 1_000_000)]
    pub count: usize,
    /// Write the generated workloads as .rays / .points files into this folder and exit.
    #[arg(long)]
    pub write_workloads: Option<PathBuf>,
    /// Print one JSON object (see docs/workloads.md).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Image modes of `rayscope render`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderMode {
    /// Lambert with a headlight and a shadowed directional light.
    Shaded,
    /// Geometric normals, facing the viewer.
    Normals,
    /// Distance from the eye.
    Depth,
    /// Nodes (grid: cells) visited per pixel.
    HeatNodes,
    /// Primitives tested per pixel.
    HeatPrims,
    /// cost-trav · nodes + cost-isect · prims per pixel.
    HeatCost,
}

/// Heatmap colour maps.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColormapArg {
    Turbo,
    Viridis,
}

impl From<ColormapArg> for rayscope_core::render::Colormap {
    fn from(c: ColormapArg) -> Self {
        match c {
            ColormapArg::Turbo => Self::Turbo,
            ColormapArg::Viridis => Self::Viridis,
        }
    }
}

/// Standard views (`--view`).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The camera of docs/workloads.md's primary rays.
    Standard,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Mesh file, or `bunny` / `teapot`.
    pub mesh: String,
    #[command(flatten)]
    pub accel: AccelArgs,
    /// What to show.
    #[arg(long, value_enum, default_value = "shaded")]
    pub mode: RenderMode,
    /// Image size, `N` or `WxH` (heatmaps get a 40-pixel legend band below).
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera: `eye,target,up,fov` (ten numbers; fov vertical, in degrees).
    #[arg(long, conflicts_with = "view", allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// A named view instead of --camera (the default: standard).
    #[arg(long, value_enum)]
    pub view: Option<View>,
    /// Output PNG.
    #[arg(long, default_value = "render.png")]
    pub out: PathBuf,
    /// Render with the CPU structures instead of the GPU.
    #[arg(long)]
    pub cpu: bool,
    /// Heatmap colour map.
    #[arg(long, value_enum, default_value = "turbo")]
    pub colormap: ColormapArg,
    /// Heatmap: the percentile of the frame's values that gets the top colour.
    #[arg(long, default_value_t = 99.0)]
    pub percentile: f32,
    /// Heatmap: a fixed value for the top colour instead (the same scale for every image).
    #[arg(long)]
    pub heat_max: Option<f32>,
    /// heat-cost: weight of a node visit.
    #[arg(long, default_value_t = 1.0)]
    pub cost_trav: f32,
    /// heat-cost: weight of a primitive test.
    #[arg(long, default_value_t = 1.0)]
    pub cost_isect: f32,
    /// Print what was rendered as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub gpu: RenderGpuArgs,
}

/// Device choice for `render` (which uses the GPU unless --cpu).
#[derive(Args, Debug, Clone)]
pub struct RenderGpuArgs {
    /// Graphics API: vulkan (lavapipe without a GPU).
    #[arg(long, value_enum, default_value = "vulkan")]
    pub backend: GpuBackend,
    /// How a BVH lies in device memory: bvh2 (the default), bvh2x (both children's boxes in
    /// one 64-byte node) or cwbvh (eight quantized child boxes in one 80-byte node).
    #[arg(long, value_enum, default_value = "bvh2")]
    pub gpu_layout: GpuLayoutArg,
    /// Print the adapter chosen.
    #[arg(short, long)]
    pub verbose: bool,
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Mesh file, `bunny` / `teapot`, or a built-in scene name (default: the bundled bunny).
    pub mesh: Option<String>,
    /// Draw the real UI for --frames frames, save a screenshot to this PNG, and exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Frames to draw before the screenshot.
    #[arg(long, default_value_t = 10)]
    pub frames: u32,
    /// Window size, `N` or `WxH`.
    #[arg(long, default_value = "1280x800", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Orbit the camera for this many seconds through the real app loop, then stop, print the
    /// timings as JSON (updates_per_s, frame_ms_p50/p95, ui_blocked_ms_max, trace_ms_p50,
    /// still_frame_ms, tracer, …) and exit.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub bench_orbit: Option<f64>,
    /// Who traces the viewer's frames: auto (the GPU kernels on a real GPU, the CPU
    /// structures on a software adapter), gpu or cpu.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub tracer: String,
    /// What paints the window: auto (OpenGL when the GPU is a software one, where it paints the
    /// UI about 4x cheaper than wgpu; wgpu on a real GPU), wgpu or glow.
    #[arg(long, default_value = "auto", value_parser = ["auto", "wgpu", "glow"])]
    pub renderer: String,
    /// Open a lesson: its scene, structure, mode and inspector (see --list-lessons).
    #[arg(long, value_name = "NAME", conflicts_with = "mesh")]
    pub lesson: Option<String>,
    /// Print the lessons' names, one per line, and exit.
    #[arg(long)]
    pub list_lessons: bool,
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 3600.0 => Ok(s),
        _ => Err(format!("'{text}' is not a number of seconds between 0 and 3600")),
    }
}

impl ViewArgs {
    /// The viewer on the bundled bunny, as `rayscope` with no arguments opens it.
    pub fn default_bunny() -> Self {
        Self {
            mesh: None,
            screenshot: None,
            frames: 10,
            size: (1280, 800),
            bench_orbit: None,
            tracer: "auto".into(),
            renderer: "auto".into(),
            lesson: None,
            list_lessons: false,
        }
    }
}
