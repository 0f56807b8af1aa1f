//! FMI 3.0 C types (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).
//!
//! Written out by hand rather than taken from `fmi-sys`, for the reason
//! given in `fmi2/types.rs`; checked against the official headers in
//! `tests/header_layout.rs`.

use libc::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float32 = f32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int8 = i8;
pub type Fmi3UInt8 = u8;
pub type Fmi3Int16 = i16;
pub type Fmi3UInt16 = u16;
pub type Fmi3Int32 = i32;
pub type Fmi3UInt32 = u32;
pub type Fmi3Int64 = i64;
pub type Fmi3UInt64 = u64;
/// C `bool`. Read as a byte, so that a master passing a value other than
/// 0 or 1 is not undefined behaviour on our side: any non-zero is true.
pub type Fmi3Boolean = u8;
pub type Fmi3Char = c_char;
pub type Fmi3String = *const Fmi3Char;
pub type Fmi3Byte = u8;
pub type Fmi3Binary = *const Fmi3Byte;
/// C `bool`, as [`Fmi3Boolean`].
pub type Fmi3Clock = u8;
/// C enums are `int`-sized on every platform FMI targets.
pub type Fmi3Status = c_int;
pub type Fmi3DependencyKind = c_int;
pub type Fmi3IntervalQualifier = c_int;

pub const FMI3_TRUE: Fmi3Boolean = 1;
pub const FMI3_FALSE: Fmi3Boolean = 0;

pub const FMI3_OK: Fmi3Status = 0;
pub const FMI3_WARNING: Fmi3Status = 1;
pub const FMI3_DISCARD: Fmi3Status = 2;
pub const FMI3_ERROR: Fmi3Status = 3;
pub const FMI3_FATAL: Fmi3Status = 4;

/// `fmi3LogMessageCallback`: not variadic, unlike FMI 2.0's logger.
pub type Fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(env: Fmi3InstanceEnvironment, status: Fmi3Status, category: Fmi3String, message: Fmi3String),
>;
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        env: Fmi3InstanceEnvironment,
        intermediate_update_time: Fmi3Float64,
        intermediate_variable_set_requested: Fmi3Boolean,
        intermediate_variable_get_allowed: Fmi3Boolean,
        intermediate_step_finished: Fmi3Boolean,
        can_return_early: Fmi3Boolean,
        early_return_requested: *mut Fmi3Boolean,
        early_return_time: *mut Fmi3Float64,
    ),
>;
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(env: Fmi3InstanceEnvironment)>;
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type Fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
