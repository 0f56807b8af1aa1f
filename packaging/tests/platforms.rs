//! Every binary that `dist/` ships fits its platform, read from the packed
//! archives' own headers (goblin), not from a shell-out: each archive holds
//! every platform of its standard, each binary passes its folder's checks
//! (format, architecture, FMI exports, the floor of its operating system),
//! the masters too; and the checks refuse a binary tampered with. Run after
//! `cargo run --release -p packaging` (scripts/test.sh does).

use packaging::binaries::{self, Arch, BinaryError, Format, Signature, SignatureFault, GLIBC_FLOOR, LINUX_LIBRARIES};
use packaging::{Packed, Standard};
use std::io::Read;
use std::path::PathBuf;

fn dist() -> PathBuf {
    std::env::var_os("GANNET_DIST").map(PathBuf::from).unwrap_or_else(|| packaging::workspace_root().join("dist"))
}

/// (archive, standard, model) for every archive packaging writes.
fn archives() -> Vec<(PathBuf, Standard, &'static str)> {
    let mut v = Vec::new();
    for t in packaging::targets() {
        for s in [Standard::Fmi2, Standard::Fmi3] {
            v.push((dist().join(s.file_name(t.model_identifier)), s, t.model_identifier));
        }
    }
    v
}

/// Every `binaries/<folder>/<file>` entry of an archive, with its bytes.
fn binaries_of(archive: &PathBuf) -> Vec<(String, String, Vec<u8>)> {
    let file = std::fs::File::open(archive)
        .unwrap_or_else(|e| panic!("{}: {e} (run `cargo run --release -p packaging` first)", archive.display()));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    let names: Vec<String> =
        zip.file_names().filter(|n| n.starts_with("binaries/") && !n.ends_with('/')).map(String::from).collect();
    names
        .into_iter()
        .map(|n| {
            let mut bytes = Vec::new();
            zip.by_name(&n).unwrap().read_to_end(&mut bytes).unwrap();
            let folder = n.split('/').nth(1).unwrap().to_string();
            (n, folder, bytes)
        })
        .collect()
}

fn read(archive: &PathBuf, entry: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(entry).unwrap_or_else(|_| panic!("{}: no {entry}", archive.display())).read_to_end(&mut bytes).unwrap();
    bytes
}

fn host_library(archive: &PathBuf, standard: Standard, model: &str) -> binaries::Binary {
    binaries::inspect(&read(archive, &format!("binaries/{}/{model}.so", standard.platform_dir()))).unwrap()
}

