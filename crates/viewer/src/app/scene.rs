//! What the viewer looks at: a mesh (from a file, a bundled model or a built-in scene) and the
//! structure built over it, rebuilt on a worker thread whenever the structure or its parameters
//! change, so the window never waits for a build.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use rayscope_core::accel::AccelStats;
use rayscope_core::accel::NodeRef;
use rayscope_core::accel::bvh::inspect::Topology;
use rayscope_core::geometry::{Aabb, Triangle};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::select::{BuildOptions, Structure};
use rayscope_gpu::{GpuAccel, GpuContext};

/// Built-in scenes, by the name the scene menu shows.
pub const BUILTIN: [&str; 6] =
    ["bunny", "teapot", "all centroids equal", "all boxes equal", "dense cluster", "cornell box"];

/// Load a built-in scene or a file (`bunny` and `teapot` are bundled).
pub fn load(name: &str) -> Result<Mesh, String> {
    match name {
        "all centroids equal" => Ok(scenes::all_centroids_equal(500, 1)),
        "all boxes equal" => Ok(scenes::all_boxes_equal(500, 2)),
        "dense cluster" => Ok(scenes::dense_cluster(5000, 3)),
        "cornell box" => Ok(scenes::cornell_box()),
        _ => crate::mesh_source::load(name),
    }
}

/// A scene being loaded on a thread of its own (a large file takes a parse, and its triangle
/// list a pass, that the window must not wait for).
pub struct Loading {
    /// What is being opened.
    pub name: String,
    done: Receiver<Result<Scene, String>>,
}

impl Loading {
    /// Start loading `name` (see [`load`]).
    pub fn start(name: &str) -> Self {
        let (tx, done) = channel();
        let owned = name.to_string();
        std::thread::spawn(move || {
            let _ = tx.send(load(&owned).map(Scene::new));
        });
        Self { name: name.to_string(), done }
    }

    /// The result, once loaded.
    pub fn poll(&self) -> Option<Result<Scene, String>> {
        self.done.try_recv().ok()
    }

    /// Wait for the result (tests and screenshots).
    pub fn wait(&self) -> Result<Scene, String> {
        self.done.recv().map_err(|_| format!("{}: the loading thread stopped", self.name))?
    }
}

/// A mesh and what the renderer needs of it.
pub struct Scene {
    /// The mesh as loaded.
    pub mesh: Mesh,
    /// Every face as loaded, indexed by primitive id.
    pub triangles: Vec<Triangle>,
    /// The vertex box.
    pub bounds: Aabb,
    /// Length of the box's diagonal (shadow-ray offsets).
    pub scale: f32,
}

impl Scene {
    /// Wrap a loaded mesh.
    pub fn new(mesh: Mesh) -> Self {
        let bounds = mesh.vertex_bounds();
        let scale = if bounds.is_empty() { 1.0 } else { (bounds.max - bounds.min).length().max(f32::MIN_POSITIVE) };
        Self { triangles: mesh.all_triangles(), mesh, bounds, scale }
    }
}

/// A finished build: the CPU structure, its statistics, and its copy on the GPU (when there is
/// one).
pub struct Built {
    /// A number no other build has: what a traced frame records of the structure it shows.
    pub serial: u64,
    /// Structure name (`--accel`).
    pub name: String,
    /// The CPU structure.
    pub structure: Structure,
    /// Its statistics (build time included).
    pub stats: AccelStats,
    /// The structure uploaded to the device, or why not.
    pub gpu: Result<GpuAccel, String>,
    /// Wall time of build and upload, ms.
    pub total_ms: f64,
    /// Parents, depths and subtree ranges (BVH structures).
    pub topology: Option<Topology>,
    /// The nodes level by level, for the overlay by depth.
    pub levels: Vec<Vec<NodeRef>>,
}

/// A build running on a worker thread.
pub struct Job {
    /// What is being built.
    pub name: String,
    /// Started at.
    pub started: Instant,
    done: Receiver<Result<Built, String>>,
}

impl Job {
    /// Start building `name` with `options` over the scene's mesh, uploading to `gpu` if given
    /// (only when the GPU traces: a CPU tracer never reads the device's copy).
    pub fn start(scene: Arc<Scene>, name: &str, options: BuildOptions, gpu: Option<Arc<GpuContext>>) -> Self {
        static SERIAL: AtomicU64 = AtomicU64::new(1);
        let serial = SERIAL.fetch_add(1, Ordering::Relaxed);
        let (tx, done) = channel();
        let owned = name.to_string();
        std::thread::spawn(move || {
            let start = Instant::now();
            let result = Structure::build(&scene.mesh, &owned, &options).map(|structure| {
                let stats = structure.accel().stats();
                let gpu = match &gpu {
                    Some(ctx) => GpuAccel::new(ctx, &structure).map_err(|e| e.to_string()),
                    None => Err("not uploaded: the CPU traces".to_string()),
                };
                let topology = match &structure {
                    Structure::Bvh(b) => Some(Topology::of(&b.bvh().nodes)),
                    _ => None,
                };
                let levels = structure.inspect().levels();
                let total_ms = start.elapsed().as_secs_f64() * 1e3;
                Built { serial, name: owned, structure, stats, gpu, total_ms, topology, levels }
            });
            let _ = tx.send(result);
        });
        Self { name: name.to_string(), started: Instant::now(), done }
    }

    /// The result, once the worker is done.
    pub fn poll(&self) -> Option<Result<Built, String>> {
        self.done.try_recv().ok()
    }

    /// Wait for the result (tests and screenshots).
    pub fn wait(self) -> Result<Built, String> {
        self.done.recv().map_err(|_| "the build thread stopped".to_string())?
    }
}
