//! macOS: Mach-O headers (the export trie, LC_LOAD_DYLIB, the minimum
//! macOS, the install name) and the code signature, checked as the kernel
//! checks it when it pages the library in: every page's SHA-256 against
//! the CodeDirectory. macOS kills a process that loads an arm64 library
//! without a valid signature; an ad-hoc one (zig's linker writes it) is
//! enough. No crate verifies a signature without signing anew (rcodesign
//! does both, at several minutes of build), so the few big-endian structs
//! of Apple's `cs_blobs.h` are read here by hand.

use super::{Arch, BinaryError, BinaryInfo, Format, MACOS_FLOOR_AARCH64, MACOS_FLOOR_X86_64, MACOS_LIBRARIES};
use goblin::mach::load_command::CommandVariant;
use goblin::mach::{MachO, MultiArch, SingleArch};
use std::fmt;

/// A macOS version X.Y.Z (Mach-O encodes it as nibbles xxxx.yy.zz).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct MacOsVersion(pub u32, pub u32, pub u32);

impl MacOsVersion {
    fn decode(v: u32) -> Self {
        MacOsVersion(v >> 16, (v >> 8) & 0xff, v & 0xff)
    }
}

impl fmt::Display for MacOsVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.2 {
            0 => write!(f, "{}.{}", self.0, self.1),
            z => write!(f, "{}.{}.{z}", self.0, self.1),
        }
    }
}

/// What the code signature (LC_CODE_SIGNATURE) holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Signature {
    Missing,
    /// Every page's hash matches; `ad_hoc` without a certificate.
    Valid {
        pages: usize,
        ad_hoc: bool,
    },
    Invalid(SignatureFault),
}

/// Why an embedded code signature is not valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SignatureFault {
    #[error("the signature lies beyond the end of the file")]
    BeyondEnd,
    #[error("the signature is truncated")]
    Truncated,
    #[error("no embedded-signature superblob")]
    NoSuperblob,
    #[error("no CodeDirectory")]
    NoCodeDirectory,
    #[error("the CodeDirectory has a wrong magic")]
    WrongMagic,
    /// Page hashes of another kind or size than SHA-256's 32 bytes.
    #[error("hash type {hash_type} (size {hash_size}), not SHA-256")]
    HashType { hash_type: u8, hash_size: usize },
    /// The signed range is not the code before the signature.
    #[error("it covers {covers} bytes, but the code ends at {code_end}")]
    Coverage { covers: usize, code_end: usize },
    #[error("{hashes} page hashes for {pages} pages")]
    PageCount { hashes: usize, pages: usize },
    /// A page of code whose SHA-256 is not the one recorded: the binary
    /// changed after it was signed.
    #[error("page {page} (bytes {start}..{end}) does not match its hash")]
    PageHash { page: usize, start: usize, end: usize },
}

/// The Mach-O parts of a slice's description.
#[derive(Debug, Clone)]
pub struct MacInfo {
    /// From LC_BUILD_VERSION (platform macOS) or LC_VERSION_MIN_MACOSX.
    pub min_macos: Option<MacOsVersion>,
    /// LC_ID_DYLIB: the name a loader records for the library.
    pub install_name: Option<String>,
    pub signature: Signature,
}

impl MacInfo {
    pub(super) fn summary(&self) -> String {
        let mut s = String::new();
        if let Some(v) = self.min_macos {
            s.push_str(&format!(", needs macOS ≥ {v}"));
        }
        if let Some(n) = &self.install_name {
            s.push_str(&format!(", install name {n}"));
        }
        s.push_str(match &self.signature {
            Signature::Missing => ", unsigned",
            Signature::Valid { ad_hoc: true, .. } => ", ad-hoc signed",
            Signature::Valid { ad_hoc: false, .. } => ", signed",
            Signature::Invalid(_) => ", invalid signature",
        });
        s
    }
}

const LC_BUILD_VERSION_PLATFORM_MACOS: u32 = 1;