#[test]
fn every_archive_carries_every_platform_of_its_standard_each_fit_for_its_folder() {
    let mut checked = 0;
    for (archive, standard, model) in archives() {
        let host = host_library(&archive, standard, model);
        let required = binaries::fmi_functions(&host, standard);
        assert!(
            required.len() > 30,
            "{}: {} {} functions",
            archive.display(),
            required.len(),
            standard.function_prefix()
        );
        let bins = binaries_of(&archive);
        let folders: Vec<&str> = bins.iter().map(|b| b.1.as_str()).collect();
        let expected: Vec<&str> =
            binaries::PLATFORMS.iter().filter(|p| p.standard == standard).map(|p| p.folder).collect();
        assert_eq!(folders.len(), expected.len(), "{}: {folders:?}", archive.display());
        let page = String::from_utf8(read(&archive, "documentation/index.html")).unwrap();
        for folder in &expected {
            let (name, _, bytes) = bins
                .iter()
                .find(|b| b.1 == *folder)
                .unwrap_or_else(|| panic!("{}: no binaries/{folder}", archive.display()));
            let platform = binaries::platform(folder).unwrap();
            assert_eq!(name, &format!("binaries/{folder}/{model}.{}", platform.extension));
            let binary = binaries::inspect(bytes).unwrap_or_else(|e| panic!("{}:{name}: {e}", archive.display()));
            binary.check(platform, &required).unwrap_or_else(|e| panic!("{}:{name}: {e}", archive.display()));
            // the page lists it with what its headers say
            assert!(
                page.contains(&format!("<code>{name}</code>: {}", binary.summary().replace('&', "&amp;"))),
                "{name} on the page"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 8 * packaging::targets().len(), "3 FMI 2.0 and 5 FMI 3.0 platforms per model");
}

#[test]
fn darwin64_is_universal_and_every_arm64_library_carries_a_valid_signature() {
    for (archive, _, _) in archives() {
        for (name, folder, bytes) in binaries_of(&archive) {
            let binary = binaries::inspect(&bytes).unwrap();
            if folder == "darwin64" {
                assert!(binary.universal, "{name}");
                let mut archs: Vec<Arch> = binary.slices.iter().map(|s| s.arch).collect();
                archs.sort();
                assert_eq!(archs, [Arch::X86_64, Arch::Aarch64], "{name}");
            }
            for slice in binary.slices.iter().filter(|s| s.format == Format::MachO) {
                let mac = slice.mac.as_ref().unwrap();
                assert!(
                    mac.install_name.as_deref().is_some_and(|n| n.starts_with("@rpath/")),
                    "{name}: {:?}",
                    mac.install_name
                );
                if slice.arch == Arch::Aarch64 {
                    assert!(
                        matches!(mac.signature, Signature::Valid { ad_hoc: true, pages } if pages > 10),
                        "{name}: {:?}",
                        mac.signature
                    );
                }
            }
        }
    }
}

#[test]
fn every_bundled_master_keeps_the_floor_of_its_platform() {
    for (name, folder) in
        [("gannet-master", "linux64"), ("gannet-master.exe", "win64"), ("gannet-master-aarch64-linux", "aarch64-linux")]
    {
        let path = dist().join(name);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let binary = binaries::inspect(&bytes).unwrap();
        binary
            .check(binaries::platform(folder).unwrap(), &Default::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        if let Some(glibc) = binary.slices[0].glibc {
            assert!(glibc <= GLIBC_FLOOR, "{name}");
            assert!(binary.slices[0].needed.iter().all(|l| LINUX_LIBRARIES.contains(&l.as_str())), "{name}");
        }
    }
    assert!(packaging::master_binaries().len() == 3);
}

/// `bytes` with the first `from` replaced by `to` (of the same length).
fn patched(bytes: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let at = bytes
        .windows(from.len())
        .position(|w| w == from)
        .unwrap_or_else(|| panic!("{:?} not found", String::from_utf8_lossy(from)));
    let mut out = bytes.to_vec();
    out[at..at + to.len()].copy_from_slice(to);
    out
}

#[test]
fn the_checks_refuse_a_library_tampered_with() {
    let archive = dist().join("GannetPlant-fmi3.fmu");
    let required = binaries::fmi_functions(&host_library(&archive, Standard::Fmi3, "GannetPlant"), Standard::Fmi3);
    let check = |folder: &str, bytes: &[u8]| {
        binaries::inspect(bytes).unwrap().check(binaries::platform(folder).unwrap(), &required)
    };
    // one byte of code changed: its page no longer matches the signature
    let arm = read(&archive, "binaries/aarch64-darwin/GannetPlant.dylib");
    let mut flipped = arm.clone();
    flipped[arm.len() / 3] ^= 1;
    assert!(matches!(
        check("aarch64-darwin", &flipped),
        Err(BinaryError::BadSignature { arch: Arch::Aarch64, reason: SignatureFault::PageHash { .. } })
    ));
    // an install name that is a path
    let moved = patched(&arm, b"@rpath/libGannetPlant", b"/rpath/libGannetPlant");
    assert!(matches!(check("aarch64-darwin", &moved), Err(BinaryError::InstallName { .. })));
    // a DLL that imports a MinGW runtime DLL
    let dll = read(&archive, "binaries/x86_64-windows/GannetPlant.dll");
    let runtime = patched(&dll, b"USERENV.dll", b"libgcc_s.dl");
    assert!(matches!(check("x86_64-windows", &runtime), Err(BinaryError::WindowsDlls(d)) if d == ["libgcc_s.dl"]));
    // the arm64 slice is not an x86-64 library
    assert!(matches!(check("x86_64-darwin", &arm), Err(BinaryError::WrongPlatform { .. })));
    // a universal file in a one-architecture folder
    let fat = read(&dist().join("GannetPlant.fmu"), "binaries/darwin64/GannetPlant.dylib");
    assert!(matches!(check("aarch64-darwin", &fat), Err(BinaryError::FatMachO { .. })));
}

#[test]
fn the_floor_check_refuses_a_binary_built_for_this_machines_glibc() {
    // The test binary itself is built natively: on this Debian 12 host
    // (glibc 2.36) it needs a version above the floor, which the check names.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    let info = binaries::inspect(&me).unwrap();
    let platform = binaries::platform("linux64").unwrap();
    match info.check(platform, &Default::default()) {
        Err(BinaryError::GlibcTooNew { found }) => assert!(found > GLIBC_FLOOR),
        Err(BinaryError::ExtraLibraries(libs)) => assert!(libs.iter().any(|l| l.starts_with("libgcc_s")), "{libs:?}"),
        other => panic!("a native test binary passed the floor check: {other:?} ({:?})", info.slices[0].glibc),
    }
}
