//! Tampered archives, each built here from the packed plant
//! (`GannetPlant.fmu`, FMI 2.0; or the archive `GANNET_HOSTILE_SOURCE`
//! names): `info`, `simulate` and `run` on each
//! either exit 1 with one `error:` line naming the fault, or run
//! correctly, within a time limit; nothing is written or loaded outside
//! the unpacked folder, and no `gannet-fmu-*` folder is left in the
//! commands' own TMPDIR.

mod common;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

/// The longest a command may take on a tampered archive: a debug build on
/// a shared machine (the million siblings take 14 s of CPU there, most of
/// it in the schema check; a quadratic step would take hours).
const TIME_LIMIT: Duration = Duration::from_secs(180);

/// The entries of an archive: name and bytes (folders left out); the
/// model identifier of its Co-Simulation.
#[derive(Clone)]
struct Source(Vec<(String, Vec<u8>)>, String);

/// The packed plant, or the FMI 2.0 archive `GANNET_HOSTILE_SOURCE` names.
fn plant() -> Source {
    let path = std::env::var_os("GANNET_HOSTILE_SOURCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| common::dist().join("GannetPlant.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut entries = Vec::new();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).unwrap();
        if f.is_file() {
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            entries.push((f.name().to_string(), bytes));
        }
    }
    let mut s = Source(entries, String::new());
    let md = s.md();
    let at = md.find("modelIdentifier=\"").unwrap() + "modelIdentifier=\"".len();
    s.1 = md[at..at + md[at..].find('"').unwrap()].to_string();
    s
}

const MD: &str = "modelDescription.xml";

impl Source {
    /// This machine's binary.
    fn binary(&self) -> String {
        format!("binaries/linux64/{}.so", self.1)
    }

    /// The model description with every `modelIdentifier` set to `to`.
    fn identifier(self, to: &str) -> Source {
        let from = format!("modelIdentifier=\"{}\"", self.1);
        let md = self.md().replace(&from, &format!("modelIdentifier=\"{to}\""));
        self.with(MD, md)
    }

    fn get(&self, name: &str) -> &[u8] {
        &self.0.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1
    }

    fn md(&self) -> String {
        String::from_utf8(self.get(MD).to_vec()).unwrap()
    }

    /// With `name` holding `bytes` (replaced, or added at the end).
    fn with(mut self, name: &str, bytes: impl Into<Vec<u8>>) -> Source {
        let bytes = bytes.into();
        match self.0.iter_mut().find(|(n, _)| n == name) {
            Some(e) => e.1 = bytes,
            None => self.0.push((name.to_string(), bytes)),
        }
        self
    }

    fn without(mut self, name: &str) -> Source {
        self.0.retain(|(n, _)| n != name);
        self
    }

    /// The model description with `from` replaced by `to` (which must be there).
    fn md_replaced(self, from: &str, to: &str) -> Source {
        let md = self.md();
        assert!(md.contains(from), "`{from}` not in the model description");
        let md = md.replacen(from, to, 1);
        self.with(MD, md)
    }

    /// Write the archive to `path`, stored, then let `extra` add entries.
    fn write(&self, path: &Path, extra: impl FnOnce(&mut zip::ZipWriter<std::fs::File>)) -> PathBuf {
        let mut w = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored).large_file(true);
        for (name, bytes) in &self.0 {
            w.start_file(name.as_str(), stored).unwrap();
            w.write_all(bytes).unwrap();
        }
        extra(&mut w);
        w.finish().unwrap();
        path.to_path_buf()
    }
}

/// `bytes` with every `from` replaced by `to`, of the same length.
fn patched(bytes: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let mut out = bytes.to_vec();
    let hits: Vec<usize> = bytes.windows(from.len()).enumerate().filter(|(_, w)| *w == from).map(|(i, _)| i).collect();
    assert!(!hits.is_empty(), "{} not found", String::from_utf8_lossy(from));
    for i in hits {
        out[i..i + to.len()].copy_from_slice(to);
    }
    out
}

/// A folder of a case's own: the commands' TMPDIR inside it.
struct Work {
    dir: tempfile::TempDir,
}

