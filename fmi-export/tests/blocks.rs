//! Bulk get and set through a model's `RealBlock`s: any mix of runs, single
//! values and other variables reads and writes what the table's accessors
//! do; the checks (phase, finiteness) are those of one value at a time; a
//! block that disagrees with the table is caught by `check_real_blocks`.

use fmi_export::instance::{Instance, LogSink, Status};
use fmi_export::{check_real_blocks, BlockAt, Error, Events, FmuModel, RealBlock};
use model_description::{DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

/// u (1..=4) is an input vector, y (10..=12) an output vector, s (13) a
/// scalar output computed from them.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Vectors {
    u: [f64; 4],
    y: [f64; 3],
}

type V = Variable<Vectors>;

const INFO: ModelInfo = ModelInfo {
    model_name: "Vectors",
    model_identifier: "Vectors",
    description: "test model",
    author: "tests",
    version: "0",
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
};

const TABLE: &[V] = &[
    V::real_input("u1", 1, None, "", |m| m.u[0], |m, v| m.u[0] = v),
    V::real_input("u2", 2, None, "", |m| m.u[1], |m, v| m.u[1] = v),
    V::real_input("u3", 3, None, "", |m| m.u[2], |m, v| m.u[2] = v),
    V::real_input("u4", 4, None, "", |m| m.u[3], |m, v| m.u[3] = v).range(-100.0, 100.0),
    V::real_output("y1", 10, None, "", |m| m.y[0]).output_deps(Deps::On(&["u1"])),
    V::real_output("y2", 11, None, "", |m| m.y[1]).output_deps(Deps::On(&["u2"])),
    V::real_output("y3", 12, None, "", |m| m.y[2]).output_deps(Deps::On(&["u3"])),
    V::real_output("s", 13, None, "", |m| m.y.iter().sum()).output_deps(Deps::On(&["u1", "u2", "u3"])),
];

impl Interface for Vectors {
    type Error = String; // a test model: its messages are all it needs
    const INFO: ModelInfo = INFO;
    const VARIABLES: &'static [V] = TABLE;
}

/// y_i = 10·u_i; u4 = 99 makes y1 not finite (the model "fails").
fn outputs(u: &[f64; 4], y: &mut [f64; 3]) {
    for i in 0..3 {
        y[i] = 10.0 * u[i];
    }
    if u[3] == 99.0 {
        y[0] = f64::NAN;
    }
}

impl FmuModel for Vectors {
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[
        RealBlock { first_vr: 1, len: 4, get: |m| &m.u, get_mut: |m| &mut m.u },
        RealBlock { first_vr: 10, len: 3, get: |m| &m.y, get_mut: |m| &mut m.y },
    ];
    fn exit_initialization(&mut self, _t: f64) -> Result<(), String> {
        Ok(())
    }
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), String> {
        outputs(&self.u, &mut self.y);
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64, _events: &mut Events) -> Result<(), String> {
        Ok(())
    }
}

/// The same table with a block one value reference off.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Shifted(Vectors);

impl Interface for Shifted {
    type Error = String; // a test model: its messages are all it needs
    const INFO: ModelInfo = INFO;
    const VARIABLES: &'static [Variable<Shifted>] = &[
        Variable::real_input("u1", 1, None, "", |m| m.0.u[0], |m, v| m.0.u[0] = v),
        Variable::real_input("u2", 2, None, "", |m| m.0.u[1], |m, v| m.0.u[1] = v),
    ];
}

impl FmuModel for Shifted {
    const REAL_BLOCKS: &'static [RealBlock<Self>] =
        &[RealBlock { first_vr: 1, len: 2, get: |m| &m.0.u[1..3], get_mut: |m| &mut m.0.u[1..3] }];
    fn exit_initialization(&mut self, _t: f64) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64, _events: &mut Events) -> Result<(), String> {
        Ok(())
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn log(&self, _: Status, _: &str, _: &str) {}
}

fn stepping() -> Instance<Vectors> {
    let mut inst = Instance::<Vectors>::new("v", "{guid}".into(), Box::new(Quiet), false, None);
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

#[test]
fn the_blocks_agree_with_the_table() {
    check_real_blocks::<Vectors>().unwrap();
}

#[test]
fn a_block_off_by_one_reference_is_caught() {
    let e = check_real_blocks::<Shifted>().unwrap_err();
    assert!(matches!(e, Error::BlockReads { at: BlockAt { block: 0, .. }, variable: "u1", .. }), "{e:?}");
    let e = e.to_string();
    assert!(e.starts_with("block 0") && e.contains("`u1` reads 0 where the block holds 1.25"), "{e}");
}

#[test]
fn any_mix_of_runs_reads_what_the_accessors_read() {
    let mut inst = stepping();
    inst.set_real(&[3, 1, 2, 4], &[3.0, 1.0, 2.0, 0.5]).unwrap();
    assert_eq!(inst.model().u, [1.0, 2.0, 3.0, 0.5]);
    let vrs = [10, 11, 12, 13, 12, 11, 1, 2, 3, 4, 4, 11, 12, 10];
    let mut out = [0.0; 14];
    inst.get_real(&vrs, &mut out).unwrap();
    let by_accessor: Vec<f64> = vrs
        .iter()
        .map(|&vr| {
            let v = TABLE.iter().find(|v| v.value_reference == vr).unwrap();
            match &v.access {
                model_description::Access::Real { get, .. } => get(inst.model()),
                _ => unreachable!(),
            }
        })
        .collect();
    assert_eq!(out.to_vec(), by_accessor);
    assert_eq!(out[..4], [10.0, 20.0, 30.0, 60.0]);
}

#[test]
fn a_run_with_one_bad_value_changes_nothing() {
    let mut inst = stepping();
    inst.set_real(&[1, 2, 3, 4], &[1.0, 2.0, 3.0, 4.0]).unwrap();
    let e = inst.set_real(&[1, 2, 3, 4], &[5.0, 6.0, f64::INFINITY, 8.0]).unwrap_err();
    assert!(e.message.contains("`u3` is not finite"), "{}", e.message);
    assert_eq!(inst.model().u, [1.0, 2.0, 3.0, 4.0]);
    let e = inst.set_real(&[1, 2, 10], &[5.0, 6.0, 7.0]).unwrap_err();
    assert!(e.message.contains("`y1`") && e.message.contains("cannot be set"), "{}", e.message);
    assert_eq!(inst.model().u, [1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn a_value_that_is_not_finite_in_a_run_is_named() {
    let mut inst = stepping();
    inst.set_real(&[4], &[99.0]).unwrap();
    let mut out = [0.0; 3];
    let e = inst.get_real(&[10, 11, 12], &mut out).unwrap_err();
    assert!(e.message.contains("output `y1` = NaN"), "{}", e.message);
}

#[test]
fn a_value_outside_its_range_is_refused_and_changes_nothing() {
    let mut inst = stepping();
    inst.set_real(&[1, 2, 3, 4], &[1.0, 2.0, 3.0, 4.0]).unwrap();
    let e = inst.set_real(&[1, 4], &[5.0, 150.0]).unwrap_err();
    assert!(e.message.contains("value 150 for `u4` is outside its range [-100, 100]; refused"), "{}", e.message);
    assert_eq!(inst.model().u, [1.0, 2.0, 3.0, 4.0]);
    inst.set_real(&[4], &[-100.0]).unwrap();
}
