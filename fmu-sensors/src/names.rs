//! The names of the sensors' variables that the rest of the project reads
//! (the master tells the sensors' instance by [`USBL_COUNT`]; the tests
//! connect the plant by [`PLANT_OUTPUTS`]): each is spelled here once;
//! `fmu.rs` builds its table from these constants (and re-exports them).

/// The inputs, in the order of η then ν: the plant's outputs x … r.
pub const TRUE_STATE: [&str; 12] = [
    "x_true",
    "y_true",
    "z_true",
    "phi_true",
    "theta_true",
    "psi_true",
    "u_true",
    "v_true",
    "w_true",
    "p_true",
    "q_true",
    "r_true",
];
/// The plant output each input takes (the same order).
pub const PLANT_OUTPUTS: [&str; 12] = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];
/// The sensors, by the prefix of their parameters and status outputs.
pub const SENSORS: [&str; 4] = ["depth", "ahrs", "dvl", "usbl"];
/// The USBL's count of fixes: an output only the sensors have.
pub const USBL_COUNT: &str = "usbl_count";