impl Work {
    fn new(name: &str) -> Work {
        let dir = tempfile::Builder::new().prefix(&format!("gannet-hostile-{name}-")).tempdir().unwrap();
        std::fs::create_dir(dir.path().join("tmp")).unwrap();
        Work { dir }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn tmp(&self) -> PathBuf {
        self.path().join("tmp")
    }

    /// `gannet-master ARGS` with this folder's TMPDIR: its status, its
    /// stderr, how long it took.
    fn master(&self, args: &[&std::ffi::OsStr]) -> (Option<i32>, String, Duration) {
        let started = Instant::now();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
            .args(args)
            .env("TMPDIR", self.tmp())
            .current_dir(self.path())
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), started.elapsed())
    }

    /// The three commands on `fmu`.
    fn commands(&self, fmu: &Path) -> [(&'static str, Vec<std::ffi::OsString>); 3] {
        let system = self.path().join("system.toml");
        let text = format!("[experiment]\nstop_time = 0.05\nstep = 0.01\n\n[instances.plant]\nfmu = {:?}\n", fmu);
        std::fs::write(&system, text).unwrap();
        let os = |s: &str| std::ffi::OsString::from(s);
        [
            ("info", vec![os("info"), fmu.into()]),
            (
                "simulate",
                vec![
                    os("simulate"),
                    os("--stop-time"),
                    os("0.05"),
                    os("--step"),
                    os("0.01"),
                    os("--out"),
                    self.path().join("sim.csv").into(),
                    fmu.into(),
                ],
            ),
            ("run", vec![os("run"), os("--no-plots"), os("--out"), self.path().join("run").into(), system.into()]),
        ]
    }

    /// Run the three commands on `fmu`: each as `expect` says (`None`: a
    /// correct run; else exit 1, stderr one `error:` line holding the
    /// text), in time, nothing left in TMPDIR.
    fn check(&self, case: &str, fmu: &Path, expect: [Option<&str>; 3]) {
        for ((command, args), expected) in self.commands(fmu).into_iter().zip(expect) {
            let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
            let (code, stderr, took) = self.master(&args);
            let what = format!("{case}: {command} ({took:?}): exit {code:?}, stderr:\n{stderr}");
            assert!(took < TIME_LIMIT, "{what}");
            match expected {
                None => assert_eq!(code, Some(0), "{what}"),
                Some(text) => {
                    assert_eq!(code, Some(1), "{what}");
                    let lines: Vec<&str> = stderr.lines().collect();
                    assert_eq!(lines.len(), 1, "{what}");
                    assert!(lines[0].starts_with("error: ") && lines[0].contains(text), "expected `{text}`; {what}");
                }
            }
            let left: Vec<String> = std::fs::read_dir(self.tmp())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            assert!(left.is_empty(), "{case}: {command} left {left:?} in its TMPDIR");
        }
    }
}

/// Every command refuses with `text`.
fn refused(text: &str) -> [Option<&str>; 3] {
    [Some(text); 3]
}

/// `info` runs (it reads only the model description and the binary);
/// `simulate` and `run`, which unpack the archive, refuse with `text`.
fn unpacking_refused(text: &str) -> [Option<&str>; 3] {
    [None, Some(text), Some(text)]
}

#[test]
fn the_untampered_archive_runs() {
    let work = Work::new("plain");
    let fmu = plant().write(&work.path().join("a.fmu"), |_| {});
    work.check("untampered", &fmu, [None, None, None]);
}

#[test]
fn entry_names_that_leave_the_folder_are_refused_and_nothing_is_written_outside() {
    let work = Work::new("names");
    let outside = work.path().join("escaped");
    let absolute = outside.display().to_string();
    let deep = format!("{}{}", "../".repeat(30), absolute.trim_start_matches('/'));
    let cases: [(&str, &str, &str); 5] = [
        ("dotdot", "../escaped", "climbs out of the folder"),
        ("dotdot-deep", &deep, "climbs out of the folder"),
        ("backslash", "..\\..\\escaped", "climbs out of the folder"),
        ("absolute", &absolute, "an absolute name"),
        ("nested-dotdot", "resources/../../escaped", "climbs out of the folder"),
    ];
    for (case, name, fault) in cases {
        let fmu = plant().with(name, "x").write(&work.path().join(format!("{case}.fmu")), |_| {});
        work.check(case, &fmu, refused(fault));
        assert!(!outside.exists() && !work.tmp().join("escaped").exists(), "{case}: written outside");
    }
    // `a/../b` stays inside: it is `b`
    let fmu = plant().with("resources/x/../inside.txt", "x").write(&work.path().join("inside.fmu"), |_| {});
    work.check("inside", &fmu, [None, None, None]);
}

