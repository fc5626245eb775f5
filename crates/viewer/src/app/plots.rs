//! The plots panel: the histogram of per-pixel cost of the last frame, the leaf-size
//! histogram of the structure (both structures, overlaid, in compare mode), and (BVH) the SAH
//! cost spent at each depth of the tree.

use egui::{Color32, Ui};
use egui_plot::{Bar, BarChart, Legend, Plot};
use rayscope_core::accel::bvh::inspect::sah_cost_by_depth;
use rayscope_core::render::Mode;
use rayscope_core::render::shade::heat_values;

use super::ViewerApp;
use super::sweep::{self, SweepKind};

/// Buckets of the per-pixel cost histogram.
const COST_BUCKETS: usize = 40;

fn bars(values: impl IntoIterator<Item = (f64, f64)>, width: f64, color: Color32) -> Vec<Bar> {
    values.into_iter().map(|(x, h)| Bar::new(x, h).width(width).fill(color)).collect()
}

/// The panel's three plots, side by side.
pub fn panel(app: &ViewerApp, ui: &mut Ui) {
    let height = 140.0;
    let width = (ui.available_width() / 3.0 - 8.0).max(120.0);
    let sides = app.sides();
    let colors = [Color32::LIGHT_BLUE.gamma_multiply(0.8), Color32::from_rgb(255, 150, 90).gamma_multiply(0.6)];
    let name = |k: usize| sides[k].built.as_ref().map_or("?".to_string(), |b| b.name.to_string());
    ui.horizontal(|ui| {
        // Per-pixel cost of the last frame: the heat mode's measure, or nodes visited. Pixels
        // whose ray missed even the root box cost nothing and are left out (they would swamp
        // the first bar); rays that enter the structure and miss the mesh stay in.
        ui.vertical(|ui| {
            ui.set_width(width);
            let mode = if app.settings.mode.is_heatmap() { app.settings.mode } else { Mode::HeatNodes };
            let label = match mode {
                Mode::HeatPrims => "primitives per pixel",
                Mode::HeatCost => "weighted cost per pixel",
                _ => "nodes (cells) per pixel",
            };
            let values: Vec<Vec<f32>> = (sides.iter())
                .map(|side| {
                    let r = side.rendered.as_ref();
                    let v = r.and_then(|r| heat_values(&r.frame, mode, &app.settings.heat)).unwrap_or_default();
                    v.into_iter().filter(|&v| v > 0.0).collect()
                })
                .collect();
            let pixels: usize = sides.iter().filter_map(|s| s.rendered.as_ref()).map(|r| r.frame.samples.len()).sum();
            let free = pixels - values.iter().map(Vec::len).sum::<usize>();
            ui.label(format!("{label} ({free} pixels of no work left out)"));
            let max = values.iter().flatten().copied().fold(0.0f32, f32::max).max(1.0) as f64;
            let step = max / COST_BUCKETS as f64;
            let charts: Vec<BarChart> = (values.iter().enumerate())
                .map(|(k, vals)| {
                    let mut counts = vec![0.0; COST_BUCKETS + 1];
                    for v in vals {
                        counts[((*v as f64 / step) as usize).min(COST_BUCKETS)] += 1.0;
                    }
                    let at = counts.into_iter().enumerate().map(|(j, c)| (j as f64 * step, c));
                    BarChart::new(name(k), bars(at, step, colors[k]))
                })
                .collect();
            let plot = Plot::new("cost-histogram").height(height).allow_scroll(false);
            let plot = if sides.len() > 1 { plot.legend(Legend::default()) } else { plot };
            plot.x_axis_label(label).y_axis_label("pixels").show(ui, |p| {
                for c in charts {
                    p.bar_chart(c);
                }
            });
        });
        ui.vertical(|ui| {
            ui.set_width(width);
            ui.label("leaves (cells) by primitive count");
            let charts: Vec<BarChart> = (sides.iter().enumerate())
                .map(|(k, side)| {
                    let hist = side.built.as_ref().map(|b| b.stats.leaf_size_histogram.clone()).unwrap_or_default();
                    let at = hist.into_iter().enumerate().map(|(j, n)| (j as f64, n as f64));
                    BarChart::new(name(k), bars(at, 0.8, colors[k]))
                })
                .collect();
            let plot = Plot::new("leaf-histogram").height(height).allow_scroll(false);
            let plot = if sides.len() > 1 { plot.legend(Legend::default()) } else { plot };
            plot.x_axis_label("primitives in the leaf").y_axis_label("leaves").show(ui, |p| {
                for c in charts {
                    p.bar_chart(c);
                }
            });
        });
        ui.vertical(|ui| {
            ui.set_width(width);
            let built = app.main.built.as_deref();
            match built.zip(super::inspect::bvh_of(built)) {
                Some((b, view)) => {
                    let by_depth = sah_cost_by_depth(view.bvh, view.topo);
                    ui.label(format!("SAH cost by depth (total {:.2})", b.stats.sah_cost.unwrap_or(0.0)));
                    let chart = BarChart::new(
                        "SAH cost",
                        bars(
                            by_depth.iter().enumerate().map(|(d, &c)| (d as f64, c)),
                            0.8,
                            Color32::from_rgb(255, 170, 60),
                        ),
                    );
                    Plot::new("cost-by-depth")
                        .height(height)
                        .allow_scroll(false)
                        .x_axis_label("depth")
                        .y_axis_label("SAH cost")
                        .show(ui, |p| p.bar_chart(chart));
                }
                _ => {
                    ui.label("SAH cost by depth: BVH structures");
                }
            }
        });
    });
}

/// The sweep row: a button per sweep, then the running or finished sweep's plots.
pub fn sweeps(app: &mut ViewerApp, ui: &mut Ui) {
    ui.horizontal(|ui| {
        ui.label("sweep, measured on a small frame of this view:");
        for kind in SweepKind::ALL {
            if ui.button(kind.label()).on_hover_text("build with each value, trace, plot the costs").clicked() {
                app.start_sweep(kind);
            }
        }
    });
    if let Some(s) = &app.sweep {
        sweep::plot(ui, s);
    }
}