/// One thin Mach-O; `bytes` is the slice's own bytes (offsets in its load
/// commands count from its start).
pub(super) fn info(m: &MachO, bytes: &[u8]) -> Result<BinaryInfo, BinaryError> {
    use goblin::mach::constants::cputype::{CPU_TYPE_ARM64, CPU_TYPE_X86_64};
    let arch = match m.header.cputype {
        CPU_TYPE_X86_64 => Arch::X86_64,
        CPU_TYPE_ARM64 => Arch::Aarch64,
        _ => Arch::Other,
    };
    let exports = m
        .exports()
        .map_err(|e| BinaryError::Unreadable(e.to_string()))?
        .into_iter()
        .map(|e| e.name.strip_prefix('_').unwrap_or(&e.name).to_string())
        .collect();
    let mut min_macos = None;
    let mut signature = Signature::Missing;
    for lc in &m.load_commands {
        match &lc.command {
            CommandVariant::BuildVersion(b) if b.platform == LC_BUILD_VERSION_PLATFORM_MACOS => {
                min_macos = Some(MacOsVersion::decode(b.minos))
            }
            CommandVariant::VersionMinMacosx(v) => min_macos = Some(MacOsVersion::decode(v.version)),
            CommandVariant::CodeSignature(c) => {
                signature = verify_signature(bytes, c.dataoff as usize, c.datasize as usize)
            }
            _ => {}
        }
    }
    Ok(BinaryInfo {
        format: Format::MachO,
        arch,
        exports,
        // goblin lists the library itself first, as "self"
        needed: m.libs.iter().skip(1).map(|s| s.to_string()).collect(),
        glibc: None,
        mac: Some(MacInfo { min_macos, install_name: m.name.map(str::to_string), signature }),
        extent: m.segments.iter().map(|s| s.fileoff.saturating_add(s.filesize)).max().unwrap_or(0),
    })
}

/// Every slice of a universal Mach-O, and each slice's byte length.
pub(super) fn fat_info(fat: &MultiArch, bytes: &[u8]) -> Result<(Vec<BinaryInfo>, Vec<u64>), BinaryError> {
    let unreadable = |e: goblin::error::Error| BinaryError::Unreadable(e.to_string());
    let arches = fat.arches().map_err(unreadable)?;
    let (mut slices, mut sizes) = (Vec::new(), Vec::new());
    for (i, arch) in arches.iter().enumerate() {
        let slice = arch.slice(bytes);
        if slice.is_empty() {
            return Err(BinaryError::Unreadable(format!("slice {i} lies beyond the end of the file")));
        }
        match fat.get(i).map_err(unreadable)? {
            SingleArch::MachO(m) => slices.push(info(&m, slice)?),
            SingleArch::Archive(_) => return Err(BinaryError::Unreadable(format!("slice {i} is a static archive"))),
        }
        sizes.push(slice.len() as u64);
    }
    Ok((slices, sizes))
}

pub(super) fn check(info: &BinaryInfo) -> Result<(), BinaryError> {
    let extra: Vec<String> = info.needed.iter().filter(|l| !MACOS_LIBRARIES.contains(&l.as_str())).cloned().collect();
    if !extra.is_empty() {
        return Err(BinaryError::MacLibraries(extra));
    }
    let Some(mac) = &info.mac else { return Ok(()) };
    let arch = info.arch;
    let floor = if arch == Arch::Aarch64 { MACOS_FLOOR_AARCH64 } else { MACOS_FLOOR_X86_64 };
    match mac.min_macos {
        None => return Err(BinaryError::NoMinimumMacOs { arch }),
        Some(found) if found > floor => return Err(BinaryError::MacOsTooNew { arch, found, floor }),
        Some(_) => {}
    }
    if let Some(name) = mac.install_name.as_ref().filter(|n| n.starts_with('/')) {
        return Err(BinaryError::InstallName { arch, name: name.clone() });
    }
    match &mac.signature {
        Signature::Missing if arch == Arch::Aarch64 => Err(BinaryError::Unsigned { arch }),
        Signature::Invalid(reason) => Err(BinaryError::BadSignature { arch, reason: reason.clone() }),
        _ => Ok(()),
    }
}

// cs_blobs.h
const CSMAGIC_EMBEDDED_SIGNATURE: u32 = 0xfade_0cc0;
const CSMAGIC_CODEDIRECTORY: u32 = 0xfade_0c02;
const CSSLOT_CODEDIRECTORY: u32 = 0;
const CSSLOT_SIGNATURESLOT: u32 = 0x10000;
const CS_ADHOC: u32 = 0x2;
const CS_HASHTYPE_SHA256: u8 = 2;

fn be32(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4).map(|s| u32::from_be_bytes([s[0], s[1], s[2], s[3]]))
}

