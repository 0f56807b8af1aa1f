//! The names of the autopilot's variables that the rest of the project
//! reads (the master's summary, figures and campaign tables): each is
//! spelled here once, below every other module; `fmu.rs` builds its table
//! from these constants (and re-exports them), and the master uses them.

/// The commands τ_X, τ_Z, τ_N (eq. 4), by FMU name: the names the
/// application's summary, plots and campaign tables use.
pub const COMMANDS: [&str; 3] = ["tau_X", "tau_Z", "tau_N"];
/// The reference [x_d y_d z_d ψ_d] the guidance gives: four outputs, next
/// to one another in this order.
pub const REFERENCE: [&str; 4] = ["x_d", "y_d", "z_d", "psi_d"];
/// The index (from 0) of the way-point being approached.
pub const WAYPOINT_INDEX: &str = "waypoint_index";
/// True once the last way-point is reached: the paper mission's stop condition.
pub const MISSION_COMPLETE: &str = "mission_complete";
/// The estimates, by FMU name: the paper's six p̂ = [m_x d_x m_z d_z m_N
/// d_N] (eq. 5), then the four of the extended regressor, the linear
/// damping of each DOF and W − B (0 with the paper's regressor, which
/// leaves them out).
pub const ESTIMATES: [&str; 10] = [
    "m_x_hat",
    "d_x_hat",
    "m_z_hat",
    "d_z_hat",
    "m_N_hat",
    "d_N_hat",
    "d_lin_x_hat",
    "d_lin_z_hat",
    "d_lin_N_hat",
    "W_minus_B_hat",
];
/// The plant parameter each estimate approximates: per DOF the model
/// m·v̇ + d·|v|·v (eq. 7), m the inertia and d the quadratic damping, and
/// with the extended regressor + d_l·v − (W−B)·cos θ cos φ.
pub const ESTIMATED_PLANT_PARAMETERS: [&str; 10] =
    ["m_x", "d_quad_x", "m_z", "d_quad_z", "m_N", "d_quad_N", "d_lin_x", "d_lin_z", "d_lin_N", "W_minus_B"];
/// The estimates only the extended regressor adapts (indices in ESTIMATES).
pub const EXTENDED_ESTIMATES: std::ops::Range<usize> = 6..10;
/// Per DOF (surge, heave, yaw), the index in ESTIMATES of each entry of
/// the DOF's p̂ = [m, d, d_l, W−B] (`crate::dof::MASS` ...).
pub const DOF_ESTIMATES: [[Option<usize>; 4]; 3] =
    [[Some(0), Some(1), Some(6), None], [Some(2), Some(3), Some(7), Some(9)], [Some(4), Some(5), Some(8), None]];
/// The FMU parameter that chooses the law, and its values.
pub const ADAPTATION_LAW: &str = "adaptation_law";
