//! The `rayscope` binary end to end: what a user runs, checked against brute force.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::{Accel, Hit};
use rayscope_core::geometry::{Ray, Triangle, WatertightRay, WatertightTriangle};
use rayscope_core::mesh::Mesh;
use rayscope_core::workload;

#[path = "cli/fresh_machine.rs"]
mod fresh_machine;

fn rayscope(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rayscope")).args(args).output().expect("run rayscope")
}

fn ok(args: &[&str]) -> String {
    let out = rayscope(args);
    assert!(out.status.success(), "rayscope {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn model(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/models").join(name)
}

/// This test thread's folder for outputs, in the target folder's scratch space (Cargo's
/// `CARGO_TARGET_TMPDIR`), not the system's: `cargo clean` removes it.
fn scratch() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "cli-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn no_arguments_prints_help_and_the_bunny_stats() {
    // Without a display; with one, `rayscope` opens the viewer instead.
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope")).env_remove("DISPLAY").output().unwrap();
    assert!(out.status.success());
    let out = String::from_utf8(out.stdout).unwrap();
    assert!(out.contains("Usage:") && out.contains("bench"), "{out}");
    for name in ["bvh-sah", "bvh-sweep", "bvh-median", "bvh-midpoint"] {
        assert!(out.contains(name), "{out}");
    }
    assert!(out.contains("bunny.ply: 3674 triangles"), "{out}");
}

#[test]
fn stats_json_shows_sah_close_to_sweep_and_below_the_medians() {
    let out = ok(&["stats", model("bunny.ply").to_str().unwrap(), "--accel", "all", "--json"]);
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cost = |name: &str| {
        let row = rows.as_array().unwrap().iter().find(|r| r["accel"] == name).unwrap();
        for field in ["mesh", "triangles", "nodes", "leaves", "depth", "sah_cost", "memory_bytes", "build_ms"] {
            assert!(!row[field].is_null(), "{name} lacks {field}");
        }
        row["sah_cost"].as_f64().unwrap()
    };
    let (sah, sweep) = (cost("bvh-sah"), cost("bvh-sweep"));
    assert!(sah <= 1.02 * sweep, "sah {sah} sweep {sweep}");
    assert!(sah < cost("bvh-median") && sah < cost("bvh-midpoint"));
    let one: serde_json::Value = serde_json::from_str(&ok(&["stats", "teapot", "--json"])).unwrap();
    assert_eq!(one["accel"], "bvh-sah");
    assert_eq!(one["triangles"], 992);
}

fn read_hits(path: &Path) -> Vec<Option<Hit>> {
    workload::read_hits(path).unwrap()
}

/// Brute force answers every `STRIDE`-th query of a standard workload (all of them took
/// minutes on two cores); every structure is compared with it there and with the first
/// structure's answers on every query, so each query is checked and one wrong structure cannot
/// hide behind the others.
const STRIDE: usize = 8;

