//! Lessons: one preset per topic of a lecture on acceleration structures (scene, structure,
//! image mode, which inspector opens on the image's centre pixel, and two lines of what to look
//! at), so a lecturer jumps to "grid too coarse" in one click, or `rayscope view --lesson NAME`.

use std::time::Instant;

use rayscope_core::render::Mode;
use rayscope_core::select::Kind;

use super::panels::Dock;
use super::point_inspect::PointInspection;
use super::ray_inspect::{QueryKind, RayInspection};
use super::sweep::SweepKind;
use super::viewport::query_point;
use super::{ClickAction, OrbitCamera, Settings, ViewerApp};

/// What a lesson opens once its frame is on screen, at the image's centre pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opens {
    /// Nothing: the image (and overlays) say it.
    Nothing,
    /// The ray inspector on that query.
    Ray(QueryKind),
    /// The ray inspector stopped on the first slab test (the root's box), its numbers per axis.
    SlabTest,
    /// The ray inspector stopped on the test that found the hit, that test's panel open.
    HitTest,
    /// The closest-point inspector.
    Point,
    /// The node inspector on the root (the bucket plot of the first split).
    RootNode,
    /// A sweep plot.
    Sweep(SweepKind),
}

/// One lesson.
#[derive(Clone, Copy, Debug)]
pub struct Lesson {
    /// Its name on the command line.
    pub name: &'static str,
    /// Its title in the menu.
    pub title: &'static str,
    /// What to look at (shown under the menu).
    pub caption: &'static str,
    /// The scene it opens.
    pub scene: &'static str,
    /// Its settings, from the defaults.
    pub setup: fn(&mut Settings),
    /// What it opens.
    pub opens: Opens,
}

