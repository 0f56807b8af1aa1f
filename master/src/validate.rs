//! `gannet-master validate FMU`: every problem of an FMU archive, one line
//! each, then their count; exit status 0 only when there is none.
//!
//! * the archive: entry names that start with `/` or `.`, hold a `\` or a
//!   `..` part (as fmusim and fmpy check);
//! * `modelDescription.xml`: the XML, the FMI schema and the rules the
//!   schema cannot state, each at `modelDescription.xml:line:column`
//!   ([`model_description::read::rules`]);
//! * the binaries, of every platform folder the archive ships (not only
//!   this machine's): each interface's `<modelIdentifier>` library there,
//!   read from its headers (ELF, PE, Mach-O; [`fmi_import::binaries`]),
//!   of its folder's format and architecture, whole, exporting every
//!   function the interface needs (`fmi_import::ffi::fmi2::required`).
//!
//! Nothing is unpacked to disk and no code is loaded: the entries it reads
//! are read from the zip into memory, each up to a limit.

use anyhow::{anyhow, Result};
use fmi_import::binaries::{self, Binary, BinaryError};
use fmi_import::{Kind, Standard};
use model_description::read::rules::{self, is_c_identifier};
use model_description::read::tree;
use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The FMU archive (FMI 2.0 or 3.0)
    pub fmu: PathBuf,
}

/// The largest `modelDescription.xml` read (bytes).
pub const MAX_MODEL_DESCRIPTION: u64 = 32 << 20;
/// The largest binary read for its headers (bytes).
pub const MAX_BINARY: u64 = 256 << 20;

/// Print every problem of the archive, then their count: exit status 0
/// if there is none, 1 otherwise.
pub fn main(args: Args) -> ExitCode {
    let problems = problems(&args.fmu);
    for p in &problems {
        crate::outln!("{p}");
    }
    let n = problems.len();
    crate::outln!("{n} problem{}", if n == 1 { "" } else { "s" });
    if n == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Every problem of the archive at `path`, one line each.
pub fn problems(path: &Path) -> Vec<String> {
    let mut zip = match open(path) {
        Ok(zip) => zip,
        Err(e) => return vec![format!("{}: {e}", path.display())],
    };
    let names: Vec<String> = zip.file_names().map(str::to_string).collect();
    let mut out = entry_names(&names);
    let text = match read_entry(&mut zip, "modelDescription.xml", MAX_MODEL_DESCRIPTION) {
        Ok(Some(bytes)) => match String::from_utf8(bytes) {
            Ok(text) => text,
            Err(e) => {
                out.push(format!("modelDescription.xml: not UTF-8 text ({e})"));
                return out;
            }
        },
        Ok(None) => {
            out.push(format!("{}: the archive has no modelDescription.xml", path.display()));
            return out;
        }
        Err(e) => {
            out.push(format!("modelDescription.xml: {e}"));
            return out;
        }
    };
    out.extend(rules::validate(&text).iter().map(ToString::to_string));
    if let Ok(root) = tree::parse(&text) {
        out.extend(binaries_of(&mut zip, &names, &root));
    }
    if !names.iter().any(|n| n.starts_with("binaries/") || n.starts_with("sources/")) {
        out.push(format!("{}: the archive has neither binaries/ nor sources/: nothing can run it", path.display()));
    }
    out
}

/// The zip file, its directory first checked within the import layer's
/// limits (entries, directory size, name lengths, a name given twice,
/// which the zip crate would silently keep one of), as `info` and `run`
/// check it.
fn open(path: &Path) -> Result<zip::ZipArchive<std::fs::File>> {
    let mut file = std::fs::File::open(path).map_err(|e| anyhow!("cannot open: {e}"))?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(anyhow!("not an FMU archive (a zip file): a folder"));
    }
    let declared = fmi_import::zipdir::check(&mut file).map_err(|e| anyhow!("not an FMU archive (a zip file): {e}"))?;
    let zip = zip::ZipArchive::new(file).map_err(|e| anyhow!("not an FMU archive (a zip file): {e}"))?;
    if declared.is_some_and(|n| n != zip.len() as u64) {
        return Err(anyhow!("not an FMU archive (a zip file): two entries have the same name"));
    }
    Ok(zip)
}

