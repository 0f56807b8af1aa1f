//! How well a run excites each DOF's estimation problem: the information
//! matrix R(t) = Σ_k h·φ̃_k·φ̃_kᵀ of the exact discrete regressor
//! (`fmu_autopilot::estimation::regressor`, the one the laws use), computed
//! from the trace (the u, w, r, φ, θ the autopilot read, the plant's or the
//! navigation's, and the autopilot's τ at every
//! communication point), whatever the law flown. Each entry of φ is scaled
//! by the magnitude of its parameter's true value (the plant's; the nominal
//! one where that is 0), φ̃_i = φ_i·|p_i|: R then has the unit N²·s (yaw:
//! N²·m²·s), and a relative error δ of the parameters along a unit vector x
//! changes the model's force by √(xᵀRx/T)·|δ| in the rms over T seconds.
//! Its smallest eigenvalue is the excitation of the worst-determined
//! combination of parameters, its eigenvector that combination.

use crate::record::Trace;
use fmu_autopilot::estimation::{regressor, solve, symmetric_eigen, upright, Filter, Params, Sample, N};
use fmu_autopilot::fmu::{COMMANDS, DOF_ESTIMATES, ESTIMATED_PLANT_PARAMETERS, ESTIMATES, EXTENDED_ESTIMATES};
use fmu_autopilot::params::{NOMINAL, NOMINAL_EXTENDED};
use serde::Serialize;
use std::collections::BTreeMap;

/// The DOFs, in the order of `DOF_ESTIMATES`, with the plant's velocity.
pub const DOFS: [(&str, &str); 3] = [("surge", "u"), ("heave", "w"), ("yaw", "r")];

/// One DOF's information matrix at the end of the run.
#[derive(Serialize, Debug, Clone)]
pub struct DofInformation {
    pub dof: &'static str,
    /// The estimates of the DOF's model, in the order of the matrix.
    pub parameters: Vec<&'static str>,
    /// Eigenvalues of R at the end, ascending (N²·s; yaw N²·m²·s).
    pub eigenvalues: Vec<f64>,
    /// The unit eigenvector of the smallest, by parameter.
    pub weakest: Vec<f64>,
    /// λ_max / λ_min.
    pub condition: f64,
    /// The rms of y_f − φ_fᵀp with the true p on the law's filtered data
    /// (N; yaw N·m): the equation error the noise leaves; none without
    /// the true values.
    pub residual_rms: Option<f64>,
    /// The largest eigenvalue of the noise's own matrix, Σ h·δφ̃_fδφ̃_fᵀ
    /// with δφ_f the law's filtered regressor of the measured state less
    /// that of the true one (0 without a navigation): information below it
    /// is the noise's.
    pub noise_floor: f64,
    /// Per parameter: the eigen-directions of the signal's matrix (the
    /// filtered regressor of the true state) above the noise floor span
    /// more than 90 % of its axis.
    pub well_excited: Vec<bool>,
    /// Per parameter: its Cramér–Rao bound relative to the true value.
    pub crb: Vec<Option<f64>>,
    /// (t, λ_min, λ_max) every second, for the figure.
    #[serde(skip)]
    pub over_time: Vec<(f64, f64, f64)>,
}

/// Whether the run's law estimates the extended regressor's parameters:
/// their outputs are recorded and not identically 0 (the value the paper's
/// regressor gives them).
pub fn extended(t: &Trace) -> bool {
    ESTIMATES[EXTENDED_ESTIMATES]
        .iter()
        .any(|name| t.column_ending(name).is_some_and(|c| t.series(c).any(|v| v != 0.0)))
}

/// The plant's true value of estimate `i` (`ESTIMATES` order), if the run
/// reports the plant's parameters.
pub fn truth(parameters: &BTreeMap<String, f64>, i: usize) -> Option<f64> {
    let name = ESTIMATED_PLANT_PARAMETERS[i];
    parameters.iter().find(|(k, _)| k.rsplit('.').next() == Some(name)).map(|(_, v)| *v)
}

fn nominal(i: usize) -> f64 {
    if i < NOMINAL.len() {
        NOMINAL[i]
    } else {
        NOMINAL_EXTENDED[i - NOMINAL.len()]
    }
}

/// The columns one DOF's regressor takes from a trace: its velocity, the
/// autopilot's command, φ and θ (for heave's cos θ·cos φ).
#[derive(Clone, Copy)]
struct Columns {
    v: usize,
    tau: usize,
    phi: usize,
    theta: usize,
    heave: bool,
}

