//! An FMU archive: its entries checked when it is opened ([`Listing`]),
//! read from the zip file on demand (the model description, this
//! machine's binary checked from its headers), and unpacked into a folder
//! of its own only to be loaded. Every path taken from the archive or its
//! model description resolves inside that folder or is refused, and the
//! folder goes when the archive is dropped, and on every other way out of
//! the process ([`remove_all`]).
//!
//! Nothing is read without a limit: the entries' number, names and sizes
//! ([`crate::zipdir`]), what one entry may hold ([`MAX_DESCRIPTION_BYTES`],
//! [`MAX_BINARY_BYTES`]), all of them together ([`MAX_UNPACKED_BYTES`]). An
//! entry holding more than its header declares is refused once it does.

use crate::binaries::{self, BinaryError};
use crate::entries::{is_absolute, normalize, Entry, EntryFault, EntryKind, Listing};
use crate::ffi::{self, Kind, LoadError};
use crate::zipdir::{self, DirectoryFault};
use crate::Standard;
use std::collections::HashSet;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// The largest `modelDescription.xml` read, in bytes (the reader's own
/// limit, `model_description::read::MAX_DOCUMENT_BYTES`, is the same).
pub const MAX_DESCRIPTION_BYTES: u64 = 128 << 20;
/// The largest binary checked from its headers (read into memory), in bytes.
pub const MAX_BINARY_BYTES: u64 = 512 << 20;
/// The most an archive may unpack to, every file together, in bytes.
pub const MAX_UNPACKED_BYTES: u64 = 2 << 30;

/// Why an archive cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("no such FMU file")]
    Missing,
    #[error("not an FMU archive (a zip file): {0}")]
    NotZip(String),
    #[error("{0}")]
    Directory(#[from] DirectoryFault),
    #[error("{0}")]
    Entry(#[from] EntryFault),
    #[error("cannot unpack: {0}")]
    Unpack(String),
    #[error("the archive has no modelDescription.xml")]
    NoModelDescription,
    /// An entry (or all of them) larger than the master reads.
    #[error("{what} is {size} bytes, more than the master's limit {limit}")]
    TooLarge { what: String, size: u64, limit: u64 },
    #[error("the entry `{entry}` is not UTF-8 text (at byte {at})")]
    NotText { entry: String, at: usize },
    /// A name the archive's description gives that is no file of it.
    #[error("the archive has no file `{0}`")]
    NoFile(String),
    #[error("modelIdentifier `{0}` is not a C identifier: it would name a binary outside its platform folder")]
    Identifier(String),
    #[error("no binary for this platform: the archive has no {binary} (it has {})", if .found.is_empty() { "no binaries".to_string() } else { .found.join(", ") })]
    NoBinary { binary: String, found: Vec<String> },
    #[error("{binary}: {error}")]
    Binary { binary: String, error: BinaryError },
    #[error("{binary}: {error}")]
    Load { binary: String, error: LoadError },
}

/// `s` for a message: control characters escaped, cut after 80 characters.
pub(crate) fn shown(s: &str) -> String {
    let cut = s.char_indices().nth(80).map_or(s.len(), |(i, _)| i);
    let mut out: String = s[..cut].chars().flat_map(|c| c.escape_debug().collect::<Vec<_>>()).collect();
    if cut < s.len() {
        out.push_str(&format!("… ({} bytes)", s.len()));
    }
    out
}

/// The unpacked folders alive in this process.
static UNPACKED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Remove every unpacked folder still alive: for the ways out of the
/// process that run no destructors (`exit`, a second Ctrl-C).
pub fn remove_all() {
    let folders = std::mem::take(&mut *UNPACKED.lock().unwrap_or_else(|e| e.into_inner()));
    for f in folders {
        let _ = std::fs::remove_dir_all(f);
    }
}

/// The zip file, and what of it is on disk.
struct Zip {
    zip: zip::ZipArchive<File>,
    /// The entries written into the folder.
    written: HashSet<String>,
    /// Every entry is.
    all: bool,
}

/// An FMU archive, opened.
pub struct Archive {
    path: PathBuf,
    listing: Listing,
    zip: Mutex<Zip>,
    /// The folder it unpacks into, made at the first entry written.
    dir: OnceLock<tempfile::TempDir>,
}

impl Drop for Archive {
    fn drop(&mut self) {
        if let Some(dir) = self.dir.get() {
            UNPACKED.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != dir.path());
        }
    }
}

