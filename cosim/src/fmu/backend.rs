//! The four ways the master drives an FMU: FMI 2.0 or 3.0, Co-Simulation
//! or Model Exchange (integrated here, with its events: [`super::events`]).
//! An enum rather than a trait object, so that the hot get/set calls stay
//! direct; FMI 2.0 and 3.0 instances share the Model Exchange calls through
//! [`MeCalls`].

use super::buffer::Buffer;
use super::events::Integrated;
use fmi_import::ffi::{fmi2, fmi3};
use fmi_import::{CallError, CallResult, EventInfo, Health, Stepped};
use std::ffi::CString;

pub enum Backend {
    Cs2(fmi2::Instance),
    Me2(Integrated<fmi2::Instance>),
    Cs3(fmi3::Instance),
    Me3(Integrated<fmi3::Instance>),
}

/// The Model Exchange calls of an instance, the same for both standards.
pub trait MeCalls {
    fn enter_event_mode(&mut self) -> CallResult;
    fn update_discrete_states(&mut self) -> CallResult<EventInfo>;
    fn enter_continuous_time_mode(&mut self) -> CallResult;
    fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)>;
    fn set_time(&mut self, t: f64) -> CallResult;
    fn set_continuous_states(&mut self, x: &[f64]) -> CallResult;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult;
    fn get_nominals(&mut self, n: &mut [f64]) -> CallResult;
}

macro_rules! me_calls {
    ($t:ty, $update:ident) => {
        impl MeCalls for $t {
            fn enter_event_mode(&mut self) -> CallResult {
                <$t>::enter_event_mode(self)
            }
            fn update_discrete_states(&mut self) -> CallResult<EventInfo> {
                <$t>::$update(self)
            }
            fn enter_continuous_time_mode(&mut self) -> CallResult {
                <$t>::enter_continuous_time_mode(self)
            }
            fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
                <$t>::completed_integrator_step(self)
            }
            #[inline]
            fn set_time(&mut self, t: f64) -> CallResult {
                <$t>::set_time(self, t)
            }
            #[inline]
            fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
                <$t>::set_continuous_states(self, x)
            }
            fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
                <$t>::get_continuous_states(self, x)
            }
            #[inline]
            fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
                <$t>::get_derivatives(self, dx)
            }
            fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
                <$t>::get_event_indicators(self, z)
            }
            fn get_nominals(&mut self, n: &mut [f64]) -> CallResult {
                <$t>::get_nominals(self, n)
            }
        }
    };
}
me_calls!(fmi2::Instance, new_discrete_states);
me_calls!(fmi3::Instance, update_discrete_states);

/// One body for the two FMI 2.0 kinds (`$i`) and one for the two FMI 3.0
/// kinds (`$j`).
macro_rules! by_version {
    ($self:ident, $i:ident => $body2:expr, $j:ident => $body3:expr) => {
        match $self {
            Backend::Cs2($i) => $body2,
            Backend::Me2(Integrated { inst: $i, .. }) => $body2,
            Backend::Cs3($j) => $body3,
            Backend::Me3(Integrated { inst: $j, .. }) => $body3,
        }
    };
}

/// A call the standard of the FMU has no function for (never made).
fn no_such_type(call: &'static str, what: &str) -> CallError {
    fmi2::not_supported(call, &format!("FMI 2.0 has no {what} type"))
}

