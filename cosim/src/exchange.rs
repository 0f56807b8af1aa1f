//! What crosses the FMI boundary around the stepping loop: parameters and
//! structural parameters before initialization, values along the
//! connections at each communication point (typed, arrays whole), the
//! events' inputs, and the recorded row (a float per column, and the exact
//! cells of the columns a float cannot hold).

use crate::error::{Error, Result};
use crate::fmu::{Buffer, Causality, Cell, Fmu, Value, VarType};
use crate::record::Kind;
use crate::schedule::Batch;
use crate::system::{Port, System};
use std::collections::BTreeMap;

/// The column names of a system's rows: `time`, then `instance.variable`
/// for each recorded variable, `instance.variable[i]` (from 1) for each
/// element of an array (`[i,j]` for a matrix, row by row).
pub fn columns(sys: &System) -> Vec<String> {
    let mut columns = vec!["time".to_string()];
    for p in &sys.record {
        let name = sys.port_name(p);
        if p.var.sizes.is_empty() {
            columns.push(name);
        } else {
            columns.extend(element_names(&p.var).into_iter().map(|e| format!("{name}{e}")));
        }
    }
    columns
}

/// `[1]`, `[2]`, … (or `[1,1]`, `[1,2]`, …, row by row) for the elements
/// of an array.
pub fn element_names(var: &crate::fmu::VarInfo) -> Vec<String> {
    let sizes = if var.sizes.is_empty() { vec![var.elements] } else { var.sizes.clone() };
    let mut names = Vec::with_capacity(var.elements);
    let mut index = vec![1usize; sizes.len()];
    for _ in 0..var.elements {
        let parts: Vec<String> = index.iter().map(usize::to_string).collect();
        names.push(format!("[{}]", parts.join(",")));
        for k in (0..sizes.len()).rev() {
            index[k] += 1;
            if index[k] <= sizes[k] {
                break;
            }
            index[k] = 1;
        }
    }
    names
}

/// How each column is written (time first): as its type, or every
/// Integer and Boolean as a real where the file asks (`[output]
/// discrete_as_reals`, the paper mission's results.csv of earlier
/// releases).
pub fn kinds(sys: &System) -> Vec<Kind> {
    let mut kinds = vec![Kind::Float64];
    for p in &sys.record {
        let kind = match Kind::of(p.var.ty, p.var.fmi3) {
            Kind::Integer | Kind::Boolean if sys.discrete_as_reals => Kind::Float64,
            k => k,
        };
        kinds.extend(std::iter::repeat_n(kind, p.var.elements));
    }
    kinds
}

/// Structural parameters first, in configuration mode (FMI 3.0), then the
/// arrays sized from them and the ports' variables brought up to date.
/// Not for a state restored in place of the initialization
/// ([`crate::system::States`]): every parameter is set after it.
pub fn configure(sys: &mut System) -> Result<()> {
    if sys.states.restore.is_some() {
        return Ok(());
    }
    for f in 0..sys.fmus.len() {
        let structural: Vec<(Port, Value)> = sys
            .parameters
            .iter()
            .filter(|(p, _)| p.fmu == f && p.var.causality == Causality::StructuralParameter)
            .cloned()
            .collect();
        if structural.is_empty() {
            continue;
        }
        sys.fmus[f].enter_configuration_mode()?;
        for (port, value) in &structural {
            set_given(sys, port, value)?;
        }
        sys.fmus[f].exit_configuration_mode()?;
        let sizes: BTreeMap<u32, u64> =
            structural.iter().filter_map(|(p, v)| Some((p.var.vr, v.as_f64().filter(|x| *x >= 0.0)? as u64))).collect();
        sys.fmus[f].resize_arrays(&|vr| sizes.get(&vr).copied());
    }
    // by name: an alias (another name of the same value reference) stays itself
    let refresh = |fmus: &[Fmu], p: &mut Port| {
        if let Some(v) = fmus[p.fmu].vars.iter().find(|v| v.name == p.var.name) {
            p.var = v.clone();
        }
    };
    let fmus = std::mem::take(&mut sys.fmus);
    for p in sys.record.iter_mut().chain(sys.stop_when.iter_mut()) {
        refresh(&fmus, p);
    }
    for (p, _) in &mut sys.parameters {
        refresh(&fmus, p);
    }
    for c in &mut sys.connections {
        refresh(&fmus, &mut c.from);
        refresh(&fmus, &mut c.to);
    }
    sys.fmus = fmus;
    Ok(())
}

