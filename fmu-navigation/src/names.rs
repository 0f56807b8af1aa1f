//! The names of the navigation's variables that the rest of the project
//! reads (the master tells the navigation's instance by
//! [`SIGMA_POSITION`], packaging's reference runs map the inputs by
//! [`MEASURED`]): each is spelled here once; `fmu.rs` builds its table
//! from these constants (and re-exports them).

/// The measurement inputs, in the order of the sensors' outputs they take.
pub const MEASURED: [(&str, &str); 12] = [
    ("z_meas", "z"),
    ("phi_meas", "phi"),
    ("theta_meas", "theta"),
    ("psi_meas", "psi"),
    ("p_meas", "p"),
    ("q_meas", "q"),
    ("r_meas", "r"),
    ("u_meas", "u"),
    ("v_meas", "v"),
    ("w_meas", "w"),
    ("x_meas", "x"),
    ("y_meas", "y"),
];
/// The estimate outputs: η then ν, the autopilot's inputs.
pub const ESTIMATE: [&str; 12] = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];
/// The position's uncertainty, √(σ_x² + σ_y² + σ_z²): an output only the
/// navigation has.
pub const SIGMA_POSITION: &str = "sigma_position";
