//! The one reading of a system file: names, the connect_by_name rule,
//! typed values, and places (1-based line and column) in every refusal.

use std::path::Path;
use system_format::{
    resolve_with, Causality, Error, Model, Overrides, Port, Resolved, Source, SystemFile, Unresolved, Value, Var,
    VarType,
};

struct V(&'static str, Causality, VarType);

impl Var for V {
    fn name(&self) -> &str {
        self.0
    }
    fn ty(&self) -> VarType {
        self.2
    }
    fn causality(&self) -> Causality {
        self.1
    }
}

use Causality::{Input, Output, Parameter};
use VarType::{Boolean, Float64 as Real, Int32 as Integer};

/// A vehicle with output `x` and input `u`; a controller the other way
/// round; a logger that also has an output `x`.
fn models() -> Vec<Vec<V>> {
    vec![
        vec![V("u", Input, Real), V("done", Output, Boolean), V("mass", Parameter, Real), V("n", Parameter, Integer)],
        vec![V("x", Output, Real), V("u", Output, Real)],
        vec![V("x", Input, Real), V("u", Input, Real)],
    ]
}

fn read(text: &str, instances: &[usize]) -> Result<Resolved, String> {
    read_with(text, instances, &Overrides::default()).map_err(|e| e.to_string())
}

fn read_with(text: &str, instances: &[usize], overrides: &Overrides) -> Result<Resolved, Error> {
    let path = Path::new("system.toml");
    let file: SystemFile = Source { path, text }.parse()?;
    let all = models();
    let chosen: Vec<Model<'_, V>> = instances.iter().map(|&i| Model { model_name: "M", vars: &all[i] }).collect();
    resolve_with(&file, &Source { path, text }, &chosen, overrides)
}

const HEAD: &str = "[experiment]\nstop_time = 10.0\nstep = 0.1\n";

#[test]
fn connect_by_name_takes_the_one_source_and_an_explicit_connection_wins() {
    // instances sort as a (model 0), b (model 1), c (model 2)
    let text = format!("{HEAD}connect_by_name = true\n[instances.a]\nfmu = \"a.fmu\"\n[instances.b]\nfmu = \"b.fmu\"\n[instances.c]\nfmu = \"c.fmu\"\n[[connection]]\nfrom = \"b.x\"\nto = \"c.u\"\n");
    let r = read(&text, &[0, 1, 2]).unwrap();
    let port = |instance, var| Port { instance, var };
    assert_eq!(
        r.connections,
        vec![(port(1, 0), port(2, 1)), (port(1, 1), port(0, 0)), (port(1, 0), port(2, 0))],
        "explicit b.x→c.u first; then a.u←b.u and c.x←b.x by name; c.u keeps its explicit source"
    );
}

#[test]
fn an_ambiguous_input_is_refused_at_the_flag() {
    // two instances of model 1 both offer `u` to a.u
    let text = format!("{HEAD}connect_by_name = true\n[instances.a]\nfmu = \"a.fmu\"\n[instances.b]\nfmu = \"b.fmu\"\n[instances.b2]\nfmu = \"b.fmu\"\n");
    let e = read_with(&text, &[0, 1, 1], &Overrides::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Unresolved { at, fault } if (at.line, at.column) == (4, 19)
            && matches!(&**fault, Unresolved::SeveralOutputs { instance, input, outputs_of }
                if instance == "a" && input == "u" && outputs_of == &["b", "b2"])),
        "{e:?}"
    );
    let e = e.to_string();
    assert!(
        e.starts_with("system.toml:4:19: connect_by_name: input `a.u` matches outputs of several instances (b, b2)"),
        "{e}"
    );
}

