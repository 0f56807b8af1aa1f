//! The plant's FMU table: FMI rules, names of the spec, XML and GUID.

use fmu_plant::fmu::GannetPlantFmu;
use model_description::{fmi2, guid, Causality, Interface};

#[test]
fn table_keeps_the_fmi2_rules() {
    model_description::check_table::<GannetPlantFmu>().unwrap();
}

#[test]
fn the_spec_names_are_there() {
    let names = |c: Causality| {
        GannetPlantFmu::VARIABLES.iter().filter(|v| v.causality == c).map(|v| v.name).collect::<Vec<_>>()
    };
    assert_eq!(
        names(Causality::Input),
        ["tau_X", "tau_Y", "tau_Z", "tau_K", "tau_M", "tau_N", "current_N", "current_E", "current_D"]
    );
    assert_eq!(names(Causality::Output), ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]);
    assert!(names(Causality::Parameter).contains(&"W_minus_B"));
}

#[test]
fn xml_carries_start_values_exactly_and_none_on_calculated_outputs() {
    let xml = fmi2::model_description_xml::<GannetPlantFmu>(fmi_export::fmi2::CAPABILITIES, "test").unwrap();
    assert!(xml.contains(&format!("guid=\"{}\"", guid::<GannetPlantFmu>())));
    assert!(xml.contains(r#"name="m_x" valueReference="100""#));
    assert!(xml.contains(r#"<Real unit="kg" start="49.5"/>"#));
    assert!(xml.contains(r#"<Real unit="kg/m" start="5.92"/>"#));
    // x is initial="calculated": no start value
    let x = xml.split("name=\"x\"").nth(1).unwrap().split("</ScalarVariable>").next().unwrap();
    assert!(x.contains(r#"initial="calculated""#) && !x.contains("start="), "{x}");
    assert!(xml.contains(r#"canGetAndSetFMUstate="true""#) && xml.contains(r#"canSerializeFMUstate="true""#));
}
