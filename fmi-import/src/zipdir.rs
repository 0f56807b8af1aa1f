//! A first look at a zip file's central directory, before the zip crate
//! reads it: how many entries it declares and how large it is, and a name
//! given to two entries.
//!
//! Written by hand because the zip crate (2.x and 8.x alike) keeps one
//! entry per name, silently dropping an earlier entry of the same name,
//! and reads the whole directory into memory before it can be counted. The
//! look is lenient: a structure it cannot follow is left for the zip crate
//! to refuse, so that it refuses nothing the zip crate would read, but
//! for a count, a size or a repeated name beyond the limits below.

use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};

/// The most entries an archive may have.
pub const MAX_ENTRIES: u64 = 100_000;
/// The largest central directory read, in bytes.
pub const MAX_DIRECTORY_BYTES: u64 = 64 << 20;
/// The longest entry name, in bytes.
pub const MAX_ENTRY_NAME_BYTES: usize = 1024;

/// What the directory refuses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DirectoryFault {
    #[error("the archive declares {0} entries, more than the master's limit {MAX_ENTRIES}")]
    Entries(u64),
    #[error("the archive's central directory is {0} bytes, more than the master's limit {MAX_DIRECTORY_BYTES}")]
    Size(u64),
    #[error("an entry name of {0} bytes, more than the master's limit {MAX_ENTRY_NAME_BYTES}")]
    Name(usize),
    #[error("two entries are named `{0}`, with different contents")]
    Repeated(String),
}

fn u16_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at + 2).map(|s| u64::from(u16::from_le_bytes([s[0], s[1]])))
}

fn u32_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at + 4).map(|s| u64::from(u32::from_le_bytes([s[0], s[1], s[2], s[3]])))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at + 8).and_then(|s| s.try_into().ok()).map(u64::from_le_bytes)
}

fn read_at<R: Read + Seek>(r: &mut R, at: u64, len: u64) -> Option<Vec<u8>> {
    r.seek(SeekFrom::Start(at)).ok()?;
    let mut buf = Vec::new();
    r.take(len).read_to_end(&mut buf).ok()?;
    (buf.len() as u64 == len).then_some(buf)
}

/// The declared number of entries, the directory's size and where it ends
/// (the start of the end records), from the end of central directory
/// record and its zip64 form; `None` where they cannot be found.
fn end_records<R: Read + Seek>(r: &mut R) -> Option<(u64, u64, u64)> {
    let len = r.seek(SeekFrom::End(0)).ok()?;
    let tail_len = len.min(22 + 65_535);
    let tail = read_at(r, len - tail_len, tail_len)?;
    let at = (0..tail.len().saturating_sub(21)).rev().find(|&i| tail[i..].starts_with(b"PK\x05\x06"))?;
    let eocd = len - tail_len + at as u64;
    let (entries, size) = (u16_at(&tail, at + 10)?, u32_at(&tail, at + 12)?);
    if entries != 0xFFFF && size != 0xFFFF_FFFF && u32_at(&tail, at + 16)? != 0xFFFF_FFFF {
        return Some((entries, size, eocd));
    }
    // zip64: the locator just before, then the record it points to
    let locator = read_at(r, eocd.checked_sub(20)?, 20)?;
    if !locator.starts_with(b"PK\x06\x07") {
        return Some((entries, size, eocd));
    }
    let record_at = u64_at(&locator, 8)?;
    let record = read_at(r, record_at, 56)?;
    if !record.starts_with(b"PK\x06\x06") {
        return None;
    }
    Some((u64_at(&record, 32)?, u64_at(&record, 40)?, record_at))
}