impl Columns {
    fn sample(&self, r: &[f64], h: f64) -> Sample {
        let upright = if self.heave { upright(r[self.phi], r[self.theta]) } else { 0.0 };
        Sample { v: r[self.v], tau: r[self.tau], upright, h }
    }

    /// The regressor and τ of the step from row `a` to row `b`.
    fn step(&self, a: &[f64], b: &[f64], n: usize) -> Option<(Params, f64)> {
        let h = b[0] - a[0];
        (h > 0.0).then(|| regressor(&self.sample(a, h), &self.sample(b, h), n))
    }
}

/// Each DOF's information matrix, from the trace; `None` without the
/// columns it needs. The data are those the law had, the autopilot's
/// inputs ([`crate::roles::measured`]); where a navigation stands between
/// the plant and the autopilot, the plant's true state gives the noise's
/// own part of the information too ([`DofInformation::noise_floor`]).
pub fn information(t: &Trace, parameters: &BTreeMap<String, f64>) -> Option<Vec<DofInformation>> {
    let autopilot = crate::roles::autopilot(t)?;
    let tau: Vec<usize> = COMMANDS.iter().map(|c| t.column(&format!("{autopilot}.{c}"))).collect::<Option<_>>()?;
    let read = crate::roles::measured(t)?;
    let plant = crate::roles::plant(t).filter(|p| *p != read);
    let columns = |instance: &str, dof: usize| -> Option<Columns> {
        let col = |name: &str| crate::roles::column(t, instance, name);
        Some(Columns { v: col(DOFS[dof].1)?, tau: tau[dof], phi: col("phi")?, theta: col("theta")?, heave: dof == 1 })
    };
    let extended = extended(t);
    let mut out = Vec::new();
    for (dof, estimates) in DOF_ESTIMATES.iter().enumerate().take(DOFS.len()) {
        let entries: Vec<usize> =
            estimates.iter().flatten().copied().filter(|i| extended || !EXTENDED_ESTIMATES.contains(i)).collect();
        let true_columns = plant.as_deref().and_then(|p| columns(p, dof));
        out.push(dof_information(t, parameters, dof, &entries, columns(&read, dof)?, true_columns));
    }
    Some(out)
}

/// One DOF's matrix R = Σ h·φ̃φ̃ᵀ (φ̃ scaled by the true values), its
/// eigenvalues over time; with the true values, the equation's residual
/// and the Cramér–Rao bound; with the true state (`truth`), the noise's own
/// matrix and which estimates stand above it.
fn dof_information(
    t: &Trace,
    parameters: &BTreeMap<String, f64>,
    dof: usize,
    entries: &[usize],
    read: Columns,
    truth_columns: Option<Columns>,
) -> DofInformation {
    let n = entries.len();
    let known: Vec<Option<f64>> = entries.iter().map(|&i| truth(parameters, i)).collect();
    let scale: Vec<f64> =
        entries.iter().zip(&known).map(|(&i, p)| p.filter(|p| *p != 0.0).unwrap_or(nominal(i)).abs()).collect();
    let mut m = [[0.0; N]; N];
    let mut law = LawData::new(parameters, n);
    let mut over_time = Vec::new();
    let mut next_mark = 0.0;
    for w in t.rows.windows(2) {
        let Some((phi, y)) = read.step(&w[0], &w[1], n) else { continue };
        let h = w[1][0] - w[0][0];
        for i in 0..n {
            for j in 0..n {
                m[i][j] += h * phi[i] * scale[i] * phi[j] * scale[j];
            }
        }
        let true_phi = truth_columns.and_then(|c| c.step(&w[0], &w[1], n)).map(|(p, _)| p).unwrap_or(phi);
        law.add(&phi, y, &true_phi, h, &scale, &known);
        if w[1][0] >= next_mark {
            let e = symmetric_eigen(&m, n);
            over_time.push((w[1][0], e[0].0, e[n - 1].0));
            next_mark += 1.0;
        }
    }
    let e = symmetric_eigen(&m, n);
    let (noise_floor, well_excited) = law.excitation(truth_columns.is_some());
    let crb = law.cramer_rao(&known);
    let (low, high) = (e[0].0, e[n - 1].0);
    // the sign of an eigenvector is free: make its largest entry positive
    let v = e[0].1;
    let big = (0..n).max_by(|a, b| v[*a].abs().total_cmp(&v[*b].abs())).unwrap_or(0);
    let sign = if v[big] < 0.0 { -1.0 } else { 1.0 };
    DofInformation {
        dof: DOFS[dof].0,
        parameters: entries.iter().map(|&i| ESTIMATES[i]).collect(),
        eigenvalues: e.iter().map(|x| x.0).collect(),
        weakest: (0..n).map(|i| sign * v[i]).collect(),
        condition: if low > 0.0 { high / low } else { f64::INFINITY },
        residual_rms: law.residual_rms(),
        noise_floor,
        well_excited,
        crb,
        over_time,
    }
}

