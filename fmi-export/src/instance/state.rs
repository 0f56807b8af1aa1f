//! FMU state: snapshots of an instance, restored and (de)serialized.

use super::{CallResult, Fail, Instance};
use crate::model::FmuModel;
use crate::snapshot::Snapshot;

impl<M: FmuModel> Instance<M> {
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            guid: self.guid.clone(),
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            outputs_stale: self.outputs_stale,
            model: self.model.clone(),
        }
    }

    pub fn restore(&mut self, s: &Snapshot<M>) -> CallResult {
        if s.guid != self.guid {
            return Err(Fail::error("the FMU state belongs to another FMU"));
        }
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.outputs_stale = s.outputs_stale;
        self.model = s.model.clone();
        Ok(())
    }

    pub fn serialize_state(&self, s: &Snapshot<M>) -> CallResult<Vec<u8>> {
        s.to_bytes().map_err(Fail::from)
    }

    pub fn deserialize_state(&self, bytes: &[u8]) -> CallResult<Snapshot<M>> {
        Snapshot::from_bytes(bytes, &self.guid).map_err(Fail::from)
    }
}
