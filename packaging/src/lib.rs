//! Packing FMUs: build the `cdylib`, generate `modelDescription.xml` and the
//! documentation page from the variable table, zip them.

/// The binaries' headers and their checks live with the import side, which
/// checks a binary before it loads it too.
pub use fmi_import::binaries;
pub mod build;
mod docs;
mod error;
pub mod merge;
pub mod platforms;
pub mod references;
pub mod systems;

use error::io;
pub use error::Error;

pub use build::Build;

use fmu_autopilot::fmu::MracAutopilotFmu;
use fmu_navigation::fmu::GannetNavigationFmu;
use fmu_plant::fmu::GannetPlantFmu;
use fmu_sensors::fmu::GannetSensorsFmu;
use fmu_thrusters::fmu::GannetThrustersFmu;
use model_description::{fmi2, fmi3, osp, Interface};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One FMU to pack: its model type and the cargo package of its `cdylib`.
pub struct FmuTarget {
    pub package: &'static str,
    pub model_description: fn() -> Result<String, Error>,
    pub model_description_fmi3: fn() -> Result<String, Error>,
    /// The page, given the HTML list of the archive's binaries.
    pub documentation: fn(&str) -> String,
    pub model_identifier: &'static str,
    pub ports: fn() -> Vec<systems::Port>,
    /// Whether the FMU has a Model Exchange interface (continuous states).
    pub model_exchange: bool,
    /// OSP-IS groups, and the `<modelName>_OspModelDescription.xml` of them.
    pub groups: &'static [model_description::osp::Group],
    pub osp_file_name: fn() -> String,
    pub osp_model_description: fn() -> Result<String, Error>,
}

fn target<M: Interface>(package: &'static str) -> FmuTarget {
    FmuTarget {
        package,
        model_description: || {
            fmi2::model_description_xml::<M>(fmi_export::fmi2::CAPABILITIES, &generation_tool()).map_err(|source| {
                Error::Xml { what: format!("{} modelDescription.xml (FMI 2.0)", M::INFO.model_identifier), source }
            })
        },
        model_description_fmi3: || {
            fmi3::model_description_xml::<M>(fmi_export::fmi3::CAPABILITIES, &generation_tool()).map_err(|source| {
                Error::Xml { what: format!("{} modelDescription.xml (FMI 3.0)", M::INFO.model_identifier), source }
            })
        },
        documentation: docs::page::<M>,
        model_identifier: M::INFO.model_identifier,
        ports: systems::ports::<M>,
        model_exchange: !M::STATES.is_empty(),
        groups: M::GROUPS,
        osp_file_name: osp::file_name::<M>,
        osp_model_description: || {
            osp::model_description_xml::<M>().map_err(|source| Error::Xml { what: osp::file_name::<M>(), source })
        },
    }
}