/// Every lesson, in lecture order.
pub const LESSONS: &[Lesson] = &[
    Lesson {
        name: "front-to-back",
        title: "BVH: front-to-back traversal with pruning",
        caption: "Step through one ray: the nearer child first, the farther pushed with its entry t. \
                  Boxes entered beyond the best hit are pruned (orange), not just missed (grey).",
        scene: "bunny",
        setup: |_| {},
        opens: Opens::Ray(QueryKind::Closest),
    },
    Lesson {
        name: "slab-test",
        title: "The slab test: a ray against a box",
        caption: "Per axis the ray is inside the box's slab for t in [(min - o)/d, (max - o)/d]; it hits \
                  the box when the latest entry comes before the earliest exit (and before the best hit).",
        scene: "bunny",
        setup: |_| {},
        opens: Opens::SlabTest,
    },
    Lesson {
        name: "moller-trumbore",
        title: "Ray–triangle: Möller–Trumbore",
        caption: "The textbook ray-triangle test on the triangle of the hit, term by term: edges, the \
                  determinant (zero when parallel), u and v against the edges, then t; beside it the \
                  answer of the watertight test, which the structures use by default.",
        scene: "bunny",
        setup: |_| {},
        opens: Opens::HitTest,
    },
    Lesson {
        name: "ray-sphere-plane",
        title: "Ray–sphere and ray–plane tests",
        caption: "Spheres and rectangles go through the same structures as triangles. A sphere solves \
                  a quadratic (stable form, no cancellation); a rectangle meets its plane, then its bounds.",
        scene: super::scene::SPHERES,
        setup: |_| {},
        opens: Opens::Ray(QueryKind::Closest),
    },
    Lesson {
        name: "shadow-any-hit",
        title: "Any hit: shadow rays stop at the first blocker",
        caption: "The shadow ray from the hit toward the light only asks whether anything is in the way: \
                  it stops at the first hit. The panel counts the steps saved against a closest-hit query.",
        scene: "bunny",
        setup: |_| {},
        opens: Opens::Ray(QueryKind::Shadow),
    },
    Lesson {
        name: "sah-buckets",
        title: "Binned SAH: the bucket sweep of the root",
        caption: "Every bucket boundary on three axes is a candidate plane, priced by the SAH formula \
                  with the numbers filled in; the cheapest wins unless a leaf (N·C_isect) is cheaper.",
        scene: "bunny",
        setup: |_| {},
        opens: Opens::RootNode,
    },
    Lesson {
        name: "sah-vs-median",
        title: "SAH vs object median, on one heat scale",
        caption: "Same rays, same colour scale: the median split cuts through dense regions and leaves \
                  big overlapping boxes, so rays visit more nodes (brighter pixels).",
        scene: "bunny",
        setup: |s| {
            s.mode = Mode::HeatCost;
            s.compare = true;
            s.compare_accel = Kind::BvhMedian;
        },
        opens: Opens::Nothing,
    },
    Lesson {
        name: "all-centroids-equal",
        title: "Troublesome case: all centroids equal",
        caption: "Every triangle has the same centre: no bucket plane separates them. The node \
                  inspector says which fallback the builder took (a leaf, or equal halves).",
        scene: "all centroids equal",
        setup: |_| {},
        opens: Opens::RootNode,
    },
    Lesson {
        name: "grid-walk",
        title: "Uniform grid: the 3D DDA walk",
        caption: "The ray steps cell by cell: each step crosses the nearest boundary (smallest tMax) \
                  and adds tDelta on that axis. A hit beyond the current cell waits for its cell.",
        scene: "bunny",
        setup: |s| s.accel = Kind::Grid,
        opens: Opens::Ray(QueryKind::Closest),
    },
    Lesson {
        name: "grid-too-coarse",
        title: "Grid too coarse: 4 x 4 x 4 cells",
        caption: "Few cells, many triangles in each: rays walk only a cell or two but test nearly a \
                  hundred triangles per pixel. Compare the heat and its mean with grid-too-fine.",
        scene: "bunny",
        setup: |s| {
            s.accel = Kind::Grid;
            s.options.grid.resolution = Some([4, 4, 4]);
            s.mode = Mode::HeatCost;
        },
        opens: Opens::Nothing,
    },
    Lesson {
        name: "grid-too-fine",
        title: "Grid too fine: 16 cells per triangle",
        caption: "Cells are mostly empty: rays walk about eight times more cells than at 4 x 4 x 4 but \
                  test some forty times fewer triangles. The cost moves from triangle tests to cell steps.",
        scene: "bunny",
        setup: |s| {
            s.accel = Kind::Grid;
            s.options.grid.density = 16.0;
            s.mode = Mode::HeatCost;
        },
        opens: Opens::Nothing,
    },
    Lesson {
        name: "grid-density-curve",
        title: "Grid resolution: the cost curve",
        caption: "The same view traced with λ from 1/8 to 16 cells per triangle: the cost per pixel \
                  falls while cells empty out, then rises as walks lengthen. The SAH has no say here.",
        scene: "bunny",
        setup: |s| {
            s.accel = Kind::Grid;
            s.show_plots = true;
        },
        opens: Opens::Sweep(SweepKind::GridDensity),
    },
    Lesson {
        name: "kd-hit-in-leaf",
        title: "k-d tree: a hit counts only inside its leaf",
        caption: "Split planes order the leaves along the ray. A triangle spans several leaves: a hit \
                  found beyond the current leaf is deferred (blue) until the walk reaches its leaf.",
        scene: "bunny",
        setup: |s| s.accel = Kind::KdSah,
        opens: Opens::Ray(QueryKind::Closest),
    },
    Lesson {
        name: "octree",
        title: "Octree: space cut in eight, level by level",
        caption: "Cells split regardless of where triangles are: a triangle crossing cell walls is \
                  listed in each, and rays visit many near-empty cells.",
        scene: "bunny",
        setup: |s| {
            s.accel = Kind::Octree;
            s.mode = Mode::HeatNodes;
        },
        opens: Opens::Nothing,
    },
    Lesson {
        name: "primitive-vs-space",
        title: "Primitive partitioning vs space partitioning",
        caption: "BVH (left) splits the triangles, boxes may overlap; the k-d tree (right) splits \
                  space, triangles may be listed twice. Same rays, one heat scale.",
        scene: "bunny",
        setup: |s| {
            s.mode = Mode::HeatCost;
            s.compare = true;
            s.compare_accel = Kind::KdSah;
        },
        opens: Opens::Nothing,
    },
    Lesson {
        name: "closest-point",
        title: "Closest point on a mesh",
        caption: "A query point in front of the surface: boxes are visited nearest first and pruned once \
                  they lie outside the sphere of the best distance so far, which shrinks step by step.",
        scene: "bunny",
        setup: |s| s.click = ClickAction::Point,
        opens: Opens::Point,
    },
];

