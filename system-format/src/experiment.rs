//! The experiment a run takes, and the one check of it: whoever gives the
//! numbers (a system file and `run`'s flags, `simulate`'s flags and the
//! model description, a campaign), the same rules and the same words. Here,
//! below both the system file's reader and the engine, so that each checks
//! with it.

/// The experiment a run takes: start, stop and communication step (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

/// The number of an [`Experiment`] at fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    Start,
    Stop,
    Step,
}

impl Field {
    /// The system file's name of the number.
    pub fn key(self) -> &'static str {
        match self {
            Field::Start => "start_time",
            Field::Stop => "stop_time",
            Field::Step => "step",
        }
    }
}

/// Why an experiment cannot be run: which number, its value, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{value} {why}")]
pub struct ExperimentFault {
    pub field: Field,
    pub value: f64,
    pub why: String,
}

impl Experiment {
    /// The one check of an experiment, whoever gives it (a system file and
    /// `run`'s flags, `simulate`'s flags and the model description, a
    /// campaign): finite times, a run that ends after it starts, a
    /// positive step no longer than the run.
    pub fn check(&self) -> std::result::Result<(), ExperimentFault> {
        let fault = |field, value, why: String| Err(ExperimentFault { field, value, why });
        for (field, t) in [(Field::Start, self.start), (Field::Stop, self.stop), (Field::Step, self.step)] {
            if let Some(why) = crate::file::not_a_time(t) {
                return fault(field, t, why);
            }
        }
        if self.step <= 0.0 {
            return fault(Field::Step, self.step, "must be > 0 (the communication step, in seconds)".into());
        }
        if self.stop <= self.start {
            return fault(Field::Stop, self.stop, format!("must be > {} (the start time, in seconds)", self.start));
        }
        if self.step > self.stop - self.start {
            let why =
                format!("is longer than the run ({} s to {} s): not one step would be taken", self.start, self.stop);
            return fault(Field::Step, self.step, why);
        }
        Ok(())
    }
}
