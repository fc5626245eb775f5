//! What the viewer looks at: a mesh (from a file, a bundled model or a built-in scene), or the
//! lecture's scene of spheres, rectangles and triangles, and the structure built over it, rebuilt on a worker thread whenever the structure or its parameters
//! change, so the window never waits for a build.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use rayscope_core::accel::AccelStats;
use rayscope_core::accel::bvh::Bvh;
use rayscope_core::accel::bvh::inspect::{NodeMetrics, Topology};
use rayscope_core::accel::{Accel, Inspect};
use rayscope_core::accel::{NodeRef, Step};
use rayscope_core::geometry::{Aabb, Triangle};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::render::Surfaces;
use rayscope_core::select::{BuildError, BuildOptions, Kind, Structure, StructureOf};
use rayscope_core::shape::{self, Shape};
use rayscope_gpu::{GpuAccel, GpuContext};

/// Built-in scenes, by the name the scene menu shows.
pub const BUILTIN: [&str; 7] =
    ["bunny", "teapot", "all centroids equal", "all boxes equal", "dense cluster", "cornell box", SPHERES];

/// The lecture scene of spheres, rectangles and triangles ([`shape::spheres_and_planes`]).
pub const SPHERES: &str = "spheres and planes";

/// Load a built-in scene or a file (`bunny` and `teapot` are bundled).
pub fn load(name: &str) -> Result<Scene, String> {
    let mesh = match name {
        SPHERES | "spheres" => return Ok(Scene::of_shapes(SPHERES, shape::spheres_and_planes())),
        "all centroids equal" => scenes::all_centroids_equal(500, 1),
        "all boxes equal" => scenes::all_boxes_equal(500, 2),
        "dense cluster" => scenes::dense_cluster(5000, 3),
        "cornell box" => scenes::cornell_box(),
        _ => crate::mesh_source::load(name)?,
    };
    Ok(Scene::new(mesh))
}

