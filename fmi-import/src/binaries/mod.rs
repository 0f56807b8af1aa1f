//! What a shared library (or the master's executable) is, read from its own
//! headers with goblin, and whether it is fit for its platform folder. One
//! parser per format: `elf.rs` (Linux), `pe.rs` (Windows), `macho.rs`
//! (macOS, with the code signature). Every binary is checked against its
//! platform folder before it goes into an archive or into `dist/`.
//!
//! The floors, one per operating system:
//! - Linux (x86-64 and aarch64): glibc 2.17 (manylinux2014), glibc's own
//!   libraries only;
//! - Windows: 7, x86-64 (Rust's `x86_64-win7-windows-gnu`), system DLLs of
//!   Windows 7 only: no MinGW runtime DLL;
//! - macOS: 10.12 on x86-64, 11.0 on Apple silicon, libraries of `/usr/lib`
//!   only; an arm64 library carries a valid (ad-hoc) code signature.

mod elf;
mod macho;
mod pe;

use crate::Standard;
use std::collections::BTreeSet;
use std::fmt;

pub use macho::{MacOsVersion, Signature, SignatureFault};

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

/// The DLLs a Windows binary may import: system DLLs that every Windows
/// since 7 has (compared without case, as Windows does). Not the MinGW
/// runtime (`libgcc_s_seh-1.dll`, `libwinpthread-1.dll`,
/// `libstdc++-6.dll`), nor `bcryptprimitives.dll` or the `api-ms-win-*`
/// sets of Windows 8 and later.
pub const WINDOWS_DLLS: &[&str] =
    &["kernel32.dll", "advapi32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll"];

/// The libraries a macOS binary may load: those of `/usr/lib` that every
/// Mac has (libSystem; libiconv, which Rust's std links, and the
/// libcharset that libiconv's stub names).
pub const MACOS_LIBRARIES: &[&str] =
    &["/usr/lib/libSystem.B.dylib", "/usr/lib/libiconv.2.dylib", "/usr/lib/libcharset.1.dylib"];

/// The oldest macOS an x86-64 binary must load on (Rust's own minimum).
pub const MACOS_FLOOR_X86_64: MacOsVersion = MacOsVersion(10, 12, 0);
/// The oldest macOS an Apple-silicon binary must load on (the first one).
pub const MACOS_FLOOR_AARCH64: MacOsVersion = MacOsVersion(11, 0, 0);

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

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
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

/// What one architecture of a binary says of itself.
#[derive(Debug, Clone)]
pub struct BinaryInfo {
    pub format: Format,
    pub arch: Arch,
    /// Exported function names (Mach-O's leading underscore removed).
    pub exports: BTreeSet<String>,
    /// The libraries it loads: ELF DT_NEEDED, the DLLs of the PE import
    /// table, Mach-O LC_LOAD_DYLIB (and weak, re-exported, lazy) paths.
    pub needed: Vec<String>,
    /// ELF: the newest `GLIBC_x.y` among the symbol versions it needs.
    pub glibc: Option<GlibcVersion>,
    /// Mach-O: the minimum macOS, install name and code signature.
    pub mac: Option<macho::MacInfo>,
    /// How far into the file (the slice, for a universal Mach-O) the
    /// headers say its contents go: what the loader maps.
    pub extent: u64,
}

/// A binary file: one architecture, or several in a universal Mach-O.
#[derive(Debug, Clone)]
pub struct Binary {
    pub slices: Vec<BinaryInfo>,
    /// The byte length of each slice (of the file, but for a universal Mach-O).
    pub sizes: Vec<u64>,
    /// A universal (fat) Mach-O.
    pub universal: bool,
}

/// A platform folder under `binaries/`, and what may live in it.
#[derive(Debug, Clone, Copy)]
pub struct Platform {
    pub folder: &'static str,
    pub standard: Standard,
    pub format: Format,
    pub arch: Arch,
    pub extension: &'static str,
    /// The other slice a universal Mach-O of this folder holds (FMI 2.0's
    /// `darwin64` has no Apple-silicon name of its own, so its library is
    /// universal: x86-64 and arm64).
    pub universal_with: Option<Arch>,
}

const fn p(folder: &'static str, standard: Standard, format: Format, arch: Arch, extension: &'static str) -> Platform {
    Platform { folder, standard, format, arch, extension, universal_with: None }
}

