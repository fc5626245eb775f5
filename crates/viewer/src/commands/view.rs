//! `rayscope view` (and `rayscope` with no subcommand): the egui viewer in a window.

use std::sync::{Arc, Mutex};

use crate::app::lessons::{self, Lesson};
use crate::app::{OrbitBench, ScreenshotRequest, TracerChoice, ViewerApp, open_gpu};
use crate::args::ViewArgs;

/// True when a window can be opened here (an X11 display; eframe is built for X11).
pub fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Which of eframe's renderers paints the window. Profiled on lavapipe (2 cores, 1280x720, the
/// bunny): egui's wgpu renderer spent 43–53 ms of CPU per frame in the software rasterizer,
/// its OpenGL one on Mesa's llvmpipe 12 ms for the same UI. So on a software adapter the
/// window is painted through OpenGL; compute never runs on GL (a Mesa GL driver miscompiled a
/// traversal loop here): the ray tracing uses its own Vulkan device or the CPU.
fn renderer(choice: &str, software: bool) -> eframe::Renderer {
    match choice {
        "glow" => eframe::Renderer::Glow,
        "wgpu" => eframe::Renderer::Wgpu,
        _ if software => eframe::Renderer::Glow,
        _ => eframe::Renderer::Wgpu,
    }
}

/// Run the viewer until its window closes.
pub fn run(args: &ViewArgs) -> Result<(), String> {
    if args.list_lessons {
        let names: String = lessons::LESSONS.iter().map(|l| format!("{}\n", l.name)).collect();
        return crate::commands::emit(&names);
    }
    let lesson = match &args.lesson {
        Some(name) => Some(lessons::find(name).ok_or_else(|| {
            format!("unknown lesson '{name}' (expected one of: {}; see --list-lessons)", lessons::names())
        })?),
        None => None,
    };
    if let Some(name) = &args.mesh {
        crate::app::scene::check_exists(name)?;
    }
    if let Some(path) = &args.screenshot {
        let inputs: Vec<&std::path::Path> = args.mesh.iter().map(std::path::Path::new).collect();
        rayscope_core::output::check_output(path, &inputs)?;
        rayscope_gpu::render::image_format(path)?;
    }
    if !has_display() {
        return Err("no display to open a window on (DISPLAY is unset); run it under X11 or Xvfb, \
                    or use `rayscope render` for images"
            .into());
    }
    let gpu = open_gpu();
    let software = gpu.as_ref().map_or(true, |g| g.is_software());
    let first = renderer(&args.renderer, software);
    match open(args, lesson, first, gpu.clone()) {
        // winit found no X libraries: a window cannot open with either painter (and winit's
        // event loop cannot be made a second time in one process).
        Err(e) if e.contains(XLIB_MISSING) => Err(missing_library("an X11 library could not be loaded")),
        // OpenGL may be missing where Vulkan is not (no libEGL / Mesa GL driver): say so, paint
        // through wgpu instead.
        Err(e)
            if first == eframe::Renderer::Glow
                && args.renderer == "auto"
                && !e.contains(MISSING_LIBRARY)
                && !e.contains(EVENT_LOOP) =>
        {
            eprintln!("rayscope: OpenGL painting unavailable ({e}); painting with wgpu");
            open(args, lesson, eframe::Renderer::Wgpu, gpu)
        }
        r => r,
    }
}