/// Every FMU the project ships.
pub fn targets() -> Vec<FmuTarget> {
    vec![
        target::<GannetPlantFmu>("gannet-plant-fmu"),
        target::<MracAutopilotFmu>("mrac-autopilot-fmu"),
        target::<GannetThrustersFmu>("gannet-thrusters-fmu"),
        target::<GannetSensorsFmu>("gannet-sensors-fmu"),
        target::<GannetNavigationFmu>("gannet-navigation-fmu"),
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

/// How to pack: which build, which platforms, binaries built elsewhere.
#[derive(Debug, Clone)]
pub struct Options {
    pub build: Build,
    pub merge: Option<PathBuf>,
    /// The platform folders to fill (`binaries/<folder>/`); the host's
    /// (`linux64`, `x86_64-linux`) are always built.
    pub platforms: Vec<&'static str>,
    /// The folder of the [`MISSIONS`] to ship (the workspace's `missions/`).
    pub missions: PathBuf,
}

impl Default for Options {
    /// The portable build of every platform.
    fn default() -> Self {
        Options {
            build: Build::Portable,
            merge: None,
            platforms: platforms::all(),
            missions: workspace_root().join("missions"),
        }
    }
}

/// The system files of `missions/` that the project ships, each copied into
/// `dist/` beside the FMUs: this list, and nothing else. Any other file there
/// (a user's copy of a mission, whose paths are relative to `missions/`) is
/// neither read nor shipped.
pub const MISSIONS: [&str; 12] = [
    "current-step.toml",
    "estimation-matched.toml",
    "estimation-sensors.toml",
    "estimation.toml",
    "identification.toml",
    "paper-fmi3.toml",
    "paper-me.toml",
    "paper-thrusters.toml",
    "paper.toml",
    "sensors.toml",
    "thruster-failure-any.toml",
    "thruster-failure.toml",
];

/// The missions of [`MISSIONS`] written for other masters: (system file,
/// SSP, OSP structure) in `dist/`.
pub const MISSION_FILES: [(&str, &str, &str); 3] = [
    ("paper.toml", "PaperMission.ssp", "OspSystemStructure.xml"),
    ("paper-thrusters.toml", "PaperThrustersMission.ssp", "OspSystemStructure-thrusters.xml"),
    ("sensors.toml", "SensorsMission.ssp", "OspSystemStructure-sensors.xml"),
];

/// The missions of [`MISSIONS`] whose events become OSP scenarios:
/// (system file, `dist/scenarios/<name>.json`).
pub const SCENARIOS: [(&str, &str); 2] =
    [("current-step.toml", "current_step"), ("thruster-failure.toml", "thruster_failure")];

/// Read every system file packaging ships from `missions` with the
/// engine's rules, against the variables of the FMUs packaging builds, and
/// write (in memory) the SSP, OSP and scenario files made of them: what
/// would fail after the build fails here, before it, naming the file, line
/// and column.
pub fn check_missions(missions: &Path) -> Result<(), Error> {
    let targets = targets();
    for name in MISSIONS {
        read_mission(&targets, &missions.join(name))?;
    }
    for (name, _, _) in MISSION_FILES {
        let mission = read_mission(&targets, &missions.join(name))?;
        systems::ssp::ssd(&mission)?;
        systems::osp::system_structure(&mission)?;
    }
    for (name, _) in SCENARIOS {
        systems::scenario::json(&read_mission(&targets, &missions.join(name))?)?;
    }
    Ok(())
}

/// The host master's name in `dist/`.
pub const MASTER_BINARY: &str = "gannet-master";
/// Every master binary `dist/` may hold, by target.
pub fn master_binaries() -> Vec<&'static str> {
    build::TARGETS.iter().filter_map(|t| t.master).collect()
}

/// One binary of an archive: its platform folder and bytes.
struct Entry<'a> {
    platform: &'static binaries::Platform,
    bytes: &'a [u8],
    summary: String,
}

/// Build the shared libraries and the masters of every platform asked for,
/// then pack each FMU into `out`, with the masters and the system files
/// beside them.
pub fn build_all(out: &Path, options: &Options) -> Result<Vec<Written>, Error> {
    // the system files first: a broken one stops packaging in a second, not
    // after the build of every platform
    check_missions(&options.missions)?;
    let models: Vec<(&'static str, &'static str)> = targets().iter().map(|t| (t.package, t.model_identifier)).collect();
    let built = platforms::build_every(options.build, &options.platforms, &models, &workspace_root(), &target_dir())?;
    pack_all(&built, out, options)
}

/// Pack `out` from what `build_every` built (and `options.merge`).
pub fn pack_all(built: &platforms::Built, out: &Path, options: &Options) -> Result<Vec<Written>, Error> {
    let targets = targets();
    fs::create_dir_all(out).map_err(io(out, "cannot create"))?;
    let host = build::host();
    let local = local_binaries(&targets, built, options)?;
    let foreign = foreign_binaries(&targets, &local, built, options)?;
    let mut archives = Vec::new();
    for (t, (_, bytes, info)) in targets.iter().zip(&local) {
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            let mut bins = vec![Entry {
                platform: binaries::platform(standard.platform_dir()).expect("our folders are in the table"),
                bytes,
                summary: format!("{}; {}", info.summary(), options.build.description(host)),
            }];
            for (f, how) in
                foreign.iter().filter(|(f, _)| f.model == t.model_identifier && f.platform.standard == standard)
            {
                bins.push(Entry {
                    platform: f.platform,
                    bytes: &f.bytes,
                    summary: format!("{}; {how}", f.info.summary()),
                });
            }
            bins.sort_by_key(|b| binaries::PLATFORMS.iter().position(|p| p.folder == b.platform.folder));
            pack(t, &bins, out, standard, &[])?;
            archives.push((t, bins, standard));
        }
    }
    let mut written = copy_masters(built, out, options.build)?;
    let missions = &options.missions;
    written.extend(dist_system_files(missions, out)?);
    // each archive again, with the reference results of its first version
    let refs = references::compute(&targets, out)?;
    for (t, bins, standard) in &archives {
        let files =
            refs.iter().find(|r| r.model == t.model_identifier && r.standard == *standard).expect("one per archive");
        written.push(pack(t, bins, out, *standard, &files.archive_entries())?);
    }
    written.extend(references::cross_check_tree(&targets, &refs, out)?);
    for (mission, ssp, osp) in MISSION_FILES {
        written.extend(mission_files(&targets, &missions.join(mission), out, ssp, osp)?);
    }
    let scenarios: Vec<(PathBuf, &str)> = SCENARIOS.iter().map(|(m, name)| (missions.join(m), *name)).collect();
    let scenarios: Vec<(&Path, &str)> = scenarios.iter().map(|(p, name)| (p.as_path(), *name)).collect();
    written.extend(scenario_files(&targets, &scenarios, out)?);
    Ok(written)
}