/// The lesson called `name`.
pub fn find(name: &str) -> Option<&'static Lesson> {
    LESSONS.iter().find(|l| l.name == name)
}

/// Every lesson's name, for messages.
pub fn names() -> String {
    LESSONS.iter().map(|l| l.name).collect::<Vec<_>>().join(", ")
}

impl ViewerApp {
    /// Start with a lesson (`view --lesson`).
    pub fn with_lesson(mut self, lesson: &'static Lesson) -> Self {
        self.start_lesson(lesson);
        self
    }

    /// Switch to `lesson`: its scene (from the standard view), its settings at once (no edit
    /// pause), and, once its first frame is in, what it opens.
    pub fn start_lesson(&mut self, lesson: &'static Lesson) {
        let mut s = Settings { tracer: self.settings.tracer, ..Settings::default() };
        (lesson.setup)(&mut s);
        self.settings = s.clone();
        self.applied = s.clone();
        self.edited = (s, Instant::now());
        (self.selected, self.inspection, self.point_inspection, self.dock) = (None, None, None, None);
        if self.scene_name == lesson.scene {
            self.camera = OrbitCamera::standard(&self.scene.bounds);
        } else {
            self.open(lesson.scene);
        }
        self.lesson = Some((lesson, true));
        self.rebuild_if_needed();
    }

    /// Open what the lesson opens, once its structure is built and its frame is on screen.
    pub(super) fn lesson_step(&mut self) {
        let Some((lesson, true)) = self.lesson else { return };
        if self.building() || self.requested.is_none() || !self.frames_current() {
            return;
        }
        let (Some(r), Some(built)) = (&self.main.rendered, &self.main.built) else { return };
        let cam = r.frame.camera;
        let [x, y] = [cam.width / 2, cam.height / 2];
        let sample = r.frame.samples[(y * cam.width + x) as usize];
        match lesson.opens {
            Opens::Nothing => {}
            Opens::Ray(_) | Opens::SlabTest | Opens::HitTest => {
                let shadow = r.frame.shadow_ray_of(x, y, self.scene.surfaces(), self.scene.scale);
                let mut insp = RayInspection::new(&built.structure, cam.ray(x, y), shadow, [x, y], sample);
                match lesson.opens {
                    Opens::Ray(query) => insp.record(&built.structure, query),
                    Opens::SlabTest => insp.focus_first_box(),
                    _ => insp.focus_hit_test(),
                }
                self.inspection = Some(insp);
                self.dock = Some(Dock::Ray);
            }
            Opens::Point => {
                let point = query_point(&cam.ray(x, y), &sample, &self.scene, self.settings.point_offset);
                self.point_inspection = Some(PointInspection::new(&built.structure, point, [x, y]));
                self.dock = Some(Dock::Point);
            }
            Opens::Sweep(kind) => {
                self.start_sweep(kind);
                self.dock = Some(Dock::Sweep);
            }
            Opens::RootNode => {
                if built.topology.is_some() {
                    self.selected = Some(0);
                    self.settings.click = ClickAction::Node;
                    self.applied.click = ClickAction::Node;
                    self.dock = Some(Dock::Node);
                }
            }
        }
        self.lesson = Some((lesson, false));
        self.lesson_opened_at = self.frame_count;
    }
}