/// The platform folders of FMI 2.0 (section 2.3) and the FMI 3.0 platform
/// tuples (section 2.5.1.1) that we know how to check.
pub const PLATFORMS: &[Platform] = &[
    p("linux64", Standard::Fmi2, Format::Elf, Arch::X86_64, "so"),
    p("win64", Standard::Fmi2, Format::Pe, Arch::X86_64, "dll"),
    Platform {
        universal_with: Some(Arch::Aarch64),
        ..p("darwin64", Standard::Fmi2, Format::MachO, Arch::X86_64, "dylib")
    },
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
    #[error("cannot be read as a shared library: {0}")]
    Unreadable(String),
    #[error("a universal (fat) Mach-O, but binaries/{folder} holds one architecture (`lipo -thin`)")]
    FatMachO { folder: &'static str },
    #[error("a universal Mach-O of {found}, but binaries/{folder} holds {expected}")]
    WrongSlices { folder: &'static str, expected: String, found: String },
    #[error("{found_format} {found_arch} binary, but binaries/{folder} holds {format} {arch} libraries")]
    WrongPlatform { folder: &'static str, format: Format, arch: Arch, found_format: Format, found_arch: Arch },
    #[error("lacks {} of the FMI functions the archive's standard needs: {}", .0.len(), .0.join(", "))]
    MissingFunctions(Vec<String>),
    #[error("needs GLIBC_{found}, newer than the floor GLIBC_{GLIBC_FLOOR}")]
    GlibcTooNew { found: GlibcVersion },
    #[error("needs {}, beyond glibc and the loader (allowed: {})", .0.join(", "), LINUX_LIBRARIES.join(", "))]
    ExtraLibraries(Vec<String>),
    #[error("imports {}, beyond the system DLLs of Windows 7 (allowed: {})", .0.join(", "), WINDOWS_DLLS.join(", "))]
    WindowsDlls(Vec<String>),
    #[error("loads {}, beyond the libraries every Mac has (allowed: {})", .0.join(", "), MACOS_LIBRARIES.join(", "))]
    MacLibraries(Vec<String>),
    #[error("{arch}: names no minimum macOS (no LC_BUILD_VERSION or LC_VERSION_MIN_MACOSX)")]
    NoMinimumMacOs { arch: Arch },
    #[error("{arch}: needs macOS {found}, newer than the floor {floor}")]
    MacOsTooNew { arch: Arch, found: MacOsVersion, floor: MacOsVersion },
    #[error("{arch}: install name `{name}` is a path (of the build machine); expected @rpath/<name>")]
    InstallName { arch: Arch, name: String },
    #[error(
        "{arch}: no code signature (LC_CODE_SIGNATURE): macOS kills a process that loads an unsigned arm64 library"
    )]
    Unsigned { arch: Arch },
    #[error("{arch}: invalid code signature: {reason}")]
    BadSignature { arch: Arch, reason: SignatureFault },
    #[error("is cut short: its headers describe {extent} bytes, the file holds {size}")]
    Truncated { extent: u64, size: u64 },
    #[error("is a {found_format} {found_arch} binary; this machine loads {host_format} {host_arch} ones")]
    NotForThisMachine { found_format: Format, found_arch: Arch, host_format: Format, host_arch: Arch },
}

/// The format and architecture of the binaries this machine loads.
pub const HOST: (Format, Arch) = (
    if cfg!(windows) {
        Format::Pe
    } else if cfg!(target_os = "macos") {
        Format::MachO
    } else {
        Format::Elf
    },
    if cfg!(target_arch = "x86_64") {
        Arch::X86_64
    } else if cfg!(target_arch = "aarch64") {
        Arch::Aarch64
    } else {
        Arch::Other
    },
);

/// Read a binary's headers: each architecture's.
pub fn inspect(bytes: &[u8]) -> Result<Binary, BinaryError> {
    use goblin::Object;
    if bytes.is_empty() {
        return Err(BinaryError::Unreadable("the file is empty".into()));
    }
    let one = |slice: BinaryInfo| Binary { slices: vec![slice], sizes: vec![bytes.len() as u64], universal: false };
    let unreadable =
        |e: goblin::error::Error| BinaryError::Unreadable(format!("{e} (the file holds {} bytes)", bytes.len()));
    match Object::parse(bytes).map_err(unreadable)? {
        Object::Elf(elf) => Ok(one(elf::info(&elf))),
        Object::PE(pe) => Ok(one(pe::info(&pe))),
        Object::Mach(goblin::mach::Mach::Binary(m)) => Ok(one(macho::info(&m, bytes)?)),
        Object::Mach(goblin::mach::Mach::Fat(fat)) => {
            let (slices, sizes) = macho::fat_info(&fat, bytes)?;
            Ok(Binary { slices, sizes, universal: true })
        }
        _ => Err(BinaryError::Unreadable("neither ELF, PE nor Mach-O".into())),
    }
}

/// The FMI functions of a standard among a binary's exports (for a
/// universal binary, those every slice exports).
pub fn fmi_functions(binary: &Binary, standard: Standard) -> BTreeSet<String> {
    let mut slices = binary.slices.iter().map(|s| {
        s.exports.iter().filter(|n| n.starts_with(standard.function_prefix())).cloned().collect::<BTreeSet<_>>()
    });
    let first = slices.next().unwrap_or_default();
    slices.fold(first, |all, s| all.intersection(&s).cloned().collect())
}

impl Binary {
    /// Check that the binary belongs in `platform`'s folder (format and
    /// architectures) and that each slice exports every function of
    /// `required` and keeps to its operating system's floor.
    pub fn check(&self, platform: &Platform, required: &BTreeSet<String>) -> Result<(), BinaryError> {
        let found: Vec<Arch> = self.slices.iter().map(|s| s.arch).collect();
        if self.universal {
            let mut expected = vec![platform.arch];
            expected.extend(platform.universal_with);
            let mut sorted = found.clone();
            sorted.sort();
            expected.sort();
            if platform.universal_with.is_none() {
                return Err(BinaryError::FatMachO { folder: platform.folder });
            }
            if sorted != expected {
                let names = |a: &[Arch]| a.iter().map(Arch::to_string).collect::<Vec<_>>().join(" + ");
                return Err(BinaryError::WrongSlices {
                    folder: platform.folder,
                    expected: names(&expected),
                    found: names(&sorted),
                });
            }
        }
        for slice in &self.slices {
            let arch = if self.universal { slice.arch } else { platform.arch };
            slice.check(platform, arch, required)?;
        }
        Ok(())
    }

    /// Whether this machine can load the binary without harm: its format
    /// and architecture (a slice of them, for a universal Mach-O), every
    /// part its headers describe within the file, the `required` functions
    /// exported. Checked before a library is loaded: the loader maps a
    /// file cut short past its end, and the process dies of SIGBUS.
    pub fn check_loadable(&self, required: &[&str]) -> Result<(), BinaryError> {
        let (host_format, host_arch) = HOST;
        let Some(i) = self.slices.iter().position(|s| (s.format, s.arch) == HOST) else {
            let first = &self.slices[0];
            return Err(BinaryError::NotForThisMachine {
                found_format: first.format,
                found_arch: first.arch,
                host_format,
                host_arch,
            });
        };
        let (slice, size) = (&self.slices[i], self.sizes[i]);
        if slice.extent > size {
            return Err(BinaryError::Truncated { extent: slice.extent, size });
        }
        let missing: Vec<String> =
            required.iter().filter(|f| !slice.exports.contains(**f)).map(|f| f.to_string()).collect();
        if !missing.is_empty() {
            return Err(BinaryError::MissingFunctions(missing));
        }
        Ok(())
    }

    /// One line for the documentation page: what was packed.
    pub fn summary(&self) -> String {
        let slices: Vec<String> = self.slices.iter().map(BinaryInfo::summary).collect();
        if self.universal {
            format!("universal Mach-O: {}", slices.join("; "))
        } else {
            slices.join("")
        }
    }
}

impl BinaryInfo {
    /// One architecture against its folder: format and `arch`, the
    /// `required` functions, the floor of its operating system.
    fn check(&self, platform: &Platform, arch: Arch, required: &BTreeSet<String>) -> Result<(), BinaryError> {
        if (self.format, self.arch) != (platform.format, arch) {
            return Err(BinaryError::WrongPlatform {
                folder: platform.folder,
                format: platform.format,
                arch,
                found_format: self.format,
                found_arch: self.arch,
            });
        }
        let missing: Vec<String> = required.difference(&self.exports).cloned().collect();
        if !missing.is_empty() {
            return Err(BinaryError::MissingFunctions(missing));
        }
        match self.format {
            Format::Elf => elf::check(self),
            Format::Pe => pe::check(self),
            Format::MachO => macho::check(self),
        }
    }

    /// What the headers say, in a line.
    pub fn summary(&self) -> String {
        let mut s = format!("{} {}", self.format, self.arch);
        if let Some(v) = self.glibc {
            s.push_str(&format!(", needs glibc ≥ {v}"));
        }
        if let Some(mac) = &self.mac {
            s.push_str(&mac.summary());
        }
        if !self.needed.is_empty() {
            let verb = if self.format == Format::Pe { "imports" } else { "links" };
            s.push_str(&format!(", {verb} {}", self.needed.join(" ")));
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
        // only FMI 2.0's darwin64 is universal
        let universal: Vec<_> = PLATFORMS.iter().filter(|p| p.universal_with.is_some()).map(|p| p.folder).collect();
        assert_eq!(universal, ["darwin64"]);
    }

    #[test]
    fn garbage_is_not_a_library() {
        assert!(matches!(inspect(b"not a binary at all"), Err(BinaryError::Unreadable(_))));
    }
}
