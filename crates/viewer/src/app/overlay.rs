//! Wireframes over the ray-cast image: boxes (BVH nodes by depth) projected through the same
//! camera the image was traced with.

use egui::{Color32, Pos2, Rect, Stroke};
use glam::Vec3;
use rayscope_core::accel::{NodeKind, NodeRef};
use rayscope_core::geometry::Aabb;
use rayscope_core::render::{Colormap, Frame, PixelCamera};
use rayscope_core::shape::Shape;

use super::scene::Built;

/// Maps world points to positions in the image's screen rectangle.
pub struct Projector {
    camera: PixelCamera,
    rect: Rect,
}

/// Points nearer to the eye than this (along the view) are clipped.
const NEAR: f32 = 1e-4;

impl Projector {
    /// For the image traced with `camera`, shown in `rect`.
    pub fn new(camera: PixelCamera, rect: Rect) -> Self {
        Self { camera, rect }
    }

    /// Camera-space coordinates: (right, up, depth along the view).
    fn view(&self, p: Vec3) -> Vec3 {
        let v = p - self.camera.eye;
        Vec3::new(v.dot(self.camera.right), v.dot(self.camera.up), v.dot(self.camera.forward))
    }

    /// The image pixel a world point falls on, `None` outside the image or behind the eye.
    pub fn pixel_of(&self, p: Vec3) -> Option<[u32; 2]> {
        let v = self.view(p);
        if v.z < NEAR {
            return None;
        }
        let c = &self.camera;
        let x = ((v.x / v.z + c.sx_bias) / c.sx_scale - 1.0) / 2.0 + 0.5;
        let y = ((c.sy_bias - v.y / v.z) / c.sy_scale - 1.0) / 2.0 + 0.5;
        let inside = x >= 0.0 && y >= 0.0 && x < c.width as f32 && y < c.height as f32;
        inside.then_some([x as u32, y as u32])
    }

    /// True when the surface `frame` sees at `p`'s pixel lies nearer the eye than `p`: the
    /// point is behind the mesh (points on the surface itself, within a relative 1e-3, are not).
    pub fn behind_surface(&self, frame: &Frame, p: Vec3) -> bool {
        let Some([x, y]) = self.pixel_of(p) else { return false };
        let Some(sample) = frame.samples.get((y * frame.camera.width + x) as usize) else { return false };
        let Some(hit) = sample.hit else { return false };
        let ray = frame.camera.ray(x, y);
        let surface = (ray.at(hit.t) - self.camera.eye).length();
        (p - self.camera.eye).length() > surface * (1.0 + 1e-3)
    }

    /// Draw segment `a`–`b`, the pieces behind `frame`'s surface faded: each piece (one per
    /// ~12 points on screen, at most 8) depth-tested at its middle against the image's depth.
    pub fn segment_over(&self, painter: &egui::Painter, frame: &Frame, a: Vec3, b: Vec3, stroke: Stroke) {
        let faded = Stroke::new(0.6, stroke.color.gamma_multiply(0.3));
        for (p0, p1, behind) in self.pieces_over(frame, a, b) {
            if let Some(seg) = self.segment(p0, p1) {
                painter.line_segment(seg, if behind { faded } else { stroke });
            }
        }
    }

    /// The pieces of `a`–`b` that [`Self::segment_over`] draws, each with whether it is behind
    /// the surface.
    pub fn pieces_over(&self, frame: &Frame, a: Vec3, b: Vec3) -> Vec<(Vec3, Vec3, bool)> {
        let Some([sa, sb]) = self.segment(a, b) else { return Vec::new() };
        let pieces = ((sa - sb).length() / 12.0).ceil().clamp(1.0, 8.0) as usize;
        (0..pieces)
            .map(|k| {
                let (p0, p1) = (a.lerp(b, k as f32 / pieces as f32), a.lerp(b, (k + 1) as f32 / pieces as f32));
                (p0, p1, self.behind_surface(frame, p0.lerp(p1, 0.5)))
            })
            .collect()
    }

    /// Screen position of a camera-space point in front of the eye.
    fn screen(&self, v: Vec3) -> Pos2 {
        // Pixel x satisfies sx = (2x + 1)·sx_scale - sx_bias = v.x / v.z (same for y).
        let c = &self.camera;
        let x = ((v.x / v.z + c.sx_bias) / c.sx_scale - 1.0) / 2.0 + 0.5;
        let y = ((c.sy_bias - v.y / v.z) / c.sy_scale - 1.0) / 2.0 + 0.5;
        let (w, h) = (c.width.max(1) as f32, c.height.max(1) as f32);
        Pos2::new(self.rect.left() + x / w * self.rect.width(), self.rect.top() + y / h * self.rect.height())
    }

