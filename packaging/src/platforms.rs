//! Every platform's binaries for one packing: the host's first (Linux
//! x86-64: its libraries compute the reference results and its master runs
//! the tests), then each other target's, copied into a staging folder laid
//! out as `--merge` expects (`<folder>/<Model>.<ext>`), so that a binary
//! built here passes the very checks of one built elsewhere
//! (`merge::collect`). FMI 2.0's `darwin64` gets a universal library, made
//! by `lipo` from the two macOS slices. Also the `--platforms` list, read
//! against the folders of `binaries::PLATFORMS`.

use crate::build::{self, Build, Target, TARGETS};
use crate::error::io;
use crate::{binaries, Error};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The package of the master binary.
pub const MASTER_PACKAGE: &str = "master";

/// Every platform folder, in the table's order: the default selection.
pub fn all() -> Vec<&'static str> {
    binaries::PLATFORMS.iter().map(|p| p.folder).collect()
}

/// `--platforms a,b,...` (or `all`): known folders only; the host's two
/// are always built, whether named or not.
pub fn parse(list: &str) -> Result<Vec<&'static str>, Error> {
    let mut chosen: Vec<&'static str> = build::host().folders.to_vec();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "all" {
            return Ok(all());
        }
        let p = binaries::platform(name)
            .ok_or_else(|| Error::UnknownPlatform { name: name.to_string(), known: all().join(", ") })?;
        if !chosen.contains(&p.folder) {
            chosen.push(p.folder);
        }
    }
    Ok(chosen)
}

/// A master binary for `dist/`.
pub struct MasterBinary {
    /// Its name in `dist/`.
    pub name: &'static str,
    /// Where cargo wrote it.
    pub path: PathBuf,
    /// The platform folder whose rules it keeps (format, floor).
    pub folder: &'static str,
}

/// What one packing built.
pub struct Built {
    /// The host's `lib<Model>.so` and `gannet-master`.
    pub host_dir: PathBuf,
    /// The other platforms' libraries as `<folder>/<Model>.<ext>`, if any.
    pub staged: Option<PathBuf>,
    /// How each staged folder was built, for the documentation page.
    pub how: BTreeMap<&'static str, String>,
    pub masters: Vec<MasterBinary>,
}

/// Build the host and every target that `platforms` needs; stage the
/// libraries of the other platforms under `target_dir/platforms/`.
pub fn build_every(
    build_kind: Build,
    platforms: &[&str],
    models: &[(&'static str, &'static str)],
    root: &Path,
    target_dir: &Path,
) -> Result<Built, Error> {
    let host = build::host();
    let mut packages: Vec<&str> = models.iter().map(|m| m.0).collect();
    packages.push(MASTER_PACKAGE);
    let host_dir = build::build(build_kind, host, &packages, root, target_dir)?;
    let masters = vec![MasterBinary {
        name: host.master.expect("the host ships a master"),
        path: host_dir.join(host.master_file()),
        folder: host.folders[0],
    }];
    let mut built = Built { host_dir, staged: None, how: BTreeMap::new(), masters };
    let others: Vec<&Target> = TARGETS[1..].iter().filter(|t| platforms.iter().any(|f| t.fills(f))).collect();
    if others.is_empty() {
        return Ok(built);
    }
    let stage = target_dir.join("platforms");
    if stage.exists() {
        fs::remove_dir_all(&stage).map_err(io(&stage, "cannot clear"))?;
    }
    let mut slices: Vec<(&Target, PathBuf)> = Vec::new();
    for t in others {
        let mut packages: Vec<&str> = models.iter().map(|m| m.0).collect();
        packages.extend(t.master.map(|_| MASTER_PACKAGE));
        let dir = build::build(build_kind, t, &packages, root, target_dir)?;
        for folder in t.folders.iter().filter(|f| platforms.contains(f)) {
            let platform = binaries::platform(folder).expect("a target's folders are in the table");
            for (_, model) in models {
                copy(&dir.join(t.library(model)), &stage.join(folder).join(format!("{model}.{}", platform.extension)))?;
            }
            built.how.insert(folder, build_kind.description(t));
        }
        if t.darwin64_slice {
            slices.push((t, dir.clone()));
        }
        if let Some(name) = t.master {
            built.masters.push(MasterBinary { name, path: dir.join(t.master_file()), folder: t.folders[0] });
        }
    }
    if platforms.contains(&"darwin64") {
        let lipo = find_lipo()?;
        for (_, model) in models {
            let to = stage.join("darwin64").join(format!("{model}.dylib"));
            fs::create_dir_all(to.parent().expect("a folder")).map_err(io(&stage, "cannot create"))?;
            let mut cmd = Command::new(&lipo);
            cmd.arg("-create").arg("-output").arg(&to);
            for (t, dir) in &slices {
                cmd.arg(dir.join(t.library(model)));
            }
            let status = cmd
                .status()
                .map_err(|source| build::BuildError::Spawn { program: lipo.display().to_string(), source })?;
            if !status.success() {
                return Err(build::BuildError::Failed(format!("{} -create for {model}", lipo.display())).into());
            }
        }
        let triples: Vec<&str> = slices.iter().map(|(t, _)| t.triple).collect();
        built.how.insert(
            "darwin64",
            format!("universal: `lipo -create` of the cargo-zigbuild builds for {}", triples.join(" and ")),
        );
    }
    built.staged = Some(stage);
    Ok(built)
}

fn copy(from: &Path, to: &Path) -> Result<(), Error> {
    fs::create_dir_all(to.parent().expect("a folder")).map_err(io(to, "cannot create the folder of"))?;
    fs::copy(from, to).map_err(io(from, "cannot copy"))?;
    Ok(())
}

/// `lipo` (a Mac), else LLVM's `llvm-lipo`, plain or versioned as Debian
/// installs it (`llvm-lipo-14`).
fn find_lipo() -> Result<PathBuf, Error> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let dirs: Vec<PathBuf> = std::env::split_paths(&path).collect();
    for name in ["lipo", "llvm-lipo"] {
        if let Some(p) = dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()) {
            return Ok(p);
        }
    }
    for d in &dirs {
        let mut versioned: Vec<PathBuf> = fs::read_dir(d)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("llvm-lipo-")))
            .collect();
        versioned.sort();
        if let Some(p) = versioned.pop() {
            return Ok(p);
        }
    }
    Err(build::BuildError::CrossToolchain {
        target: "darwin64 (universal)".into(),
        reason: "no lipo or llvm-lipo on PATH (Debian: package llvm)".into(),
    }
    .into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platforms_are_known_folders_or_all() {
        assert_eq!(parse("all").unwrap(), all());
        let e = parse("linux64,nowhere").unwrap_err();
        assert!(matches!(&e, Error::UnknownPlatform { name, .. } if name == "nowhere"), "{e:?}");
        assert!(e.to_string().starts_with("`nowhere` is not a platform folder; known: "), "{e}");
        assert!(e.to_string().ends_with(", or all"), "{e}");
        assert!(e.to_string().contains(&all().join(", ")), "every folder is named: {e}");
    }
}
