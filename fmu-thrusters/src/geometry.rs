//! The configuration matrix B of the thrusters' geometry (the parameters'
//! positions and directions, `params.rs`): a thrust T along e at r gives
//! the force T e and the moment r × T e, so τ = B T with column i of
//! B = [e_i; r_i × e_i].

use crate::{Configuration, ThrustersParams, N};
use nalgebra::Vector3;

impl ThrustersParams {
    /// B: column i is the generalized force of one newton of thruster i.
    pub fn configuration(&self) -> Configuration {
        let mut b = Configuration::zeros();
        for i in 0..N {
            let e = Vector3::from(self.direction[i]).normalize();
            let m = Vector3::from(self.position[i]).cross(&e);
            b.fixed_view_mut::<3, 1>(0, i).copy_from(&e);
            b.fixed_view_mut::<3, 1>(3, i).copy_from(&m);
        }
        b
    }
}
