//! The names of the plant's variables that the rest of the project reads
//! (the master's summary and figures find the vehicle by them): each is
//! spelled here once, and `fmu.rs` builds its table from these constants
//! (and re-exports them).

/// η = [x y z φ θ ψ], the position and attitude outputs (NED).
pub const ETA: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// ν = [u v w p q r], the velocity outputs (body frame).
pub const NU: [&str; 6] = ["u", "v", "w", "p", "q", "r"];