/// Look at the directory of `r`: its declared entries and size within the
/// limits, each name within its limit and given once, or again only as a
/// copy: the same CRC-32 and sizes (some zip writers, e.g. the one the
/// Reference FMUs' build uses for `Roberts.fmu`, repeat a folder's
/// entries; fmpy and fmusim read such an archive, and so does the master,
/// whose one zip reader keeps one of the copies). `Ok(None)` when the
/// directory cannot be followed (the zip crate will say why); else the
/// number of distinct names, what the zip crate counts.
pub fn check<R: Read + Seek>(r: &mut R) -> Result<Option<u64>, DirectoryFault> {
    let Some((entries, size, end)) = end_records(r) else { return Ok(None) };
    if entries > MAX_ENTRIES {
        return Err(DirectoryFault::Entries(entries));
    }
    if size > MAX_DIRECTORY_BYTES {
        return Err(DirectoryFault::Size(size));
    }
    // the directory ends where the end records start (data prepended to
    // the archive moves both)
    let Some(directory) = end.checked_sub(size).and_then(|start| read_at(r, start, size)) else { return Ok(None) };
    // each name with its CRC-32, compressed and uncompressed size
    let mut names: HashMap<&[u8], &[u8]> = HashMap::new();
    let mut at = 0usize;
    let mut count = 0u64;
    while at < directory.len() {
        if !directory[at..].starts_with(b"PK\x01\x02") {
            return Ok(None);
        }
        let (Some(name), Some(extra), Some(comment)) =
            (u16_at(&directory, at + 28), u16_at(&directory, at + 30), u16_at(&directory, at + 32))
        else {
            return Ok(None);
        };
        let name = name as usize;
        if name > MAX_ENTRY_NAME_BYTES {
            return Err(DirectoryFault::Name(name));
        }
        let (Some(raw), Some(sums)) = (directory.get(at + 46..at + 46 + name), directory.get(at + 16..at + 28)) else {
            return Ok(None);
        };
        if names.insert(raw, sums).is_some_and(|first| first != sums) {
            return Err(DirectoryFault::Repeated(String::from_utf8_lossy(raw).into_owned()));
        }
        at += 46 + name + extra as usize + comment as usize;
        count += 1;
    }
    Ok((count == entries).then_some(names.len() as u64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Cursor, Write};

    fn zip_of(names: &[&str]) -> Vec<u8> {
        let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (*n, &b"x"[..])).collect();
        zip_of_contents(&entries)
    }

    fn zip_of_contents(entries: &[(&str, &[u8])]) -> Vec<u8> {
        let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
        for (n, bytes) in entries {
            w.start_file(*n, zip::write::SimpleFileOptions::default()).unwrap();
            w.write_all(bytes).unwrap();
        }
        w.finish().unwrap().into_inner()
    }

    /// `bytes` with every `from` replaced by `to` (of the same length).
    fn replaced(bytes: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
        let mut out = bytes.to_vec();
        let hits: Vec<usize> =
            bytes.windows(from.len()).enumerate().filter(|(_, w)| *w == from).map(|(i, _)| i).collect();
        for i in hits {
            out[i..i + to.len()].copy_from_slice(to);
        }
        out
    }

    #[test]
    fn the_directory_is_counted_and_a_repeated_name_found() {
        let bytes = zip_of(&["first.txt", "b/c", "other.txt"]);
        assert_eq!(check(&mut Cursor::new(&bytes)), Ok(Some(3)));
        // the writer refuses a repeated name: rename an entry in place
        let twice = replaced(&bytes, b"other.txt", b"first.txt");
        // the same bytes under the name: a copy, counted once
        assert_eq!(check(&mut Cursor::new(&twice)), Ok(Some(2)));
        let other = zip_of_contents(&[("first.txt", b"x"), ("b/c", b"x"), ("other.txt", b"y")]);
        let twice = replaced(&other, b"other.txt", b"first.txt");
        assert_eq!(check(&mut Cursor::new(&twice)), Err(DirectoryFault::Repeated("first.txt".into())));
        // which the zip crate reads as two entries, not three
        assert_eq!(zip::ZipArchive::new(Cursor::new(&twice)).unwrap().len(), 2);
        assert_eq!(check(&mut Cursor::new(b"not a zip".to_vec())), Ok(None));
        assert_eq!(check(&mut Cursor::new(&bytes[..bytes.len() - 30])), Ok(None));
    }
}
