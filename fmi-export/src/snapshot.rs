//! FMU state: everything that evolves, captured and (de)serialized.

use crate::instance::Phase;
use crate::Error;
use serde::{Deserialize, Serialize};

/// A saved FMU state. The GUID guards against restoring a state into
/// another FMU.
#[derive(Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub guid: String,
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub outputs_stale: bool,
    pub model: M,
}

impl<M: Serialize + serde::de::DeserializeOwned> Snapshot<M> {
    /// postcard's compact binary form: every double is stored as its eight
    /// bytes, so a restored state reproduces a run bit for bit, and a state
    /// that holds ±∞ or NaN (a model pushed past its range) round-trips too
    /// (JSON writes those as `null` and cannot read them back).
    pub fn to_bytes(&self) -> Result<Vec<u8>, Error> {
        postcard::to_stdvec(self).map_err(Error::SerializeState)
    }

    /// A state from its bytes, refused unless it is one of the FMU of `guid`.
    pub fn from_bytes(bytes: &[u8], guid: &str) -> Result<Self, Error> {
        let s: Self = postcard::from_bytes(bytes).map_err(Error::InvalidState)?;
        if s.guid != guid {
            return Err(Error::OtherFmu { found: s.guid, expected: guid.to_string() });
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_of_another_fmu_or_no_state_is_refused() {
        let s = Snapshot {
            guid: "{a}".into(),
            phase: Phase::StepMode,
            time: 1.0,
            start_time: 0.0,
            outputs_stale: false,
            model: 2.5f64,
        };
        let bytes = s.to_bytes().unwrap();
        assert_eq!(Snapshot::<f64>::from_bytes(&bytes, "{a}").unwrap().model, 2.5);
        let e = Snapshot::<f64>::from_bytes(&bytes, "{b}").err().unwrap();
        assert!(matches!(&e, Error::OtherFmu { found, expected } if found == "{a}" && expected == "{b}"), "{e:?}");
        assert_eq!(e.to_string(), "serialized FMU state belongs to another FMU (GUID {a}, expected {b})");
        let e = Snapshot::<f64>::from_bytes(&bytes[..3], "{a}").err().unwrap();
        assert!(matches!(e, Error::InvalidState(_)), "{e:?}");
        assert!(e.to_string().starts_with("serialized FMU state is not valid: "), "{e}");
    }
}
