//! The plots panel: the histogram of per-pixel cost of the last frame, the leaf-size
//! histogram of the structure, and (BVH) the SAH cost spent at each depth of the tree.

use egui::{Color32, Ui};
use egui_plot::{Bar, BarChart, Plot};
use rayscope_core::accel::bvh::inspect::sah_cost_by_depth;
use rayscope_core::render::Mode;
use rayscope_core::render::shade::heat_values;
use rayscope_core::select::Structure;

use super::ViewerApp;

/// Buckets of the per-pixel cost histogram.
const COST_BUCKETS: usize = 40;

fn bars(values: impl IntoIterator<Item = (f64, f64)>, width: f64, color: Color32) -> Vec<Bar> {
    values.into_iter().map(|(x, h)| Bar::new(x, h).width(width).fill(color)).collect()
}

/// The panel's three plots, side by side.
pub fn panel(app: &ViewerApp, ui: &mut Ui) {
    let height = 140.0;
    let width = (ui.available_width() / 3.0 - 8.0).max(120.0);
    ui.horizontal(|ui| {
        // Per-pixel cost of the last frame: the heat mode's measure, or nodes visited.
        ui.vertical(|ui| {
            ui.set_width(width);
            let mode = if app.settings.mode.is_heatmap() { app.settings.mode } else { Mode::HeatNodes };
            let label = match mode {
                Mode::HeatPrims => "primitives per pixel",
                Mode::HeatCost => "weighted cost per pixel",
                _ => "nodes (cells) per pixel",
            };
            ui.label(label);
            let values = app.main.rendered.as_ref().and_then(|r| heat_values(&r.frame, mode, &app.settings.heat));
            let values = values.unwrap_or_default();
            let max = values.iter().copied().fold(0.0f32, f32::max).max(1.0) as f64;
            let step = max / COST_BUCKETS as f64;
            let mut counts = vec![0.0; COST_BUCKETS + 1];
            for v in &values {
                counts[((*v as f64 / step) as usize).min(COST_BUCKETS)] += 1.0;
            }
            let chart = BarChart::new(
                "pixels",
                bars(counts.into_iter().enumerate().map(|(k, c)| (k as f64 * step, c)), step, Color32::LIGHT_BLUE),
            );
            Plot::new("cost-histogram").height(height).allow_scroll(false).show(ui, |p| p.bar_chart(chart));
        });
        ui.vertical(|ui| {
            ui.set_width(width);
            ui.label("leaves (cells) by primitive count");
            let hist = app.main.built.as_ref().map(|b| b.stats.leaf_size_histogram.clone()).unwrap_or_default();
            let chart = BarChart::new(
                "leaves",
                bars(hist.iter().enumerate().map(|(k, &n)| (k as f64, n as f64)), 0.8, Color32::LIGHT_GREEN),
            );
            Plot::new("leaf-histogram").height(height).allow_scroll(false).show(ui, |p| p.bar_chart(chart));
        });
        ui.vertical(|ui| {
            ui.set_width(width);
            match app.main.built.as_deref() {
                Some(b @ super::scene::Built { structure: Structure::Bvh(bvh), topology: Some(topo), .. }) => {
                    let by_depth = sah_cost_by_depth(bvh.bvh(), topo);
                    ui.label(format!("SAH cost by depth (total {:.2})", b.stats.sah_cost.unwrap_or(0.0)));
                    let chart = BarChart::new(
                        "SAH cost",
                        bars(
                            by_depth.iter().enumerate().map(|(d, &c)| (d as f64, c)),
                            0.8,
                            Color32::from_rgb(255, 170, 60),
                        ),
                    );
                    Plot::new("cost-by-depth").height(height).allow_scroll(false).show(ui, |p| p.bar_chart(chart));
                }
                _ => {
                    ui.label("SAH cost by depth: BVH structures");
                }
            }
        });
    });
}
