//! A panicking model behind the real C entry points: the call returns
//! fmi2Error, the instance moves to the error phase, the process lives.

use fmi_export::fmi2::types::*;
use fmi_export::{Events, FmuModel};
use model_description::{Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};
use std::ffi::CString;

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Panicky {
    x: f64,
}

impl Interface for Panicky {
    type Error = String; // a test model: its messages are all it needs
    const INFO: ModelInfo = ModelInfo::named("Panicky");
    const VARIABLES: &'static [Variable<Self>] = &[Variable::real_output("x", 1, None, "", |m: &Panicky| m.x)];
}

impl FmuModel for Panicky {
    fn exit_initialization(&mut self, _: f64) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64, _: &mut Events) -> Result<(), String> {
        panic!("deliberate panic in do_step");
    }
}

// The functions `export_fmi2!` would export for `Panicky`, unexported.
fmi_export::fmi2_functions!(Panicky);

#[test]
fn a_panic_becomes_fmi2_error_and_the_error_phase() {
    std::panic::set_hook(Box::new(|_| {})); // keep the test output quiet
    let name = CString::new("p").unwrap();
    let guid = CString::new(model_description::guid::<Panicky>()).unwrap();
    // SAFETY: valid C strings; NULL callbacks and resource location are
    // accepted; the component is used and freed below, once.
    unsafe {
        let c =
            fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), FMI2_ERROR);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), FMI2_ERROR, "error phase: refused, no second panic");
        let vr = [1u32];
        let mut x = [f64::NAN];
        assert_eq!(fmi2GetReal(c, vr.as_ptr(), 1, x.as_mut_ptr()), FMI2_OK);
        assert_eq!(x[0], 0.0);
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, x.as_mut_ptr()), FMI2_ERROR, "NULL array");
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 1), FMI2_ERROR, "NULL component");
        fmi2FreeInstance(c);
    }
    let _ = std::panic::take_hook();
}
