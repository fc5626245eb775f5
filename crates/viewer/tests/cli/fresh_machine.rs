//! A fresh Debian machine, simulated: in a private mount namespace every file of the installed
//! packages that neither a minimal Debian system (its required packages and apt) nor the README's
//! install line (with everything those packages depend on) would bring is hidden, and then the
//! viewer opens and the GPU renders. A library the binary loads that the README forgets to
//! name fails here, on the developer's machine, instead of on a newcomer's.

use std::collections::{BTreeSet, HashMap};
use std::process::Command;

/// One installed package of the dpkg database: what it depends on (every alternative) and what
/// it provides.
struct Package {
    depends: Vec<String>,
    provides: Vec<String>,
    base: bool,
}

/// Package names of a `Depends:`-style field, version constraints and architectures dropped.
fn names(field: &str) -> Vec<String> {
    field
        .split([',', '|'])
        .filter_map(|d| d.split_whitespace().next())
        .map(|d| d.split(':').next().unwrap_or(d).to_string())
        .collect()
}

/// The installed packages, from dpkg's status file.
fn installed() -> HashMap<String, Package> {
    let status = std::fs::read_to_string("/var/lib/dpkg/status").expect("a Debian machine (dpkg's status file)");
    let mut packages = HashMap::new();
    for stanza in status.split("\n\n") {
        let field = |name: &str| {
            stanza.lines().find_map(|l| l.strip_prefix(name).and_then(|r| r.strip_prefix(": "))).unwrap_or("")
        };
        if field("Package").is_empty() || !field("Status").ends_with(" installed") {
            continue;
        }
        let depends = [field("Depends"), field("Pre-Depends")].map(names).concat();
        let base = field("Priority") == "required" || field("Essential") == "yes";
        packages.insert(field("Package").to_string(), Package { depends, provides: names(field("Provides")), base });
    }
    packages
}

/// The packages the `apt-get install` line of the README's Test section names.
fn readme_packages() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    let test = readme.split("\n## Test\n").nth(1).expect("the README's Test section");
    let line = test.split("`apt-get install ").nth(1).expect("the README's install line");
    line[..line.find('`').unwrap()].split_whitespace().map(String::from).collect()
}

/// The minimal system, the README's packages, and everything they depend on (virtual
/// packages through what provides them).
fn kept(packages: &HashMap<String, Package>, wanted: &[String]) -> BTreeSet<String> {
    let mut providers: HashMap<&str, Vec<&str>> = HashMap::new();
    for (name, p) in packages {
        for v in &p.provides {
            providers.entry(v).or_default().push(name);
        }
    }
    let mut todo: Vec<String> = packages.iter().filter(|(_, p)| p.base).map(|(n, _)| n.clone()).collect();
    // Debian's container images carry apt (and what it links) beside the required packages.
    todo.push("apt".to_string());
    todo.extend(wanted.iter().cloned());
    let mut kept = BTreeSet::new();
    while let Some(name) = todo.pop() {
        let real: Vec<String> = match packages.get(&name) {
            Some(_) => vec![name],
            None => providers.get(name.as_str()).map_or(vec![], |p| p.iter().map(|s| s.to_string()).collect()),
        };
        for name in real {
            if kept.insert(name.clone()) {
                todo.extend(packages[&name].depends.iter().cloned());
            }
        }
    }
    kept
}

/// Files of `package` that a program could load or run (shared libraries, the Vulkan and EGL
/// drivers' manifests, programs), which a fresh machine would lack.
fn files_of(package: &str) -> Vec<String> {
    let lists = [format!("/var/lib/dpkg/info/{package}.list"), format!("/var/lib/dpkg/info/{package}:amd64.list")];
    let listed: String = lists.iter().filter_map(|l| std::fs::read_to_string(l).ok()).collect();
    let library = |f: &str| (f.starts_with("/usr/lib/") || f.starts_with("/lib/")) && f.contains(".so");
    let other = ["/usr/share/vulkan/", "/usr/share/glvnd/", "/usr/bin/"];
    listed
        .lines()
        .filter(|f| library(f) || other.iter().any(|h| f.starts_with(h)))
        .filter(|f| std::fs::symlink_metadata(f).is_ok_and(|m| m.is_file()))
        .map(String::from)
        .collect()
}

/// With only what the README installs, the viewer opens under Xvfb (itself from the README's
/// line) and saves a screenshot, and `render` traces on lavapipe. The tests run as root, as CI
/// does, so `unshare -m` can bind `/dev/null` over the hidden files.
#[test]
fn the_readme_install_line_is_all_a_fresh_debian_needs() {
    let packages = installed();
    let wanted = readme_packages();
    for p in &wanted {
        assert!(packages.contains_key(p), "the README names {p}, which is not installed here");
    }
    let kept = kept(&packages, &wanted);
    let hidden: Vec<String> = packages.keys().filter(|p| !kept.contains(*p)).flat_map(|p| files_of(p)).collect();
    assert!(hidden.len() > 10, "a development machine has more than a fresh one ({} files hidden)", hidden.len());
    let dir = super::scratch();
    let list = dir.join("hidden.txt");
    std::fs::write(&list, hidden.join("\n")).unwrap();
    let (shot, image) = (dir.join("fresh-view.png"), dir.join("fresh-render.png"));
    let bin = env!("CARGO_BIN_EXE_rayscope");
    let display = format!(":{}", 150 + std::process::id() % 100);
    let script = format!(
        "while read -r f; do mount --bind /dev/null \"$f\" || exit 90; done < '{list}'
         Xvfb {display} -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 & x=$!
         sleep 1.5
         DISPLAY={display} '{bin}' view bunny --screenshot '{shot}' --frames 2 || {{ kill $x; exit 91; }}
         kill $x
         exec '{bin}' render bunny --size 64x48 --out '{image}'",
        list = list.display(),
        shot = shot.display(),
        image = image.display(),
    );
    let out = Command::new("unshare").args(["-m", "sh", "-c", &script]).output().expect("unshare");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{} files of packages beyond the README's hidden:\n{stdout}\n{stderr}", hidden.len());
    assert!(shot.exists() && image.exists(), "{stdout}\n{stderr}");
    assert!(stdout.contains("llvmpipe") || stderr.contains("llvmpipe"), "traced on lavapipe: {stdout}\n{stderr}");
}