/// `rayscope trace` on every ray of the standard workloads, for every structure (and the wide
/// BVH layouts), against brute force computed here (see [`STRIDE`]).
fn trace_agrees_with_brute_force(file: &str) {
    let dir = scratch().join(file);
    let mesh_path = model(file);
    let mesh_arg = mesh_path.to_str().unwrap();
    ok(&["bench", mesh_arg, "--write-workloads", dir.to_str().unwrap()]);
    let mesh = Mesh::load(&mesh_path).unwrap();
    let (tris, ids) = mesh.triangles();
    let all = mesh.all_triangles();
    // The reference uses the default triangle test, the watertight one.
    let brute = BruteForce::new(tris.into_iter().map(WatertightTriangle).collect(), ids);
    let direct =
        |tri: &Triangle, ray: &Ray| tri.intersect_watertight(&WatertightRay::new(ray), ray, f32::INFINITY).map(|h| h.0);
    // Equal hits, or a tie: the reported primitive really is hit at the expected distance.
    let agree = |what: &str, ray: &Ray, e: &Option<Hit>, g: &Option<Hit>| match (e, g) {
        (None, None) => {}
        (Some(e), Some(g)) if e.prim == g.prim => assert_eq!(e.t, g.t, "{what}"),
        (Some(e), Some(g)) => {
            let t = direct(&all[g.prim as usize], ray);
            assert!(t.is_some_and(|t| (t - e.t).abs() <= 1e-5 * e.t.abs()), "{what}: {e:?} vs {g:?}");
        }
        _ => panic!("{what}: expected {e:?}, rayscope {g:?}"),
    };
    for set in ["primary", "diffuse", "random"] {
        let rays_path = dir.join(format!("{set}.rays"));
        let rays = workload::read_rays(&rays_path).unwrap();
        let expected = match set {
            "primary" => 1 << 20,
            "random" => 1_000_000,
            _ => rays.len(),
        };
        assert_eq!(rays.len(), expected);
        let sample: Vec<Ray> = rays.iter().step_by(STRIDE).copied().collect();
        let reference = brute.closest_hits(&sample);
        assert!(reference.iter().filter(|h| h.is_some()).count() > sample.len() / 50, "{file} {set}: rays hit");
        let runs = [
            ("bvh-sah", "bvh2"),
            ("bvh-sweep", "bvh2"),
            ("bvh-median", "bvh2"),
            ("bvh-midpoint", "bvh2"),
            ("bvh-sah", "bvh4"),
            ("bvh-sah", "bvh8"),
            ("kd-sah", "bvh2"),
            ("kd-median", "bvh2"),
            ("grid", "bvh2"),
            ("octree", "bvh2"),
        ];
        let mut first: Option<Vec<Option<Hit>>> = None;
        for (accel, layout) in runs {
            let out = dir.join(format!("{set}-{accel}-{layout}.hits"));
            let (rays_arg, out_arg) = (rays_path.to_str().unwrap(), out.to_str().unwrap());
            ok(&["trace", mesh_arg, "--accel", accel, "--layout", layout, "--rays", rays_arg, "--out", out_arg]);
            let hits = read_hits(&out);
            assert_eq!(hits.len(), rays.len());
            for (i, (e, g)) in reference.iter().zip(hits.iter().step_by(STRIDE)).enumerate() {
                agree(&format!("{file} {set} {accel} {layout} ray {}", i * STRIDE), &rays[i * STRIDE], e, g);
            }
            match &first {
                None => first = Some(hits),
                Some(f) => {
                    for (i, (e, g)) in f.iter().zip(&hits).enumerate() {
                        agree(&format!("{file} {set} {accel} {layout} ray {i} against bvh-sah"), &rays[i], e, g);
                    }
                }
            }
        }
        // Any hit: the same mask, and each reported hit real.
        let first = first.unwrap();
        let out = dir.join(format!("{set}-any.hits"));
        ok(&["trace", mesh_arg, "--any-hit", "--rays", rays_path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        for (i, (e, a)) in first.iter().zip(read_hits(&out)).enumerate() {
            assert_eq!(e.is_some(), a.is_some(), "{file} {set} any-hit ray {i}");
            if let Some(a) = a {
                let t = direct(&all[a.prim as usize], &rays[i]);
                assert_eq!(t, Some(a.t), "{file} {set} any-hit ray {i}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn trace_agrees_with_brute_force_on_the_teapot_workloads() {
    trace_agrees_with_brute_force("teapot.ply");
}

#[test]
fn trace_agrees_with_brute_force_on_the_bunny_workloads() {
    trace_agrees_with_brute_force("bunny.ply");
}

/// Closest-point queries per structure in [`closest_agrees_with_brute_force_for_every_structure`].
const QUERIES: usize = 250_000;

#[test]
fn closest_agrees_with_brute_force_for_every_structure() {
    for file in ["teapot.ply", "bunny.glb"] {
        // The standard `points` workload (1,000,000 queries), as `rayscope bench` writes it.
        let dir = scratch().join(format!("closest-{file}"));
        let mesh_path = model(file);
        let mesh_arg = mesh_path.to_str().unwrap();
        ok(&["bench", mesh_arg, "--workload", "points", "--write-workloads", dir.to_str().unwrap()]);
        let points = workload::read_points(&dir.join("points.points")).unwrap();
        assert_eq!(points.len(), 1_000_000);
        // The structures answer its first quarter (eight of them at a million queries each took
        // 40 s of the two cores, the spatial subdivisions 5 to 7 times the BVH's time).
        let points = &points[..QUERIES];
        let pts = dir.join("quarter.points");
        workload::write_points(&pts, points).unwrap();
        let mesh = Mesh::load(&mesh_path).unwrap();
        let (tris, ids) = mesh.triangles();
        let sample: Vec<_> = points.iter().step_by(STRIDE).copied().collect();
        let reference: Vec<f32> =
            BruteForce::new(tris, ids).closest_points(&sample).iter().map(|e| e.unwrap().distance).collect();
        let close = |what: &str, got: f32, expected: f32| {
            assert!((got - expected).abs() <= 1e-5 * expected + 1e-7, "{what}: {got} vs {expected}");
        };
        let mut first: Option<Vec<f32>> = None;
        for accel in ["bvh-sah", "bvh-sweep", "bvh-median", "bvh-midpoint", "kd-sah", "kd-median", "grid", "octree"] {
            let out = dir.join(format!("{accel}.closest"));
            let args = ["closest", mesh_arg, "--accel", accel, "--points", pts.to_str().unwrap()];
            ok(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
            let bytes = std::fs::read(&out).unwrap();
            assert_eq!(bytes.len(), points.len() * 20);
            let distances: Vec<f32> =
                bytes.chunks_exact(20).map(|rec| f32::from_le_bytes(rec[12..16].try_into().unwrap())).collect();
            for (i, (&e, &g)) in reference.iter().zip(distances.iter().step_by(STRIDE)).enumerate() {
                close(&format!("{file} {accel} point {}", i * STRIDE), g, e);
            }
            match &first {
                None => first = Some(distances),
                Some(f) => {
                    for (i, (&e, &g)) in f.iter().zip(&distances).enumerate() {
                        close(&format!("{file} {accel} point {i} against bvh-sah"), g, e);
                    }
                }
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

#[test]
fn bench_json_has_the_standard_fields() {
    let out = ok(&["bench", "teapot", "--json", "--runs", "1", "--size", "64", "--count", "2000"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for field in
        ["mesh", "triangles", "accel", "triangle_test", "threads", "device", "build_ms", "memory_bytes", "workloads"]
    {
        assert!(!v[field].is_null(), "missing {field}");
    }
    assert_eq!(v["triangle_test"], "watertight", "the default triangle test");
    assert!(v.get("device_bytes").is_none(), "device bytes only for --gpu");
    for w in ["primary", "diffuse", "random"] {
        for field in ["rays", "mrays_per_s", "nodes_per_ray", "prims_per_ray", "hits"] {
            assert!(v["workloads"][w][field].is_number(), "{w}.{field}");
        }
    }
    assert!(v["workloads"]["points"]["mqueries_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["workloads"]["primary"]["rays"], 64 * 64);
}

#[test]
fn errors_are_one_line_and_a_nonzero_exit() {
    let dir = scratch();
    std::fs::write(dir.join("bad.rays"), [0u8; 7]).unwrap();
    let cases: Vec<Vec<String>> = vec![
        vec!["stats".into(), "/no/such/mesh.ply".into()],
        vec!["stats".into(), "teapot".into(), "--accel".into(), "kd-magic".into()],
        vec![
            "trace".into(),
            "teapot".into(),
            "--rays".into(),
            dir.join("bad.rays").display().to_string(),
            "--out".into(),
            dir.join("o").display().to_string(),
        ],
        vec!["bench".into(), "teapot".into(), "--bins".into(), "1".into()],
        vec!["stats".into(), "teapot".into(), "--bins".into(), "100".into()],
        vec!["stats".into(), "teapot".into(), "--triangle".into(), "exact".into()],
    ];
    for args in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = rayscope(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("rayscope: error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn trace_on_the_gpu_matches_the_cpu() {
    // Runs on whatever adapter there is (lavapipe in CI); no adapter is a failure, not a skip.
    let dir = scratch().join("gpu");
    let mesh = model("teapot.ply");
    let mesh_arg = mesh.to_str().unwrap();
    ok(&["bench", mesh_arg, "--workload", "primary", "--size", "256", "--write-workloads", dir.to_str().unwrap()]);
    let rays = dir.join("primary.rays");
    // Both triangle tests run on the GPU (watertight, the default, and Möller–Trumbore).
    for extra in [&[][..], &["--any-hit"][..], &["--triangle", "mt"][..]] {
        let (cpu, gpu) = (dir.join("cpu.hits"), dir.join("gpu.hits"));
        let base = ["trace", mesh_arg, "--rays", rays.to_str().unwrap()];
        ok(&[&base[..], extra, &["--out", cpu.to_str().unwrap()]].concat());
        ok(&[&base[..], extra, &["--gpu", "--out", gpu.to_str().unwrap()]].concat());
        let (c, g) = (read_hits(&cpu), read_hits(&gpu));
        assert_eq!(c.len(), g.len());
        let same_mask = c.iter().zip(&g).filter(|(a, b)| a.is_some() == b.is_some()).count();
        assert_eq!(same_mask, c.len(), "hit masks differ ({extra:?})");
        if extra != ["--any-hit"] {
            for (a, b) in c.iter().zip(&g).filter_map(|(a, b)| a.zip(*b)) {
                assert!((a.t - b.t).abs() <= 1e-4 * a.t, "{a:?} vs {b:?}");
            }
        }
    }
    // Closest points run on the GPU for the BVH family only, and say so for the others.
    let points = dir.join("p.points");
    std::fs::write(&points, [0u8; 12]).unwrap();
    let out = rayscope(&[
        "closest",
        mesh_arg,
        "--gpu",
        "--accel",
        "grid",
        "--points",
        points.to_str().unwrap(),
        "--out",
        "/dev/null",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("BVH structures only, not 'grid'; drop --gpu"), "{err}");
    assert!(!err.contains("limit"), "not a limit: {err}");
}

/// `--gpu-layout bvh2x` traces the same hits as the binary layout, and `bench` reports the
/// kernel's memory work: fewer node bytes and dependent loads per ray on the same rays.
#[test]
fn every_gpu_layout_traces_the_same_hits_and_each_reads_less_than_the_one_before() {
    let mesh = model("teapot.ply");
    let mesh_arg = mesh.to_str().unwrap();
    let dir = scratch().join("gpu-layout");
    ok(&["bench", mesh_arg, "--workload", "random", "--count", "20000", "--write-workloads", dir.to_str().unwrap()]);
    let rays = dir.join("random.rays");
    let mut hits = Vec::new();
    let mut work = Vec::new();
    for layout in ["bvh2", "bvh2x", "cwbvh"] {
        let out = dir.join(format!("{layout}.hits"));
        let base = ["trace", mesh_arg, "--rays", rays.to_str().unwrap(), "--gpu", "--gpu-layout", layout];
        ok(&[&base[..], &["--out", out.to_str().unwrap()]].concat());
        hits.push(read_hits(&out));
        let bench = ["bench", mesh_arg, "--gpu", "--gpu-layout", layout, "--workload", "random", "--count", "20000"];
        let json: serde_json::Value =
            serde_json::from_str(&ok(&[&bench[..], &["--runs", "1", "--json"]].concat())).unwrap();
        assert_eq!(json["layout"], layout);
        // Triangles alone take 48 bytes each on the device.
        let triangles = json["triangles"].as_u64().unwrap();
        assert!(json["device_bytes"].as_u64().unwrap() > 48 * triangles, "{layout}: {}", json["device_bytes"]);
        let row = &json["workloads"]["random"];
        work.push([row["node_bytes_per_ray"].as_f64().unwrap(), row["dependent_steps_per_ray"].as_f64().unwrap()]);
        assert!(row["triangle_bytes_per_ray"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(hits[0], hits[1], "bvh2x traces the same hits");
    assert_eq!(hits[0], hits[2], "cwbvh traces the same hits");
    assert!(work[1][0] < work[0][0] && work[1][1] < work[0][1], "bvh2x reads less: {work:?}");
    assert!(work[2][0] < work[1][0] && work[2][1] < work[1][1], "cwbvh reads less still: {work:?}");
    // Closest points have no kernel on it yet, and say what to do.
    let points = dir.join("p.points");
    std::fs::write(&points, [0u8; 12]).unwrap();
    let closest = ["closest", mesh_arg, "--gpu", "--gpu-layout", "bvh2x", "--points", points.to_str().unwrap()];
    let out = rayscope(&[&closest[..], &["--out", "/dev/null"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--gpu-layout bvh2"), "{err}");
}

/// Read a PNG's size and pixels.
fn png(path: &std::path::Path) -> (u32, u32, Vec<[u8; 4]>) {
    let p = rayscope_gpu::render::load_png(path).unwrap();
    (p.width, p.height, p.pixels)
}

#[test]
fn render_writes_every_mode_on_the_gpu_and_the_cpu() {
    let dir = scratch().join("render");
    std::fs::create_dir_all(&dir).unwrap();
    for mode in ["shaded", "normals", "depth", "heat-nodes", "heat-prims", "heat-cost"] {
        let (gpu, cpu) = (dir.join(format!("{mode}-gpu.png")), dir.join(format!("{mode}-cpu.png")));
        let base = ["render", "bunny", "--mode", mode, "--size", "96x64", "--accel", "kd-sah"];
        let said = ok(&[&base[..], &["--out", gpu.to_str().unwrap()]].concat());
        assert!(!said.contains("cpu)") && said.contains("Vulkan"), "{said}");
        // The size said is the file's, the legend named where there is one (heatmaps, depth).
        let banded = mode.starts_with("heat") || mode == "depth";
        let size = if banded { "96x104 (with a 40-pixel legend below the 96x64 image)" } else { "96x64 " };
        assert!(said.contains(size), "{said}");
        ok(&[&base[..], &["--cpu", "--out", cpu.to_str().unwrap()]].concat());
        let (g, c) = (png(&gpu), png(&cpu));
        let legend = if banded { 40 } else { 0 };
        assert_eq!((g.0, g.1), (96, 64 + legend), "{mode}");
        let differ = g.2.iter().zip(&c.2).filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 1));
        assert!(differ.count() <= 6, "{mode}: GPU and CPU images differ");
    }
    // A custom camera, and the JSON report.
    let out = dir.join("camera.png");
    let json = ok(&[
        "render",
        "teapot",
        "--camera",
        "0,2,-9,0,1,0,0,1,0,40",
        "--size",
        "64",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["hits"].as_u64().unwrap() > 100, "{json}");
    assert_eq!(png(&out).0, 64);
}

#[test]
fn render_falls_back_to_the_cpu_without_an_adapter() {
    let out_png = scratch().join("fallback.png");
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
        .args(["render", "bunny", "--size", "64", "--out", out_png.to_str().unwrap()])
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .env("VK_DRIVER_FILES", "/nonexistent.json")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("warning") && err.contains("mesa-vulkan-drivers") && err.contains("CPU"), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("on cpu"));
    assert_eq!(png(&out_png).0, 64);
}

#[test]
fn render_rejects_bad_arguments_plainly() {
    for args in [
        &["render", "bunny", "--camera", "1,2,3"][..],
        &["render", "bunny", "--camera", "0,0,0,0,0,0,0,1,0,45"],
        &["render", "bunny", "--percentile", "0"],
        &["render", "bunny", "--heat-max=-1"],
        &["render", "bunny", "--out", "/nonexistent-dir/x.png", "--cpu", "--size", "8"],
        &["render", "missing.ply"],
    ] {
        let out = rayscope(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains("rayscope: error:") && !err.contains("panicked"), "{args:?}: {err}");
    }
}

/// An Xvfb X server on a display of this test process's own, stopped when dropped. Without
/// Xvfb installed the test fails (CI installs it), never skips.
struct Xvfb(std::process::Child, String);

impl Xvfb {
    fn start(offset: u32) -> Self {
        let display = format!(":{}", 90 + offset + std::process::id() % 100 * 2);
        let child = Command::new("Xvfb")
            .args([display.as_str(), "-screen", "0", "1280x800x24", "-nolisten", "tcp"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("this test needs Xvfb (apt-get install xvfb)");
        std::thread::sleep(std::time::Duration::from_millis(1500));
        Self(child, display)
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The real window: `rayscope view --screenshot` draws the UI (painted through OpenGL, as
/// chosen on a software adapter), saves a screenshot and exits.
#[test]
fn viewer_opens_under_xvfb_and_saves_a_screenshot() {
    let x = Xvfb::start(0);
    let shot = scratch().join("viewer.png");
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
        .args(["view", "teapot", "--screenshot", shot.to_str().unwrap(), "--frames", "3", "--size", "900x600"])
        .env("DISPLAY", &x.1)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (w, h, pixels) = png(&shot);
    assert_eq!((w, h), (900, 600));
    // The teapot is drawn: many pixels of the shaded surface's warm grey, not only UI colours.
    let warm = pixels.iter().filter(|p| p[0] > 90 && p[0] as i32 > p[2] as i32 + 10).count();
    assert!(warm > 2000, "only {warm} shaded pixels in the screenshot");
    // A scene that does not load: an error naming it, no screenshot of the bunny in its place.
    let missing = scratch().join("missing.png");
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
        .args(["view", "nosuch.ply", "--screenshot", missing.to_str().unwrap(), "--frames", "2"])
        .env("DISPLAY", &x.1)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("nosuch.ply: no such file"), "{err}");
    assert!(!missing.exists());
}

/// `view --bench-orbit` orbits through the real window and prints its timings as JSON.
#[test]
fn viewer_bench_orbit_prints_its_timings() {
    let x = Xvfb::start(1);
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
        .args(["view", "teapot", "--bench-orbit", "1", "--size", "1000x600"])
        .env("DISPLAY", &x.1)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for field in
        ["updates_per_s", "frame_ms_p50", "frame_ms_p95", "ui_blocked_ms_max", "trace_ms_p50", "still_frame_ms"]
    {
        assert!(json[field].as_f64().is_some_and(|v| v > 0.0), "{field}: {json}");
    }
    assert!(json["images"].as_u64().unwrap() >= 2, "images shown while orbiting: {json}");
    assert_eq!(json["tracer"], "cpu", "lavapipe is a software adapter: {json}");
    assert_eq!(json["renderer"], "glow", "{json}");
    assert!(json["image"][0].as_u64().unwrap() > 100, "{json}");
    // Refused plainly: a bad duration.
    let bad = Command::new(env!("CARGO_BIN_EXE_rayscope")).args(["view", "--bench-orbit=0"]).output().unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("seconds"));
}

#[test]
fn view_without_a_display_says_so() {
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope")).args(["view"]).env_remove("DISPLAY").output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("no display") && !err.contains("panicked"), "{err}");
}

/// `view --list-lessons` names every lesson, one per line; `view --lesson NAME --screenshot`
/// opens it in the real window (scene, structure and its inspector) and saves it.
#[test]
fn lessons_are_listed_and_open_from_the_command_line() {
    let names = ok(&["view", "--list-lessons"]);
    let names: Vec<&str> = names.lines().collect();
    assert!(names.len() >= 10 && names.contains(&"kd-hit-in-leaf") && names.contains(&"grid-too-coarse"), "{names:?}");
    let bad = rayscope(&["view", "--lesson", "no-such-lesson"]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("unknown lesson 'no-such-lesson'") && err.contains("kd-hit-in-leaf"), "{err}");
    let x = Xvfb::start(4);
    let shot = scratch().join("lesson.png");
    let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
        .args(["view", "--lesson", "kd-hit-in-leaf", "--screenshot", shot.to_str().unwrap(), "--frames", "3"])
        .args(["--size", "1100x700"])
        .env("DISPLAY", &x.1)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (w, h, pixels) = png(&shot);
    assert_eq!((w, h), (1100, 700));
    // The ray inspector's k-d split planes (violet) are drawn over the image.
    let violet = pixels.iter().filter(|p| p[0] > 150 && p[2] > 200 && p[1] < 150).count();
    assert!(violet > 200, "only {violet} split-plane pixels in the screenshot");
}

/// `render spheres`: the lecture scene of spheres, rectangles and triangles, traced through
/// `Primitive` on the CPU by every structure: the same picture from each, and the spheres are
/// shaded as spheres (many distinct normals), not as facets.
#[test]
fn render_spheres_gives_one_picture_from_every_structure() {
    let dir = scratch();
    let mut first: Option<Vec<[u8; 4]>> = None;
    for accel in ["bvh-sah", "bvh-median", "kd-sah", "grid", "octree", "brute"] {
        let out = dir.join(format!("spheres-{accel}.png"));
        let text =
            ok(&["render", "spheres", "--accel", accel, "--size", "160x120", "--cpu", "--out", out.to_str().unwrap()]);
        assert!(text.contains("spheres and planes") && text.contains("on cpu"), "{text}");
        let (w, h, pixels) = png(&out);
        assert_eq!((w, h), (160, 120));
        match &first {
            None => first = Some(pixels),
            Some(p) => assert!(p == &pixels, "{accel} renders another picture"),
        }
    }
    let normals = dir.join("spheres-normals.png");
    ok(&["render", "spheres", "--mode", "normals", "--size", "160x120", "--cpu", "--out", normals.to_str().unwrap()]);
    let (_, _, pixels) = png(&normals);
    let distinct: std::collections::HashSet<[u8; 4]> = pixels.into_iter().collect();
    assert!(distinct.len() > 300, "only {} distinct normal colours", distinct.len());
}

#[test]
fn sizes_and_resolutions_past_the_memory_budget_are_refused_or_coarsened() {
    let out = rayscope(&["render", "bunny", "--size", "16384x16384", "--mode", "heat-nodes"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("(7680x4320) an image may have"), "{err}");
    let out = rayscope(&["stats", "bunny", "--accel", "grid", "--grid-res", "134217728,1,1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("the product at most 16777216"), "{err}");
    // Within the cell limit but past the reference budget: built coarser, and said so.
    let out = rayscope(&["stats", "bunny", "--accel", "grid", "--grid-res", "4000,4000,1", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && err.contains("rayscope: note: grid built at"), "{err}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(json["notes"][0].as_str().unwrap().contains("instead of 4000x4000x1"), "{json}");
    let refs = json["primitive_references"].as_u64().unwrap();
    assert!(refs <= 32 * 3674 + (1 << 20), "{refs}");
    assert_eq!(json["probe"]["rays"], 65536, "an ordinary grid's probe traces every ray");
    // A degenerate grid (10140 x 1 x 1: every ray skips some 80,000 repeated references) stops
    // its probe at the work budget instead of tracing for 40 s, and says so.
    let out = rayscope(&["stats", "bunny", "--accel", "grid", "--grid-res", "16000000,1,1"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && text.contains("grid: per-ray figures over 4096 of the 65536 probe rays"), "{text}");
}

#[test]
fn outputs_are_checked_first_written_whole_and_never_over_an_input() {
    let dir = scratch().join("outputs");
    std::fs::create_dir_all(&dir).unwrap();
    let out = |args: &[&str]| {
        let o = rayscope(args);
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // A kept file is not touched by a refused render: wrong format, a folder, the mesh itself.
    std::fs::write(p("keep.jpg"), b"precious").unwrap();
    let (good, _, err) = out(&["render", "bunny", "--cpu", "--size", "8", "--out", &p("keep.jpg")]);
    assert!(!good && err.contains("keep.jpg: images are written as PNG"), "{err}");
    assert_eq!(std::fs::read(p("keep.jpg")).unwrap(), b"precious");
    let (good, _, err) = out(&["render", "bunny", "--cpu", "--size", "8", "--out", dir.to_str().unwrap()]);
    assert!(!good && err.contains("is a folder"), "{err}");
    // trace: the rays file given as the output is refused, and left as it was.
    ok(&["bench", "bunny", "--write-workloads", &p("w"), "--workload", "random", "--count", "500"]);
    let rays = dir.join("w/random.rays");
    let before = std::fs::read(&rays).unwrap();
    let (good, _, err) = out(&["trace", "bunny", "--rays", rays.to_str().unwrap(), "--out", rays.to_str().unwrap()]);
    assert!(!good && err.contains("is also an input"), "{err}");
    assert_eq!(std::fs::read(&rays).unwrap(), before);
    // Success: one line on what was written, the file whole, no temporary left beside it.
    let (good, said, err) = out(&["trace", "bunny", "--rays", rays.to_str().unwrap(), "--out", &p("hits.bin")]);
    assert!(good, "{err}");
    assert!(said.contains("hits.bin: 500 closest hits") && said.lines().count() == 1, "{said}");
    assert_eq!(std::fs::metadata(p("hits.bin")).unwrap().len(), 500 * 16);
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    // Unusable rays: counted on stderr with the first index, written as misses.
    let good_ray = workload::read_rays(&rays).unwrap()[0];
    let bad = [
        rayscope_core::geometry::Ray::new(glam::Vec3::NAN, glam::Vec3::X),
        rayscope_core::geometry::Ray::new(glam::Vec3::ZERO, glam::Vec3::ZERO),
        good_ray,
        rayscope_core::geometry::Ray::new(glam::Vec3::ZERO, glam::Vec3::new(f32::INFINITY, 0.0, 0.0)),
    ];
    workload::write_rays(&dir.join("bad.rays"), &bad).unwrap();
    let (good, said, err) = out(&["trace", "bunny", "--rays", &p("bad.rays"), "--out", &p("bad-hits.bin")]);
    assert!(
        good && err.contains("3 of 4 rays have a NaN or infinite component or a zero direction (the first is ray 0)"),
        "{err}"
    );
    assert!(said.contains("3 unusable rays"), "{said}");
    let hits = read_hits(&dir.join("bad-hits.bin"));
    assert!(hits[0].is_none() && hits[1].is_none() && hits[3].is_none());
    let (good, said, _) = out(&["render", "bunny", "--cpu", "--size", "16", "--out", &p("img.png")]);
    assert!(good && said.contains("img.png: 16x16"), "{said}");
}

/// The messages issue 15 found wrong: a typo'd model, a missing scene for the viewer (which
/// exited 0 showing the bunny), `--accel all` where one structure is used, a value clap
/// refuses, an option out of core's range. Each: one line, non-zero exit, what is wrong.
#[test]
fn misnamed_inputs_and_options_say_what_is_wrong() {
    let out = scratch().join("never.png");
    let out = out.to_str().unwrap();
    for (args, part) in [
        (vec!["stats", "buny"], "buny: no such file (built-in models: bunny, teapot, sphere:N); did you mean 'bunny'?"),
        (vec!["view", "nosuchscene"], "nosuchscene: no such file"),
        (vec!["render", "teapot", "--accel", "all", "--out", out], "--accel all is for stats and bench"),
        (vec!["trace", "teapot", "--accel", "all", "--rays", "x", "--out", out], "--accel all is for stats and bench"),
        (vec!["stats", "teapot", "--accel", "kd-magic"], "unknown structure 'kd-magic' (expected one of: bvh-sah"),
        (vec!["stats", "teapot", "--grid-density", "0"], "--grid-density: must be in (0, 64], got 0"),
        (vec!["stats", "teapot", "--octree-leaf", "0"], "--octree-leaf: must be at least 1"),
        (vec!["stats", "teapot", "--max-leaf", "256"], "--max-leaf: must be between 1 and 255, got 256"),
    ] {
        let o = rayscope(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("rayscope: error: ") && err.contains(part), "{args:?}: {err}");
    }
    assert!(!std::path::Path::new(out).exists());
}

/// A GPU command where XDG_RUNTIME_DIR is unset (containers, CI) prints no driver noise, and a
/// mesh whose triangles alone exceed the adapter's buffer limit is refused before the build.
#[test]
fn gpu_commands_are_quiet_and_refuse_oversized_meshes_before_building() {
    let dir = scratch();
    let rays = dir.join("one.rays");
    std::fs::write(&rays, [0f32, 0.0, -5.0, 0.0, 0.0, 1.0].map(f32::to_le_bytes).concat()).unwrap();
    let run = |mesh: &str| {
        Command::new(env!("CARGO_BIN_EXE_rayscope"))
            .args(["trace", mesh, "--gpu", "--rays", rays.to_str().unwrap(), "--out"])
            .arg(dir.join("out.hits"))
            .env_remove("XDG_RUNTIME_DIR")
            .output()
            .unwrap()
    };
    let quiet = run("teapot");
    let err = String::from_utf8_lossy(&quiet.stderr);
    assert!(quiet.status.success() && !err.contains("XDG_RUNTIME_DIR"), "{err}");
    // 20 million triangles: 720 MB of triangles alone, over lavapipe's 128 MiB binding.
    let start = std::time::Instant::now();
    let big = run("sphere:20000000");
    let err = String::from_utf8_lossy(&big.stderr);
    assert!(!big.status.success() && err.contains("its triangle array alone") && err.contains("CPU path"), "{err}");
    assert!(start.elapsed().as_secs() < 60, "refused before a build of minutes");
    // The grid's kernel counts cells: reported as cells, as the CPU reports them.
    let json = ok(&[
        "bench",
        "teapot",
        "--gpu",
        "--accel",
        "grid",
        "--workload",
        "primary",
        "--size",
        "64",
        "--runs",
        "1",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let primary = &v["workloads"]["primary"];
    assert!(primary["cells_per_ray"].as_f64().unwrap() > 0.5 && primary["nodes_per_ray"] == 0.0, "{primary}");
    assert_eq!(primary["unusable_rays"], 0, "the standard rays are all usable, and counted");
    // --backend without --gpu is refused, not ignored.
    let o = rayscope(&["trace", "teapot", "--backend", "vulkan", "--rays", "x", "--out", "y"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--gpu"));
}

/// Every `rayscope` command in the README's code blocks runs as written and succeeds, in a
/// folder holding the files the README's own lines make or name (`model.glb`, `q.points`, the
/// `assets/` models). Optional `[...]` parts are left out; viewer commands that would wait for
/// the window to close get `--screenshot` to exit after two frames, `--bench-orbit` orbits for
/// 2 s whatever the README asks, and `bench` times one run after its warm-up, not five (timed
/// runs: the command is the same, only shorter).
#[test]
fn every_readme_command_runs() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut lines = Vec::new();
    let mut in_block = false;
    for line in readme.lines() {
        if line.starts_with("```") {
            in_block = !in_block;
        } else if in_block && line.starts_with("rayscope ") {
            let command = line.split(" #").next().unwrap();
            let without_optional: String =
                command.split('[').map(|p| p.split_once(']').map_or(p, |(_, r)| r)).collect();
            lines.push(without_optional.split_whitespace().skip(1).map(str::to_string).collect::<Vec<_>>());
        }
    }
    assert!(lines.len() >= 15, "the README's commands were found: {lines:?}");
    let dir = scratch().join("readme");
    std::fs::create_dir_all(dir.join("docs/images")).unwrap();
    std::fs::copy(model("teapot.glb"), dir.join("model.glb")).unwrap();
    std::fs::write(dir.join("q.points"), [0.1f32, 0.2, 0.0, -0.05, 0.1, 0.02].map(f32::to_le_bytes).concat()).unwrap();
    let assets = dir.join("assets");
    if !assets.exists() {
        std::os::unix::fs::symlink(root.join("assets"), &assets).unwrap();
    }
    let x = Xvfb::start(7);
    for (i, mut args) in lines.into_iter().enumerate() {
        let exits = ["--screenshot", "--bench-orbit", "--list-lessons"];
        if args[0] == "view" && !args.iter().any(|a| exits.contains(&a.as_str())) {
            args.extend(["--screenshot".into(), format!("view-{i}.png"), "--frames".into(), "2".into()]);
        }
        if let Some(at) = args.iter().position(|a| a == "--bench-orbit") {
            args[at + 1] = "2".into();
        }
        if args[0] == "bench" && !args.iter().any(|a| a == "--write-workloads") {
            match args.iter().position(|a| a == "--runs") {
                Some(at) => args[at + 1] = "1".into(),
                None => args.extend(["--runs".into(), "1".into()]),
            }
        }
        let out = Command::new(env!("CARGO_BIN_EXE_rayscope"))
            .args(&args)
            .current_dir(&dir)
            .env("DISPLAY", &x.1)
            .output()
            .unwrap();
        let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success(), "rayscope {}: {stderr}", args.join(" "));
        assert!(!stdout.trim().is_empty(), "rayscope {}: says nothing", args.join(" "));
    }
}

/// Long work shows progress on a terminal (run under `script`, which gives it a pseudo-terminal)
/// and nothing when stderr is a pipe or the output is JSON.
#[test]
fn progress_is_shown_on_a_terminal_only() {
    let dir = scratch();
    let rays = dir.join("many.rays");
    let one = [0f32, 0.0, -5.0, 0.0, 0.0, 1.0].map(f32::to_le_bytes).concat();
    std::fs::write(&rays, one.repeat(200_000)).unwrap();
    let bin = env!("CARGO_BIN_EXE_rayscope");
    // Quoted: the scratch folder's name has parentheses, which `script -c`'s shell would read.
    let trace = format!("'{bin}' trace sphere:200000 --rays '{}' --out '{}'", rays.display(), dir.join("h").display());
    let typescript = dir.join("typescript");
    let tty = Command::new("script").args(["-qec", &trace]).arg(&typescript).output().expect("script (bsdutils)");
    assert!(tty.status.success(), "{}", String::from_utf8_lossy(&tty.stdout));
    let seen = std::fs::read_to_string(&typescript).unwrap();
    assert!(seen.contains("building bvh-sah over") && seen.contains("tracing with bvh-sah"), "{seen}");
    let piped = rayscope(&[
        "trace",
        "sphere:200000",
        "--rays",
        rays.to_str().unwrap(),
        "--out",
        dir.join("h").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&piped.stderr);
    assert!(piped.status.success() && !err.contains("tracing with"), "{err}");
    let json = format!("'{bin}' stats sphere:200000 --json");
    let tty = Command::new("script").args(["-qec", &json]).arg(&typescript).output().unwrap();
    assert!(tty.status.success() && !std::fs::read_to_string(&typescript).unwrap().contains("building"));
}

/// A window-system library that cannot be loaded (hidden here in a private mount namespace: the
/// tests run as root, as CI does) is one error naming it and the packages, not a panic.
#[test]
fn a_missing_window_library_is_named_not_a_panic() {
    let x = Xvfb::start(9);
    // libxkbcommon-x11 (winit panics without it) and Xcursor (winit's Xlib loader fails).
    for (lib, named) in [("libxkbcommon-x11.so.0", "libxkbcommon-x11"), ("libXcursor.so.1", "X11 library")] {
        let lib = format!("/usr/lib/x86_64-linux-gnu/{lib}");
        assert!(std::path::Path::new(&lib).exists(), "the test hides {lib}, which CI installs");
        let shot = scratch().join("never.png");
        let bin = env!("CARGO_BIN_EXE_rayscope");
        let script =
            format!("mount --bind /dev/null {lib} && exec '{bin}' view bunny --screenshot '{}'", shot.display());
        let out =
            Command::new("unshare").args(["-m", "sh", "-c", &script]).env("DISPLAY", &x.1).output().expect("unshare");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{err}");
        assert!(err.contains(named) && err.contains("apt-get install libxkbcommon-x11-0"), "{err}");
        assert!(!err.contains("panicked") && !err.contains("stack backtrace") && !err.contains("recreated"), "{err}");
        assert!(!shot.exists());
    }
}
