//! The entries of an FMU archive, each name checked before anything is
//! read or written: relative, no NUL, nothing outside the folder, given
//! once, nothing under a file or a link; a symbolic link only to a place
//! further down the folder. What [`crate::archive`] reads and unpacks.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;

/// The longest target of a symbolic link entry, in bytes.
pub const MAX_LINK_BYTES: u64 = 1024;
/// The most links followed from one name.
pub const MAX_LINK_HOPS: usize = 8;

/// What an entry is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EntryKind {
    File,
    Folder,
    /// A symbolic link, to this target (relative, going down only).
    Link(String),
}

/// One entry of the archive.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its index in the zip file.
    pub index: usize,
    pub kind: EntryKind,
    /// The uncompressed size its header declares.
    pub size: u64,
    /// The owner may execute it (Unix).
    pub executable: bool,
}

/// Why an entry is refused, with its name as the archive gives it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the entry `{entry}`: {why}")]
pub struct EntryFault {
    pub entry: String,
    pub why: String,
}

/// `path` starts at a root (`/`, `\`) or a drive (`C:`).
pub fn is_absolute(path: &str) -> bool {
    let bytes = path.as_bytes();
    path.starts_with(['/', '\\']) || (bytes.len() >= 2 && bytes[1] == b':' && bytes[0].is_ascii_alphabetic())
}

/// `path` (an entry's name, or a path an archive's file names) with `/`
/// between its parts (a `\` is read as one too), `.` and empty parts
/// dropped, a `..` taking the part before it; refused if it is absolute,
/// holds a NUL or leaves the folder.
pub fn normalize(path: &str) -> Result<String, &'static str> {
    if path.contains('\0') {
        return Err("a NUL in the name");
    }
    if is_absolute(path) {
        return Err("an absolute name: it would land outside the folder");
    }
    let path = path.replace('\\', "/");
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err("a name that climbs out of the folder (`..`)");
                }
            }
            p => parts.push(p),
        }
    }
    Ok(parts.join("/"))
}

/// The checked entries of an archive, by normalized name; the folders
/// implied by the names (`a/` of `a/b`) included.
#[derive(Debug, Default)]
pub struct Listing {
    entries: BTreeMap<String, Entry>,
}

fn fault(entry: &str, why: impl Into<String>) -> EntryFault {
    EntryFault { entry: crate::archive::shown(entry), why: why.into() }
}

/// A link's target, checked: relative and going down only, so that it
/// resolves inside the folder whatever the links it passes.
fn link_target(entry: &str, zip: &mut zip::ZipArchive<File>, index: usize, size: u64) -> Result<String, EntryFault> {
    if size > MAX_LINK_BYTES {
        return Err(fault(entry, format!("a symbolic link of {size} bytes, more than the limit {MAX_LINK_BYTES}")));
    }
    let mut target = Vec::new();
    zip.by_index(index)
        .and_then(|f| Ok(f.take(MAX_LINK_BYTES).read_to_end(&mut target)?))
        .map_err(|e| fault(entry, e.to_string()))?;
    let target = String::from_utf8(target).map_err(|_| fault(entry, "a symbolic link to a name that is not UTF-8"))?;
    let down =
        normalize(&target).is_ok_and(|t| !t.is_empty()) && !target.replace('\\', "/").split('/').any(|p| p == "..");
    if !down {
        let why = format!(
            "a symbolic link to `{}`: the master unpacks only links to a place further down the folder",
            crate::archive::shown(&target)
        );
        return Err(fault(entry, why));
    }
    Ok(target.replace('\\', "/"))
}

