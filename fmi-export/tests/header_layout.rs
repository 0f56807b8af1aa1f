//! Our hand-written FMI 2.0 C types against bindgen's reading of the
//! official headers (`fmi-sys`).

use fmi_export::fmi2::types::*;
use fmi_sys::fmi2 as h;
use std::mem::{align_of, offset_of, size_of};

#[test]
fn callback_struct_matches_the_header() {
    assert_eq!(size_of::<Fmi2CallbackFunctions>(), size_of::<h::fmi2CallbackFunctions>());
    assert_eq!(align_of::<Fmi2CallbackFunctions>(), align_of::<h::fmi2CallbackFunctions>());
    assert_eq!(offset_of!(Fmi2CallbackFunctions, logger), offset_of!(h::fmi2CallbackFunctions, logger));
    assert_eq!(offset_of!(Fmi2CallbackFunctions, allocate_memory), offset_of!(h::fmi2CallbackFunctions, allocateMemory));
    assert_eq!(offset_of!(Fmi2CallbackFunctions, free_memory), offset_of!(h::fmi2CallbackFunctions, freeMemory));
    assert_eq!(offset_of!(Fmi2CallbackFunctions, step_finished), offset_of!(h::fmi2CallbackFunctions, stepFinished));
    assert_eq!(
        offset_of!(Fmi2CallbackFunctions, component_environment),
        offset_of!(h::fmi2CallbackFunctions, componentEnvironment)
    );
}

#[test]
fn scalar_types_and_constants_match_the_header() {
    assert_eq!(size_of::<Fmi2Real>(), size_of::<h::fmi2Real>());
    assert_eq!(size_of::<Fmi2Integer>(), size_of::<h::fmi2Integer>());
    assert_eq!(size_of::<Fmi2Boolean>(), size_of::<h::fmi2Boolean>());
    assert_eq!(size_of::<Fmi2ValueReference>(), size_of::<h::fmi2ValueReference>());
    assert_eq!(size_of::<Fmi2Status>(), size_of::<h::fmi2Status>());
    assert_eq!(FMI2_OK as i64, h::fmi2Status_fmi2OK as i64);
    assert_eq!(FMI2_WARNING as i64, h::fmi2Status_fmi2Warning as i64);
    assert_eq!(FMI2_DISCARD as i64, h::fmi2Status_fmi2Discard as i64);
    assert_eq!(FMI2_ERROR as i64, h::fmi2Status_fmi2Error as i64);
    assert_eq!(FMI2_FATAL as i64, h::fmi2Status_fmi2Fatal as i64);
    assert_eq!(FMI2_CO_SIMULATION as i64, h::fmi2Type_fmi2CoSimulation as i64);
    assert_eq!(FMI2_MODEL_EXCHANGE as i64, h::fmi2Type_fmi2ModelExchange as i64);
    assert_eq!(FMI2_LAST_SUCCESSFUL_TIME as i64, h::fmi2StatusKind_fmi2LastSuccessfulTime as i64);
    assert_eq!(FMI2_TERMINATED as i64, h::fmi2StatusKind_fmi2Terminated as i64);
    assert_eq!(FMI2_TRUE as i64, h::fmi2True as i64);
    assert_eq!(FMI2_FALSE as i64, h::fmi2False as i64);
}
