//! `rayscope view` (and `rayscope` with no subcommand): the egui viewer in a window.

use std::sync::{Arc, Mutex};

use crate::app::{ScreenshotRequest, ViewerApp};
use crate::args::ViewArgs;

/// True when a window can be opened here (an X11 display; eframe is built for X11).
pub fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Run the viewer until its window closes.
pub fn run(args: &ViewArgs) -> Result<(), String> {
    if !has_display() {
        return Err("no display to open a window on (DISPLAY is unset); run it under X11 or Xvfb, \
                    or use `rayscope render` for images"
            .into());
    }
    let scene = args.mesh.clone().unwrap_or_else(|| "bunny".into());
    let done = Arc::new(Mutex::new(None));
    let screenshot =
        args.screenshot.clone().map(|path| ScreenshotRequest { path, frames: args.frames, done: done.clone() });
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("rayscope")
            .with_inner_size([args.size.0 as f32, args.size.1 as f32]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native("rayscope", options, Box::new(move |_cc| Ok(Box::new(ViewerApp::new(&scene, screenshot)))))
        .map_err(|e| format!("cannot open the viewer window: {e}"))?;
    if args.screenshot.is_some() {
        return match done.lock().map_err(|e| e.to_string())?.take() {
            Some(r) => r,
            None => Err("the window closed before the screenshot was taken".into()),
        };
    }
    Ok(())
}
