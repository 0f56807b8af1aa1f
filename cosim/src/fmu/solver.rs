//! The master's own integrators for Model Exchange FMUs, with the inputs
//! held over each communication step (as a Co-Simulation FMU holds them).
//!
//! * `rk4`: classical RK4, one step per communication step. Written by
//!   hand because the stage and update expressions must be in the same
//!   order as the plant's own RK4 (`fmu_plant::Plant::step`): with the
//!   plant's internal step equal to the communication step the two then
//!   give the same doubles, which is how the tests check the ME path.
//! * `dopri5`: adaptive Dormand–Prince 5(4) from the `ode_solvers` crate,
//!   restarted at every communication point (inputs jump there).

use fmi_import::{CallError, CallResult};
use ode_solvers::dop_shared::IntegrationError as Dop;
use std::cell::RefCell;

/// Why an integration step failed.
#[derive(Debug, thiserror::Error)]
pub enum IntegrationError {
    /// The system could not give its derivatives (an FMI call failed).
    #[error(transparent)]
    System(#[from] CallError),
    /// An RK4 step from `t` left state `state` no longer finite.
    #[error("RK4 step from t = {t} s: state {state} is no longer finite")]
    Rk4NotFinite { t: f64, state: usize },
    /// Dopri5 from `t` could not reach the end of the step.
    #[error("Dopri5 from t = {t} s: {fault}")]
    Dopri5 { t: f64, fault: Dopri5Fault },
}

/// What stopped Dopri5.
#[derive(Debug, thiserror::Error)]
pub enum Dopri5Fault {
    /// The system's derivatives or event indicators (an FMI call failed).
    #[error(transparent)]
    System(CallError),
    /// `ode_solvers` found the problem stiff.
    #[error(
        "{0} Dopri5 is explicit and the master has no implicit solver: a stiff model needs another master (fmpy's \
         CVode, for one)"
    )]
    Stiff(Dop),
    /// `ode_solvers` stopped otherwise (too many steps, step underflow).
    #[error(transparent)]
    Solver(Dop),
    #[error("no output")]
    NoOutput,
    #[error("stopped at t = {reached} s, short of {t_end} s")]
    Short { reached: f64, t_end: f64 },
    #[error("state {state} is no longer finite")]
    NotFinite { state: usize },
}

/// The result of an integration step.
pub type Result<T> = std::result::Result<T, IntegrationError>;

/// What an integrator needs from a Model Exchange instance.
pub trait OdeSystem {
    /// Set the time and the states, then read the derivatives into `dx`.
    fn derivatives_at(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> CallResult;
    /// Set the time and the states, then read the event indicators into
    /// `z` (none, unless the system has them).
    fn indicators_at(&mut self, _t: f64, _x: &[f64], _z: &mut [f64]) -> CallResult {
        Ok(())
    }
}

pub use system_format::Solver;

/// Relative and absolute tolerance of the adaptive solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { rtol: 1e-8, atol: 1e-10 }
    }
}

/// Whether an event indicator changed its domain between two values: the
/// standard's event is a change from z > 0 to z ≤ 0 or back.
pub fn crossed(before: &[f64], after: &[f64]) -> bool {
    before.iter().zip(after).any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

/// Where an adaptive integration stopped at an event: the last accepted
/// point before the indicators changed domain, and the first after.
#[derive(Debug, Clone)]
pub struct Bracket {
    pub t_before: f64,
    pub t_after: f64,
}

/// `ode_solvers` calls the right-hand side through `&self` and cannot fail:
/// the FMU (which needs `&mut`) sits in a `RefCell`, and the first error is
/// kept and stops the integration at the next accepted step. With
/// `watch` (the indicators at the start), each accepted step's indicators
/// are compared with the last, and the first change of domain stops it.
struct Rhs<'a, S> {
    sys: RefCell<&'a mut S>,
    error: &'a RefCell<Option<CallError>>,
    watch: &'a RefCell<Option<Watch>>,
}