#[test]
fn connect_by_name_pairs_connect_only_the_instances_they_name() {
    // b and b2 both offer `u`: the pair b2 → a chooses, and c stays open
    let text = format!(
        "{HEAD}connect_by_name = [[\"b2\", \"a\"]]\n[instances.a]\nfmu = \"a.fmu\"\n[instances.b]\nfmu = \"b.fmu\"\n\
         [instances.b2]\nfmu = \"b.fmu\"\n[instances.c]\nfmu = \"c.fmu\"\n"
    );
    let r = read(&text, &[0, 1, 1, 2]).unwrap();
    assert_eq!(r.connections, vec![(Port { instance: 2, var: 1 }, Port { instance: 0, var: 0 })]);
    let text = format!(
        "{HEAD}connect_by_name = [[\"b\", \"A\"]]\n[instances.a]\nfmu = \"a.fmu\"\n[instances.b]\nfmu = \"b.fmu\"\n"
    );
    let e = read_with(&text, &[0, 1], &Overrides::default()).unwrap_err();
    let fault = Unresolved::UnknownInstance {
        name: "A".into(),
        instances: vec!["a".into(), "b".into()],
        suggestion: Some("a".into()),
    };
    assert!(matches!(&e, Error::Unresolved { fault: f, .. } if **f == fault), "{e:?}");
    let e = e.to_string();
    assert!(e.contains("unknown instance `A`") && e.contains("did you mean `a`?"), "{e}");
}

#[test]
fn a_set_on_the_command_line_is_checked_as_a_parameter_of_the_file_is() {
    let text = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n");
    let set = |target: &str, value: &str| {
        let overrides = Overrides { sets: vec![(target.into(), value.into())], ..Overrides::default() };
        read_with(&text, &[0], &overrides)
    };
    let r = set("a.mass", "2.5").unwrap();
    assert_eq!(r.parameters, vec![(Port { instance: 0, var: 2 }, Value::Real(2.5))]);
    // the fault of a refused --set, which names the argument
    let fault = |e: Error| match e {
        Error::UnresolvedArgument { argument, fault } => (argument, *fault),
        e => panic!("not an argument's fault: {e:?}"),
    };
    let e = set("a.mas", "2.5").unwrap_err();
    assert_eq!(e.to_string(), "--set a.mas=2.5: instance `a` (M) has no variable `mas`; did you mean `mass`?");
    let (argument, f) = fault(e);
    assert_eq!(argument, "--set a.mas=2.5");
    assert!(matches!(&f, Unresolved::NoVariable { suggestion: Some(s), .. } if s == "mass"), "{f:?}");
    assert!(matches!(fault(set("a.u", "x").unwrap_err()).1, Unresolved::NotOfType { .. }));
    assert!(matches!(fault(set("a.done", "1").unwrap_err()).1, Unresolved::NotSettable { .. }));
    assert!(matches!(fault(set("mass", "1").unwrap_err()).1, Unresolved::NotInstanceVariable { .. }));
}

#[test]
fn values_take_the_variables_type() {
    let text = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\nparameters = {{ mass = 30, n = 2 }}\n");
    let r = read(&text, &[0]).unwrap();
    assert_eq!(r.parameters[0].1, Value::Real(30.0), "an integer literal for a Real is a Real");
    assert_eq!(r.parameters[1].1, Value::Integer(2));
    let text = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\nparameters = {{ n = 2.5 }}\n");
    let e = read(&text, &[0]).unwrap_err();
    assert!(e.starts_with("system.toml:6:20: `a.n` is Integer; 2.5 does not fit"), "{e}");
}

#[test]
fn refusals_name_line_and_column() {
    let cases = [
        (
            format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n[[connection]]\nfrom = \"a.done\"\nto = \"z.u\"\n"),
            "system.toml:8:6: unknown instance `z` in `z.u` (instances: a)",
        ),
        (
            format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n[[connection]]\nfrom = \"a.u\"\nto = \"a.u\"\n"),
            "system.toml:7:8: `a.u` is not an output",
        ),
        (
            format!("{HEAD}stop_when = \"a.mass\"\n[instances.a]\nfmu = \"a.fmu\"\n"),
            "system.toml:4:13: stop_when `a.mass` must be a Boolean output",
        ),
        (
            "[experiment]\nstop_time = 1.0\nstep = 0.0\n[instances]\n".to_string(),
            "system.toml:3:8: step = 0 must be > 0",
        ),
        (format!("{HEAD}colour = 1\n[instances]\n"), "system.toml:4:1: unknown field `colour`"),
    ];
    for (text, want) in cases {
        let n = text.matches("[instances.").count();
        let e = read(&text, &[0; 1][..n]).unwrap_err();
        assert!(e.starts_with(want), "expected `{want}`, got `{e}`");
    }
}

