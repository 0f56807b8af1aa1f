//! Shared by the master's tests: the packed FMUs and scratch system files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn dist() -> PathBuf {
    let d = std::env::var_os("GANNET_DIST")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../dist"));
    for f in ["GannetPlant.fmu", "MracAutopilot.fmu"] {
        assert!(d.join(f).exists(), "{} missing: run `cargo run --release -p packaging` first", d.join(f).display());
    }
    d.canonicalize().unwrap()
}

/// A scratch folder with `system.toml` holding `text`, where `{dist}`
/// stands for the folder of the packed FMUs.
pub fn system_file(name: &str, text: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("gannet-master-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("system.toml");
    std::fs::write(&path, text.replace("{dist}", &dist().display().to_string())).unwrap();
    (path, dir)
}

pub const PAPER: &str = r#"
[experiment]
stop_time = 1500.0
step = 0.01
stop_when = "autopilot.mission_complete"
connect_by_name = true

[instances.plant]
fmu = "{dist}/GannetPlant.fmu"

[instances.autopilot]
fmu = "{dist}/MracAutopilot.fmu"
"#;
