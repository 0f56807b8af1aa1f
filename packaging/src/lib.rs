//! Packing FMUs: build the `cdylib`, generate `modelDescription.xml` and the
//! documentation page from the variable table, zip them.

mod docs;
pub mod system_files;

use fmu_autopilot::fmu::MracAutopilotFmu;
use fmu_plant::fmu::GannetPlantFmu;
use model_description::{fmi2, fmi3, Interface};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU to pack: its model type and the cargo package of its `cdylib`.
pub struct FmuTarget {
    pub package: &'static str,
    pub model_description: fn() -> Result<String, String>,
    pub model_description_fmi3: fn() -> Result<String, String>,
    pub documentation: fn() -> String,
    pub model_identifier: &'static str,
    pub ports: fn() -> Vec<system_files::Port>,
}

fn target<M: Interface>(package: &'static str) -> FmuTarget {
    FmuTarget {
        package,
        model_description: || {
            fmi2::model_description_xml::<M>(fmi_export::fmi2::CAPABILITIES, &generation_tool())
                .map_err(|e| e.to_string())
        },
        model_description_fmi3: || {
            fmi3::model_description_xml::<M>(fmi_export::fmi3::CAPABILITIES, &generation_tool())
                .map_err(|e| e.to_string())
        },
        documentation: docs::page::<M>,
        model_identifier: M::INFO.model_identifier,
        ports: system_files::ports::<M>,
    }
}

/// Every FMU the project ships.
pub fn targets() -> Vec<FmuTarget> {
    vec![
        target::<GannetPlantFmu>("gannet-plant-fmu"),
        target::<MracAutopilotFmu>("mrac-autopilot-fmu"),
    ]
}

pub fn generation_tool() -> String {
    format!("gannet-mrac-fmu packaging {} (fmi-export, Rust)", env!("CARGO_PKG_VERSION"))
}

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("packaging/ sits in the workspace").to_path_buf()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_root().join("target"))
}

pub struct Written {
    pub path: PathBuf,
    pub bytes: u64,
    pub entries: Vec<String>,
}

/// Build the shared libraries in release, then pack each FMU into `out`.
pub fn build_all(out: &Path) -> Result<Vec<Written>, String> {
    let targets = targets();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root()).args(["build", "--release", "--locked"]);
    for t in &targets {
        cmd.args(["-p", t.package]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the FMU libraries failed ({status})"));
    }
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let lib_dir = target_dir().join("release");
    let mut written = Vec::new();
    for t in &targets {
        written.push(pack(t, &lib_dir, out, Standard::Fmi2)?);
        written.push(pack(t, &lib_dir, out, Standard::Fmi3)?);
    }
    written.extend(mission_files(&targets, &workspace_root().join("missions/paper.toml"), out)?);
    Ok(written)
}

/// The paper mission for other masters: `PaperMission.ssp` (SSP 1.0, the
/// FMUs inside) and `OspSystemStructure.xml` (beside the FMUs in `out`).
pub fn mission_files(targets: &[FmuTarget], system: &Path, out: &Path) -> Result<Vec<Written>, String> {
    let mission = system_files::read_mission(system, |file| {
        targets.iter().find(|t| format!("{}.fmu", t.model_identifier) == file).map(|t| (t.ports)())
    })?;
    let ssd = system_files::ssd(&mission)?;
    let mut files = vec![("SystemStructure.ssd".to_string(), ssd.into_bytes())];
    for (_, file, _, _) in &mission.instances {
        let fmu = out.join(file);
        let data = fs::read(&fmu).map_err(|e| format!("cannot read {}: {e}", fmu.display()))?;
        files.push((format!("resources/{file}"), data));
    }
    let ssp = write_zip(&out.join("PaperMission.ssp"), &files)?;
    let osp_path = out.join("OspSystemStructure.xml");
    let osp = system_files::osp(&mission)?;
    fs::write(&osp_path, &osp).map_err(|e| format!("cannot write {}: {e}", osp_path.display()))?;
    let osp = Written { path: osp_path, bytes: osp.len() as u64, entries: Vec::new() };
    Ok(vec![ssp, osp])
}

/// Which FMI standard an archive follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// `GannetPlant.fmu` (FMI 2.0) and `GannetPlant-fmi3.fmu` (FMI 3.0).
    pub fn file_name(self, model_identifier: &str) -> String {
        match self {
            Standard::Fmi2 => format!("{model_identifier}.fmu"),
            Standard::Fmi3 => format!("{model_identifier}-fmi3.fmu"),
        }
    }

    /// The platform folder under `binaries/` for Linux x86-64.
    pub fn platform_dir(self) -> &'static str {
        match self {
            Standard::Fmi2 => "linux64",
            Standard::Fmi3 => "x86_64-linux",
        }
    }
}

/// Write `<out>/<modelIdentifier>.fmu` (or `-fmi3.fmu`) from a built
/// library. The same library serves both standards: it exports the FMI 2.0
/// and the FMI 3.0 functions, whose names do not overlap.
pub fn pack(t: &FmuTarget, lib_dir: &Path, out: &Path, standard: Standard) -> Result<Written, String> {
    let lib = lib_dir.join(format!("lib{}.so", t.model_identifier));
    let binary = fs::read(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let xml = match standard {
        Standard::Fmi2 => (t.model_description)()?,
        Standard::Fmi3 => (t.model_description_fmi3)()?,
    };
    let files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (format!("binaries/{}/{}.so", standard.platform_dir(), t.model_identifier), binary),
        ("documentation/index.html".into(), (t.documentation)().into_bytes()),
    ];
    write_zip(&out.join(standard.file_name(t.model_identifier)), &files)
}

/// Write a zip archive to a temporary name and rename it into place, so a
/// failed run never leaves a truncated archive where a good one was.
fn write_zip(path: &Path, files: &[(String, Vec<u8>)]) -> Result<Written, String> {
    let tmp = path.with_extension("part");
    let file = fs::File::create(&tmp).map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut entries = Vec::new();
    for (name, data) in files {
        zip.start_file(name.as_str(), options).map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(data).map_err(|e| format!("zip {name}: {e}"))?;
        entries.push(format!("{name} ({} bytes)", data.len()));
    }
    zip.finish().map_err(|e| format!("zip {}: {e}", path.display()))?;
    fs::rename(&tmp, path).map_err(|e| format!("cannot move {} into place: {e}", path.display()))?;
    let bytes = fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    Ok(Written { path: path.to_path_buf(), bytes, entries })
}
