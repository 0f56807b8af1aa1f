//! What a shared library is, read from its own headers with goblin: file
//! format and architecture, the functions it exports, and for ELF the glibc
//! symbol versions and the libraries it needs. Every binary is checked
//! against its platform folder before it goes into an archive.

use crate::Standard;
use std::collections::BTreeSet;
use std::fmt;

/// The oldest glibc our Linux binaries must load on (manylinux2014).
pub const GLIBC_FLOOR: GlibcVersion = GlibcVersion(2, 17);

/// The only libraries a Linux binary may need: glibc's own parts and the
/// loader (no libgcc_s, no libstdc++), as manylinux2014 allows.
pub const LINUX_LIBRARIES: &[&str] = &[
    "libc.so.6",
    "libm.so.6",
    "libdl.so.2",
    "libpthread.so.0",
    "librt.so.1",
    "ld-linux-x86-64.so.2",
    "ld-linux-aarch64.so.1",
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Elf,
    Pe,
    MachO,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Elf => "ELF",
            Format::Pe => "PE (Windows DLL)",
            Format::MachO => "Mach-O",
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arch {
    X86_64,
    Aarch64,
    Other,
}

impl fmt::Display for Arch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Arch::X86_64 => "x86-64",
            Arch::Aarch64 => "aarch64",
            Arch::Other => "another architecture",
        })
    }
}

/// A `GLIBC_x.y` symbol version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct GlibcVersion(pub u32, pub u32);

impl GlibcVersion {
    fn parse(s: &str) -> Option<Self> {
        let mut it = s.strip_prefix("GLIBC_")?.split('.');
        let major = it.next()?.parse().ok()?;
        let minor = it.next().map_or(Some(0), |m| m.parse().ok())?;
        Some(GlibcVersion(major, minor))
    }
}

impl fmt::Display for GlibcVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.0, self.1)
    }
}

/// What a shared library says of itself.
#[derive(Debug, Clone)]
pub struct BinaryInfo {
    pub format: Format,
    pub arch: Arch,
    /// Exported function names (Mach-O's leading underscore removed).
    pub exports: BTreeSet<String>,
    /// ELF: the libraries in DT_NEEDED.
    pub needed: Vec<String>,
    /// ELF: the newest `GLIBC_x.y` among the symbol versions it needs.
    pub glibc: Option<GlibcVersion>,
}

/// A platform folder under `binaries/`, and what may live in it.
#[derive(Debug, Clone, Copy)]
pub struct Platform {
    pub folder: &'static str,
    pub standard: Standard,
    pub format: Format,
    pub arch: Arch,
    pub extension: &'static str,
}

const fn p(folder: &'static str, standard: Standard, format: Format, arch: Arch, extension: &'static str) -> Platform {
    Platform { folder, standard, format, arch, extension }
}

/// The platform folders of FMI 2.0 (section 2.3) and the FMI 3.0 platform
/// tuples (section 2.5.1.1) that we know how to check.
pub const PLATFORMS: &[Platform] = &[
    p("linux64", Standard::Fmi2, Format::Elf, Arch::X86_64, "so"),
    p("win64", Standard::Fmi2, Format::Pe, Arch::X86_64, "dll"),
    p("darwin64", Standard::Fmi2, Format::MachO, Arch::X86_64, "dylib"),
    p("x86_64-linux", Standard::Fmi3, Format::Elf, Arch::X86_64, "so"),
    p("aarch64-linux", Standard::Fmi3, Format::Elf, Arch::Aarch64, "so"),
    p("x86_64-windows", Standard::Fmi3, Format::Pe, Arch::X86_64, "dll"),
    p("x86_64-darwin", Standard::Fmi3, Format::MachO, Arch::X86_64, "dylib"),
    p("aarch64-darwin", Standard::Fmi3, Format::MachO, Arch::Aarch64, "dylib"),
];

pub fn platform(folder: &str) -> Option<&'static Platform> {
    PLATFORMS.iter().find(|p| p.folder == folder)
}

