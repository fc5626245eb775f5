//! From a traced frame to pixels: shaded, normals, depth and the traversal-cost heatmaps.
//! The CPU and GPU renderers share this step, so their images differ only where their
//! traversals do.

use glam::Vec3;
use rayon::prelude::*;

use super::legend::{draw_depth_legend, draw_legend, heat_caption};
use super::{Frame, Picture, Surfaces, light_direction};

/// What an image shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// Lambert with a headlight, plus a directional light with shadow rays.
    #[default]
    Shaded,
    /// Geometric normals (facing the viewer) as colours, `n / 2 + 1/2`.
    Normals,
    /// Distance from the eye, near white, far dark.
    Depth,
    /// Nodes (or grid cells) visited per pixel.
    HeatNodes,
    /// Primitives tested per pixel.
    HeatPrims,
    /// `c_trav · nodes + c_isect · prims` per pixel.
    HeatCost,
}

impl Mode {
    /// True for the heatmaps.
    pub fn is_heatmap(self) -> bool {
        matches!(self, Mode::HeatNodes | Mode::HeatPrims | Mode::HeatCost)
    }

    /// True for the modes whose pictures carry a legend band below the image (the heatmaps
    /// and depth).
    pub fn has_legend(self) -> bool {
        self.is_heatmap() || self == Mode::Depth
    }

    /// True when the mode needs shadow rays.
    pub fn needs_shadows(self) -> bool {
        self == Mode::Shaded
    }
}

/// Perceptual colour maps for heatmaps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Colormap {
    /// Google's Turbo (Mikhailov 2019).
    #[default]
    Turbo,
    /// Matplotlib's viridis (van der Walt & Smith 2015).
    Viridis,
}

impl Colormap {
    /// The colour at `t ∈ [0, 1]`.
    pub fn color(self, t: f32) -> [u8; 4] {
        let g = match self {
            Colormap::Turbo => colorous::TURBO,
            Colormap::Viridis => colorous::VIRIDIS,
        };
        let c = g.eval_continuous(t.clamp(0.0, 1.0) as f64);
        [c.r, c.g, c.b, 255]
    }
}

/// Where a heatmap's top colour sits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeatScale {
    /// This percentile (0–100) of the frame's values, so a few outliers do not wash it out.
    Percentile(f32),
    /// A fixed value (the same for every frame: for comparing images).
    Fixed(f32),
    /// A value computed over several frames shown together (the viewer's compare view), so
    /// that equal colours mean equal cost in all of them.
    Shared(f32),
}

impl Default for HeatScale {
    fn default() -> Self {
        HeatScale::Percentile(99.0)
    }
}

/// Heatmap settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatOptions {
    /// Colour map.
    pub colormap: Colormap,
    /// Scale.
    pub scale: HeatScale,
    /// Weight of a node visit in [`Mode::HeatCost`].
    pub c_trav: f32,
    /// Weight of a primitive test in [`Mode::HeatCost`].
    pub c_isect: f32,
}

impl Default for HeatOptions {
    fn default() -> Self {
        Self { colormap: Colormap::Turbo, scale: HeatScale::default(), c_trav: 1.0, c_isect: 1.0 }
    }
}

/// Background of pixels whose ray hits nothing.
pub const BACKGROUND: [u8; 4] = [28, 30, 36, 255];

/// Per-pixel values of a heatmap mode (`None` for other modes).
pub fn heat_values(frame: &Frame, mode: Mode, heat: &HeatOptions) -> Option<Vec<f32>> {
    let f: fn(&super::Sample, &HeatOptions) -> f32 = match mode {
        Mode::HeatNodes => |s, _| s.nodes as f32,
        Mode::HeatPrims => |s, _| s.prims as f32,
        Mode::HeatCost => |s, h| h.c_trav * s.nodes as f32 + h.c_isect * s.prims as f32,
        _ => return None,
    };
    Some(frame.samples.iter().map(|s| f(s, heat)).collect())
}

/// The `p`-th percentile (nearest rank) of `values`; 0 for none.
pub fn percentile(values: &[f32], p: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    let rank = ((p.clamp(0.0, 100.0) / 100.0) * v.len() as f32).ceil() as usize;
    let k = rank.clamp(1, v.len()) - 1;
    *v.select_nth_unstable_by(k, f32::total_cmp).1
}

