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

use std::cell::RefCell;

/// Why an integration step failed.
pub type Result<T> = std::result::Result<T, String>;

/// What an integrator needs from a Model Exchange instance.
pub trait OdeSystem {
    /// Set the time and the states, then read the derivatives into `dx`.
    fn derivatives_at(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()>;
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

/// `ode_solvers` calls the right-hand side through `&self` and cannot fail:
/// the FMU (which needs `&mut`) sits in a `RefCell`, and the first error is
/// kept and stops the integration at the next accepted step.
struct Rhs<'a, S> {
    sys: RefCell<&'a mut S>,
    error: &'a RefCell<Option<String>>,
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

    fn solout(&mut self, _t: f64, _y: &DVec, _dy: &DVec) -> bool {
        self.error.borrow().is_some()
    }
}

/// Advance `x` from `t` to `t + h` with Dopri5 at the given tolerances.
pub fn dopri5_step(sys: &mut impl OdeSystem, t: f64, h: f64, x: &mut [f64], tol: Tolerance) -> Result<()> {
    let error = RefCell::new(None);
    let rhs = Rhs { sys: RefCell::new(sys), error: &error };
    let mut stepper = ode_solvers::Dopri5::new(rhs, t, t + h, h, DVec::from_column_slice(x), tol.rtol, tol.atol);
    let result = stepper.integrate();
    let end = stepper.y_out().last().cloned();
    drop(stepper);
    if let Some(e) = error.into_inner() {
        return Err(format!("Dopri5 step from t = {t} s: {e}"));
    }
    result.map_err(|e| format!("Dopri5 step from t = {t} s: {e}"))?;
    let end = end.ok_or_else(|| format!("Dopri5 step from t = {t} s gave no output"))?;
    x.copy_from_slice(end.as_slice());
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(format!("Dopri5 step from t = {t} s: state {i} is no longer finite"));
    }
    Ok(())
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
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("RK4 step from t = {t} s: state {i} is no longer finite"));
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
        fn derivatives_at(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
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
            dopri5_step(&mut Decay, k as f64 * 0.05, 0.05, &mut x, Tolerance::default()).unwrap();
        }
        assert!((x[0] - (-5.0f64).exp()).abs() < 1e-9, "{}", x[0]);
    }

    struct Fails;
    impl OdeSystem for Fails {
        fn derivatives_at(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) -> Result<()> {
            if t > 0.5 {
                return Err(format!("singular at t = {t}"));
            }
            dx[0] = 1.0;
            Ok(())
        }
    }

    #[test]
    fn a_failing_right_hand_side_is_reported_by_both_solvers() {
        let e = dopri5_step(&mut Fails, 0.0, 1.0, &mut [0.0], Tolerance::default()).unwrap_err();
        assert!(format!("{e:#}").contains("singular"), "{e:#}");
        let e = Rk4::new(1).step(&mut Fails, 0.0, 1.0, &mut [0.0]).unwrap_err();
        assert!(format!("{e:#}").contains("singular"), "{e:#}");
    }
}