/// This machine's platform folder, and why there is none (FMI 2.0 names
/// none for aarch64 Linux).
pub fn platform_folder(standard: Standard) -> Result<&'static str, &'static str> {
    let (os, arch) = (std::env::consts::OS, std::env::consts::ARCH);
    match (standard, os, arch) {
        (Standard::Fmi2, "linux", "x86_64") => Ok("linux64"),
        (Standard::Fmi2, "windows", "x86_64") => Ok("win64"),
        (Standard::Fmi2, "macos", _) => Ok("darwin64"),
        (Standard::Fmi2, "linux", "aarch64") => {
            Err("FMI 2.0 names no platform folder for aarch64 Linux (binaries/linux64 is for x86-64): \
             load the archive's FMI 3.0 version, whose binaries/aarch64-linux this machine can load")
        }
        (Standard::Fmi2, ..) => Err("FMI 2.0 names no platform folder for this machine"),
        (Standard::Fmi3, "linux", "x86_64") => Ok("x86_64-linux"),
        (Standard::Fmi3, "linux", "aarch64") => Ok("aarch64-linux"),
        (Standard::Fmi3, "windows", "x86_64") => Ok("x86_64-windows"),
        (Standard::Fmi3, "macos", "x86_64") => Ok("x86_64-darwin"),
        (Standard::Fmi3, "macos", "aarch64") => Ok("aarch64-darwin"),
        (Standard::Fmi3, ..) => Err("this machine's FMI 3.0 platform is not one the master knows"),
    }
}