/// The embedded signature at `bytes[off..off + size]`: its CodeDirectory's
/// hash of every page up to the signature itself.
fn verify_signature(bytes: &[u8], off: usize, size: usize) -> Signature {
    match check_code_directory(bytes, off, size) {
        Ok(s) => s,
        Err(reason) => Signature::Invalid(reason),
    }
}

fn check_code_directory(bytes: &[u8], off: usize, size: usize) -> Result<Signature, SignatureFault> {
    use sha2::{Digest, Sha256};
    let blob = bytes.get(off..off.saturating_add(size)).ok_or(SignatureFault::BeyondEnd)?;
    if be32(blob, 0) != Some(CSMAGIC_EMBEDDED_SIGNATURE) {
        return Err(SignatureFault::NoSuperblob);
    }
    let count = be32(blob, 8).ok_or(SignatureFault::Truncated)? as usize;
    let mut directory = None;
    let mut certificate = false;
    for i in 0..count.min(64) {
        let kind = be32(blob, 12 + 8 * i).ok_or(SignatureFault::Truncated)?;
        let at = be32(blob, 16 + 8 * i).ok_or(SignatureFault::Truncated)? as usize;
        match kind {
            CSSLOT_CODEDIRECTORY => directory = Some(at),
            // an empty CMS wrapper is what an ad-hoc signature carries
            CSSLOT_SIGNATURESLOT => certificate = be32(blob, at + 4).is_some_and(|len| len > 8),
            _ => {}
        }
    }
    let cd = &blob[directory.ok_or(SignatureFault::NoCodeDirectory)?..];
    if be32(cd, 0) != Some(CSMAGIC_CODEDIRECTORY) {
        return Err(SignatureFault::WrongMagic);
    }
    let flags = be32(cd, 12).ok_or(SignatureFault::Truncated)?;
    let hash_offset = be32(cd, 16).ok_or(SignatureFault::Truncated)? as usize;
    let code_slots = be32(cd, 28).ok_or(SignatureFault::Truncated)? as usize;
    let code_limit = be32(cd, 32).ok_or(SignatureFault::Truncated)? as usize;
    let (hash_size, hash_type, page_log2) = match cd.get(36..40) {
        Some(h) => (h[0] as usize, h[1], h[3]),
        None => return Err(SignatureFault::Truncated),
    };
    if hash_type != CS_HASHTYPE_SHA256 || hash_size != 32 {
        return Err(SignatureFault::HashType { hash_type, hash_size });
    }
    if code_limit != off {
        return Err(SignatureFault::Coverage { covers: code_limit, code_end: off });
    }
    let page = if page_log2 == 0 { code_limit.max(1) } else { 1usize << page_log2 };
    if code_slots != code_limit.div_ceil(page) {
        return Err(SignatureFault::PageCount { hashes: code_slots, pages: code_limit.div_ceil(page) });
    }
    for (i, chunk) in bytes[..code_limit].chunks(page).enumerate() {
        let at = hash_offset + i * hash_size;
        let stored = cd.get(at..at + hash_size).ok_or(SignatureFault::Truncated)?;
        if Sha256::digest(chunk)[..] != *stored {
            return Err(SignatureFault::PageHash { page: i, start: i * page, end: i * page + chunk.len() });
        }
    }
    Ok(Signature::Valid { pages: code_slots, ad_hoc: flags & CS_ADHOC != 0 && !certificate })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_decode_from_nibbles() {
        assert_eq!(MacOsVersion::decode(0x000b_0000), MacOsVersion(11, 0, 0));
        assert_eq!(MacOsVersion::decode(0x000a_0c00), MacOsVersion(10, 12, 0));
        assert_eq!(MacOsVersion::decode(0x000f_0000).to_string(), "15.0");
        assert!(MacOsVersion(10, 12, 0) < MacOsVersion(11, 0, 0));
    }

    #[test]
    fn a_blob_that_is_not_a_signature_is_invalid() {
        let bytes = vec![0u8; 64];
        assert_eq!(verify_signature(&bytes, 32, 32), Signature::Invalid(SignatureFault::NoSuperblob));
        assert_eq!(verify_signature(&bytes, 48, 32), Signature::Invalid(SignatureFault::BeyondEnd));
        assert_eq!(SignatureFault::BeyondEnd.to_string(), "the signature lies beyond the end of the file");
    }
}
