//! `gannet-master validate FMU`: every Reference FMU and every archive we
//! pack is clean (exit 0, `0 problems`); broken copies of them, each made
//! here by editing the model description (or a binary) of a good archive
//! and zipping it again, are refused with exit 1, one line per problem
//! naming the rule, the variable and its `line:column`, then the count.

mod common;

use common::{dist, scratch, Scratch};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The built Reference FMUs: `fmi2/` and `fmi3/`.
fn reference_fmus() -> PathBuf {
    let dir = std::env::var_os("GANNET_REFERENCE_FMUS").map(PathBuf::from).unwrap_or_else(|| {
        let cache = std::env::var_os("GANNET_CACHE").map(PathBuf::from).unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default()).join(".cache/gannet-mrac-fmu")
        });
        cache.join("reference-fmus")
    });
    assert!(
        dir.join("fmi3/BouncingBall.fmu").exists(),
        "{}: no Reference FMUs; `bash scripts/setup.sh test`",
        dir.display()
    );
    dir
}

/// `gannet-master validate FMU`: the exit code and the lines printed.
fn validate(fmu: &Path) -> (i32, Vec<String>) {
    let out = common::master(&["validate", fmu.to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<String> = stdout.lines().map(str::to_string).collect();
    // one line per problem, then their count
    let n = lines.len() - 1;
    let count = if n == 1 { "1 problem".to_string() } else { format!("{n} problems") };
    assert_eq!(lines.last(), Some(&count), "{}:\n{stdout}", fmu.display());
    (out.status.code().unwrap(), lines[..n].to_vec())
}

fn archives(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fmu"))
        .collect();
    found.sort();
    found
}

#[test]
fn every_reference_fmu_and_every_archive_of_ours_is_clean() {
    let refs = reference_fmus();
    let all: Vec<PathBuf> = [refs.join("fmi2"), refs.join("fmi3"), dist()].iter().flat_map(|d| archives(d)).collect();
    assert!(all.len() >= 20, "{all:?}");
    for fmu in all {
        let (code, problems) = validate(&fmu);
        assert_eq!((code, problems.clone()), (0, Vec::<String>::new()), "{}", fmu.display());
    }
}

/// The entries an archive's entry becomes in a broken copy.
type Entries = Vec<(String, Vec<u8>)>;

/// A copy of the archive `src` with each (old, new) replaced once in its
/// model description, and `binary` applied to each other entry.
fn broken(src: &Path, edits: &[(&str, &str)], entry: impl Fn(&str, Vec<u8>) -> Entries) -> (Scratch, String) {
    let out = scratch("validate", "broken.fmu");
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&*out).unwrap());
    let mut text = String::new();
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        let entries = if name == "modelDescription.xml" {
            text = String::from_utf8(bytes).unwrap();
            for (old, new) in edits {
                assert!(text.contains(old), "{}: no {old:?}", src.display());
                text = text.replacen(old, new, 1);
            }
            vec![(name, text.clone().into_bytes())]
        } else {
            entry(&name, bytes)
        };
        for (name, bytes) in entries {
            if name.ends_with('/') {
                zout.add_directory(name, zip::write::SimpleFileOptions::default()).unwrap();
            } else {
                zout.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
                zout.write_all(&bytes).unwrap();
            }
        }
    }
    zout.finish().unwrap();
    (out, text)
}

/// `line:column` (1-based) of the first `needle` in `text`, or of its
/// part after a `|` in it.
fn place(text: &str, needle: &str) -> String {
    let (before, after) = needle.split_once('|').unwrap_or(("", needle));
    let whole = format!("{before}{after}");
    let offset = text.find(&whole).unwrap_or_else(|| panic!("no {whole:?} in the edited text")) + before.len();
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{line}:{column}")
}

/// One broken copy: its edits, where the problem is (the start of a text
/// of the edited document), and words the line must hold (the variable,
/// the rule).
struct Case {
    fmu: &'static str,
    edits: &'static [(&'static str, &'static str)],
    at: &'static str,
    words: &'static [&'static str],
}

const fn case(
    fmu: &'static str,
    edits: &'static [(&'static str, &'static str)],
    at: &'static str,
    words: &'static [&'static str],
) -> Case {
    Case { fmu, edits, at, words }
}