/// The value a heatmap's top colour stands for.
pub fn heat_max(values: &[f32], scale: HeatScale) -> f32 {
    match scale {
        HeatScale::Percentile(p) => percentile(values, p),
        HeatScale::Fixed(m) | HeatScale::Shared(m) => m,
    }
    .max(1e-6)
}

/// Shade a frame. `triangles` is indexed by mesh primitive id. Heatmaps and depth images get
/// a legend band of [`super::LEGEND_HEIGHT`] pixels below the image.
pub fn shade<S: Surfaces + ?Sized>(frame: &Frame, triangles: &S, mode: Mode, heat: &HeatOptions) -> Picture {
    let cam = &frame.camera;
    let (w, h) = (cam.width, cam.height);
    if let Some(values) = heat_values(frame, mode, heat) {
        let max = heat_max(&values, heat.scale);
        let mut pic = Picture::new(w, h + super::LEGEND_HEIGHT);
        let colormap = heat.colormap;
        pic.pixels
            .par_iter_mut()
            .zip(values.par_iter())
            .with_min_len(1024)
            .for_each(|(p, v)| *p = colormap.color(v / max));
        let what = match mode {
            Mode::HeatNodes => "nodes/px",
            Mode::HeatPrims => "prims/px",
            _ => "cost/px",
        };
        let mean = values.iter().sum::<f32>() / values.len().max(1) as f32;
        draw_legend(&mut pic, h, heat.colormap, max, &heat_caption(what, mean, heat.scale, w));
        return pic;
    }
    // In parallel: a 715x720 frame took 8–25 ms to shade on one thread. The depth range is a
    // min/max, the same in any order, so the picture is the serial one.
    let mut pic = Picture::new(w, if mode.has_legend() { h + super::LEGEND_HEIGHT } else { h });
    let distance = |i: usize, t: f32| t * cam.ray(i as u32 % w, i as u32 / w).direction.length();
    let (near, far) = if mode == Mode::Depth {
        (frame.samples.par_iter().enumerate())
            .filter_map(|(i, s)| s.hit.map(|hit| distance(i, hit.t)))
            .fold(|| (f32::INFINITY, 0.0f32), |(a, b), d| (a.min(d), b.max(d)))
            .reduce(|| (f32::INFINITY, 0.0), |(a, b), (c, d)| (a.min(c), b.max(d)))
    } else {
        (f32::INFINITY, 0.0)
    };
    let light = light_direction(cam);
    pic.pixels.par_iter_mut().zip(frame.samples.par_iter()).enumerate().with_min_len(1024).for_each(|(i, (px, s))| {
        let Some(hit) = s.hit else {
            *px = BACKGROUND;
            return;
        };
        let ray = cam.ray(i as u32 % w, i as u32 / w);
        let n = triangles.facing_normal(hit.prim, ray.at(hit.t), ray.direction);
        *px = match mode {
            Mode::Normals => rgb(n * 0.5 + 0.5),
            Mode::Depth => {
                let d = distance(i, hit.t);
                depth_grey(if far > near { (far - d) / (far - near) } else { 1.0 })
            }
            _ => {
                let v = -ray.direction.normalize();
                let lit = !frame.shadowed.get(i).copied().unwrap_or(false);
                let direct = if lit { n.dot(light).max(0.0) } else { 0.0 };
                let base = Vec3::new(0.86, 0.80, 0.70);
                rgb(base * (0.10 + 0.35 * n.dot(v).abs() + 0.6 * direct))
            }
        };
    });
    if mode == Mode::Depth {
        draw_depth_legend(&mut pic, h, (far >= near).then_some((near, far)));
    }
    pic
}

/// The grey of a depth image: `k` 1 at the nearest hit (light), 0 at the farthest.
pub fn depth_grey(k: f32) -> [u8; 4] {
    rgb(Vec3::splat(0.15 + 0.85 * k))
}

fn rgb(c: Vec3) -> [u8; 4] {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}

/// A number for a legend: integers plainly, small values with two significant digits.
pub fn fmt_number(x: f32) -> String {
    if x >= 100.0 || x == x.round() {
        format!("{:.0}", x)
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}