    /// The visible part of segment `a`–`b` on screen, clipped at the near plane.
    pub fn segment(&self, a: Vec3, b: Vec3) -> Option<[Pos2; 2]> {
        let (mut va, mut vb) = (self.view(a), self.view(b));
        if va.z < NEAR && vb.z < NEAR {
            return None;
        }
        if va.z < NEAR {
            va = va + (vb - va) * ((NEAR - va.z) / (vb.z - va.z));
        } else if vb.z < NEAR {
            vb = vb + (va - vb) * ((NEAR - vb.z) / (va.z - vb.z));
        }
        Some([self.screen(va), self.screen(vb)])
    }

    /// A sphere's outline on screen, approximated by a circle: its centre and radius in
    /// points (`None` behind the eye).
    pub fn sphere(&self, centre: Vec3, radius: f32) -> Option<(Pos2, f32)> {
        let v = self.view(centre);
        if v.z < NEAR {
            return None;
        }
        let (c, edge) = (self.screen(v), self.screen(v + Vec3::X * radius));
        Some((c, (edge - c).length()))
    }
}

/// The twelve edges of a box.
pub fn box_edges(b: &Aabb) -> [(Vec3, Vec3); 12] {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        )
    };
    let pairs = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)];
    pairs.map(|(i, j)| (c(i), c(j)))
}

/// Draw a box's wireframe.
pub fn draw_box(painter: &egui::Painter, projector: &Projector, b: &Aabb, stroke: Stroke) {
    for (a, e) in box_edges(b) {
        if let Some(seg) = projector.segment(a, e) {
            painter.line_segment(seg, stroke);
        }
    }
}

/// Draw a primitive's outline: a triangle's edges, a sphere's silhouette, a rectangle's border.
pub fn draw_shape(painter: &egui::Painter, projector: &Projector, shape: &Shape, stroke: Stroke) {
    match shape {
        Shape::Triangle(t) => {
            for (a, b) in [(t.v0, t.v1), (t.v1, t.v2), (t.v2, t.v0)] {
                if let Some(seg) = projector.segment(a, b) {
                    painter.line_segment(seg, stroke);
                }
            }
        }
        Shape::Sphere(s) => {
            if let Some((c, r)) = projector.sphere(s.center, s.radius) {
                painter.circle_stroke(c, r, stroke);
            }
        }
        Shape::Rect(r) => draw_box(painter, projector, &r.bounds, stroke),
    }
}

/// Colour of BVH depth `d` of `max` (turbo, blue at the root).
pub fn depth_color(d: u32, max: u32) -> Color32 {
    let [r, g, b, _] = Colormap::Turbo.color(d as f32 / max.max(1) as f32);
    Color32::from_rgb(r, g, b)
}

/// What colours the overlay's outlines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxColor {
    /// The node's depth (turbo, root blue).
    Depth,
    /// A BVH node's subtree share of the SAH cost, relative to the costliest of its depth.
    SahShare,
    /// How much a BVH node's two children overlap (0 disjoint, 1 the whole node).
    Overlap,
}

impl BoxColor {
    /// Its name in the menu.
    pub fn label(self) -> &'static str {
        match self {
            BoxColor::Depth => "depth",
            BoxColor::SahShare => "SAH share",
            BoxColor::Overlap => "children overlap",
        }
    }
}

/// Colour of `t` in 0..1 (turbo).
fn heat_color(t: f32) -> Color32 {
    let [r, g, b, _] = Colormap::Turbo.color(t.clamp(0.0, 1.0));
    Color32::from_rgb(r, g, b)
}

/// Most outlines the depth overlay draws in one frame (more hide the image and cost the
/// painter more than the frame).
pub const MAX_OUTLINES: usize = 4000;