/// The indicators at the last accepted point, and where a change was seen.
struct Watch {
    t: f64,
    z: Vec<f64>,
    z_new: Vec<f64>,
    bracket: Option<Bracket>,
}

type DVec = ode_solvers::DVector<f64>;

impl<S: OdeSystem> ode_solvers::System<f64, DVec> for Rhs<'_, S> {
    fn system(&self, t: f64, y: &DVec, dy: &mut DVec) {
        if self.error.borrow().is_some() {
            dy.fill(0.0);
            return;
        }
        if let Err(e) = self.sys.borrow_mut().derivatives_at(t, y.as_slice(), dy.as_mut_slice()) {
            *self.error.borrow_mut() = Some(e);
            dy.fill(0.0);
        }
    }

    fn solout(&mut self, t: f64, y: &DVec, _dy: &DVec) -> bool {
        if self.error.borrow().is_some() {
            return true;
        }
        let mut watch = self.watch.borrow_mut();
        let Some(w) = watch.as_mut() else { return false };
        if t <= w.t {
            return false;
        }
        if let Err(e) = self.sys.borrow_mut().indicators_at(t, y.as_slice(), &mut w.z_new) {
            *self.error.borrow_mut() = Some(e);
            return true;
        }
        if crossed(&w.z, &w.z_new) {
            w.bracket = Some(Bracket { t_before: w.t, t_after: t });
            return true;
        }
        w.t = t;
        std::mem::swap(&mut w.z, &mut w.z_new);
        false
    }
}

/// Advance `x` from `t` to `t_end` with Dopri5 at the given tolerances.
/// With `watch`, the indicators at `t`: stop at the first accepted step
/// where one changes domain, and return its [`Bracket`] (`x` is then
/// unchanged).
pub fn dopri5_step(
    sys: &mut impl OdeSystem,
    t: f64,
    t_end: f64,
    x: &mut [f64],
    tol: Tolerance,
    watch: Option<&[f64]>,
) -> Result<Option<Bracket>> {
    let error = RefCell::new(None);
    let watch = RefCell::new(watch.map(|z| Watch { t, z: z.to_vec(), z_new: vec![0.0; z.len()], bracket: None }));
    let rhs = Rhs { sys: RefCell::new(sys), error: &error, watch: &watch };
    // output at every accepted step: what solout reads is that step's state
    let mut stepper = ode_solvers::Dopri5::from_param(
        rhs,
        t,
        t_end,
        t_end - t,
        DVec::from_column_slice(x),
        tol.rtol,
        tol.atol,
        0.9,
        0.04,
        0.2,
        10.0,
        t_end - t,
        0.0,
        100_000,
        1000,
        ode_solvers::dop_shared::OutputType::Sparse,
    );
    let result = stepper.integrate();
    let end = stepper.y_out().last().cloned();
    let reached = stepper.x_out().last().copied();
    drop(stepper);
    let bracket = watch.into_inner().and_then(|w| w.bracket);
    let at = |fault| IntegrationError::Dopri5 { t, fault };
    if let Some(e) = error.into_inner() {
        return Err(at(Dopri5Fault::System(e)));
    }
    result.map_err(|e| match e {
        Dop::StiffnessDetected { .. } => at(Dopri5Fault::Stiff(e)),
        e => at(Dopri5Fault::Solver(e)),
    })?;
    if bracket.is_some() {
        return Ok(bracket);
    }
    let end = end.ok_or_else(|| at(Dopri5Fault::NoOutput))?;
    if reached.is_some_and(|r| (r - t_end).abs() > 1e-9 * t_end.abs().max(1.0)) {
        return Err(at(Dopri5Fault::Short { reached: reached.unwrap_or(t), t_end }));
    }
    x.copy_from_slice(end.as_slice());
    if let Some(state) = x.iter().position(|v| !v.is_finite()) {
        return Err(at(Dopri5Fault::NotFinite { state }));
    }
    Ok(None)
}

/// Scratch vectors for one RK4 step, allocated once per instance.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
}

impl Rk4 {
    pub fn new(n: usize) -> Self {
        Rk4 { k: std::array::from_fn(|_| vec![0.0; n]), stage: vec![0.0; n] }
    }