/// One of our host binaries: its model, its bytes, what its headers say.
type Local = (&'static str, Vec<u8>, binaries::Binary);

/// Our own host binaries, checked like any other.
fn local_binaries(targets: &[FmuTarget], built: &platforms::Built, options: &Options) -> Result<Vec<Local>, Error> {
    let host = build::host();
    let mut local = Vec::new();
    for t in targets {
        let lib = built.host_dir.join(host.library(t.model_identifier));
        let bytes = fs::read(&lib).map_err(io(&lib, "cannot read"))?;
        let info = binaries::inspect(&bytes).map_err(|source| Error::Binary { path: lib.clone(), source })?;
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            let platform = binaries::platform(standard.platform_dir()).expect("our folders are in the table");
            let own = binaries::fmi_functions(&info, standard);
            check_local(&info, platform, &own, options.build)
                .map_err(|source| Error::Binary { path: lib.clone(), source })?;
        }
        local.push((t.model_identifier, bytes, info));
    }
    Ok(local)
}

/// The other platforms built here, then those built elsewhere
/// (`options.merge`), each with how it was built: the same checks, the host
/// binary's functions required of each.
fn foreign_binaries(
    targets: &[FmuTarget],
    local: &[Local],
    built: &platforms::Built,
    options: &Options,
) -> Result<Vec<(merge::Foreign, String)>, Error> {
    let required = |model: &str, standard| {
        local.iter().find(|l| l.0 == model).map(|l| binaries::fmi_functions(&l.2, standard)).unwrap_or_default()
    };
    let models: Vec<&str> = targets.iter().map(|t| t.model_identifier).collect();
    let mut foreign = Vec::new();
    if let Some(stage) = &built.staged {
        for f in merge::collect(stage, &models, build::host().folders, required)? {
            let how = built.how.get(f.platform.folder).cloned().unwrap_or_default();
            foreign.push((f, how));
        }
    }
    if let Some(dir) = &options.merge {
        let here: Vec<&str> =
            binaries::PLATFORMS.iter().map(|p| p.folder).filter(|f| options.platforms.contains(f)).collect();
        for f in merge::collect(dir, &models, &here, required)? {
            foreign.push((f, "merged".to_string()));
        }
    }
    Ok(foreign)
}

/// Our own host binary: the right format and its own functions always; the
/// glibc floor only for the portable build (a native build is for this
/// machine).
fn check_local(
    info: &binaries::Binary,
    platform: &binaries::Platform,
    own: &std::collections::BTreeSet<String>,
    build: Build,
) -> Result<(), binaries::BinaryError> {
    match (build, info.check(platform, own)) {
        (Build::Native, Err(binaries::BinaryError::GlibcTooNew { .. } | binaries::BinaryError::ExtraLibraries(_))) => {
            Ok(())
        }
        (_, r) => r,
    }
}