/// The entry `name` read into memory, if the archive has it (a directory
/// entry of that name is none); refused beyond `limit` bytes.
fn read_entry(zip: &mut zip::ZipArchive<std::fs::File>, name: &str, limit: u64) -> Result<Option<Vec<u8>>> {
    let mut entry = match zip.by_name(name) {
        Ok(e) if e.is_file() => e,
        Ok(_) | Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return Err(anyhow!("cannot be read from the archive: {e}")),
    };
    if entry.size() > limit {
        return Err(anyhow!("{} bytes, beyond the limit of {limit}", entry.size()));
    }
    let mut bytes = Vec::new();
    entry.by_ref().take(limit + 1).read_to_end(&mut bytes).map_err(|e| anyhow!("cannot be unpacked: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(anyhow!("more than {limit} bytes unpacked, beyond the limit"));
    }
    Ok(Some(bytes))
}

/// Entry names that are not plain relative paths inside the archive.
fn entry_names(names: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for n in names {
        let why = if n.split(['/', '\\']).any(|part| part == "..") {
            "holds a \"..\" part"
        } else if n.starts_with('/') || n.starts_with('.') {
            "starts with \"/\" or \".\""
        } else if n.contains('\\') {
            "holds a backslash (the separator is \"/\")"
        } else {
            continue;
        };
        out.push(format!("{n}: the entry's path {why}: a path in an FMU is relative and inside it"));
    }
    out
}

/// Each model identifier a model description declares (C names only: the
/// others are the model description's problems), with the functions its
/// interfaces need, in order, each once, and the interfaces' elements.
fn identifiers(root: &tree::Node, standard: Standard) -> Vec<(String, Vec<&'static str>, Vec<&'static str>)> {
    let mut out: Vec<(String, Vec<&'static str>, Vec<&'static str>)> = Vec::new();
    // Scheduled Execution's functions are not among those the master calls:
    // its binary is checked for its place, format and length only
    let kinds = [
        ("ModelExchange", Some(Kind::ModelExchange)),
        ("CoSimulation", Some(Kind::CoSimulation)),
        ("ScheduledExecution", None),
    ];
    for (element, kind) in kinds {
        let Some(id) = root.child(element).and_then(|i| i.attr("modelIdentifier")).filter(|id| is_c_identifier(id))
        else {
            continue;
        };
        let required = match (standard, kind) {
            (_, None) => Vec::new(),
            (Standard::Fmi2, Some(kind)) => fmi_import::ffi::fmi2::required(kind),
            (Standard::Fmi3, Some(kind)) => fmi_import::ffi::fmi3::required(kind),
        };
        let i = match out.iter().position(|(known, ..)| known == id) {
            Some(i) => i,
            None => {
                out.push((id.to_string(), Vec::new(), Vec::new()));
                out.len() - 1
            }
        };
        let (_, functions, elements) = &mut out[i];
        functions.extend(required.into_iter().filter(|f| !functions.contains(f)).collect::<Vec<_>>());
        elements.push(element);
    }
    out
}

/// The binaries of every platform folder under `binaries/`, for each
/// interface.
fn binaries_of(zip: &mut zip::ZipArchive<std::fs::File>, names: &[String], root: &tree::Node) -> Vec<String> {
    let fmi3 = root.attr("fmiVersion").is_some_and(|v| v.trim().starts_with('3'));
    let standard = if fmi3 { Standard::Fmi3 } else { Standard::Fmi2 };
    let folders: BTreeSet<&str> = names
        .iter()
        .filter_map(|n| n.strip_prefix("binaries/")?.split_once('/').map(|(folder, _)| folder))
        .filter(|f| !f.is_empty())
        .collect();
    let mut out = Vec::new();
    let identifiers = identifiers(root, standard);
    for folder in folders {
        let platform = binaries::platform(folder);
        if platform.is_some_and(|p| p.standard != standard) {
            let (theirs, ours) = if fmi3 { ("FMI 2.0", "FMI 3.0") } else { ("FMI 3.0", "FMI 2.0") };
            out.push(format!("binaries/{folder}: a platform folder of {theirs}, in an {ours} archive"));
            continue;
        }
        let extension = platform.map_or_else(|| guess_extension(folder), |p| p.extension);
        for (id, required, elements) in &identifiers {
            let binary = format!("binaries/{folder}/{id}.{extension}");
            if let Err(why) = check_binary(zip, &binary, platform, required) {
                let of = elements.iter().map(|e| format!("<{e}>")).collect::<Vec<_>>().join(" and ");
                out.push(format!("{binary}: {why} (the binary of {of})"));
            }
        }
    }
    out
}

/// The library's file name ending in a folder this master does not know.
fn guess_extension(folder: &str) -> &'static str {
    if folder.contains("win") {
        "dll"
    } else if folder.contains("darwin") {
        "dylib"
    } else {
        "so"
    }
}

/// One binary from its headers: there, of its folder's format and
/// architecture (a known folder), whole, exporting `required`.
fn check_binary(
    zip: &mut zip::ZipArchive<std::fs::File>,
    binary: &str,
    platform: Option<&binaries::Platform>,
    required: &[&str],
) -> Result<()> {
    let bytes = read_entry(zip, binary, MAX_BINARY)?.ok_or_else(|| {
        let folder = binary.rsplit_once('/').map_or(binary, |(f, _)| f);
        anyhow!("missing: the archive has {folder}/ without it")
    })?;
    let b: Binary = binaries::inspect(&bytes)?;
    for (slice, size) in b.slices.iter().zip(&b.sizes) {
        if let Some(p) = platform {
            let expected = [Some(p.arch), p.universal_with];
            if slice.format != p.format || !expected.contains(&Some(slice.arch)) {
                return Err(BinaryError::WrongPlatform {
                    folder: p.folder,
                    format: p.format,
                    arch: p.arch,
                    found_format: slice.format,
                    found_arch: slice.arch,
                }
                .into());
            }
        }
        if slice.extent > *size {
            return Err(BinaryError::Truncated { extent: slice.extent, size: *size }.into());
        }
        let missing: Vec<String> =
            required.iter().filter(|f| !slice.exports.contains(**f)).map(|f| f.to_string()).collect();
        if !missing.is_empty() {
            return Err(BinaryError::MissingFunctions(missing).into());
        }
    }
    Ok(())
}