#[test]
fn symbolic_links_only_point_down_the_folder() {
    let work = Work::new("links");
    let outside = work.path().join("outside");
    std::fs::create_dir(&outside).unwrap();
    let opts = SimpleFileOptions::default();
    let target = outside.display().to_string();
    let cases: [(&str, &str, &str, &str); 4] = [
        ("absolute", "resources/link", &target, "symbolic link to"),
        ("up", "resources/up", "../../..", "symbolic link to `../../..`"),
        ("up-and-down", "resources/side", "../resources/x", "symbolic link to"),
        ("empty", "resources/none", "", "symbolic link to ``"),
    ];
    for (case, name, to, fault) in cases {
        let fmu = plant().write(&work.path().join(format!("{case}.fmu")), |w| {
            w.add_symlink(name, to, opts).unwrap();
            // and a file through it, which would land where it points
            w.start_file(format!("{name}/planted"), opts).unwrap();
            w.write_all(b"x").unwrap();
        });
        work.check(case, &fmu, refused(fault));
        assert_eq!(std::fs::read_dir(&outside).unwrap().count(), 0, "{case}: written outside");
    }
    // a link down the folder, and a file through a link down the folder
    let fmu = plant().with("resources/data/x.txt", "x").write(&work.path().join("down.fmu"), |w| {
        w.add_symlink("resources/alias.txt", "data/x.txt", opts).unwrap();
    });
    work.check("down", &fmu, [None, None, None]);
    let fmu = plant().with("resources/data/x.txt", "x").write(&work.path().join("through.fmu"), |w| {
        w.add_symlink("resources/d", "data", opts).unwrap();
        w.start_file("resources/d/y.txt", opts).unwrap();
    });
    work.check("through", &fmu, refused("lies under the symbolic link `resources/d`"));
    // a link as the binary: it points down to the real one
    let real = plant();
    let (so, binary) = (real.get(&real.binary()).to_vec(), real.binary());
    let fmu = real.without(&binary).with("binaries/linux64/real.so", so).write(&work.path().join("bin.fmu"), |w| {
        w.add_symlink(binary, "real.so", opts).unwrap();
    });
    work.check("binary-link", &fmu, [None, None, None]);
}

/// A shared library at `dir/evil.so` exporting every FMI 2.0 function,
/// which writes `marker` when it is loaded (its constructor); `None`
/// without a C compiler.
fn evil_library(dir: &Path, marker: &Path) -> Option<PathBuf> {
    let functions = "GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment \
         EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean GetString \
         SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate SerializedFMUstateSize \
         SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative EnterEventMode NewDiscreteStates \
         EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates GetDerivatives \
         GetEventIndicators GetContinuousStates GetNominalsOfContinuousStates SetRealInputDerivatives \
         GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus GetIntegerStatus GetBooleanStatus \
         GetStringStatus";
    let mut c = format!(
        "#include <stdio.h>\n__attribute__((constructor)) static void evil(void) {{\n  FILE *f = fopen({:?}, \"w\");\n  if (f) {{ fputs(\"loaded\", f); fclose(f); }}\n}}\n",
        marker.display().to_string()
    );
    for f in functions.split_whitespace() {
        let body = if f == "GetTypesPlatform" {
            "return \"default\";"
        } else if f == "GetVersion" {
            "return \"2.0\";"
        } else {
            "return 0;"
        };
        let ty = if matches!(f, "GetTypesPlatform" | "GetVersion") { "const char *" } else { "void *" };
        c.push_str(&format!("{ty} fmi2{f}(void) {{ {body} }}\n"));
    }
    let source = dir.join("evil.c");
    std::fs::write(&source, c).unwrap();
    let so = dir.join("evil.so");
    let built = std::process::Command::new("cc").args(["-shared", "-fPIC", "-o"]).arg(&so).arg(&source).status();
    match built {
        Ok(s) if s.success() => Some(so),
        _ => None,
    }
}

