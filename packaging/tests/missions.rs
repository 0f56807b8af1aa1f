//! Packaging ships the system files `packaging::MISSIONS` lists and no
//! other file of `missions/` (a user's copy there is neither read nor
//! shipped), and checks every one of them before it builds anything.

use packaging::{Options, Packed, Standard, MISSIONS, MISSION_FILES, SCENARIOS};
use std::path::{Path, PathBuf};

fn missions() -> PathBuf {
    packaging::workspace_root().join("missions")
}

/// A scratch folder, removed with everything in it when dropped.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("gannet-packaging-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// `dir/missions/` with a copy of every shipped mission.
fn copy_of_ours(dir: &Path) -> PathBuf {
    let m = dir.join("missions");
    std::fs::create_dir_all(&m).unwrap();
    for name in MISSIONS {
        std::fs::copy(missions().join(name), m.join(name)).unwrap();
    }
    m
}

#[test]
fn the_shipped_missions_pass_the_check_and_every_list_names_only_them() {
    packaging::check_missions(&missions()).unwrap();
    for (name, _, _) in MISSION_FILES {
        assert!(MISSIONS.contains(&name), "{name} is written for other masters but not shipped");
    }
    for (name, _) in SCENARIOS {
        assert!(MISSIONS.contains(&name), "{name} becomes a scenario but is not shipped");
    }
    // every mission the project keeps in git is shipped (where git knows)
    let git = std::process::Command::new("git")
        .args(["ls-files", "missions"])
        .current_dir(packaging::workspace_root())
        .output();
    if let Some(out) = git.ok().filter(|o| o.status.success() && !o.stdout.is_empty()) {
        for file in String::from_utf8_lossy(&out.stdout).lines().filter(|l| l.ends_with(".toml")) {
            let name = Path::new(file).file_name().unwrap().to_str().unwrap();
            assert!(MISSIONS.contains(&name), "{file} is in git but not in packaging::MISSIONS");
        }
    }
}

#[test]
fn a_users_file_in_missions_is_neither_read_nor_shipped() {
    let dir = scratch("user");
    let m = copy_of_ours(&dir.0);
    std::fs::write(m.join("my-broken.toml"), "[experiment\nstop_time = ").unwrap();
    std::fs::copy(missions().join("paper.toml"), m.join("my-copy.toml")).unwrap();
    packaging::check_missions(&m).unwrap();
    // the archives' places, for the system files to sit beside
    let out = dir.0.join("dist");
    std::fs::create_dir_all(&out).unwrap();
    for t in packaging::targets() {
        for s in [Standard::Fmi2, Standard::Fmi3] {
            std::fs::write(out.join(s.file_name(t.model_identifier)), b"").unwrap();
        }
    }
    let written = packaging::dist_system_files(&m, &out).unwrap();
    let names: Vec<String> =
        written.iter().map(|w| w.path.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, MISSIONS);
    for user in ["my-broken.toml", "my-copy.toml"] {
        assert!(!out.join(user).exists(), "{user} was shipped");
    }
    let paper = std::fs::read_to_string(out.join("paper.toml")).unwrap();
    assert!(paper.contains(r#"fmu = "GannetPlant.fmu""#), "beside the FMUs: {paper}");
    // a shipped mission whose FMU is not packed is refused, by name
    std::fs::remove_file(out.join("GannetSensors.fmu")).unwrap();
    let err = packaging::dist_system_files(&m, &out).err().expect("refused").to_string();
    assert!(err.contains("GannetSensors.fmu: not packed") && err.contains(".toml runs it"), "{err}");
}

#[test]
fn a_broken_shipped_mission_stops_packaging_before_the_build() {
    let dir = scratch("broken");
    let m = copy_of_ours(&dir.0);
    let text = std::fs::read_to_string(m.join("paper.toml")).unwrap();
    assert!(text.contains("\nwaypoints = "), "the paper mission sets the way-points");
    let line = 1 + text.lines().position(|l| l.starts_with("waypoints = ")).unwrap();
    std::fs::write(m.join("paper.toml"), text.replace("\nwaypoints = ", "\nwaypoint = ")).unwrap();
    let out = dir.0.join("dist");
    let options = Options {
        missions: m.clone(),
        build: packaging::Build::Native,
        platforms: packaging::build::host().folders.to_vec(),
        ..Options::default()
    };
    let start = std::time::Instant::now();
    let err = packaging::build_all(&out, &options).err().expect("refused").to_string();
    assert!(err.contains(&format!("paper.toml:{line}:")) && err.contains("`waypoint`"), "{err}");
    assert!(start.elapsed().as_secs() < 20, "refused before building: {:?}", start.elapsed());
    assert!(!out.exists(), "nothing built, nothing written");
    // a shipped file that is missing is named
    std::fs::write(m.join("paper.toml"), text).unwrap();
    std::fs::remove_file(m.join("sensors.toml")).unwrap();
    let err = packaging::check_missions(&m).expect_err("refused").to_string();
    assert!(err.contains("sensors.toml"), "{err}");
}