/// Set a parameter the file or the command line gave; a refusal names where.
fn set_given(sys: &mut System, port: &Port, value: &Value) -> Result<()> {
    sys.fmus[port.fmu].set_value(&port.var, value).map_err(|error| {
        match sys.origins.get(&(port.fmu, port.var.ty, port.var.vr)) {
            Some(origin) => Error::Given { origin: origin.clone(), error: Box::new(error) },
            None => error,
        }
    })
}

/// Set the other parameters, then set up, enter and exit initialization
/// mode (or restore the lone FMU's state, then set every parameter:
/// [`crate::system::States`]). The Float64 parameters of every instance
/// after initialization, by `instance.name` (the "true values" for the
/// summary), and the instance that ended the simulation during
/// initialization, if one did.
pub fn initialize(sys: &mut System) -> Result<(BTreeMap<String, f64>, Option<usize>)> {
    let ended = match sys.states.restore.take() {
        Some(saved) => restore(sys, saved)?,
        None => initialize_fmus(sys)?,
    };
    let mut params = BTreeMap::new();
    for f in &mut sys.fmus {
        let reals: Vec<_> = f
            .vars
            .iter()
            .filter(|v| v.ty == VarType::Float64 && v.causality == Causality::Parameter && v.elements == 1)
            .map(|v| (v.name.clone(), v.vr))
            .collect();
        let vrs: Vec<u32> = reals.iter().map(|r| r.1).collect();
        let mut values = vec![0.0; vrs.len()];
        f.get_real(&vrs, &mut values)?;
        for ((name, _), v) in reals.into_iter().zip(values) {
            params.insert(format!("{}.{name}", f.name), v);
        }
    }
    Ok((params, ended))
}

/// The parameters but the structural ones, then every FMU set up (without
/// a stop time where its state is saved at the end), through
/// initialization mode; the first instance that ended the simulation there.
fn initialize_fmus(sys: &mut System) -> Result<Option<usize>> {
    for (port, value) in sys.parameters.clone() {
        if port.var.causality != Causality::StructuralParameter {
            set_given(sys, &port, &value)?;
        }
    }
    let (start, stop, save) = (sys.start_time, sys.stop_time, sys.states.save);
    for f in &mut sys.fmus {
        if save {
            f.setup_without_stop(start)?;
        } else {
            f.setup(start, stop)?;
        }
    }
    let mut ended = None;
    for (i, f) in sys.fmus.iter_mut().enumerate() {
        if f.exit_initialization()? && ended.is_none() {
            ended = Some(i);
        }
    }
    Ok(ended)
}

/// The lone FMU put in the saved state (a refusal named where the state
/// was given), then every parameter set (one the FMU no longer takes is
/// its error, named where it was given).
fn restore(sys: &mut System, saved: crate::system::Restore) -> Result<Option<usize>> {
    let ended = sys.fmus[0]
        .restore_state(&saved.bytes)
        .map_err(|error| Error::Given { origin: saved.origin, error: Box::new(error) })?;
    for (port, value) in sys.parameters.clone() {
        set_given(sys, &port, &value)?;
    }
    Ok(ended.then_some(0))
}

/// Set the inputs of an event; a refusal names where the file gave it.
pub fn apply(fmus: &mut [Fmu], e: &crate::system::Event) -> Result<()> {
    for ((port, value), origin) in e.sets.iter().zip(&e.origins) {
        fmus[port.fmu].set_value(&port.var, value).map_err(|error| Error::Given {
            origin: format!("{origin} (event at t = {} s)", e.time),
            error: Box::new(error),
        })?;
    }
    Ok(())
}

/// A batch ready to move: its scratch of its type (Float64 continuous
/// values go through the loop's shared scratch instead).
pub struct Transfer {
    pub batch: Batch,
    buf: Option<Buffer>,
}