/// The structure's nodes at `depth` (or every level up to it) coloured by `color` (by depth
/// where the structure has no such measure): boxes, k-d split planes (clipped to their
/// node's region), grid cells. Returns how many were drawn and how many there were.
///
/// With `frame` (the image under the overlay), the parts of outlines behind the mesh are drawn
/// faded.
pub fn draw_levels(
    painter: &egui::Painter,
    projector: &Projector,
    built: &Built,
    frame: Option<&Frame>,
    depth: u32,
    up_to: bool,
    color: BoxColor,
) -> (usize, usize) {
    let inspect = built.structure.inspect();
    let max = built.levels.len().saturating_sub(1) as u32;
    // One level (a grid): every depth shows it.
    let depth = if max == 0 { 0 } else { depth };
    let (first, last) = (if up_to { 0 } else { depth as usize }, depth as usize);
    let chosen = built.levels.iter().enumerate().skip(first).take(last + 1 - first.min(last + 1));
    let total: usize = chosen.clone().map(|(_, l)| l.len()).sum();
    let mut drawn = 0;
    for (d, level) in chosen {
        let by_depth = depth_color(d as u32, max);
        let metric = |node: NodeRef| match (node, &built.metrics, color) {
            (NodeRef::Bvh(i), Some(m), BoxColor::SahShare) => m.sah_share.get(i as usize).copied(),
            (NodeRef::Bvh(i), Some(m), BoxColor::Overlap) => m.overlap.get(i as usize).copied(),
            _ => None,
        };
        // SAH shares relative to the costliest node of this depth: the level's hot spots.
        let top =
            if color == BoxColor::SahShare { level.iter().filter_map(|&n| metric(n)).fold(0.0, f32::max) } else { 1.0 };
        for &node in level {
            if drawn >= MAX_OUTLINES {
                return (drawn, total);
            }
            let Some(b) = inspect.node_box(node) else { continue };
            let stroke =
                Stroke::new(1.0, metric(node).map_or(by_depth, |v| heat_color(v / top.max(f32::MIN_POSITIVE))));
            let (plane, cube);
            let edges: &[(Vec3, Vec3)] = match inspect.node_kind(node) {
                Some(NodeKind::Split(axis, at)) => {
                    plane = plane_edges(&b, axis, at);
                    &plane
                }
                _ => {
                    cube = box_edges(&b);
                    &cube
                }
            };
            for &(p, q) in edges {
                match frame {
                    Some(f) => projector.segment_over(painter, f, p, q, stroke),
                    None => {
                        if let Some(seg) = projector.segment(p, q) {
                            painter.line_segment(seg, stroke);
                        }
                    }
                }
            }
            drawn += 1;
        }
    }
    (drawn, total)
}

/// The split plane `axis = at` clipped to the region `b`, as a rectangle.
pub fn draw_plane(painter: &egui::Painter, projector: &Projector, b: &Aabb, axis: usize, at: f32, stroke: Stroke) {
    for (p, q) in plane_edges(b, axis, at) {
        if let Some(seg) = projector.segment(p, q) {
            painter.line_segment(seg, stroke);
        }
    }
}

/// The four edges of the plane `axis = at` clipped to `b`.
fn plane_edges(b: &Aabb, axis: usize, at: f32) -> [(Vec3, Vec3); 4] {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let corner = |cu: f32, cv: f32| {
        let mut p = Vec3::ZERO;
        p[axis] = at;
        p[u] = cu;
        p[v] = cv;
        p
    };
    let q = [
        corner(b.min[u], b.min[v]),
        corner(b.max[u], b.min[v]),
        corner(b.max[u], b.max[v]),
        corner(b.min[u], b.max[v]),
    ];
    [0, 1, 2, 3].map(|k| (q[k], q[(k + 1) % 4]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayscope_core::workload::Camera;

    #[test]
    fn projection_inverts_the_pixel_rays() {
        let cam = Camera::standard(&Aabb::new(Vec3::ZERO, Vec3::ONE));
        let pc = PixelCamera::new(&cam, 64, 48);
        let p = Projector::new(pc, Rect::from_min_size(Pos2::ZERO, egui::vec2(64.0, 48.0)));
        let ray = pc.ray(10, 20);
        let [a, _] = p.segment(ray.at(3.0), ray.at(4.0)).unwrap();
        // The centre of pixel (10, 20).
        assert!((a.x - 10.5).abs() < 1e-3 && (a.y - 20.5).abs() < 1e-3, "{a:?}");
    }

    #[test]
    fn outlines_behind_the_surface_are_faded_piece_by_piece() {
        use rayscope_core::mesh::scenes;
        use rayscope_core::select::{BuildOptions, Structure};
        let mesh = scenes::flat_grid(8);
        let bounds = mesh.vertex_bounds();
        let cam = Camera::standard(&bounds);
        let pc = PixelCamera::new(&cam, 64, 48);
        let s = Structure::build(&mesh, rayscope_core::select::Kind::BvhSah, &BuildOptions::default()).unwrap();
        let mut frame = Frame::untraced(pc);
        frame.trace_rows_cpu(s.accel(), 0..48, &mesh.all_triangles(), 1.0, false);
        let p = Projector::new(pc, Rect::from_min_size(Pos2::ZERO, egui::vec2(64.0, 48.0)));
        let ray = pc.ray(32, 24);
        let hit = frame.samples[24 * 64 + 32].hit.expect("the centre pixel sees the grid");
        assert!(p.behind_surface(&frame, ray.at(hit.t * 1.5)), "behind the surface");
        assert!(!p.behind_surface(&frame, ray.at(hit.t * 0.5)), "in front of it");
        assert!(!p.behind_surface(&frame, ray.at(hit.t)), "on it");
        // A segment across the image from in front of the surface to behind it: its first
        // pieces drawn, its last faded.
        let at = |x: u32, f: f32| pc.ray(x, 24).at(frame.samples[24 * 64 + x as usize].hit.unwrap().t * f);
        let pieces = p.pieces_over(&frame, at(16, 0.8), at(48, 1.2));
        assert!(pieces.len() > 2, "{}", pieces.len());
        assert!(!pieces[0].2 && pieces.last().unwrap().2, "{pieces:?}");
    }
}
