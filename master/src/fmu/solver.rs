//! The master's own integrator for Model Exchange FMUs.
//!
//! Classical RK4, one step per communication step, with the inputs held
//! over the step (as a Co-Simulation FMU holds them). The stage and update
//! expressions are written in the same order as the plant's own RK4
//! (`fmu_plant::Plant::step`), so that with the plant's internal step equal
//! to the communication step the two give the same doubles.

use anyhow::Result;

/// What an integrator needs from a Model Exchange instance.
pub trait OdeSystem {
    /// Set the time and the states, then read the derivatives into `dx`.
    fn derivatives_at(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()>;
}

/// Which integrator the master uses for a Model Exchange FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Fixed-step RK4 at the communication step.
    #[default]
    Rk4,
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
            anyhow::bail!("RK4 step from t = {t} s: state {i} is no longer finite");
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
}