/// The regressor as the law has it, through its filter (x_f ← a·x_f +
/// (1 − a)·x, a = exp(−h/T_f), `filter_time_constant`), sums over the run:
/// the signal's information (the true state's regressor), the noise's (the
/// measured less the true), and the equation error with the true values.
struct LawData {
    n: usize,
    time_constant: f64,
    measured: Filter,
    truth: Filter,
    signal: [[f64; N]; N],
    noise: [[f64; N]; N],
    raw: [[f64; N]; N],
    residual: f64,
    samples: usize,
    /// a of the last step (their steps are equal)
    a: f64,
}

impl LawData {
    fn new(parameters: &BTreeMap<String, f64>, n: usize) -> LawData {
        let time_constant = parameters
            .iter()
            .find(|(k, _)| k.rsplit('.').next() == Some("filter_time_constant"))
            .map_or(1.0, |(_, v)| *v);
        LawData {
            n,
            time_constant,
            measured: Filter::default(),
            truth: Filter::default(),
            signal: [[0.0; N]; N],
            noise: [[0.0; N]; N],
            raw: [[0.0; N]; N],
            residual: 0.0,
            samples: 0,
            a: 0.0,
        }
    }

    fn add(&mut self, phi: &Params, y: f64, true_phi: &Params, h: f64, scale: &[f64], known: &[Option<f64>]) {
        self.measured.push(phi, y, h, self.time_constant);
        self.truth.push(true_phi, y, h, self.time_constant);
        self.a = if self.time_constant > 0.0 { (-h / self.time_constant).exp() } else { 0.0 };
        let (f, g) = (&self.measured.phi, &self.truth.phi);
        for i in 0..self.n {
            for j in 0..self.n {
                self.signal[i][j] += h * g[i] * scale[i] * g[j] * scale[j];
                self.noise[i][j] += h * (f[i] - g[i]) * scale[i] * (f[j] - g[j]) * scale[j];
                self.raw[i][j] += f[i] * f[j];
            }
        }
        if known.iter().all(Option::is_some) {
            let e = self.measured.y - (0..self.n).map(|i| f[i] * known[i].unwrap_or(0.0)).sum::<f64>();
            self.residual += e * e;
            self.samples += 1;
        }
    }

    fn variance(&self) -> Option<f64> {
        (self.samples > 0).then(|| self.residual / self.samples as f64)
    }

    fn residual_rms(&self) -> Option<f64> {
        self.variance().map(f64::sqrt)
    }

    /// The noise floor (the largest eigenvalue of the noise's matrix; 0
    /// without the true state) and, per parameter, whether the signal's
    /// eigen-directions above it span more than 90 % of its axis.
    fn excitation(&self, with_truth: bool) -> (f64, Vec<bool>) {
        let floor = if with_truth { symmetric_eigen(&self.noise, self.n).last().map_or(0.0, |x| x.0) } else { 0.0 };
        let signal = symmetric_eigen(&self.signal, self.n);
        let above = |i: usize| signal.iter().filter(|(l, _)| *l > floor).map(|(_, v)| v[i] * v[i]).sum::<f64>();
        (floor, (0..self.n).map(|i| above(i) > 0.9).collect())
    }

    /// The Cramér–Rao bound of each parameter relative to its true value,
    /// for the law's filtered regression: √(σ²·[(Σ φ_fφ_fᵀ)⁻¹]_ii·(1+a)/(1−a))
    /// / |p_i|, σ² the filtered equation error's variance with the true
    /// values and (1+a)/(1−a) the count of samples per independent one of
    /// an error the filter has made correlated (first order). An
    /// approximation of the bound, stated as such in docs/estimation.md.
    fn cramer_rao(&self, known: &[Option<f64>]) -> Vec<Option<f64>> {
        let n = self.n;
        let Some(sigma2) = self.variance() else { return vec![None; n] };
        let inflation = if self.a < 1.0 { (1.0 + self.a) / (1.0 - self.a) } else { f64::INFINITY };
        (0..n)
            .map(|i| {
                let unit: Params = std::array::from_fn(|j| if j == i { 1.0 } else { 0.0 });
                let inv_ii = solve(&self.raw, &unit, n)?[i];
                known[i].filter(|p| *p != 0.0).map(|p| (sigma2 * inv_ii * inflation).max(0.0).sqrt() / p.abs())
            })
            .collect()
    }
}