/// Each refused with exit 1, and a line `modelDescription.xml:L:C: …`
/// at the expected place with the expected words.
fn refused(cases: &[Case]) {
    let refs = reference_fmus();
    for c in cases {
        let (fmu, text) = broken(&refs.join(c.fmu), c.edits, |n, b| vec![(n.to_string(), b)]);
        let (code, problems) = validate(&fmu);
        let prefix = format!("modelDescription.xml:{}: ", place(&text, c.at));
        let found = problems.iter().any(|p| p.starts_with(&prefix) && c.words.iter().all(|w| p.contains(w)));
        assert!(code == 1 && found, "{} {:?}: expected {prefix}… {:?}, got {problems:#?}", c.fmu, c.edits, c.words);
    }
}

const BB2: &str = "fmi2/BouncingBall.fmu";
const BB3: &str = "fmi3/BouncingBall.fmu";
const FT2: &str = "fmi2/Feedthrough.fmu";
const FT3: &str = "fmi3/Feedthrough.fmu";

#[test]
fn the_causality_variability_and_initial_tables_of_both_standards() {
    refused(&[
        case(
            BB2,
            &[(r#"causality="parameter" variability="fixed""#, r#"causality="parameter" variability="continuous""#)],
            r#"variability="continuous" initial="exact" description="Gravity"#,
            &["\"g\"", "causality=\"parameter\" with variability=\"continuous\"", "FMI 2.0's table"],
        ),
        case(
            BB3,
            &[(r#"causality="parameter" variability="fixed""#, r#"causality="parameter" variability="discrete""#)],
            r#"variability="discrete""#,
            &["\"g\"", "FMI 3.0's table", "fixed or tunable"],
        ),
        case(
            BB2,
            &[(r#"name="v_min" valueReference="7""#, r#"name="v_min" valueReference="7" initial="approx""#)],
            r#"initial="approx""#,
            &["\"v_min\"", "initial=\"approx\"", "allows exact"],
        ),
        case(
            FT2,
            &[(r#"causality="input">"#, r#"causality="input" initial="exact">"#)],
            r#"initial="exact">"#,
            &["\"Float64_continuous_input\"", "FMI 2.0 gives no initial to an input"],
        ),
        case(
            FT3,
            &[(
                r#"name="Int8_input" valueReference="11""#,
                r#"name="Int8_input" valueReference="11" variability="continuous""#,
            )],
            r#"valueReference="11" |variability="continuous""#,
            &["\"Int8_input\"", "only a Float32 or Float64", "Int8"],
        ),
        case(
            FT2,
            &[(
                r#"name="Int32_input" valueReference="19" causality="input" variability="discrete""#,
                r#"name="Int32_input" valueReference="19" causality="input""#,
            )],
            r#"<ScalarVariable name="Int32_input""#,
            &["\"Int32_input\"", "FMI 2.0's default is continuous"],
        ),
        case(
            BB2,
            &[(
                r#"name="h" valueReference="1" causality="output" variability="continuous" initial="exact""#,
                r#"name="h" valueReference="1" causality="output" variability="continuous" initial="calculated""#,
            )],
            r#"start="1""#,
            &["\"h\"", "initial=\"calculated\" forbids"],
        ),
        case(
            BB3,
            &[(r#"declaredType="Acceleration" start="-9.81""#, r#"declaredType="Acceleration""#)],
            r#"<Float64 name="g""#,
            &["\"g\"", "no start value", "initial=\"exact\"", "requires"],
        ),
        case(
            FT3,
            &[(
                r#"causality="output" initial="calculated"/>"#,
                r#"causality="output" initial="calculated" start="1"/>"#,
            )],
            r#"start="1"/>"#,
            &["\"Float64_continuous_output\"", "forbids"],
        ),
        case(
            BB3,
            &[(
                r#"causality="independent" variability="continuous""#,
                r#"causality="independent" variability="continuous" start="0""#,
            )],
            r#"start="0" description="Simulation"#,
            &["\"time\"", "the independent variable takes no start value"],
        ),
        case(
            BB3,
            &[(r#"causality="independent""#, r#"causality="local""#)],
            "<ModelVariables>",
            &["causality=\"independent\"", "exactly one"],
        ),
    ]);
}

#[test]
fn start_within_min_and_max_min_below_max_and_a_positive_nominal() {
    refused(&[
        case(BB2, &[(r#"start="0.7""#, r#"start="2""#)], r#"start="2""#, &["\"e\"", "start 2 above max 1"]),
        case(BB3, &[(r#"start="0.7""#, r#"start="0.1""#)], r#"start="0.1" min"#, &["\"e\"", "start 0.1 below min 0.5"]),
        case(
            BB2,
            &[(r#"min="0.5" max="1""#, r#"min="0.8" max="0.75""#)],
            r#"max="0.75""#,
            &["\"e\"", "min 0.8 above max 0.75"],
        ),
        case(
            BB3,
            &[(r#"min="0.5" max="1""#, r#"min="0.5" max="1" nominal="0""#)],
            r#"nominal="0""#,
            &["\"e\"", "nominal 0", "> 0"],
        ),
        case(
            FT3,
            &[(
                r#"declaredType="Option" valueReference="33" causality="input" start="1""#,
                r#"declaredType="Option" valueReference="33" causality="input" start="3""#,
            )],
            r#"start="3""#,
            &["\"Enumeration_input\"", "no item of enumeration \"Option\""],
        ),
    ]);
}

#[test]
fn names_and_value_references_unique_as_each_standard_allows_aliases() {
    refused(&[
        case(
            BB3,
            &[(r#"name="e" valueReference="6""#, r#"name="e" valueReference="5""#)],
            r#"valueReference="5" causality="parameter" variability="tunable""#,
            &["\"e\"", "value reference 5 is also that of \"g\"", "FMI 3.0"],
        ),
        case(
            BB2,
            &[(r#"name="e" valueReference="6""#, r#"name="e" valueReference="5""#)],
            r#"valueReference="5" causality="parameter" variability="tunable""#,
            &["\"e\"", "an alias of \"g\"", "start value"],
        ),
        case(
            BB2,
            &[(
                r#"name="v_min" valueReference="7" variability="constant""#,
                r#"name="v_min" valueReference="5" variability="constant""#,
            )],
            r#"valueReference="5" variability="constant""#,
            &["\"v_min\"", "an alias of \"g\"", "only constants may be aliases of constants"],
        ),
        // the reader's refusal, collected with the others
        case(
            BB2,
            &[(r#"name="v_min""#, r#"name="e""#)],
            r#"<ScalarVariable name="e" valueReference="7""#,
            &["\"e\"", "a second variable named `e`"],
        ),
    ]);
}

#[test]
fn units_display_units_and_declared_types_that_resolve() {
    refused(&[
        case(
            BB3,
            &[(r#"min="0.5" max="1""#, r#"min="0.5" max="1" unit="kg""#)],
            r#"unit="kg""#,
            &["\"e\"", "unit \"kg\" is not among the UnitDefinitions"],
        ),
        case(
            BB2,
            &[(r#"unit="m/s2"/>"#, r#"unit="m/s3"/>"#)],
            r#"unit="m/s3""#,
            &["\"Acceleration\"", "\"g\"", "not among the UnitDefinitions"],
        ),
        case(
            BB3,
            &[(r#"displayUnit="ft""#, r#"displayUnit="yd""#)],
            r#"displayUnit="yd""#,
            &["\"h_ft\"", "displayUnit \"yd\" is no DisplayUnit of unit \"m\""],
        ),
        case(
            BB2,
            &[(r#"min="0.5" max="1""#, r#"min="0.5" max="1" displayUnit="%""#)],
            r#"displayUnit="%""#,
            &["\"e\"", "without a unit"],
        ),
        case(
            BB2,
            &[(r#"min="0.5" max="1"/>"#, r#"min="0.5" max="1" declaredType="Nope"/>"#)],
            r#"<Real start="0.7""#,
            &["\"e\"", "declaredType `Nope` is not among the TypeDefinitions"],
        ),
        case(
            FT3,
            &[(
                r#"name="Float64_fixed_parameter" valueReference="5""#,
                r#"name="Float64_fixed_parameter" declaredType="Option" valueReference="5""#,
            )],
            r#"declaredType="Option" valueReference="5""#,
            &["\"Float64_fixed_parameter\"", "<EnumerationType> type, not a <Float64Type> one"],
        ),
    ]);
}

#[test]
fn model_identifiers_are_c_names_and_structured_names_keep_their_grammar() {
    refused(&[
        case(
            BB2,
            &[(r#"modelIdentifier="BouncingBall""#, r#"modelIdentifier="../../tmp/evil""#)],
            r#"modelIdentifier="../../tmp/evil""#,
            &["<ModelExchange>", "not a C identifier"],
        ),
        case(
            BB3,
            &[(r#"modelIdentifier="BouncingBall""#, r#"modelIdentifier="a b""#)],
            r#"modelIdentifier="a b""#,
            &["not a C identifier"],
        ),
        case(
            BB2,
            &[
                ("generationTool=", "variableNamingConvention=\"structured\" generationTool="),
                (r#"name="v_min""#, r#"name="v..min""#),
            ],
            r#"name="v..min""#,
            &["\"v..min\"", "not a structured name", "at character 3"],
        ),
        case(
            BB3,
            &[
                ("generationTool=", "variableNamingConvention=\"structured\" generationTool="),
                (r#"name="e""#, r#"name="1e""#),
            ],
            r#"name="1e""#,
            &["\"1e\"", "not a structured name", "at character 1"],
        ),
        case(BB2, &[(r#"name="v_min""#, "name=\"v&#9;min\"")], "name=\"v&#9;min\"", &["v\tmin", "'\\t'", "flat"]),
    ]);
}

#[test]
fn model_structure_lists_each_output_and_derivative_once_in_range_with_states() {
    refused(&[
        case(
            BB2,
            &[(r#"<Unknown index="4" dependencies=""/>"#, "")],
            r#"<ScalarVariable name="v""#,
            &["\"v\"", "an output, not listed in ModelStructure/Outputs"],
        ),
        case(
            BB3,
            &[(r#"<Output valueReference="3" dependencies=""/>"#, "")],
            r#"<Float64 name="v""#,
            &["\"v\"", "not listed in ModelStructure <Output>"],
        ),
        case(
            BB2,
            &[(r#"<Unknown index="4" dependencies=""/>"#, r#"<Unknown index="2" dependencies=""/>"#)],
            r#"<Unknown index="2" dependencies=""/>
    </Outputs>"#,
            &["\"h\"", "listed twice"],
        ),
        case(
            BB2,
            &[(r#"<Unknown index="4" dependencies=""/>"#, r#"<Unknown index="3" dependencies=""/>"#)],
            r#"<Unknown index="3" dependencies=""/>"#,
            &["\"der(h)\"", "which is no output"],
        ),
        case(
            BB2,
            &[(r#"<Unknown index="4" dependencies=""/>"#, r#"<Unknown index="44" dependencies=""/>"#)],
            r#"index="44""#,
            &["ModelStructure/Outputs", "index 44 names no variable (1 to 8)"],
        ),
        case(
            BB3,
            &[(r#"<Output valueReference="3" dependencies=""/>"#, r#"<Output valueReference="3" dependencies="99"/>"#)],
            r#"dependencies="99""#,
            &["<Output>", "valueReference 99 names no variable"],
        ),
        case(
            BB2,
            &[(r#"dependencies="4" dependenciesKind="constant""#, r#"dependencies="4 2" dependenciesKind="constant""#)],
            r#"dependenciesKind="constant""#,
            &["dependencies lists 2", "dependenciesKind 1"],
        ),
        case(
            BB3,
            &[(
                r#"<InitialUnknown valueReference="2" dependencies="3" dependenciesKind="constant"/>"#,
                r#"<InitialUnknown valueReference="2" dependenciesKind="constant"/>"#,
            )],
            r#"dependenciesKind="constant"/>
    <InitialUnknown valueReference="4""#,
            &["dependenciesKind without dependencies"],
        ),
        case(
            BB2,
            &[(
                r#"<Real derivative="2" declaredType="Velocity"/>"#,
                r#"<Real derivative="6" declaredType="Velocity"/>"#,
            )],
            r#"derivative="6""#,
            &["\"der(h)\"", "names \"g\"", "no state", "continuous Real"],
        ),
        case(
            BB3,
            &[(r#"derivative="1""#, r#"derivative="77""#)],
            r#"derivative="77""#,
            &["\"der(h)\"", "derivative=\"77\" names no variable"],
        ),
        case(
            BB2,
            &[(
                r#"<Unknown index="3" dependencies="4" dependenciesKind="constant"/>"#,
                r#"<Unknown index="2" dependencies="4" dependenciesKind="constant"/>"#,
            )],
            r#"<Unknown index="2" dependencies="4""#,
            &["\"h\"", "no derivative attribute"],
        ),
        case(
            BB3,
            &[(r#"<InitialUnknown valueReference="4" dependencies="5" dependenciesKind="constant"/>"#, "")],
            r#"<Float64 name="der(v)""#,
            &["\"der(v)\"", "an initial unknown", "not listed in ModelStructure <InitialUnknown>"],
        ),
        case(
            BB3,
            &[(r#"<EventIndicator valueReference="1"/>"#, r#"<EventIndicator valueReference="6"/>"#)],
            r#"<EventIndicator"#,
            &["\"e\"", "an event indicator is a continuous"],
        ),
    ]);
}

#[test]
fn every_problem_is_listed_schema_and_rules_alike() {
    let refs = reference_fmus();
    // three faults of the schema, each found
    let edits = [
        (r#"canSerializeFMUstate="true">"#, r#"canSerializeFMUstate="yes">"#),
        (r#"stepSize="1e-2""#, r#"stepSize="x""#),
        (r#"name="g" valueReference="5""#, r#"name="g" foo="1" valueReference="5""#),
    ];
    let (fmu, text) = broken(&refs.join(BB2), &edits, |n, b| vec![(n.to_string(), b)]);
    let (code, problems) = validate(&fmu);
    assert_eq!(code, 1);
    let expected = [
        (r#"canSerializeFMUstate="yes""#, "`yes` is not a boolean"),
        (r#"stepSize="x""#, "`x` is not a number"),
        (r#"foo="1""#, "has no attribute `foo`"),
    ];
    assert_eq!(problems.len(), expected.len(), "{problems:#?}");
    for ((at, words), p) in expected.iter().zip(&problems) {
        assert!(p.starts_with(&format!("modelDescription.xml:{}: ", place(&text, at))) && p.contains(words), "{p}");
        assert!(p.ends_with("(the FMI schema)"), "{p}");
    }
    // faults of three rules in one document, in the order of the document
    let edits = [
        (r#"start="0.7""#, r#"start="2""#),
        (r#"<Unknown index="4" dependencies=""/>"#, ""),
        (r#"name="v_min""#, r#"name="g""#),
    ];
    let (fmu, _) = broken(&refs.join(BB2), &edits, |n, b| vec![(n.to_string(), b)]);
    let (code, problems) = validate(&fmu);
    assert_eq!(code, 1);
    let words = ["\"v\": an output, not listed", "\"e\": start 2 above max 1", "a second variable named `g`"];
    assert_eq!(problems.len(), 3, "{problems:#?}");
    for (p, w) in problems.iter().zip(words) {
        assert!(p.contains(w), "{p} lacks {w}");
    }
}

#[test]
fn the_binaries_of_every_platform_folder_are_checked_from_their_headers() {
    let refs = reference_fmus();
    let so = "binaries/linux64/BouncingBall.so";
    let expect = |entry: &dyn Fn(&str, Vec<u8>) -> Entries, line: &str| {
        let (fmu, _) = broken(&refs.join(BB2), &[], entry);
        let (code, problems) = validate(&fmu);
        assert!(code == 1 && problems.iter().any(|p| p.starts_with(line)), "expected {line}…, got {problems:#?}");
    };
    let same = |n: &str, b: Vec<u8>| vec![(n.to_string(), b)];
    // a function the interface needs, renamed in the export table
    let renamed = |n: &str, b: Vec<u8>| {
        let b = if n == so { replace(&b, b"fmi2DoStep", b"fmi2DoStop") } else { b };
        same(n, b)
    };
    expect(&renamed, &format!("{so}: lacks 1 of the FMI functions the archive's standard needs: fmi2DoStep"));
    let missing = |n: &str, b: Vec<u8>| if n == so { Vec::new() } else { same(n, b) };
    expect(&missing, &format!("{so}: missing"));
    let cut = |n: &str, b: Vec<u8>| {
        let half = b.len() / 2;
        same(n, if n == so { b[..half].to_vec() } else { b })
    };
    expect(&cut, &format!("{so}: "));
    // another platform's folder holding this machine's library
    let windows = |n: &str, b: Vec<u8>| {
        let mut out = same(n, b.clone());
        if n == so {
            out.push(("binaries/win64/BouncingBall.dll".into(), b));
        }
        out
    };
    expect(&windows, "binaries/win64/BouncingBall.dll: ELF x86-64 binary, but binaries/win64 holds PE");
    // an entry name outside the archive's tree
    let outside = |n: &str, b: Vec<u8>| {
        let mut out = same(n, b);
        if n == so {
            out.push(("resources\\a.txt".into(), b"x".to_vec()));
        }
        out
    };
    expect(&outside, "resources\\a.txt: the entry's path holds a backslash");
}

fn replace(bytes: &[u8], old: &[u8], new: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let mut i = 0;
    while let Some(k) = out[i..].windows(old.len()).position(|w| w == old) {
        out[i + k..i + k + old.len()].copy_from_slice(new);
        i += k + old.len();
    }
    assert!(i > 0, "nothing replaced");
    out
}

#[test]
fn what_is_no_archive_is_one_problem() {
    let dir = scratch("validate", "not.fmu");
    std::fs::write(&*dir, b"not a zip").unwrap();
    let (code, problems) = validate(&dir);
    assert_eq!(code, 1);
    assert!(problems.len() == 1 && problems[0].contains("not an FMU archive"), "{problems:?}");
}