#[test]
fn fmu_paths_are_rewritten_and_nothing_else() {
    let text =
        "# a comment\n[experiment]\nstop_time = 1.0 # s\nstep = 0.1\n[instances.a]\nfmu = \"../dist/a.fmu\" # here\n";
    let file: SystemFile = Source { path: Path::new("s.toml"), text }.parse().unwrap();
    let out = file.with_fmu_paths(text, |p| Path::new(p).file_name().map(|f| f.to_string_lossy().into_owned()));
    assert_eq!(out, text.replace("../dist/a.fmu", "a.fmu"));
}

#[test]
fn events_are_typed_sorted_and_set_only_open_inputs() {
    // a (model 0) has input u and parameter mass; c (model 2) has inputs x, u
    let text = format!(
        "{HEAD}[instances.a]\nfmu = \"a.fmu\"\n[instances.c]\nfmu = \"c.fmu\"\n\
         [[event]]\ntime = 5.0\nset = {{ \"c.x\" = 2 }}\n[[event]]\ntime = 1.5\nset = {{ \"a.u\" = 0.5, \"c.u\" = -1.0 }}\n"
    );
    let r = read(&text, &[0, 2]).unwrap();
    let times: Vec<f64> = r.events.iter().map(|e| e.time).collect();
    assert_eq!(times, [1.5, 5.0], "sorted by time");
    assert_eq!(
        r.events[0].sets,
        vec![(Port { instance: 0, var: 0 }, Value::Real(0.5)), (Port { instance: 1, var: 1 }, Value::Real(-1.0))]
    );
    assert_eq!(r.events[1].sets[0].1, Value::Real(2.0), "an integer literal for a Real is a Real");
    assert_eq!(r.events[1].origins, ["system.toml:10:17"]);
    assert!(system_format::is_due(1.5, 1.5 - 1e-12) && !system_format::is_due(1.5, 1.49));
}

#[test]
fn event_refusals_name_line_and_column() {
    let head =
        format!("{HEAD}connect_by_name = true\n[instances.a]\nfmu = \"a.fmu\"\n[instances.b]\nfmu = \"b.fmu\"\n");
    // lines: 9 [[event]], 10 time, 11 set
    let cases = [
        ("time = 10.0\nset = { \"a.mass\" = 1.0 }", "system.toml:10:8: event time 10 s is outside the run [0, 10) s"),
        ("time = -1.0\nset = { \"a.mass\" = 1.0 }", "system.toml:10:8: event time -1 s is outside the run"),
        ("time = 1.0\nset = { \"a.speed\" = 1.0 }", "system.toml:11:9: instance `a` (M) has no variable `speed`"),
        ("time = 1.0\nset = { \"a.mass\" = 1.0 }", "system.toml:11:9: `a.mass` is not an input: an event sets inputs"),
        (
            "time = 1.0\nset = { \"a.u\" = 1.0 }",
            "system.toml:11:9: `a.u` is connected to `b.u`: an event sets only unconnected inputs",
        ),
        ("time = 1.0\nset = {}", "system.toml:10:8: the event sets nothing"),
        ("time = 1.0\nset = { \"a.u\" = 1.0 }\nwhen = 2", "system.toml:12:1: unknown field `when`"),
    ];
    for (event, want) in cases {
        let text = format!("{head}[[event]]\n{event}\n");
        let e = read(&text, &[0, 1]).unwrap_err();
        assert!(e.starts_with(want), "expected `{want}`, got `{e}`");
    }
}

#[test]
fn the_output_interval_is_a_whole_number_of_steps() {
    let ok = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n[output]\ninterval = 0.5\n");
    assert_eq!(read(&ok, &[0]).unwrap().record_every, 5);
    let none = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n");
    assert_eq!(read(&none, &[0]).unwrap().record_every, 1);
    let bad = format!("{HEAD}[instances.a]\nfmu = \"a.fmu\"\n[output]\ninterval = 0.25\n");
    let e = read(&bad, &[0]).unwrap_err();
    assert!(e.starts_with("system.toml:7:12: interval = 0.25 s is not a whole number of steps of 0.1 s"), "{e}");
}