/// `[A-Za-z_][A-Za-z0-9_]*`, as the standards make a `modelIdentifier`
/// (the model description's reader refuses any other with its place).
fn is_c_identifier(s: &str) -> bool {
    let mut bytes = s.bytes();
    bytes.next().is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

/// The loaded library of an archive, for either standard.
#[derive(Clone)]
pub enum Library {
    Fmi2(Arc<ffi::fmi2::Library>),
    Fmi3(Arc<ffi::fmi3::Library>),
}

/// Read all of `from`, which declares `size` bytes, into `to`; refused
/// once it gives more.
fn copy_declared(name: &str, from: impl Read, size: u64, to: &mut impl std::io::Write) -> Result<(), ArchiveError> {
    let copied = std::io::copy(&mut from.take(size.saturating_add(1)), to)
        .map_err(|e| ArchiveError::Unpack(format!("{}: {e}", shown(name))))?;
    if copied > size {
        return Err(ArchiveError::Unpack(format!(
            "{}: holds more than the {size} bytes its header declares",
            shown(name)
        )));
    }
    Ok(())
}

impl Archive {
    /// Open `path` and check its entries; nothing is unpacked yet.
    pub fn open(path: &Path) -> Result<Archive, ArchiveError> {
        let mut file = File::open(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => ArchiveError::Missing,
            _ => ArchiveError::NotZip(e.to_string()),
        })?;
        if file.metadata().is_ok_and(|m| m.is_dir()) {
            return Err(ArchiveError::NotZip("a folder".into()));
        }
        let declared = zipdir::check(&mut file)?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| ArchiveError::NotZip(e.to_string()))?;
        if declared.is_some_and(|n| n != zip.len() as u64) {
            return Err(ArchiveError::NotZip("two entries have the same name".into()));
        }
        let listing = Listing::read(&mut zip)?;
        let zip = Mutex::new(Zip { zip, written: HashSet::new(), all: false });
        Ok(Archive { path: path.to_path_buf(), listing, zip, dir: OnceLock::new() })
    }

    /// The `.fmu` file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The folder it unpacks into, once an entry was written there
    /// ([`Archive::unpack`], [`Archive::file`], [`Archive::load`]).
    pub fn dir(&self) -> Option<&Path> {
        self.dir.get().map(|d| d.path())
    }

    /// Every entry's name (normalized: `a/b`), a folder before what it holds.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.listing.iter().map(|(n, _)| n)
    }

    /// The archive holds a file (or a link to one) at `path`.
    pub fn holds(&self, path: &str) -> bool {
        matches!(self.listing.resolve(path), Ok(Some((_, e))) if e.kind == EntryKind::File)
    }

    /// The file `path` names (links followed), refused outside the folder.
    fn entry(&self, path: &str) -> Result<(String, &Entry), ArchiveError> {
        match self.listing.resolve(path)? {
            Some((name, e)) if e.kind == EntryKind::File => Ok((name, e)),
            Some((name, _)) => Err(EntryFault { entry: shown(&name), why: "is a folder, not a file".into() }.into()),
            None => Err(ArchiveError::NoFile(shown(path))),
        }
    }

    /// The bytes of the file `path` names, read from the zip file, if it
    /// declares no more than `limit`.
    pub fn read(&self, path: &str, limit: u64) -> Result<Vec<u8>, ArchiveError> {
        let (name, e) = self.entry(path)?;
        if e.size > limit {
            return Err(ArchiveError::TooLarge { what: format!("`{}`", shown(&name)), size: e.size, limit });
        }
        let mut zip = self.zip.lock().unwrap_or_else(|e| e.into_inner());
        let file = zip.zip.by_index(e.index).map_err(|err| ArchiveError::Unpack(format!("{}: {err}", shown(&name))))?;
        // (what the header declares is a hint only: at most 64 MiB ahead)
        let mut bytes = Vec::with_capacity(e.size.min(64 << 20) as usize);
        copy_declared(&name, file, e.size, &mut bytes)?;
        Ok(bytes)
    }

    /// The file `path` names as text (UTF-8), within `limit` bytes.
    pub fn read_text(&self, path: &str, limit: u64) -> Result<String, ArchiveError> {
        String::from_utf8(self.read(path, limit)?)
            .map_err(|e| ArchiveError::NotText { entry: shown(path), at: e.utf8_error().valid_up_to() })
    }

    /// The text of `modelDescription.xml`, read from the zip file.
    pub fn model_description(&self) -> Result<String, ArchiveError> {
        match self.read_text("modelDescription.xml", MAX_DESCRIPTION_BYTES) {
            Err(ArchiveError::NoFile(_)) => Err(ArchiveError::NoModelDescription),
            other => other,
        }
    }

    /// `binaries/<platform>/<identifier>.<so|dll|dylib>` for this machine;
    /// an identifier that is no C identifier is refused.
    pub fn binary_path(&self, standard: Standard, identifier: &str) -> Result<String, ArchiveError> {
        if !is_c_identifier(identifier) {
            return Err(ArchiveError::Identifier(shown(identifier)));
        }
        let folder = platform_folder(standard)
            .map_err(|why| ArchiveError::NoBinary { binary: why.to_string(), found: self.platforms() })?;
        Ok(format!("binaries/{folder}/{identifier}{}", std::env::consts::DLL_SUFFIX))
    }

    /// The platform folders under `binaries/`.
    pub fn platforms(&self) -> Vec<String> {
        self.listing
            .iter()
            .filter(|(n, e)| e.kind == EntryKind::Folder && n.matches('/').count() == 1 && n.starts_with("binaries/"))
            .map(|(n, _)| n.to_string())
            .collect()
    }

    /// The binary of this machine checked from its headers (format,
    /// architecture, every segment within the file, the functions `kind`
    /// needs), read from the zip file into memory, without loading it or
    /// writing it anywhere. Its name in the archive.
    pub fn check_binary(&self, standard: Standard, kind: Kind, identifier: &str) -> Result<String, ArchiveError> {
        let binary = self.binary_path(standard, identifier)?;
        if !self.holds(&binary) {
            return Err(ArchiveError::NoBinary { binary, found: self.platforms() });
        }
        let bytes = self.read(&binary, MAX_BINARY_BYTES)?;
        Self::inspect(standard, kind, &binary, &bytes)?;
        Ok(binary)
    }

    fn inspect(standard: Standard, kind: Kind, binary: &str, bytes: &[u8]) -> Result<(), ArchiveError> {
        let required = match standard {
            Standard::Fmi2 => ffi::fmi2::required(kind),
            Standard::Fmi3 => ffi::fmi3::required(kind),
        };
        binaries::inspect(bytes)
            .and_then(|b| b.check_loadable(&required))
            .map_err(|error| ArchiveError::Binary { binary: binary.to_string(), error })
    }

    /// The folder, made at the first call.
    fn folder(&self) -> Result<&Path, ArchiveError> {
        if let Some(d) = self.dir.get() {
            return Ok(d.path());
        }
        let made = tempfile::Builder::new()
            .prefix("gannet-fmu-")
            .tempdir()
            .map_err(|e| ArchiveError::Unpack(e.to_string()))?;
        UNPACKED.lock().unwrap_or_else(|e| e.into_inner()).push(made.path().to_path_buf());
        // (callers hold the zip's lock: no other folder is being made)
        let _ = self.dir.set(made);
        self.dir.get().map(|d| d.path()).ok_or_else(|| ArchiveError::Unpack("no folder".into()))
    }

    /// Write the entry `name` into the folder (its parents are folders,
    /// never links: [`Listing`] refuses an entry under a link or a file).
    fn write(&self, zip: &mut Zip, name: &str, e: &Entry) -> Result<(), ArchiveError> {
        if zip.written.contains(name) {
            return Ok(());
        }
        let dir = self.folder()?;
        let to = dir.join(name);
        let failed = |err: std::io::Error| ArchiveError::Unpack(format!("{}: {err}", shown(name)));
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(failed)?;
        }
        match &e.kind {
            EntryKind::Folder => std::fs::create_dir_all(&to).map_err(failed)?,
            EntryKind::File => {
                let mut out = std::fs::OpenOptions::new().write(true).create_new(true).open(&to).map_err(failed)?;
                let from =
                    zip.zip.by_index(e.index).map_err(|err| ArchiveError::Unpack(format!("{}: {err}", shown(name))))?;
                copy_declared(name, from, e.size, &mut out)?;
                #[cfg(unix)]
                if e.executable {
                    use std::os::unix::fs::PermissionsExt;
                    std::fs::set_permissions(&to, std::fs::Permissions::from_mode(0o755)).map_err(failed)?;
                }
            }
            #[cfg(unix)]
            EntryKind::Link(target) => std::os::unix::fs::symlink(target, &to).map_err(failed)?,
            #[cfg(not(unix))]
            EntryKind::Link(_) => {
                return Err(ArchiveError::Unpack(format!("{}: symbolic links are unpacked on Unix only", shown(name))))
            }
        }
        zip.written.insert(name.to_string());
        Ok(())
    }

    /// Unpack every entry into the folder (once), if they declare no more
    /// than [`MAX_UNPACKED_BYTES`] together. The folder.
    pub fn unpack(&self) -> Result<&Path, ArchiveError> {
        let mut zip = self.zip.lock().unwrap_or_else(|e| e.into_inner());
        if !zip.all {
            let size = self.listing.total_size();
            if size > MAX_UNPACKED_BYTES {
                let what = "the archive's content".to_string();
                return Err(ArchiveError::TooLarge { what, size, limit: MAX_UNPACKED_BYTES });
            }
            self.folder()?;
            for (name, e) in self.listing.iter() {
                self.write(&mut zip, name, e)?;
            }
            zip.all = true;
        }
        self.folder()
    }

    /// The path in the folder of the file `path` names (a name in the
    /// archive, or a path its files give, relative to its root): refused if
    /// it leaves the folder or the archive holds no such file. Only that
    /// file (and a link's target) is unpacked, if the archive is not yet.
    pub fn file(&self, path: &str) -> Result<PathBuf, ArchiveError> {
        let (name, e) = self.entry(path)?;
        if e.size > MAX_UNPACKED_BYTES {
            let what = format!("`{}`", shown(&name));
            return Err(ArchiveError::TooLarge { what, size: e.size, limit: MAX_UNPACKED_BYTES });
        }
        let mut zip = self.zip.lock().unwrap_or_else(|e| e.into_inner());
        self.write(&mut zip, &name, e)?;
        let dir = self.folder()?;
        let full = dir.join(&name);
        // the name went through no link, and no link leaves the folder:
        // checked once more on the disk
        let inside = match (full.canonicalize(), dir.canonicalize()) {
            (Ok(f), Ok(d)) => f.starts_with(d),
            _ => false,
        };
        if !inside {
            return Err(EntryFault { entry: shown(path), why: "resolves outside the unpacked folder".into() }.into());
        }
        Ok(full)
    }

    /// Unpack the archive ([`Archive::unpack`]), check this machine's
    /// binary (as [`Archive::check_binary`]), then load it.
    pub fn load(&self, standard: Standard, kind: Kind, identifier: &str) -> Result<Library, ArchiveError> {
        let binary = self.binary_path(standard, identifier)?;
        if !self.holds(&binary) {
            return Err(ArchiveError::NoBinary { binary, found: self.platforms() });
        }
        let (_, e) = self.entry(&binary)?;
        if e.size > MAX_BINARY_BYTES {
            let what = format!("`{binary}`");
            return Err(ArchiveError::TooLarge { what, size: e.size, limit: MAX_BINARY_BYTES });
        }
        self.unpack()?;
        let full = self.file(&binary)?;
        let bytes = std::fs::read(&full).map_err(|e| ArchiveError::Unpack(format!("{binary}: {e}")))?;
        Self::inspect(standard, kind, &binary, &bytes)?;
        let failed = |error| ArchiveError::Load { binary: binary.clone(), error };
        Ok(match standard {
            Standard::Fmi2 => Library::Fmi2(ffi::fmi2::Library::load(&full, kind).map_err(failed)?),
            Standard::Fmi3 => Library::Fmi3(ffi::fmi3::Library::load(&full, kind).map_err(failed)?),
        })
    }

    /// The `resources` folder of the unpacked archive (before it is
    /// unpacked: where it will be).
    fn resources(&self) -> PathBuf {
        match self.dir() {
            Some(d) => d.join("resources"),
            None => PathBuf::from("resources"),
        }
    }

    /// FMI 2.0's `fmuResourceLocation`: the `resources` folder as a file
    /// URI, percent-encoded, with its trailing slash (once unpacked).
    pub fn resource_uri(&self) -> String {
        let dir = std::path::absolute(self.resources()).unwrap_or_else(|_| self.resources());
        url::Url::from_directory_path(&dir)
            .map(|u| u.to_string())
            .unwrap_or_else(|()| format!("file://{}/", dir.display()))
    }

    /// FMI 3.0's `resourcePath`: the absolute path of the `resources`
    /// folder, ending with the separator (once unpacked).
    pub fn resource_path(&self) -> String {
        let dir = std::path::absolute(self.resources()).unwrap_or_else(|_| self.resources());
        format!("{}{}", dir.display(), std::path::MAIN_SEPARATOR)
    }
}

/// `path`, which a file in the archive's `folder` gives, as a name in the
/// archive (`a/../b` is `b`): refused if it is absolute, holds a NUL or
/// leaves the archive's root.
pub fn archive_path(folder: &str, path: &str) -> Result<String, EntryFault> {
    let refused = |why: &str| EntryFault { entry: shown(path), why: why.to_string() };
    if is_absolute(path) {
        return Err(refused("an absolute name: it would land outside the folder"));
    }
    normalize(&format!("{folder}/{path}")).map_err(refused)
}