/// Each master binary into `out` (`gannet-master`, and for the other
/// platforms built `gannet-master.exe`, `gannet-master-aarch64-linux`),
/// checked against its platform's floor, so that `dist/` alone runs the
/// system files beside it. A master of a platform not built this time is
/// removed, so that `dist/` never mixes commits.
fn copy_masters(built: &platforms::Built, out: &Path, build: Build) -> Result<Vec<Written>, Error> {
    let mut written = Vec::new();
    for m in &built.masters {
        let bytes = fs::read(&m.path).map_err(io(&m.path, "cannot read"))?;
        let info = binaries::inspect(&bytes).map_err(|source| Error::Binary { path: m.path.clone(), source })?;
        let platform = binaries::platform(m.folder).expect("in the table");
        check_local(&info, platform, &Default::default(), build)
            .map_err(|source| Error::Binary { path: m.path.clone(), source })?;
        let to = out.join(m.name);
        let tmp = to.with_extension("part");
        fs::write(&tmp, &bytes).map_err(io(&tmp, "cannot write"))?;
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&tmp, fs::Permissions::from_mode(0o755)).map_err(io(&tmp, "chmod"))?;
        fs::rename(&tmp, &to).map_err(io(&to, "cannot move into place"))?;
        written.push(Written { path: to, bytes: bytes.len() as u64, entries: vec![info.summary()] });
    }
    for stale in master_binaries().into_iter().filter(|n| !built.masters.iter().any(|m| m.name == *n)) {
        let path = out.join(stale);
        if path.exists() {
            fs::remove_file(&path).map_err(io(&path, "cannot remove the stale"))?;
        }
    }
    Ok(written)
}

/// The system files of [`MISSIONS`] in `missions`, rewritten to sit beside
/// their FMUs in `out` (`fmu = "GannetPlant.fmu"`), for `out/gannet-master
/// run`; an FMU missing from `out` is an error. No other file of `missions`
/// is read.
pub fn dist_system_files(missions: &Path, out: &Path) -> Result<Vec<Written>, Error> {
    let mut written = Vec::new();
    for name in MISSIONS {
        let file = missions.join(name);
        let (system, text) = system_format::SystemFile::read(&file)?;
        let beside = |fmu: &str| Path::new(fmu).file_name().map(|f| f.to_string_lossy().into_owned());
        for fmu in system.instances.values().filter_map(|i| beside(i.fmu.get_ref())) {
            let packed = out.join(&fmu);
            if !packed.is_file() {
                let missing = std::io::Error::new(std::io::ErrorKind::NotFound, format!("{name} runs it"));
                return Err(io(&packed, "not packed")(missing));
            }
        }
        let body = system.with_fmu_paths(&text, beside);
        let header = format!(
            "# Written by packaging from missions/{name}, with the FMU paths relative\n\
             # to this folder: `./gannet-master run {name}` runs it here.\n\n"
        );
        let to = out.join(name);
        fs::write(&to, format!("{header}{body}")).map_err(io(&to, "cannot write"))?;
        written.push(Written { path: to, bytes: (header.len() + body.len()) as u64, entries: Vec::new() });
    }
    Ok(written)
}

/// A mission for other masters: `ssp_name` (SSP 1.0, the FMUs inside),
/// the OSP system structure `osp_name` and each of its FMUs'
/// `<modelName>_OspModelDescription.xml`, beside the FMUs in `out` (for the
/// paper mission `PaperMission.ssp` and `OspSystemStructure.xml`).
pub fn mission_files(
    targets: &[FmuTarget],
    system: &Path,
    out: &Path,
    ssp_name: &str,
    osp_name: &str,
) -> Result<Vec<Written>, Error> {
    let mission = read_mission(targets, system)?;
    let ssd = systems::ssp::ssd(&mission)?;
    let mut files = vec![("SystemStructure.ssd".to_string(), ssd.into_bytes())];
    for file in &mission.files {
        let fmu = out.join(file);
        let data = fs::read(&fmu).map_err(io(&fmu, "cannot read"))?;
        files.push((format!("resources/{file}"), data));
    }
    let mut written = vec![write_zip(&out.join(ssp_name), &files)?];
    written.push(write_text(&out.join(osp_name), &systems::osp::system_structure(&mission)?)?);
    for t in targets {
        written.push(write_text(&out.join((t.osp_file_name)()), &(t.osp_model_description)()?)?);
    }
    Ok(written)
}

/// `out/scenarios/<name>.json`, the OSP scenario of the events of each
/// system file `missions` lists: libcosim's scenario manager plays them on
/// the system of `OspSystemStructure.xml`.
pub fn scenario_files(targets: &[FmuTarget], missions: &[(&Path, &str)], out: &Path) -> Result<Vec<Written>, Error> {
    let dir = out.join("scenarios");
    fs::create_dir_all(&dir).map_err(io(&dir, "cannot create"))?;
    let mut written = Vec::new();
    for (system, name) in missions {
        let mission = read_mission(targets, system)?;
        written.push(write_text(&dir.join(format!("{name}.json")), &systems::scenario::json(&mission)?)?);
    }
    Ok(written)
}

