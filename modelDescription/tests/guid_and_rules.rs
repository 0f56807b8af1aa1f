//! GUID derivation and the FMI 2.0 table rules, on small test models.

use model_description::{
    check_table, guid, ContinuousState, Deps, Interface, ModelInfo, TableError, Variable, VariableFault,
};

macro_rules! model {
    ($name:ident, $vars:expr) => {
        #[derive(Default)]
        #[allow(dead_code)] // not every test model reads both fields
        struct $name {
            a: f64,
            b: f64,
        }
        impl Interface for $name {
            type Error = std::convert::Infallible;
            const INFO: ModelInfo = ModelInfo::named("T");
            const VARIABLES: &'static [Variable<Self>] = $vars;
        }
    };
}

model!(
    Base,
    &[
        Variable::real_input("a", 1, Some("m"), "", |m: &Base| m.a, |m: &mut Base, v| m.a = v),
        Variable::real_output("b", 2, Some("m"), "", |m: &Base| m.b).output_deps(Deps::On(&["a"])),
    ]
);
model!(
    Renamed,
    &[
        Variable::real_input("a2", 1, Some("m"), "", |m: &Renamed| m.a, |m: &mut Renamed, v| m.a = v),
        Variable::real_output("b", 2, Some("m"), "", |m: &Renamed| m.b).output_deps(Deps::On(&["a2"])),
    ]
);
model!(
    OtherVr,
    &[
        Variable::real_input("a", 3, Some("m"), "", |m: &OtherVr| m.a, |m: &mut OtherVr, v| m.a = v),
        Variable::real_output("b", 2, Some("m"), "", |m: &OtherVr| m.b).output_deps(Deps::On(&["a"])),
    ]
);
model!(
    OtherUnit,
    &[
        Variable::real_input("a", 1, Some("s"), "", |m: &OtherUnit| m.a, |m: &mut OtherUnit, v| m.a = v),
        Variable::real_output("b", 2, Some("m"), "", |m: &OtherUnit| m.b).output_deps(Deps::On(&["a"])),
    ]
);
model!(
    OtherStart,
    &[
        Variable::real_input("a", 1, Some("m"), "", |m: &OtherStart| m.a + 1.0, |m: &mut OtherStart, v| m.a = v),
        Variable::real_output("b", 2, Some("m"), "", |m: &OtherStart| m.b).output_deps(Deps::On(&["a"])),
    ]
);
model!(
    DuplicateName,
    &[
        Variable::real_input("a", 1, None, "", |m: &DuplicateName| m.a, |m: &mut DuplicateName, v| m.a = v),
        Variable::real_output("a", 2, None, "", |m: &DuplicateName| m.b),
    ]
);
model!(BadUnit, &[Variable::real_output("b", 2, Some("furlong"), "", |m: &BadUnit| m.b),]);
model!(
    DepOnOutput,
    &[
        Variable::real_output("a", 1, None, "", |m: &DepOnOutput| m.a),
        Variable::real_output("b", 2, None, "", |m: &DepOnOutput| m.b).output_deps(Deps::On(&["a"])),
    ]
);

model!(TimeVr, &[Variable::real_output("b", 0, Some("m"), "", |m: &TimeVr| m.b),]);
model!(
    SharedVr,
    &[
        Variable::real_output("b", 2, Some("m"), "", |m: &SharedVr| m.b),
        Variable::integer_output("i", 2, "", |m: &SharedVr| m.b as i32),
    ]
);

/// A model with one continuous state, `b`, for the Model Exchange parts.
#[derive(Default)]
struct WithState {
    b: f64,
}
impl Interface for WithState {
    type Error = std::convert::Infallible;
    const INFO: ModelInfo = ModelInfo::named("S");
    const VARIABLES: &'static [Variable<Self>] =
        &[Variable::real_output("b", 2, Some("m"), "", |m: &WithState| m.b).output_deps(Deps::On(&[]))];
    const STATES: &'static [ContinuousState] = &[ContinuousState::new("b", 3, 10.0)];
}