/// `Err` with [`load`]'s message when `name` names no built-in scene and no file.
pub fn check_exists(name: &str) -> Result<(), String> {
    if BUILTIN.contains(&name) || name == "spheres" {
        return Ok(());
    }
    crate::mesh_source::check_exists(name)
        .map_err(|e| format!("{e}; the viewer's scenes: {}", BUILTIN.map(|b| format!("'{b}'")).join(", ")))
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
            let _ = tx.send(load(&owned));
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

/// What a scene is made of.
pub enum Prims {
    /// A mesh's faces, indexed by primitive id (every face as loaded).
    Triangles(Vec<Triangle>),
    /// A lecture scene's shapes, indexed by primitive id: traced on the CPU only (the GPU
    /// kernels test triangles).
    Shapes(Vec<Shape>),
}

/// A mesh (or shapes) and what the renderer needs of it.
pub struct Scene {
    /// The mesh as loaded (empty, but named, for a scene of shapes).
    pub mesh: Mesh,
    /// Its primitives.
    pub prims: Prims,
    /// The vertex box.
    pub bounds: Aabb,
    /// Length of the box's diagonal (shadow-ray offsets).
    pub scale: f32,
}

impl Scene {
    /// Wrap a loaded mesh.
    pub fn new(mesh: Mesh) -> Self {
        let bounds = mesh.vertex_bounds();
        Self { prims: Prims::Triangles(mesh.all_triangles()), mesh, bounds, scale: diagonal(&bounds) }
    }

    /// A scene of shapes called `name`.
    pub fn of_shapes(name: &str, shapes: Vec<Shape>) -> Self {
        let bounds = shape::bounds(&shapes);
        let mut mesh = scenes::empty();
        mesh.name = name.to_string();
        Self { mesh, prims: Prims::Shapes(shapes), bounds, scale: diagonal(&bounds) }
    }

    /// Surface normals of its primitives (shading, shadow rays).
    pub fn surfaces(&self) -> &dyn Surfaces {
        match &self.prims {
            Prims::Triangles(t) => t,
            Prims::Shapes(s) => s,
        }
    }

    /// The mesh's triangles; empty for a scene of shapes.
    pub fn triangles(&self) -> &[Triangle] {
        match &self.prims {
            Prims::Triangles(t) => t,
            Prims::Shapes(_) => &[],
        }
    }

    /// The shapes, for a scene of them.
    #[cfg(test)]
    pub fn shapes(&self) -> Option<&[Shape]> {
        match &self.prims {
            Prims::Shapes(s) => Some(s),
            Prims::Triangles(_) => None,
        }
    }

    /// One line: what the scene holds.
    pub fn summary(&self) -> String {
        let m = &self.mesh;
        match &self.prims {
            Prims::Triangles(_) => {
                format!("{}: {} triangles ({} dropped)", short(&m.name), m.faces.len(), m.faces.len() - m.kept.len())
            }
            Prims::Shapes(s) => {
                let count = |k: &str| s.iter().filter(|p| p.kind() == k).count();
                format!(
                    "{}: {} spheres, {} rectangles, {} triangles (CPU only)",
                    m.name,
                    count("sphere"),
                    count("rectangle"),
                    count("triangle")
                )
            }
        }
    }
}

/// The length of the box's diagonal (1 for an empty box): the scene's size.
fn diagonal(bounds: &Aabb) -> f32 {
    if bounds.is_empty() { 1.0 } else { (bounds.max - bounds.min).length().max(f32::MIN_POSITIVE) }
}

fn short(name: &str) -> &str {
    std::path::Path::new(name).file_name().and_then(|n| n.to_str()).unwrap_or(name)
}

/// A build's structure, over the scene's kind of primitive.
pub enum Held {
    /// Over a mesh's triangles: the GPU traces it too.
    Mesh(Structure),
    /// Over a lecture scene's shapes.
    Shapes(StructureOf<Shape>),
}

impl Held {
    /// Build a `kind` structure over the scene's primitives.
    pub fn build(scene: &Scene, kind: Kind, options: &BuildOptions) -> Result<Self, BuildError> {
        Ok(match &scene.prims {
            Prims::Triangles(_) => Held::Mesh(Structure::build(&scene.mesh, kind, options)?),
            Prims::Shapes(s) => {
                let ids: Vec<u32> = (0..s.len() as u32).collect();
                Held::Shapes(StructureOf::build_over(s, &ids, kind, options)?)
            }
        })
    }

    /// The structure behind the common query interface.
    pub fn accel(&self) -> &dyn Accel {
        match self {
            Held::Mesh(s) => s.accel(),
            Held::Shapes(s) => s.accel(),
        }
    }

    /// The hierarchy, when it is a BVH.
    pub fn bvh(&self) -> Option<&Bvh> {
        match self {
            Held::Mesh(s) => s.bvh(),
            Held::Shapes(s) => s.bvh(),
        }
    }

    /// Its answers about the nodes and primitives a recording names.
    pub fn inspect(&self) -> &dyn Inspect {
        match self {
            Held::Mesh(s) => s.inspect(),
            Held::Shapes(s) => s.inspect(),
        }
    }

    /// "triangle 12", "sphere 3": the kind of the primitive with this id, and the id.
    pub fn name_of(&self, id: u32) -> String {
        let kind = match self {
            Held::Mesh(_) => "triangle",
            Held::Shapes(s) => {
                let inspect = s.inspect();
                let found = (0..).map_while(|slot| inspect.slot_shape(slot)).find(|p| p.1 == id);
                found.map_or("primitive", |p| p.0.kind())
            }
        };
        format!("{kind} {id}")
    }
}

/// A finished build: the CPU structure, its statistics, and its copy on the GPU (when there is
/// one).
pub struct Built {
    /// A number no other build has: what a traced frame records of the structure it shows.
    pub serial: u64,
    /// Which structure.
    pub name: Kind,
    /// The CPU structure.
    pub structure: Held,
    /// Its statistics (build time included).
    pub stats: AccelStats,
    /// The structure uploaded to the device, or why not.
    pub gpu: Result<GpuAccel, String>,
    /// Wall time of build and upload, ms.
    pub total_ms: f64,
    /// Parents, depths and subtree ranges (BVH structures).
    pub topology: Option<Topology>,
    /// Per-node SAH shares and children's overlap (BVH structures), for colouring the boxes.
    pub metrics: Option<NodeMetrics>,
    /// The nodes level by level, for the overlay by depth.
    pub levels: Vec<Vec<NodeRef>>,
}

impl Built {
    /// The first node `wanted` accepts that a recorded traversal enters at `depth` of the
    /// overlay's levels, or the deepest one it entered above that depth (where the tree ends
    /// sooner on that path): what a click at the overlay's depth picks.
    pub fn entered_at_depth(&self, steps: &[Step], depth: u32, wanted: impl Fn(NodeRef) -> bool) -> Option<NodeRef> {
        let depth_of = |node: NodeRef| self.levels.iter().position(|l| l.contains(&node));
        let mut best: Option<(usize, NodeRef)> = None;
        for step in steps {
            if let Step::Visit { node, .. } = *step
                && wanted(node)
            {
                let d = depth_of(node)?;
                if d == depth as usize {
                    return Some(node);
                }
                if d < depth as usize && best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, node));
                }
            }
        }
        best.map(|b| b.1)
    }
}

/// A build running on a worker thread.
pub struct Job {
    /// What is being built.
    pub name: Kind,
    /// Started at.
    pub started: Instant,
    done: Receiver<Result<Built, String>>,
}

impl Job {
    /// Start building `name` with `options` over the scene's mesh, uploading to `gpu` if given
    /// (only when the GPU traces: a CPU tracer never reads the device's copy).
    pub fn start(scene: Arc<Scene>, name: Kind, options: BuildOptions, gpu: Option<Arc<GpuContext>>) -> Self {
        static SERIAL: AtomicU64 = AtomicU64::new(1);
        let serial = SERIAL.fetch_add(1, Ordering::Relaxed);
        let (tx, done) = channel();
        std::thread::spawn(move || {
            let start = Instant::now();
            let result = Held::build(&scene, name, &options).map_err(|e| e.to_string()).map(|structure| {
                let stats = structure.accel().stats();
                let gpu = match (&gpu, &structure) {
                    (Some(ctx), Held::Mesh(s)) => GpuAccel::new(ctx, s).map_err(|e| e.to_string()),
                    (Some(_), Held::Shapes(_)) => {
                        Err("spheres and rectangles trace on the CPU: the GPU kernels test triangles only".to_string())
                    }
                    (None, _) => Err("not uploaded: the CPU traces".to_string()),
                };
                let bvh = structure.bvh();
                let topology = bvh.map(|b| Topology::of(&b.nodes));
                let metrics = bvh.map(NodeMetrics::of);
                let levels = structure.inspect().levels();
                let total_ms = start.elapsed().as_secs_f64() * 1e3;
                Built { serial, name, structure, stats, gpu, total_ms, topology, metrics, levels }
            });
            let _ = tx.send(result);
        });
        Self { name, started: Instant::now(), done }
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