/// A system file resolved against our FMUs' variables (each model's FMI 2.0
/// or FMI 3.0 archive: the same variables).
fn read_mission(targets: &[FmuTarget], system: &Path) -> Result<systems::Mission, Error> {
    systems::read_mission(system, |file| {
        targets
            .iter()
            .find(|t| [Standard::Fmi2, Standard::Fmi3].iter().any(|s| s.file_name(t.model_identifier) == file))
            .map(|t| systems::FmuInterface { ports: (t.ports)(), groups: t.groups })
    })
}

fn write_text(path: &Path, text: &str) -> Result<Written, Error> {
    fs::write(path, text).map_err(io(path, "cannot write"))?;
    Ok(Written { path: path.to_path_buf(), bytes: text.len() as u64, entries: Vec::new() })
}

/// Which FMI standard an archive follows (the import side's, which the
/// binaries' checks name too).
pub use fmi_import::Standard;

/// What packaging names after a standard.
pub trait Packed {
    /// `GannetPlant.fmu` (FMI 2.0) and `GannetPlant-fmi3.fmu` (FMI 3.0).
    fn file_name(self, model_identifier: &str) -> String;
    /// The platform folder under `binaries/` for Linux x86-64.
    fn platform_dir(self) -> &'static str;
}

impl Packed for Standard {
    fn file_name(self, model_identifier: &str) -> String {
        match self {
            Standard::Fmi2 => format!("{model_identifier}.fmu"),
            Standard::Fmi3 => format!("{model_identifier}-fmi3.fmu"),
        }
    }

    fn platform_dir(self) -> &'static str {
        match self {
            Standard::Fmi2 => "linux64",
            Standard::Fmi3 => "x86_64-linux",
        }
    }
}

/// Write `<out>/<modelIdentifier>.fmu` (or `-fmi3.fmu`) from its
/// binaries. The same Linux library serves both standards: it exports the
/// FMI 2.0 and the FMI 3.0 functions, whose names do not overlap.
fn pack(
    t: &FmuTarget,
    bins: &[Entry],
    out: &Path,
    standard: Standard,
    extra: &[(String, Vec<u8>)],
) -> Result<Written, Error> {
    let xml = match standard {
        Standard::Fmi2 => (t.model_description)()?,
        Standard::Fmi3 => (t.model_description_fmi3)()?,
    };
    let mut list = String::from("<ul>\n");
    let mut files: Vec<(String, Vec<u8>)> = vec![("modelDescription.xml".into(), xml.into_bytes())];
    for b in bins {
        let name = format!("binaries/{}/{}.{}", b.platform.folder, t.model_identifier, b.platform.extension);
        list.push_str(&format!("<li><code>{name}</code>: {}</li>\n", docs::escape(&b.summary)));
        files.push((name, b.bytes.to_vec()));
    }
    list.push_str("</ul>");
    files.push(("documentation/index.html".into(), (t.documentation)(&list).into_bytes()));
    files.extend(extra.iter().cloned());
    write_zip(&out.join(standard.file_name(t.model_identifier)), &files)
}

/// Write a zip archive to a temporary name and rename it into place, so a
/// failed run never leaves a truncated archive where a good one was.
fn write_zip(path: &Path, files: &[(String, Vec<u8>)]) -> Result<Written, Error> {
    let tmp = path.with_extension("part");
    let file = fs::File::create(&tmp).map_err(io(&tmp, "cannot create"))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut entries = Vec::new();
    for (name, data) in files {
        zip.start_file(name.as_str(), options)
            .map_err(|e| Error::Zip { path: path.to_path_buf(), reason: format!("{name}: {e}") })?;
        zip.write_all(data).map_err(|e| Error::Zip { path: path.to_path_buf(), reason: format!("{name}: {e}") })?;
        entries.push(format!("{name} ({} bytes)", data.len()));
    }
    zip.finish().map_err(|e| Error::Zip { path: path.to_path_buf(), reason: e.to_string() })?;
    fs::rename(&tmp, path).map_err(io(path, "cannot move into place"))?;
    let bytes = fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    Ok(Written { path: path.to_path_buf(), bytes, entries })
}
