//! The engine and the FMI layers know no model: `cosim`, `fmi-import`,
//! `fmi-export`, `model-description` and `system-format` depend, directly
//! or through one another, on none of the model crates (the workspace's
//! `fmu-*` folders: the five models and their `cdylib`s). The graph is
//! `cargo metadata`'s, as cargo resolves it; only the crates' own
//! dependencies count (normal and build), not their tests' (fmi-export's
//! tests load the plant).
//!
//! `--no-deps` is enough: a crate of the registry cannot depend on one of
//! the workspace's path crates, so every way from a layer to a model runs
//! through workspace members; it needs no network and no lock file.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// The crates that must know no model.
const LAYERS: [&str; 5] = ["cosim", "fmi-import", "fmi-export", "model-description", "system-format"];

/// A workspace member: its folder, relative to the workspace, and the
/// packages it depends on outside its tests.
struct Member {
    folder: String,
    deps: Vec<String>,
}

fn members() -> BTreeMap<String, Member> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let out = Command::new(&cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--manifest-path"])
        .arg(&manifest)
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata writes JSON");
    let root = Path::new(meta["workspace_root"].as_str().expect("a workspace_root"));
    let packages = meta["packages"].as_array().expect("a packages list");
    packages
        .iter()
        .map(|p| {
            let name = p["name"].as_str().expect("a package name").to_string();
            let dir = Path::new(p["manifest_path"].as_str().expect("a manifest_path")).parent().expect("a folder");
            let folder = dir.strip_prefix(root).expect("a member inside the workspace").to_string_lossy().into_owned();
            let deps = p["dependencies"]
                .as_array()
                .expect("a dependencies list")
                .iter()
                .filter(|d| d["kind"].as_str() != Some("dev"))
                .map(|d| d["name"].as_str().expect("a dependency name").to_string())
                .collect();
            (name, Member { folder, deps })
        })
        .collect()
}

/// A model crate: a member in an `fmu-*` folder, or any package named `fmu-*`.
fn is_model(name: &str, members: &BTreeMap<String, Member>) -> bool {
    name.starts_with("fmu-") || members.get(name).is_some_and(|m| m.folder.starts_with("fmu-"))
}

/// The first way from `from` to a model crate, as the packages along it.
fn way_to_a_model(from: &str, members: &BTreeMap<String, Member>) -> Option<Vec<String>> {
    let mut ways = vec![vec![from.to_string()]];
    let mut seen = std::collections::BTreeSet::new();
    while let Some(way) = ways.pop() {
        let last = way.last().expect("a way is never empty");
        if is_model(last, members) {
            return Some(way);
        }
        if !seen.insert(last.clone()) {
            continue;
        }
        for dep in members.get(last).map(|m| m.deps.as_slice()).unwrap_or_default() {
            let mut longer = way.clone();
            longer.push(dep.clone());
            ways.push(longer);
        }
    }
    None
}

#[test]
fn the_engine_and_the_fmi_layers_depend_on_no_model_crate() {
    let members = members();
    let models: Vec<&String> = members.keys().filter(|n| is_model(n, &members)).collect();
    // the five models and their five cdylibs: a graph without them would
    // let the check pass for nothing
    assert!(models.len() >= 10, "model crates found: {models:?}");
    for layer in LAYERS {
        assert!(members.contains_key(layer), "{layer} is not a workspace member: the test must follow a rename");
        if let Some(way) = way_to_a_model(layer, &members) {
            panic!("{layer} depends on the model crate {}: {}", way.last().expect("a model"), way.join(" → "));
        }
    }
}
