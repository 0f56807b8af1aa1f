//! OSP-IS variable groups: the rules the schema cannot check, and the
//! document's shape (units from the table, groups in the schema's order).

use model_description::osp::{check_groups, model_description_xml, Axis::*, Group, GroupError, GroupKind::*};
use model_description::{Interface, ModelInfo, Variable};

#[derive(Default)]
struct Body {
    f: f64,
    v: f64,
    x: f64,
}

macro_rules! with_groups {
    ($name:ident, $groups:expr) => {
        #[derive(Default)]
        struct $name(Body);
        impl Interface for $name {
            type Error = std::convert::Infallible;
            const INFO: ModelInfo = ModelInfo::named("T");
            const VARIABLES: &'static [Variable<Self>] = &[
                Variable::real_input("f", 1, Some("N"), "", |m: &$name| m.0.f, |m: &mut $name, v| m.0.f = v),
                Variable::real_output("v", 2, Some("m/s"), "", |m: &$name| m.0.v),
                Variable::real_output("x", 3, Some("m"), "", |m: &$name| m.0.x),
                Variable::real_input("g", 4, Some("N"), "", |m: &$name| m.0.f, |m: &mut $name, v| m.0.f = v),
            ];
            const GROUPS: &'static [Group] = $groups;
        }
    };
}

with_groups!(
    Good,
    &[
        Group::leaf(LinearDisplacement, "position", &[("x", X)]),
        Group::port(
            LinearMechanicalPort,
            "port",
            &[Group::leaf(Force, "force", &[("f", X)]), Group::leaf(LinearVelocity, "velocity", &[("v", X)])]
        ),
        Group::leaf(Force, "push", &[("g", Z)]),
    ]
);
with_groups!(NoSuchVariable, &[Group::leaf(Force, "force", &[("h", X)])]);
with_groups!(MixedUnits, &[Group::leaf(Force, "force", &[("f", X), ("v", Y)])]);
with_groups!(
    SameCausality,
    &[Group::port(
        LinearMechanicalPort,
        "port",
        &[Group::leaf(Force, "force", &[("f", X)]), Group::leaf(LinearVelocity, "velocity", &[("g", X)])],
    )]
);
with_groups!(
    HalvesSwapped,
    &[Group::port(
        LinearMechanicalPort,
        "port",
        &[Group::leaf(LinearVelocity, "velocity", &[("v", X)]), Group::leaf(Force, "force", &[("f", X)])],
    )]
);
with_groups!(NameTwice, &[Group::leaf(Force, "a", &[("f", X)]), Group::leaf(LinearDisplacement, "a", &[("x", X)])]);
with_groups!(FourAxes, &[Group::leaf(Force, "force", &[("f", X), ("g", Y), ("f", Z), ("g", X)])]);

#[test]
fn groups_keep_the_rules_of_osp_is() {
    assert_eq!(check_groups::<Good>(), Ok(()));
    let e = check_groups::<NoSuchVariable>().unwrap_err();
    assert!(matches!(e, GroupError::NoVariable { group: "force", variable: "h" }), "{e:?}");
    assert_eq!(e.to_string(), "group `force`: no variable `h`");
    let e = check_groups::<MixedUnits>().unwrap_err();
    assert!(matches!(e, GroupError::Differs { group: "force", variable: "v" }), "{e:?}");
    assert_eq!(e.to_string(), "group `force`: `v` differs from the others in causality or unit");
    let e = check_groups::<SameCausality>().unwrap_err();
    assert!(matches!(e, GroupError::SameCausality { kind: LinearMechanicalPort, group: "port" }), "{e:?}");
    assert_eq!(e.to_string(), "the halves of LinearMechanicalPort `port` must have opposite causalities");
    let e = check_groups::<HalvesSwapped>().unwrap_err();
    assert!(matches!(e, GroupError::Halves { first: Force, second: LinearVelocity, .. }), "{e:?}");
    assert_eq!(e.to_string(), "LinearMechanicalPort `port` must hold a Force then a LinearVelocity");
    let e = check_groups::<NameTwice>().unwrap_err();
    assert!(matches!(e, GroupError::NamedTwice { group: "a" }), "{e:?}");
    assert_eq!(e.to_string(), "variable group `a` is named twice");
    let e = check_groups::<FourAxes>().unwrap_err();
    assert!(matches!(e, GroupError::VariableCount { kind: Force, group: "force" }), "{e:?}");
    assert_eq!(e.to_string(), "Force `force` must hold one to three variables");
    let e = model_description_xml::<HalvesSwapped>().unwrap_err();
    assert!(matches!(e, model_description::Error::Groups { model: "T", fault: GroupError::Halves { .. } }), "{e:?}");
    assert!(e.to_string().starts_with("T: LinearMechanicalPort `port` must hold"), "{e}");
}

#[test]
fn the_document_lists_units_then_groups_in_the_schemas_order() {
    let xml = model_description_xml::<Good>().unwrap();
    let at = |needle: &str| xml.find(needle).unwrap_or_else(|| panic!("no `{needle}` in\n{xml}"));
    assert!(xml.contains(
        r#"<OspModelDescription xmlns="https://open-simulation-platform.com/OspModelDescription/1.0.1" version="1.0">"#
    ));
    // the units the groups use, with their exponents; nothing else
    let unit = |name: &str| {
        let start = at(&format!("<Unit name=\"{name}\">"));
        xml[start..start + xml[start..].find("</Unit>").unwrap()].split_whitespace().collect::<Vec<_>>().join(" ")
    };
    assert_eq!(unit("N"), r#"<Unit name="N"> <BaseUnit kg="1" m="1" s="-2"/>"#);
    assert_eq!(unit("m/s"), r#"<Unit name="m/s"> <BaseUnit m="1" s="-1"/>"#);
    assert_eq!(unit("m"), r#"<Unit name="m"> <BaseUnit m="1"/>"#);
    assert_eq!(xml.matches("<Unit ").count(), 3, "only the units the groups use");
    // Force before LinearDisplacement before LinearMechanicalPort, as the schema orders them
    assert!(at(r#"<Force name="push">"#) < at(r#"<LinearDisplacement name="position">"#));
    assert!(at(r#"<LinearDisplacement name="position">"#) < at(r#"<LinearMechanicalPort name="port">"#));
    assert!(xml.contains(r#"<Variable ref="g" unit="N" axis="z"/>"#), "{xml}");
    assert!(at(r#"<Force name="force">"#) < at(r#"<LinearVelocity name="velocity">"#), "a port's halves in order");
}
