//! docs/osp.md names every OSP-IS group of the three models, as the variable
//! table's `GROUPS` declare them, so the page users read cannot drift from
//! the files packaging writes.

use model_description::Interface;

fn names<M: Interface>() -> Vec<&'static str> {
    M::GROUPS.iter().flat_map(|g| g.with_nested()).map(|g| g.name).collect()
}

#[test]
fn the_osp_page_names_every_group() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/osp.md")).unwrap();
    let mut all = names::<fmu_plant::fmu::GannetPlantFmu>();
    all.extend(names::<fmu_autopilot::fmu::MracAutopilotFmu>());
    all.extend(names::<fmu_thrusters::fmu::GannetThrustersFmu>());
    assert!(all.len() >= 10, "{all:?}");
    for name in all {
        assert!(page.contains(&format!("`{name}`")), "docs/osp.md does not name group `{name}`");
    }
}