#[test]
fn value_references_are_unique_across_types_and_0_is_times() {
    let e = check_table::<TimeVr>().unwrap_err();
    assert!(matches!(e, TableError::Variable { name: "b", fault: VariableFault::TimeValueReference }), "{e:?}");
    assert_eq!(e.to_string(), "variable `b`: value reference 0 is the FMI 3.0 `time`");
    let e = check_table::<SharedVr>().unwrap_err();
    assert!(matches!(e, TableError::Variable { name: "i", fault: VariableFault::ValueReferenceTwice }), "{e:?}");
}

#[test]
fn a_state_brings_its_derivative_and_model_exchange_to_both_standards() {
    check_table::<WithState>().unwrap();
    let caps = model_description::Capabilities { can_get_and_set_fmu_state: true, can_serialize_fmu_state: true };
    let x2 = model_description::fmi2::model_description_xml::<WithState>(caps, "t").unwrap();
    assert!(x2.contains("<ModelExchange modelIdentifier=\"S\""), "{x2}");
    assert!(x2.contains(r#"name="der(b)" valueReference="3""#) && x2.contains(r#"unit="m/s" derivative="1""#), "{x2}");
    assert!(
        x2.contains(r#"<Unknown index="1" dependencies="1"/>"#),
        "an output that is a state depends on itself: {x2}"
    );
    assert!(x2.contains("<Derivatives>") && x2.contains(r#"nominal="10.0""#), "{x2}");
    let x3 = model_description::fmi3::model_description_xml::<WithState>(caps, "t").unwrap();
    assert!(x3.contains(r#"<Float64 name="time" valueReference="0""#), "{x3}");
    assert!(x3.contains(r#"<ContinuousStateDerivative valueReference="3"/>"#), "{x3}");
    assert!(
        x3.contains(r#"derivative="2""#)
            && x3.contains(r#"<Float64Type name="LengthState" quantity="Length" unit="m" nominal="10.0"/>"#),
        "{x3}"
    );
    assert!(x3.contains(r#"instantiationToken=""#) && x3.contains(&guid::<WithState>()));
}

#[test]
fn guid_changes_with_every_part_of_the_interface() {
    let g = guid::<Base>();
    assert!(g.starts_with('{') && g.ends_with('}') && g.len() == 38, "{g}");
    assert_eq!(g, guid::<Base>());
    for other in [guid::<Renamed>(), guid::<OtherVr>(), guid::<OtherUnit>(), guid::<OtherStart>()] {
        assert_ne!(g, other);
    }
}

#[test]
fn broken_tables_are_refused_with_the_variable_named() {
    check_table::<Base>().unwrap();
    let e = check_table::<DuplicateName>().unwrap_err();
    assert!(matches!(e, TableError::Variable { name: "a", fault: VariableFault::NameTwice }), "{e:?}");
    let e = check_table::<BadUnit>().unwrap_err();
    assert!(matches!(e, TableError::Variable { fault: VariableFault::UnknownUnit("furlong"), .. }), "{e:?}");
    assert!(e.to_string().ends_with("unit `furlong` is not in units::UNITS and units::QUANTITIES"), "{e}");
    let e = check_table::<DepOnOutput>().unwrap_err();
    assert!(matches!(e, TableError::Variable { fault: VariableFault::DependencyNotKnown(_), .. }), "{e:?}");
    assert!(e.to_string().contains("not a known"), "{e}");
}

#[test]
fn xml_declares_feedthrough_by_index() {
    let caps = model_description::Capabilities { can_get_and_set_fmu_state: true, can_serialize_fmu_state: true };
    let xml = model_description::fmi2::model_description_xml::<Base>(caps, "t").unwrap();
    assert!(xml.contains(r#"<Unknown index="2" dependencies="1"/>"#), "{xml}");
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    let e = model_description::fmi2::model_description_xml::<BadUnit>(caps, "t").unwrap_err();
    assert!(matches!(e, model_description::Error::Table(TableError::Variable { .. })), "{e:?}");
}