impl Listing {
    /// Read and check every entry's name (and a link's target).
    pub fn read(zip: &mut zip::ZipArchive<File>) -> Result<Listing, EntryFault> {
        let mut listing = Listing::default();
        for index in 0..zip.len() {
            let (raw, size, mode, dir) = {
                let f = zip.by_index_raw(index).map_err(|e| fault(&format!("#{index}"), e.to_string()))?;
                (f.name().to_string(), f.size(), f.unix_mode().unwrap_or(0), f.is_dir())
            };
            let name = normalize(&raw).map_err(|why| fault(&raw, why))?;
            let link = mode & 0o170_000 == 0o120_000;
            let folder = dir || raw.ends_with('\\') || (!link && mode & 0o170_000 == 0o040_000);
            if name.is_empty() {
                if folder {
                    continue;
                }
                return Err(fault(&raw, "a file without a name"));
            }
            let kind = match (link, folder) {
                (true, _) => EntryKind::Link(link_target(&raw, zip, index, size)?),
                (false, true) => EntryKind::Folder,
                (false, false) => EntryKind::File,
            };
            let entry = Entry { index, kind, size, executable: mode & 0o100 != 0 };
            if let Some(before) = listing.entries.get(&name) {
                if before.kind != EntryKind::Folder || entry.kind != EntryKind::Folder {
                    return Err(fault(&raw, "a second entry of that name"));
                }
            }
            listing.entries.insert(name, entry);
        }
        listing.check_parents()?;
        Ok(listing)
    }

    /// Every entry's parents are folders (given or implied), never a file
    /// or a link: nothing is written through a link.
    fn check_parents(&mut self) -> Result<(), EntryFault> {
        let mut implied = Vec::new();
        for name in self.entries.keys() {
            let mut parent = name.as_str();
            while let Some((p, _)) = parent.rsplit_once('/') {
                parent = p;
                match self.entries.get(parent).map(|e| &e.kind) {
                    Some(EntryKind::Folder) => {}
                    Some(EntryKind::File) => return Err(fault(name, format!("lies under the file `{parent}`"))),
                    Some(EntryKind::Link(_)) => {
                        return Err(fault(name, format!("lies under the symbolic link `{parent}`")));
                    }
                    None => implied.push(parent.to_string()),
                }
            }
        }
        for name in implied {
            self.entries.entry(name).or_insert(Entry {
                index: usize::MAX,
                kind: EntryKind::Folder,
                size: 0,
                executable: false,
            });
        }
        Ok(())
    }

    /// Every entry, by name, in order (a folder before what it holds).
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Entry)> {
        self.entries.iter().map(|(n, e)| (n.as_str(), e))
    }

    /// The entry named `name` (normalized), without following links.
    pub fn get(&self, name: &str) -> Option<&Entry> {
        self.entries.get(name)
    }

    /// The entry `path` names (normalized; outside the folder refused),
    /// links followed: its name and the entry. `None` if the archive holds
    /// none.
    pub fn resolve(&self, path: &str) -> Result<Option<(String, &Entry)>, EntryFault> {
        let mut name = normalize(path).map_err(|why| fault(path, why))?;
        for _ in 0..=MAX_LINK_HOPS {
            let Some(entry) = self.entries.get(&name) else { return Ok(None) };
            let EntryKind::Link(target) = &entry.kind else { return Ok(Some((name, entry))) };
            let parent = name.rsplit_once('/').map_or("", |(p, _)| p);
            // a target goes down from the link's folder: it stays inside
            name = normalize(&format!("{parent}/{target}")).map_err(|why| fault(path, why))?;
        }
        Err(fault(path, format!("more than {MAX_LINK_HOPS} symbolic links to follow")))
    }

    /// The declared size of every file, together.
    pub fn total_size(&self) -> u64 {
        self.entries.values().filter(|e| e.kind == EntryKind::File).map(|e| e.size).fold(0u64, u64::saturating_add)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_normalized_or_refused() {
        assert_eq!(normalize("a/./b//c"), Ok("a/b/c".into()));
        assert_eq!(normalize("a\\b"), Ok("a/b".into()));
        assert_eq!(normalize("a/../b"), Ok("b".into()));
        assert_eq!(normalize("./"), Ok(String::new()));
        for bad in ["../x", "a/../../x", "/etc/passwd", "\\x", "C:/x", "c:x", "a\0b", "..\\..\\x"] {
            assert!(normalize(bad).is_err(), "{bad}");
        }
    }
}