/// Open the window with `renderer` and run it; print what `--bench-orbit` measured.
fn open(
    args: &ViewArgs,
    lesson: Option<&'static Lesson>,
    renderer: eframe::Renderer,
    gpu: Result<Arc<rayscope_gpu::GpuContext>, String>,
) -> Result<(), String> {
    let scene = args.mesh.clone().or(lesson.map(|l| l.scene.to_string())).unwrap_or_else(|| "bunny".into());
    let done = Arc::new(Mutex::new(None));
    let screenshot =
        args.screenshot.clone().map(|path| ScreenshotRequest { path, frames: args.frames, done: done.clone() });
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("rayscope")
            .with_inner_size([args.size.0 as f32, args.size.1 as f32]),
        renderer,
        // The viewer's images are 8-bit already: nothing to dither, and on a software adapter
        // every per-pixel instruction counts.
        dithering: false,
        ..Default::default()
    };
    let tracer = match args.tracer.as_str() {
        "gpu" => TracerChoice::Gpu,
        "cpu" => TracerChoice::Cpu,
        _ => TracerChoice::Auto,
    };
    let bench = args.bench_orbit.map(|s| OrbitBench::new(s, renderer_name(renderer)));
    let result = bench.as_ref().map(|b| b.result.clone());
    missing_library_is_an_error(|| {
        eframe::run_native(
            "rayscope",
            options,
            Box::new(move |_cc| {
                let mut app = ViewerApp::new(&scene, screenshot, gpu);
                if tracer != TracerChoice::Auto {
                    app = app.with_tracer(tracer);
                }
                if let Some(b) = bench {
                    app = app.with_bench(b);
                }
                if let Some(l) = lesson {
                    app = app.with_lesson(l);
                }
                Ok(Box::new(app))
            }),
        )
    })?
    .map_err(|e| format!("cannot open the viewer window: {e}"))?;
    if let Some(result) = result {
        let json = result.lock().map_err(|e| e.to_string())?.take();
        return match json {
            Some(text) => crate::commands::emit(&format!("{text}\n")),
            None => Err("the window closed before the orbit was measured".into()),
        };
    }
    if let Some(path) = &args.screenshot {
        return match done.lock().map_err(|e| e.to_string())?.take() {
            Some(r) => {
                r.and_then(|_| crate::commands::emit(&format!("{}: screenshot of the window\n", path.display())))
            }
            None => Err("the window closed before the screenshot was taken".into()),
        };
    }
    Ok(())
}

/// What winit's panic says when a library is missing.
const MISSING_LIBRARY: &str = "could not be loaded";
/// winit's error when it cannot load Xlib, Xcursor, Xlib-xcb or XInput2.
const XLIB_MISSING: &str = "Failed to load one of xlib's shared libraries";
/// Any failure to start winit's event loop (which a process can start only once).
const EVENT_LOOP: &str = "EventLoopError";
/// The packages of the window-system libraries winit loads at run time.
const X11_PACKAGES: &str = "libxkbcommon-x11-0 libxi6 libxcursor1 libx11-xcb1";

/// winit loads the window system's libraries at run time and panics when one is missing
/// ("Library libxkbcommon-x11.so could not be loaded"): that panic becomes an error naming the
/// library and the packages to install, without a backtrace. Any other panic is left as it is.
fn missing_library_is_an_error<T>(open: impl FnOnce() -> T) -> Result<T, String> {
    use std::sync::atomic::{AtomicBool, Ordering};
    static MISSING: Mutex<Option<String>> = Mutex::new(None);
    static INSTALLED: AtomicBool = AtomicBool::new(false);
    if !INSTALLED.swap(true, Ordering::Relaxed) {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let text = info.payload_as_str().unwrap_or_default();
            if text.contains(MISSING_LIBRARY) {
                *MISSING.lock().unwrap_or_else(|e| e.into_inner()) = Some(text.trim_end_matches('.').to_string());
            } else {
                previous(info);
            }
        }));
    }
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(open)).map_err(|panic| {
        match MISSING.lock().unwrap_or_else(|e| e.into_inner()).take() {
            Some(text) => missing_library(&text),
            None => std::panic::resume_unwind(panic),
        }
    })
}

/// The error for a window-system library that `what` says is missing, with the packages.
fn missing_library(what: &str) -> String {
    format!(
        "cannot open the viewer window: {what}; on Debian or Ubuntu `apt-get install {X11_PACKAGES}` \
         provides the libraries it loads"
    )
}

fn renderer_name(r: eframe::Renderer) -> &'static str {
    match r {
        eframe::Renderer::Glow => "glow",
        _ => "wgpu",
    }
}
