//! Every binary that `dist/` ships loads on Linux since glibc 2.17: read
//! from the packed archives' ELF headers (symbol versions, DT_NEEDED), not
//! from a shell-out. Run after `cargo run --release -p packaging`
//! (scripts/test.sh does).

use packaging::binaries::{self, BinaryInfo, GLIBC_FLOOR, LINUX_LIBRARIES};
use packaging::{Standard, MASTER_BINARY};
use std::io::Read;
use std::path::PathBuf;

fn dist() -> PathBuf {
    std::env::var_os("GANNET_DIST").map(PathBuf::from).unwrap_or_else(|| packaging::workspace_root().join("dist"))
}

/// (archive, standard) for every archive packaging writes.
fn archives() -> Vec<(PathBuf, Standard)> {
    let mut v = Vec::new();
    for t in packaging::targets() {
        for s in [Standard::Fmi2, Standard::Fmi3] {
            v.push((dist().join(s.file_name(t.model_identifier)), s));
        }
    }
    v
}

/// Every `binaries/...` entry of an archive, with its bytes.
fn binaries_of(archive: &PathBuf) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(archive)
        .unwrap_or_else(|e| panic!("{}: {e} (run `cargo run --release -p packaging` first)", archive.display()));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    let names: Vec<String> = zip.file_names().filter(|n| n.starts_with("binaries/") && !n.ends_with('/')).map(String::from).collect();
    names
        .into_iter()
        .map(|n| {
            let mut bytes = Vec::new();
            zip.by_name(&n).unwrap().read_to_end(&mut bytes).unwrap();
            (n, bytes)
        })
        .collect()
}

fn assert_portable(what: &str, info: &BinaryInfo) {
    let glibc = info.glibc.unwrap_or_else(|| panic!("{what}: no GLIBC symbol versions at all"));
    assert!(glibc <= GLIBC_FLOOR, "{what} needs GLIBC_{glibc} > {GLIBC_FLOOR} (was dist/ packed with --native?)");
    for lib in &info.needed {
        assert!(LINUX_LIBRARIES.contains(&lib.as_str()), "{what} needs {lib}");
    }
    assert!(!info.needed.iter().any(|l| l.starts_with("libgcc_s") || l.starts_with("libstdc++")), "{what}: {:?}", info.needed);
}

#[test]
fn every_packed_linux_binary_needs_at_most_glibc_2_17_and_only_glibc() {
    let mut checked = 0;
    for (archive, standard) in archives() {
        let bins = binaries_of(&archive);
        let linux = format!("binaries/{}/", standard.platform_dir());
        assert!(bins.iter().any(|(n, _)| n.starts_with(&linux)), "{} has no {linux}", archive.display());
        for (name, bytes) in bins.iter().filter(|(n, _)| n.starts_with(&linux)) {
            let info = binaries::inspect(bytes).unwrap();
            let what = format!("{}:{name}", archive.display());
            assert_portable(&what, &info);
            // and it is what its folder says, with the standard's functions
            let platform = binaries::platform(standard.platform_dir()).unwrap();
            let own = binaries::fmi_functions(&info, standard);
            assert!(own.len() > 30, "{what} exports {} {} functions", own.len(), standard.function_prefix());
            info.check(platform, &own).unwrap();
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * packaging::targets().len(), "one FMI 2.0 and one FMI 3.0 archive per model");
}

#[test]
fn the_bundled_master_needs_at_most_glibc_2_17_and_only_glibc() {
    let path = dist().join(MASTER_BINARY);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let info = binaries::inspect(&bytes).unwrap();
    assert_eq!(info.format, binaries::Format::Elf);
    assert_portable(&path.display().to_string(), &info);
}

#[test]
fn the_floor_check_refuses_a_binary_built_for_this_machines_glibc() {
    // The test binary itself is built natively: on this Debian 12 host
    // (glibc 2.36) it needs a version above the floor, which the check names.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    let info = binaries::inspect(&me).unwrap();
    let platform = binaries::platform("linux64").unwrap();
    match info.check(platform, &Default::default()) {
        Err(binaries::BinaryError::GlibcTooNew { found }) => assert!(found > GLIBC_FLOOR),
        Err(binaries::BinaryError::ExtraLibraries(libs)) => assert!(libs.iter().any(|l| l.starts_with("libgcc_s")), "{libs:?}"),
        other => panic!("a native test binary passed the floor check: {other:?} ({:?})", info.glibc),
    }
}