#[derive(Debug, thiserror::Error)]
pub enum BinaryError {
    #[error("not a shared library goblin can read: {0}")]
    Unreadable(String),
    #[error("a universal (fat) Mach-O: merge one architecture per platform folder (`lipo -thin`)")]
    FatMachO,
    #[error("{found_format} {found_arch} binary, but binaries/{folder} holds {format} {arch} libraries")]
    WrongPlatform { folder: &'static str, format: Format, arch: Arch, found_format: Format, found_arch: Arch },
    #[error("lacks {} of the FMI functions the archive's standard needs: {}", .0.len(), .0.join(", "))]
    MissingFunctions(Vec<String>),
    #[error("needs GLIBC_{found}, newer than the floor GLIBC_{GLIBC_FLOOR}")]
    GlibcTooNew { found: GlibcVersion },
    #[error("needs {}, beyond glibc and the loader (allowed: {})", .0.join(", "), LINUX_LIBRARIES.join(", "))]
    ExtraLibraries(Vec<String>),
}

/// Read a shared library's headers.
pub fn inspect(bytes: &[u8]) -> Result<BinaryInfo, BinaryError> {
    use goblin::Object;
    match Object::parse(bytes).map_err(|e| BinaryError::Unreadable(e.to_string()))? {
        Object::Elf(elf) => Ok(elf_info(&elf)),
        Object::PE(pe) => {
            let arch = match pe.header.coff_header.machine {
                goblin::pe::header::COFF_MACHINE_X86_64 => Arch::X86_64,
                goblin::pe::header::COFF_MACHINE_ARM64 => Arch::Aarch64,
                _ => Arch::Other,
            };
            let exports = pe.exports.iter().filter_map(|e| e.name.map(str::to_string)).collect();
            Ok(BinaryInfo { format: Format::Pe, arch, exports, needed: Vec::new(), glibc: None })
        }
        Object::Mach(goblin::mach::Mach::Binary(m)) => {
            let arch = match m.header.cputype {
                goblin::mach::constants::cputype::CPU_TYPE_X86_64 => Arch::X86_64,
                goblin::mach::constants::cputype::CPU_TYPE_ARM64 => Arch::Aarch64,
                _ => Arch::Other,
            };
            let exports = m
                .exports()
                .map_err(|e| BinaryError::Unreadable(e.to_string()))?
                .into_iter()
                .map(|e| e.name.strip_prefix('_').unwrap_or(&e.name).to_string())
                .collect();
            Ok(BinaryInfo { format: Format::MachO, arch, exports, needed: Vec::new(), glibc: None })
        }
        Object::Mach(goblin::mach::Mach::Fat(_)) => Err(BinaryError::FatMachO),
        _ => Err(BinaryError::Unreadable("neither ELF, PE nor Mach-O".into())),
    }
}

fn elf_info(elf: &goblin::elf::Elf) -> BinaryInfo {
    use goblin::elf::{header, section_header::SHN_UNDEF, sym};
    let arch = match elf.header.e_machine {
        header::EM_X86_64 => Arch::X86_64,
        header::EM_AARCH64 => Arch::Aarch64,
        _ => Arch::Other,
    };
    let exports = elf
        .dynsyms
        .iter()
        .filter(|s| s.st_type() == sym::STT_FUNC && s.st_bind() == sym::STB_GLOBAL && s.st_shndx != SHN_UNDEF as usize)
        .filter_map(|s| elf.dynstrtab.get_at(s.st_name).map(str::to_string))
        .collect();
    let glibc = elf
        .verneed
        .iter()
        .flat_map(|section| section.iter())
        .flat_map(|need| need.iter().collect::<Vec<_>>())
        .filter_map(|aux| elf.dynstrtab.get_at(aux.vna_name).and_then(GlibcVersion::parse))
        .max();
    BinaryInfo {
        format: Format::Elf,
        arch,
        exports,
        needed: elf.libraries.iter().map(|s| s.to_string()).collect(),
        glibc,
    }
}

/// The FMI functions of a standard among a binary's exports.
pub fn fmi_functions(info: &BinaryInfo, standard: Standard) -> BTreeSet<String> {
    info.exports.iter().filter(|n| n.starts_with(standard.function_prefix())).cloned().collect()
}

impl BinaryInfo {
    /// Check that the binary belongs in `platform`'s folder and exports
    /// every function of `required`; Linux binaries also keep to the glibc
    /// floor and to glibc's libraries.
    pub fn check(&self, platform: &Platform, required: &BTreeSet<String>) -> Result<(), BinaryError> {
        if (self.format, self.arch) != (platform.format, platform.arch) {
            return Err(BinaryError::WrongPlatform {
                folder: platform.folder,
                format: platform.format,
                arch: platform.arch,
                found_format: self.format,
                found_arch: self.arch,
            });
        }
        let missing: Vec<String> = required.difference(&self.exports).cloned().collect();
        if !missing.is_empty() {
            return Err(BinaryError::MissingFunctions(missing));
        }
        if self.format == Format::Elf {
            if let Some(found) = self.glibc.filter(|v| *v > GLIBC_FLOOR) {
                return Err(BinaryError::GlibcTooNew { found });
            }
            let extra: Vec<String> =
                self.needed.iter().filter(|l| !LINUX_LIBRARIES.contains(&l.as_str())).cloned().collect();
            if !extra.is_empty() {
                return Err(BinaryError::ExtraLibraries(extra));
            }
        }
        Ok(())
    }

    /// One line for the documentation page: what was packed.
    pub fn summary(&self) -> String {
        let mut s = format!("{} {}", self.format, self.arch);
        if let Some(v) = self.glibc {
            s.push_str(&format!(", needs glibc ≥ {v}"));
        }
        if !self.needed.is_empty() {
            s.push_str(&format!(", links {}", self.needed.join(" ")));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glibc_versions_parse_and_order() {
        assert_eq!(GlibcVersion::parse("GLIBC_2.17"), Some(GlibcVersion(2, 17)));
        assert_eq!(GlibcVersion::parse("GLIBC_2.2.5"), Some(GlibcVersion(2, 2)));
        assert_eq!(GlibcVersion::parse("GLIBC_2.3"), Some(GlibcVersion(2, 3)));
        assert_eq!(GlibcVersion::parse("GCC_3.0"), None);
        assert!(GlibcVersion(2, 34) > GLIBC_FLOOR && GlibcVersion(2, 14) < GLIBC_FLOOR);
    }

    #[test]
    fn every_platform_folder_is_known_once_with_its_standard() {
        let folders: BTreeSet<_> = PLATFORMS.iter().map(|p| p.folder).collect();
        assert_eq!(folders.len(), PLATFORMS.len());
        assert_eq!(platform("linux64").map(|p| p.standard), Some(Standard::Fmi2));
        assert_eq!(platform("aarch64-darwin").map(|p| p.standard), Some(Standard::Fmi3));
        assert!(platform("linux32").is_none());
    }

    #[test]
    fn garbage_is_not_a_library() {
        assert!(matches!(inspect(b"not a binary at all"), Err(BinaryError::Unreadable(_))));
    }
}