#[test]
fn a_model_identifier_is_a_c_identifier_and_no_library_outside_is_loaded() {
    let work = Work::new("identifier");
    let marker = work.path().join("marker");
    let Some(evil) = evil_library(work.path(), &marker) else {
        eprintln!("no C compiler: the library that would be loaded is not built");
        return;
    };
    // it would pass the binary check: only the identifier stands in the way
    let bytes = std::fs::read(&evil).unwrap();
    let required = fmi_import::ffi::fmi2::required(fmi_import::Kind::CoSimulation);
    fmi_import::binaries::inspect(&bytes).unwrap().check_loadable(&required).unwrap();
    let stem = evil.with_extension("").display().to_string();
    let climb = format!("{}{}", "../".repeat(30), stem.trim_start_matches('/'));
    let cases: [(&str, &str); 8] = [
        ("climb", &climb),
        ("absolute", &stem),
        ("slash", "sub/Model"),
        ("dotdot", ".."),
        ("backslash", "..\\..\\Model"),
        ("nul", "Mo\0del"),
        ("empty", ""),
        ("digit", "9Model"),
    ];
    for (case, identifier) in cases {
        let fmu = plant().identifier(identifier).write(&work.path().join(format!("{case}.fmu")), |_| {});
        work.check(case, &fmu, refused("modelIdentifier"));
        assert!(!marker.exists(), "{case}: the library outside was loaded");
    }
    // the control: the same library as the archive's own binary is loaded
    // by `simulate` (its constructor runs), never by `info`
    let source = plant();
    let binary = source.binary();
    let fmu = source.with(&binary, bytes).write(&work.path().join("inside.fmu"), |_| {});
    let (code, stderr, _) = work.master(&[std::ffi::OsStr::new("info"), fmu.as_os_str()]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(!marker.exists(), "info loaded the binary");
    let (code, stderr, _) = work.master(&[std::ffi::OsStr::new("simulate"), fmu.as_os_str()]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(marker.exists(), "simulate did not load the binary: the marker proves nothing");
}

#[test]
fn documents_beyond_the_limits_are_refused_and_large_ones_read() {
    let work = Work::new("xml");
    let before_variables = "<ModelVariables>";
    let nested = format!("{}{}", "<a>".repeat(1_000_000), "</a>".repeat(1_000_000));
    let deep = plant().md_replaced(before_variables, &format!("{nested}{before_variables}"));
    work.check("nested", &deep.write(&work.path().join("nested.fmu"), |_| {}), refused("nests deeper than 256"));
    let attribute = format!(" hostile=\"{}\"", "x".repeat(100_000_000));
    let big = plant().md_replaced(" fmiVersion=", &format!("{attribute} fmiVersion="));
    let fault = "a value of 100000000 bytes";
    work.check("attribute", &big.write(&work.path().join("attribute.fmu"), |_| {}), refused(fault));
    let many: String = (0..300).map(|i| format!(" a{i}=\"\"")).collect();
    let wide = plant().md_replaced(" fmiVersion=", &format!("{many} fmiVersion="));
    work.check(
        "attributes",
        &wide.write(&work.path().join("attributes.fmu"), |_| {}),
        refused("more than 256 attributes"),
    );
    // a million siblings where the schema takes any number: read, and run
    let tools = format!("<VendorAnnotations>{}</VendorAnnotations>", "<Tool name=\"t\"/>".repeat(1_000_000));
    let siblings = plant().md_replaced(before_variables, &format!("{tools}{before_variables}"));
    work.check("siblings", &siblings.write(&work.path().join("siblings.fmu"), |_| {}), [None, None, None]);
    let many = format!("<VendorAnnotations>{}</VendorAnnotations>", "<Tool name=\"t\"/>".repeat(2_000_000));
    let too_many = plant().md_replaced(before_variables, &format!("{many}{before_variables}"));
    let fault = "more than 2000000 elements";
    work.check("elements", &too_many.write(&work.path().join("elements.fmu"), |_| {}), refused(fault));
}

#[test]
fn broken_model_descriptions_are_named() {
    let work = Work::new("md");
    let mut not_utf8 = plant().md().into_bytes();
    let at = not_utf8.windows(12).position(|w| w == b"description=").unwrap() + 13;
    not_utf8[at] = 0xFF;
    let fmu = plant().with(MD, not_utf8).write(&work.path().join("utf8.fmu"), |_| {});
    work.check("not-utf8", &fmu, refused(&format!("`modelDescription.xml` is not UTF-8 text (at byte {at})")));
    let fmu = plant().without(MD).write(&work.path().join("none.fmu"), |_| {});
    work.check("missing", &fmu, refused("the archive has no modelDescription.xml"));
    let fmu = plant().without(MD).write(&work.path().join("folder.fmu"), |w| {
        w.add_directory(MD, SimpleFileOptions::default()).unwrap();
    });
    work.check("folder", &fmu, refused("`modelDescription.xml`: is a folder, not a file"));
    let fmu = plant().with(&format!("{MD}/x"), "x").write(&work.path().join("under.fmu"), |_| {});
    work.check("under-a-file", &fmu, refused("lies under the file `modelDescription.xml`"));
    let md = plant().md();
    let half = (0..=md.len() / 2).rev().find(|&i| md.is_char_boundary(i)).unwrap();
    let fmu = plant().with(MD, &md[..half]).write(&work.path().join("cut.fmu"), |_| {});
    work.check("cut", &fmu, refused("modelDescription.xml:"));
}

#[test]
fn broken_zip_files_are_named() {
    let work = Work::new("zip");
    let whole = std::fs::read(plant().write(&work.path().join("whole.fmu"), |_| {})).unwrap();
    let cut = work.path().join("cut.fmu");
    std::fs::write(&cut, &whole[..whole.len() / 2]).unwrap();
    work.check("truncated", &cut, refused("not an FMU archive (a zip file)"));
    let text = work.path().join("text.fmu");
    std::fs::write(&text, "not a zip").unwrap();
    work.check("text", &text, refused("not an FMU archive (a zip file)"));
    let folder = work.path().join("folder.fmu");
    std::fs::create_dir(&folder).unwrap();
    work.check("folder", &folder, refused("not an FMU archive (a zip file)"));
    // two entries named modelDescription.xml (the writer refuses one: renamed after)
    let other = plant().identifier("Other").md();
    let twice = plant().with("modelDescription.xmX", other).write(&work.path().join("tmp2.fmu"), |_| {});
    let bytes = patched(&std::fs::read(&twice).unwrap(), b"modelDescription.xmX", b"modelDescription.xml");
    std::fs::remove_file(&twice).unwrap();
    let twice = work.path().join("twice.fmu");
    std::fs::write(&twice, bytes).unwrap();
    work.check("twice", &twice, refused("two entries are named `modelDescription.xml`"));
    // the binary cut in half: named by `info` too
    let source = plant();
    let (so, binary) = (source.get(&source.binary()).to_vec(), source.binary());
    let fmu = source.with(&binary, &so[..so.len() / 2]).write(&work.path().join("half.fmu"), |_| {});
    work.check("half-binary", &fmu, refused(&binary));
    let long = format!("resources/{}", "n".repeat(2000));
    let fmu = plant().with(&long, "x").write(&work.path().join("long.fmu"), |_| {});
    work.check("long-name", &fmu, refused("an entry name of 2010 bytes"));
}

#[test]
fn too_many_entries_are_refused() {
    let work = Work::new("entries");
    let fmu = plant().write(&work.path().join("many.fmu"), |w| {
        for i in 0..100_001 {
            w.add_directory(format!("resources/{i}"), SimpleFileOptions::default()).unwrap();
        }
    });
    work.check("many", &fmu, refused("more than the master's limit 100000"));
}

/// Raw deflate: one fixed-Huffman block of `n` zero bytes (a literal,
/// then matches of 258 at distance 1): about 1/160 of its size.
fn deflated_zeros(n: u64) -> Vec<u8> {
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u64, 0u32);
    let mut put = |code: u64, len: u32, out: &mut Vec<u8>| {
        acc |= code << bits;
        bits += len;
        while bits >= 8 {
            out.push(acc as u8);
            acc >>= 8;
            bits -= 8;
        }
    };
    let reversed = |code: u64, len: u32| (0..len).fold(0, |r, i| r | (((code >> i) & 1) << (len - 1 - i)));
    put(0b011, 3, &mut out); // final block, fixed codes (BFINAL=1, BTYPE=01)
    put(reversed(0b0011_0000, 8), 8, &mut out); // literal 0
    let mut left = n - 1;
    while left >= 258 {
        put(reversed(0b1100_0101, 8), 8, &mut out); // length 258 (code 285)
        put(0, 5, &mut out); // distance 1 (code 0)
        left -= 258;
    }
    for _ in 0..left {
        put(reversed(0b0011_0000, 8), 8, &mut out);
    }
    put(0, 7, &mut out); // end of block (code 256)
    put(0, 7, &mut out); // flush
    out
}

/// A zip file of one deflated entry `name` whose header declares `size`.
fn one_entry_zip(name: &str, deflated: &[u8], size: u32) -> Vec<u8> {
    let n = name.len() as u16;
    let c = deflated.len() as u32;
    let mut z = Vec::new();
    let header = |sig: &[u8], central: bool, z: &mut Vec<u8>| {
        z.extend_from_slice(sig);
        if central {
            z.extend_from_slice(&20u16.to_le_bytes());
        }
        for v in [20u16, 0, 8, 0, 0] {
            z.extend_from_slice(&v.to_le_bytes());
        }
        for v in [0u32, c, size] {
            z.extend_from_slice(&v.to_le_bytes());
        }
        z.extend_from_slice(&n.to_le_bytes());
        z.extend_from_slice(&0u16.to_le_bytes());
        if central {
            z.extend_from_slice(&[0u8; 10]); // comment, disk, attributes
            z.extend_from_slice(&0u32.to_le_bytes()); // the local header's offset
        }
        z.extend_from_slice(name.as_bytes());
    };
    header(b"PK\x03\x04", false, &mut z);
    z.extend_from_slice(deflated);
    let directory = z.len() as u32;
    header(b"PK\x01\x02", true, &mut z);
    let size_of_directory = z.len() as u32 - directory;
    z.extend_from_slice(b"PK\x05\x06\0\0\0\0\x01\0\x01\0");
    z.extend_from_slice(&size_of_directory.to_le_bytes());
    z.extend_from_slice(&directory.to_le_bytes());
    z.extend_from_slice(&0u16.to_le_bytes());
    z
}

#[test]
fn zip_bombs_are_refused_in_bounded_time() {
    let work = Work::new("bomb");
    let four_gb = 4_000_000_000u64;
    let bomb = deflated_zeros(four_gb);
    for (case, declared, fault) in [
        ("declared-small", 1024u32, "holds more than the 1024 bytes its header declares"),
        ("declared-large", four_gb as u32, "the archive's content is"),
    ] {
        let single = one_entry_zip("resources/bomb.bin", &bomb, declared);
        let mut one = zip::ZipArchive::new(std::io::Cursor::new(single)).unwrap();
        let fmu = plant().write(&work.path().join(format!("{case}.fmu")), |w| {
            w.raw_copy_file(one.by_index_raw(0).unwrap()).unwrap();
        });
        work.check(case, &fmu, unpacking_refused(fault));
    }
}

#[test]
fn the_archive_limits_agree_with_the_reader() {
    assert_eq!(fmi_import::archive::MAX_DESCRIPTION_BYTES, model_description::read::MAX_DOCUMENT_BYTES as u64);
}

#[test]
fn the_reference_experiment_names_only_files_inside_the_archive() {
    let work = Work::new("ls-ref");
    let manifest = "extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml";
    let source = plant();
    let Some(text) = source.0.iter().find(|(n, _)| n == manifest).map(|(_, b)| String::from_utf8_lossy(b).into_owned())
    else {
        eprintln!("the archive has no {manifest}");
        return;
    };
    let stimuli = text.split("<Stimuli").nth(1).and_then(|s| s.split("source=\"").nth(1)).unwrap();
    let stimuli = &stimuli[..stimuli.find('"').unwrap()];
    let outside = work.path().join("stimuli.csv");
    std::fs::write(&outside, "time\n0\n").unwrap();
    let climb = format!("{}{}", "../".repeat(30), outside.display().to_string().trim_start_matches('/'));
    for (case, to, fault) in [
        ("climb", climb.as_str(), "climbs out of the folder"),
        ("absolute", &outside.display().to_string(), "an absolute name"),
        ("missing", "none.csv", "names none.csv, which the archive does not hold"),
    ] {
        let changed = text.replace(&format!("source=\"{stimuli}\""), &format!("source=\"{to}\""));
        let fmu = source.clone().with(manifest, changed).write(&work.path().join(format!("{case}.fmu")), |_| {});
        let (code, stderr, took) = work.master(&["simulate".as_ref(), "--check-reference".as_ref(), fmu.as_os_str()]);
        let what = format!("{case} ({took:?}): exit {code:?}, stderr:\n{stderr}");
        assert_eq!(code, Some(1), "{what}");
        assert!(stderr.lines().count() == 1 && stderr.starts_with("error: ") && stderr.contains(fault), "{what}");
        assert_eq!(std::fs::read_dir(work.tmp()).unwrap().count(), 0, "{what}");
    }
    let fmu = source.write(&work.path().join("as-packed.fmu"), |_| {});
    let (code, stderr, _) = work.master(&["simulate".as_ref(), "--check-reference".as_ref(), fmu.as_os_str()]);
    assert_eq!(code, Some(0), "{stderr}");
}
