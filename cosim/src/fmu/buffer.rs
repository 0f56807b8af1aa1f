//! Values of one type, as the master moves them between FMUs and into a
//! row: one vector per FMI type, so that each get and set is one call with
//! the type the FMU expects, and 64-bit integers stay exact.

use super::{Value, VarType};
use crate::error::ValueFault;

/// A run of values of one type.
#[derive(Debug, Clone, PartialEq)]
pub enum Buffer {
    F32(Vec<f32>),
    F64(Vec<f64>),
    I8(Vec<i8>),
    U8(Vec<u8>),
    I16(Vec<i16>),
    U16(Vec<u16>),
    I32(Vec<i32>),
    U32(Vec<u32>),
    I64(Vec<i64>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
    Bin(Vec<Vec<u8>>),
}

/// One value read back exactly, for a row's cell that a float cannot hold.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    I64(i64),
    U64(u64),
    Text(String),
    Bytes(Vec<u8>),
}

/// Apply `$body` to the vector inside `$buf` (the same code for every type).
macro_rules! each {
    ($buf:expr, $v:ident => $body:expr) => {
        match $buf {
            Buffer::F32($v) => $body,
            Buffer::F64($v) => $body,
            Buffer::I8($v) => $body,
            Buffer::U8($v) => $body,
            Buffer::I16($v) => $body,
            Buffer::U16($v) => $body,
            Buffer::I32($v) => $body,
            Buffer::U32($v) => $body,
            Buffer::I64($v) => $body,
            Buffer::U64($v) => $body,
            Buffer::Bool($v) => $body,
            Buffer::Str($v) => $body,
            Buffer::Bin($v) => $body,
        }
    };
}

impl Buffer {
    /// `n` zeros (false, empty) of the type an FMU of `fmi3` moves `ty` as:
    /// FMI 2.0's Enumeration as an Int32, FMI 3.0's as an Int64.
    pub fn zeros(ty: VarType, fmi3: bool, n: usize) -> Buffer {
        match ty {
            VarType::Float32 => Buffer::F32(vec![0.0; n]),
            VarType::Float64 => Buffer::F64(vec![0.0; n]),
            VarType::Int8 => Buffer::I8(vec![0; n]),
            VarType::UInt8 => Buffer::U8(vec![0; n]),
            VarType::Int16 => Buffer::I16(vec![0; n]),
            VarType::UInt16 => Buffer::U16(vec![0; n]),
            VarType::Int32 => Buffer::I32(vec![0; n]),
            VarType::UInt32 => Buffer::U32(vec![0; n]),
            VarType::Int64 => Buffer::I64(vec![0; n]),
            VarType::UInt64 => Buffer::U64(vec![0; n]),
            VarType::Enumeration if fmi3 => Buffer::I64(vec![0; n]),
            VarType::Enumeration => Buffer::I32(vec![0; n]),
            VarType::Boolean | VarType::Clock => Buffer::Bool(vec![false; n]),
            VarType::String => Buffer::Str(vec![String::new(); n]),
            VarType::Binary => Buffer::Bin(vec![Vec::new(); n]),
        }
    }