impl Transfer {
    pub fn new(batch: Batch, fmi3: bool) -> Transfer {
        let fast = batch.ty == VarType::Float64 && !batch.discrete;
        let buf = (!fast).then(|| Buffer::zeros(batch.ty, fmi3, batch.elements));
        Transfer { batch, buf }
    }
}

/// Move values along the connections, in the planned order.
#[inline]
pub fn transfer(sys: &mut System, transfers: &mut [Transfer], real: &mut [f64]) -> Result<()> {
    for t in transfers {
        let b = &t.batch;
        match &mut t.buf {
            None => {
                let n = b.elements;
                sys.fmus[b.src].get_real(&b.src_vrs, &mut real[..n])?;
                sys.fmus[b.dst].set_real(&b.dst_vrs, &real[..n])?;
            }
            Some(buf) => {
                sys.fmus[b.src].get(&b.src_vrs, buf)?;
                sys.fmus[b.dst].set(&b.dst_vrs, buf, b.discrete)?;
            }
        }
    }
    Ok(())
}

/// What to read from one FMU for a row, per type, and where it goes.
pub struct RecordGroup {
    fmu: usize,
    vrs: Vec<u32>,
    /// Each value's column (arrays' elements one after another).
    columns: Vec<usize>,
    /// Each value's place among the row's cells, for the types that need one.
    cells: Vec<Option<usize>>,
    /// The first column, if the columns follow each other and the values
    /// are Float64: the FMU then writes straight into the row.
    start: Option<usize>,
    buf: Option<Buffer>,
}

/// The groups of a system's recorded variables, and the number of cells a row holds.
pub fn record_groups(sys: &System) -> (Vec<RecordGroup>, usize) {
    let mut groups: Vec<(VarType, RecordGroup)> = Vec::new();
    let (mut col, mut cell) = (1, 0);
    for p in &sys.record {
        let i = match groups.iter().position(|(ty, g)| g.fmu == p.fmu && *ty == p.var.ty) {
            Some(i) => i,
            None => {
                let buf = (p.var.ty != VarType::Float64).then(|| Buffer::zeros(p.var.ty, p.var.fmi3, 0));
                let g = RecordGroup {
                    fmu: p.fmu,
                    vrs: Vec::new(),
                    columns: Vec::new(),
                    cells: Vec::new(),
                    start: None,
                    buf,
                };
                groups.push((p.var.ty, g));
                groups.len() - 1
            }
        };
        let g = &mut groups[i].1;
        g.vrs.push(p.var.vr);
        let needs = Kind::of(p.var.ty, p.var.fmi3).needs_cell();
        for _ in 0..p.var.elements {
            g.columns.push(col);
            col += 1;
            g.cells.push(needs.then(|| {
                cell += 1;
                cell - 1
            }));
        }
    }
    let mut groups: Vec<RecordGroup> = groups.into_iter().map(|(_, g)| g).collect();
    for g in &mut groups {
        if let Some(b) = &mut g.buf {
            b.resize(g.columns.len());
        } else if let Some(&first) = g.columns.first() {
            g.start = g.columns.iter().enumerate().all(|(i, &c)| c == first + i).then_some(first);
        }
    }
    (groups, cell)
}

/// Read the recorded values of the row: floats into `row`, exact cells
/// into `cells` (in column order).
#[inline]
pub fn read_row(
    sys: &mut System,
    groups: &mut [RecordGroup],
    row: &mut [f64],
    cells: &mut [Cell],
    real: &mut [f64],
) -> Result<()> {
    for g in groups {
        let n = g.columns.len();
        let f = &mut sys.fmus[g.fmu];
        match (&mut g.buf, g.start) {
            (None, Some(c)) => f.get_real(&g.vrs, &mut row[c..c + n])?,
            (None, None) => {
                f.get_real(&g.vrs, &mut real[..n])?;
                for (c, v) in g.columns.iter().zip(&real[..n]) {
                    row[*c] = *v;
                }
            }
            (Some(buf), _) => {
                f.get(&g.vrs, buf)?;
                buf.write_numbers(row, &g.columns);
                if buf.needs_cells() {
                    for (i, k) in g.cells.iter().enumerate() {
                        if let (Some(k), Some(cell)) = (k, buf.cell(i)) {
                            cells[*k] = cell;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}
