//! The engine knows no model: it depends on no model crate (the
//! application, `master/`, adds the mission's analysis).

#[test]
fn the_engine_depends_on_no_model_crate() {
    let manifest = include_str!("../Cargo.toml");
    let deps = manifest.split("[dependencies]").nth(1).expect("a [dependencies] table");
    for model in ["fmu-plant", "fmu-autopilot", "fmu-thrusters", "fmu_plant", "fmu_autopilot", "fmu_thrusters"] {
        assert!(!deps.contains(model), "cosim depends on {model}");
    }
}