impl Backend {
    /// Float64 (FMI 2.0 Real): the values most runs move, straight.
    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        by_version!(self, i => i.get_real(vrs, out), j => j.get_float64(vrs, out))
    }

    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        by_version!(self, i => i.set_real(vrs, values), j => j.set_float64(vrs, values))
    }

    /// Every value of every variable of `vrs` (arrays whole) into `buf`,
    /// which holds room for them and says their type.
    #[inline]
    pub fn get(&mut self, vrs: &[u32], buf: &mut Buffer) -> CallResult {
        match self {
            Backend::Cs2(i) | Backend::Me2(Integrated { inst: i, .. }) => match buf {
                Buffer::F64(v) => i.get_real(vrs, v),
                Buffer::I32(v) => i.get_integer(vrs, v),
                Buffer::Bool(v) => i.get_boolean(vrs, v),
                Buffer::Str(v) => {
                    *v = i.get_string(vrs)?;
                    Ok(())
                }
                _ => Err(no_such_type("fmi2Get", "such")),
            },
            Backend::Cs3(j) | Backend::Me3(Integrated { inst: j, .. }) => match buf {
                Buffer::F32(v) => j.get_float32(vrs, v),
                Buffer::F64(v) => j.get_float64(vrs, v),
                Buffer::I8(v) => j.get_int8(vrs, v),
                Buffer::U8(v) => j.get_uint8(vrs, v),
                Buffer::I16(v) => j.get_int16(vrs, v),
                Buffer::U16(v) => j.get_uint16(vrs, v),
                Buffer::I32(v) => j.get_int32(vrs, v),
                Buffer::U32(v) => j.get_uint32(vrs, v),
                Buffer::I64(v) => j.get_int64(vrs, v),
                Buffer::U64(v) => j.get_uint64(vrs, v),
                Buffer::Bool(v) => j.get_boolean(vrs, v),
                Buffer::Str(v) => {
                    let n = v.len();
                    *v = j.get_string(vrs, n)?;
                    Ok(())
                }
                Buffer::Bin(v) => {
                    let n = v.len();
                    *v = j.get_binary(vrs, n)?;
                    Ok(())
                }
            },
        }
    }

    /// Set every value of `buf` to the variables of `vrs`.
    pub fn set(&mut self, vrs: &[u32], buf: &Buffer) -> CallResult {
        let strings = |v: &[String]| -> Result<Vec<CString>, CallError> {
            v.iter()
                .map(|s| {
                    CString::new(s.as_str())
                        .map_err(|_| fmi2::not_supported("fmiSetString", "a string with a NUL byte cannot cross C"))
                })
                .collect()
        };
        match self {
            Backend::Cs2(i) | Backend::Me2(Integrated { inst: i, .. }) => match buf {
                Buffer::F64(v) => i.set_real(vrs, v),
                Buffer::I32(v) => i.set_integer(vrs, v),
                Buffer::Bool(v) => i.set_boolean(vrs, v),
                Buffer::Str(v) => i.set_string(vrs, &strings(v)?),
                _ => Err(no_such_type("fmi2Set", "such")),
            },
            Backend::Cs3(j) | Backend::Me3(Integrated { inst: j, .. }) => match buf {
                Buffer::F32(v) => j.set_float32(vrs, v),
                Buffer::F64(v) => j.set_float64(vrs, v),
                Buffer::I8(v) => j.set_int8(vrs, v),
                Buffer::U8(v) => j.set_uint8(vrs, v),
                Buffer::I16(v) => j.set_int16(vrs, v),
                Buffer::U16(v) => j.set_uint16(vrs, v),
                Buffer::I32(v) => j.set_int32(vrs, v),
                Buffer::U32(v) => j.set_uint32(vrs, v),
                Buffer::I64(v) => j.set_int64(vrs, v),
                Buffer::U64(v) => j.set_uint64(vrs, v),
                Buffer::Bool(v) => j.set_boolean(vrs, v),
                Buffer::Str(v) => j.set_string(vrs, &strings(v)?),
                Buffer::Bin(v) => j.set_binary(vrs, v),
            },
        }
    }

    /// A Model Exchange instance in continuous-time mode about to take a
    /// discrete input enters event mode first (the standard sets those in
    /// event mode only); its next step starts with the event iteration.
    pub fn before_discrete_set(&mut self) -> CallResult {
        match self {
            Backend::Me2(m) => m.before_discrete_set(),
            Backend::Me3(m) => m.before_discrete_set(),
            _ => Ok(()),
        }
    }

    /// FMI 3.0 Configuration Mode, where structural parameters are set.
    pub fn enter_configuration_mode(&mut self) -> CallResult {
        by_version!(self, _i => Err(fmi2::not_supported("fmi2EnterConfigurationMode", "FMI 2.0 has no structural parameters")),
            j => j.enter_configuration_mode())
    }

    pub fn exit_configuration_mode(&mut self) -> CallResult {
        by_version!(self, _i => Ok(()), j => j.exit_configuration_mode())
    }

    /// Set up the experiment and enter initialization mode.
    pub fn setup(&mut self, start: f64, stop: f64) -> CallResult {
        by_version!(self, i => i.enter_initialization_mode(None, start, Some(stop)),
            j => j.enter_initialization_mode(None, start, Some(stop)))
    }

    /// Leave initialization mode; a Model Exchange instance then settles
    /// its discrete states, enters continuous-time mode and hands over its
    /// initial states. `Ok(true)`: the FMU ended the simulation there.
    pub fn exit_initialization(&mut self) -> CallResult<bool> {
        match self {
            Backend::Cs2(i) => i.exit_initialization_mode().map(|()| false),
            Backend::Cs3(j) => j.exit_initialization_mode().map(|()| false),
            Backend::Me2(m) => {
                m.inst.exit_initialization_mode()?;
                m.after_initialization()
            }
            Backend::Me3(m) => {
                m.inst.exit_initialization_mode()?;
                m.after_initialization()
            }
        }
    }

    /// Advance from `t` to `t + h`: the FMU's own step, or the master's
    /// integrator with the FMU's events. Where the FMU ended the
    /// simulation, [`Stepped`] says so and when.
    #[inline(always)]
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult<Stepped> {
        match self {
            Backend::Cs2(i) => i.do_step(t, h),
            Backend::Cs3(j) => j.do_step(t, h),
            Backend::Me2(m) => m.step(t, h),
            Backend::Me3(m) => m.step(t, h),
        }
    }

    pub fn reset(&mut self) -> CallResult {
        match self {
            Backend::Cs2(i) => i.reset(),
            Backend::Cs3(j) => j.reset(),
            Backend::Me2(m) => m.reset(|i| i.reset()),
            Backend::Me3(m) => m.reset(|j| j.reset()),
        }
    }

    pub fn terminate(&mut self) -> CallResult {
        by_version!(self, i => i.terminate(), j => j.terminate())
    }

    /// What the instance may still be called for (fmi-import's record of
    /// what its calls returned).
    pub fn health(&self) -> Health {
        by_version!(self, i => i.health(), j => j.health())
    }

    /// The errors the instance logged and no failed call has taken.
    pub fn take_logged_errors(&self) -> Option<String> {
        match self {
            Backend::Cs2(i) | Backend::Me2(Integrated { inst: i, .. }) => i.sink().take_errors(),
            Backend::Cs3(j) | Backend::Me3(Integrated { inst: j, .. }) => j.sink().take_errors(),
        }
    }
}