    pub fn len(&self) -> usize {
        each!(self, v => v.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Make room for `n` values (their content is overwritten by a get).
    pub fn resize(&mut self, n: usize) {
        each!(self, v => v.resize(n, Default::default()))
    }

    /// Value `i` as a float, for a row: exact for every type but the 64-bit
    /// integers (whose exact value is [`Buffer::cell`]); NaN for a String
    /// or Binary.
    #[inline]
    pub fn number(&self, i: usize) -> f64 {
        match self {
            Buffer::F32(v) => f64::from(v[i]),
            Buffer::F64(v) => v[i],
            Buffer::I8(v) => f64::from(v[i]),
            Buffer::U8(v) => f64::from(v[i]),
            Buffer::I16(v) => f64::from(v[i]),
            Buffer::U16(v) => f64::from(v[i]),
            Buffer::I32(v) => f64::from(v[i]),
            Buffer::U32(v) => f64::from(v[i]),
            Buffer::I64(v) => v[i] as f64,
            Buffer::U64(v) => v[i] as f64,
            Buffer::Bool(v) => f64::from(u8::from(v[i])),
            Buffer::Str(_) | Buffer::Bin(_) => f64::NAN,
        }
    }

    /// Every value as a float (as [`Buffer::number`]) into `row`, value
    /// `i` at `columns[i]`: one dispatch on the type for the whole run.
    #[inline]
    pub fn write_numbers(&self, row: &mut [f64], columns: &[usize]) {
        fn put<T: Copy>(v: &[T], row: &mut [f64], columns: &[usize], f: impl Fn(T) -> f64) {
            for (x, c) in v.iter().zip(columns) {
                row[*c] = f(*x);
            }
        }
        match self {
            Buffer::F32(v) => put(v, row, columns, f64::from),
            Buffer::F64(v) => put(v, row, columns, |x| x),
            Buffer::I8(v) => put(v, row, columns, f64::from),
            Buffer::U8(v) => put(v, row, columns, f64::from),
            Buffer::I16(v) => put(v, row, columns, f64::from),
            Buffer::U16(v) => put(v, row, columns, f64::from),
            Buffer::I32(v) => put(v, row, columns, f64::from),
            Buffer::U32(v) => put(v, row, columns, f64::from),
            Buffer::I64(v) => put(v, row, columns, |x| x as f64),
            Buffer::U64(v) => put(v, row, columns, |x| x as f64),
            Buffer::Bool(v) => put(v, row, columns, |x| f64::from(u8::from(x))),
            Buffer::Str(_) | Buffer::Bin(_) => columns.iter().for_each(|c| row[*c] = f64::NAN),
        }
    }

    /// Value `i` exactly, where a float cannot hold it.
    pub fn cell(&self, i: usize) -> Option<Cell> {
        match self {
            Buffer::I64(v) => Some(Cell::I64(v[i])),
            Buffer::U64(v) => Some(Cell::U64(v[i])),
            Buffer::Str(v) => Some(Cell::Text(v[i].clone())),
            Buffer::Bin(v) => Some(Cell::Bytes(v[i].clone())),
            _ => None,
        }
    }

    /// Whether the values of this type need [`Buffer::cell`] to be exact.
    pub fn needs_cells(&self) -> bool {
        matches!(self, Buffer::I64(_) | Buffer::U64(_) | Buffer::Str(_) | Buffer::Bin(_))
    }

    /// The values of `value` (a scalar, or an array's elements) into a
    /// buffer of `like`'s type; `Err` names the value that does not fit.
    pub fn from_value(like: &Buffer, value: &Value) -> Result<Buffer, ValueFault> {
        let scalars: Vec<&Value> = match value {
            Value::Array(items) => items.iter().collect(),
            v => vec![v],
        };
        let mut out = like.clone();
        out.resize(0);
        for v in scalars {
            let wrong = || ValueFault::DoesNotFit(v.clone());
            macro_rules! int {
                ($vec:ident, $t:ty) => {{
                    let n = match v {
                        Value::Integer(i) => <$t>::try_from(*i).map_err(|_| wrong())?,
                        Value::Unsigned(u) => <$t>::try_from(*u).map_err(|_| wrong())?,
                        Value::Boolean(b) => <$t>::from(*b),
                        _ => return Err(wrong()),
                    };
                    $vec.push(n)
                }};
            }
            match &mut out {
                Buffer::F32(o) => {
                    o.push(v.as_f64().filter(|_| !matches!(v, Value::Boolean(_))).ok_or_else(wrong)? as f32)
                }
                Buffer::F64(o) => o.push(v.as_f64().filter(|_| !matches!(v, Value::Boolean(_))).ok_or_else(wrong)?),
                Buffer::I8(o) => int!(o, i8),
                Buffer::U8(o) => int!(o, u8),
                Buffer::I16(o) => int!(o, i16),
                Buffer::U16(o) => int!(o, u16),
                Buffer::I32(o) => int!(o, i32),
                Buffer::U32(o) => int!(o, u32),
                Buffer::I64(o) => int!(o, i64),
                Buffer::U64(o) => int!(o, u64),
                Buffer::Bool(o) => match v {
                    Value::Boolean(b) => o.push(*b),
                    _ => return Err(wrong()),
                },
                Buffer::Str(o) => match v {
                    Value::String(s) => o.push(s.clone()),
                    _ => return Err(wrong()),
                },
                Buffer::Bin(o) => match v {
                    Value::Binary(b) => o.push(b.clone()),
                    _ => return Err(wrong()),
                },
            }
        }
        Ok(out)
    }

    /// The values as a [`Value`]: a scalar for one, an array for more.
    pub fn to_value(&self) -> Value {
        let scalar = |i: usize| match self {
            Buffer::F32(_) | Buffer::F64(_) => Value::Real(self.number(i)),
            Buffer::U64(v) => Value::Unsigned(v[i]),
            Buffer::I64(v) => Value::Integer(v[i]),
            Buffer::Bool(v) => Value::Boolean(v[i]),
            Buffer::Str(v) => Value::String(v[i].clone()),
            Buffer::Bin(v) => Value::Binary(v[i].clone()),
            _ => Value::Integer(self.number(i) as i64),
        };
        match self.len() {
            1 => scalar(0),
            n => Value::Array((0..n).map(scalar).collect()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_that_does_not_fit_is_named() {
        let like = Buffer::U8(vec![0]);
        assert_eq!(Buffer::from_value(&like, &Value::Integer(255)), Ok(Buffer::U8(vec![255])));
        let e = Buffer::from_value(&like, &Value::Array(vec![Value::Integer(1), Value::Integer(256)])).unwrap_err();
        assert_eq!(e, ValueFault::DoesNotFit(Value::Integer(256)));
        assert_eq!(e.to_string(), "the value 256 does not fit");
        assert!(matches!(Buffer::from_value(&Buffer::Bool(vec![]), &Value::Real(1.0)), Err(ValueFault::DoesNotFit(_))));
    }
}
