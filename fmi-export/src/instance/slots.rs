//! The variable table indexed by value reference, per type: resolved once
//! at instantiation, so that a get or set is one load and one call.

use super::calls::{settable_set, PhaseSet};
use crate::model::RealBlock;
use model_description::{Access, Causality, Initial, Variability, Variable};

/// One settable-or-readable scalar of type `T`, resolved from the table
/// once at instantiation: its row, its accessors, and when it may be set
/// (FMI 2.0, 4.2.4). Value references are small integers, so slots sit in
/// a dense vector indexed by value reference; a get or set is one load and
/// one call.
pub(super) struct Slot<M, T> {
    pub(super) row: u16,
    /// The phases in which a set may change it (the call table's
    /// `settable_in`, as bits).
    pub(super) settable: PhaseSet,
    /// For a Real in one of the model's [`RealBlock`]s: the block's index.
    pub(super) block: Option<u8>,
    /// For a Real with a declared range: [min, max].
    pub(super) range: Option<(f64, f64)>,
    pub(super) get: fn(&M) -> T,
    pub(super) set: Option<fn(&mut M, T)>,
}

impl<M, T> Clone for Slot<M, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M, T> Copy for Slot<M, T> {}

pub(super) type SlotVec<M, T> = Vec<Option<Slot<M, T>>>;

/// The slots of every type; strings keep their table row and phases only,
/// since their setters may refuse a value and run on a copy of the model.
pub(super) struct Slots<M> {
    pub(super) real: SlotVec<M, f64>,
    pub(super) integer: SlotVec<M, i32>,
    pub(super) boolean: SlotVec<M, bool>,
    pub(super) string: Vec<Option<(u16, PhaseSet)>>,
}

pub(super) fn put<T>(v: &mut Vec<Option<T>>, vr: u32, x: T) {
    let vr = vr as usize;
    if v.len() <= vr {
        v.resize_with(vr + 1, || None);
    }
    v[vr] = Some(x);
}

impl<M: model_description::Interface> Slots<M> {
    pub(super) fn new(vars: &[Variable<M>], blocks: &[RealBlock<M>]) -> Self {
        let mut s = Slots { real: Vec::new(), integer: Vec::new(), boolean: Vec::new(), string: Vec::new() };
        for (i, v) in vars.iter().enumerate() {
            let row = i as u16;
            let before_step = v.is_settable()
                && v.variability != Variability::Constant
                && (v.causality == Causality::Input
                    || matches!(v.effective_initial(), Some(Initial::Exact | Initial::Approx)));
            let in_step = v.is_settable()
                && (v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable));
            let input = v.is_settable() && v.causality == Causality::Input;
            let settable = settable_set(before_step, in_step, input);
            let vr = v.value_reference;
            match &v.access {
                Access::Real { get, set, .. } => {
                    let block = blocks.iter().position(|b| b.holds(vr)).map(|i| i as u8);
                    put(&mut s.real, vr, Slot { row, settable, block, range: v.range, get: *get, set: *set })
                }
                Access::Integer { get, set } => {
                    put(&mut s.integer, vr, Slot { row, settable, block: None, range: None, get: *get, set: *set })
                }
                Access::Boolean { get, set } => {
                    put(&mut s.boolean, vr, Slot { row, settable, block: None, range: None, get: *get, set: *set })
                }
                Access::String { .. } => put(&mut s.string, vr, (row, settable)),
            }
        }
        s
    }
}

pub(super) fn slot<M, T>(slots: &[Option<Slot<M, T>>], vr: u32) -> Option<&Slot<M, T>> {
    slots.get(vr as usize).and_then(Option::as_ref)
}