    /// Advance `x` from `t` to `t + h`.
    pub fn step(&mut self, sys: &mut impl OdeSystem, t: f64, h: f64, x: &mut [f64]) -> Result<()> {
        let [k1, k2, k3, k4] = &mut self.k;
        let stage = &mut self.stage;
        sys.derivatives_at(t, x, k1)?;
        for i in 0..x.len() {
            stage[i] = x[i] + k1[i] * (h / 2.0);
        }
        sys.derivatives_at(t + h / 2.0, stage, k2)?;
        for i in 0..x.len() {
            stage[i] = x[i] + k2[i] * (h / 2.0);
        }
        sys.derivatives_at(t + h / 2.0, stage, k3)?;
        for i in 0..x.len() {
            stage[i] = x[i] + k3[i] * h;
        }
        sys.derivatives_at(t + h, stage, k4)?;
        for i in 0..x.len() {
            x[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0);
        }
        if let Some(state) = x.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::Rk4NotFinite { t, state });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = -x: one RK4 step of h gives the 4th-order Taylor polynomial.
    struct Decay;
    impl OdeSystem for Decay {
        fn derivatives_at(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> CallResult {
            dx[0] = -x[0];
            Ok(())
        }
    }

    #[test]
    fn rk4_step_is_the_fourth_order_taylor_polynomial() {
        let h: f64 = 0.1;
        let mut x = [1.0];
        Rk4::new(1).step(&mut Decay, 0.0, h, &mut x).unwrap();
        let taylor = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!((x[0] - taylor).abs() < 1e-15, "{} vs {taylor}", x[0]);
        assert!((x[0] - (-h).exp()).abs() < 1e-7);
    }

    #[test]
    fn dopri5_meets_its_tolerance_over_many_steps() {
        let mut x = [1.0];
        for k in 0..100 {
            let t = k as f64 * 0.05;
            dopri5_step(&mut Decay, t, t + 0.05, &mut x, Tolerance::default(), None).unwrap();
        }
        assert!((x[0] - (-5.0f64).exp()).abs() < 1e-9, "{}", x[0]);
    }

    struct Fails;
    impl OdeSystem for Fails {
        fn derivatives_at(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) -> CallResult {
            if t > 0.5 {
                let reason = Some(format!("singular at t = {t}"));
                return Err(CallError { call: "fmi2GetDerivatives", status: fmi_import::Status::Error, reason });
            }
            dx[0] = 1.0;
            Ok(())
        }
    }

    #[test]
    fn a_failing_right_hand_side_is_reported_by_both_solvers() {
        let e = dopri5_step(&mut Fails, 0.0, 1.0, &mut [0.0], Tolerance::default(), None).unwrap_err();
        assert!(matches!(e, IntegrationError::Dopri5 { t: 0.0, fault: Dopri5Fault::System(_) }), "{e:?}");
        assert!(e.to_string().starts_with("Dopri5 from t = 0 s: fmi2GetDerivatives returned Error: singular"), "{e}");
        let e = Rk4::new(1).step(&mut Fails, 0.0, 1.0, &mut [0.0]).unwrap_err();
        assert!(matches!(e, IntegrationError::System(CallError { call: "fmi2GetDerivatives", .. })), "{e:?}");
        assert!(format!("{e:#}").contains("singular"), "{e:#}");
    }

    /// ẋ = x² from 1 leaves the finite numbers before t = 1.
    struct Blows;
    impl OdeSystem for Blows {
        fn derivatives_at(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> CallResult {
            dx[0] = x[0] * x[0] * 1e300;
            Ok(())
        }
    }

    #[test]
    fn a_state_that_leaves_the_finite_numbers_is_refused() {
        let e = Rk4::new(1).step(&mut Blows, 0.0, 1.0, &mut [1.0]).unwrap_err();
        assert!(matches!(e, IntegrationError::Rk4NotFinite { state: 0, .. }), "{e:?}");
        assert_eq!(e.to_string(), "RK4 step from t = 0 s: state 0 is no longer finite");
    }
}
