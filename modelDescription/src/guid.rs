//! A GUID derived from the interface, so it changes whenever the interface
//! (or a start value) does, and two different FMUs never share one.

use crate::{Access, Interface};
use std::fmt::Write;

/// Namespace for our name-based (v5) UUIDs.
const NAMESPACE: uuid::Uuid = uuid::Uuid::from_u128(0x6a1d_4f0e_9c3b_4b8e_8f2a_3c5d_7e9f_1a2b);

/// The canonical text of the interface that the GUID hashes.
pub fn interface_text<M: Interface>() -> String {
    let info = M::INFO;
    let start = M::default();
    let mut s = format!("{}|{}|{}\n", info.model_name, info.model_identifier, info.version);
    for v in M::VARIABLES {
        let start_text = match &v.access {
            Access::Real { get, .. } => format!("{:e}", get(&start)),
            Access::Integer { get, .. } => get(&start).to_string(),
            Access::Boolean { get, .. } => get(&start).to_string(),
            Access::String { get, .. } => get(&start),
        };
        let _ = writeln!(
            s,
            "{}|{}|{}|{}|{}|{:?}|{:?}|{}|{:?}|{:?}",
            v.name,
            v.value_reference,
            v.var_type().as_str(),
            v.causality.as_str(),
            v.variability.as_str(),
            v.initial,
            v.unit(),
            start_text,
            v.output_deps,
            v.initial_deps,
        );
    }
    for st in M::STATES {
        let _ = writeln!(s, "state|{}|{}|{:e}", st.variable, st.derivative_vr, st.nominal);
    }
    s
}

/// `{xxxxxxxx-xxxx-5xxx-xxxx-xxxxxxxxxxxx}`, a UUID v5 of [`interface_text`].
pub fn guid<M: Interface>() -> String {
    let id = uuid::Uuid::new_v5(&NAMESPACE, interface_text::<M>().as_bytes());
    format!("{{{id}}}")
}
