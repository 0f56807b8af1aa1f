//! The C side shared by FMI 2.0 and FMI 3.0: the [`Handle`] behind every
//! component pointer, and the conversions of the master's pointers into
//! Rust references. With the functions that `export_fmi2!` and
//! `export_fmi3!` generate and the two `instantiate` modules, this is the
//! only `unsafe` code of the project.
//!
//! Each conversion is an `unsafe fn` whose contract is what the FMI
//! standard requires of the master for that kind of argument; each checks
//! what can be checked (NULL, a length of zero) and returns a refusal the
//! instance logs. Out of scope, as for every FMU: an instance pointer that
//! this library did not return, or arrays shorter than the counts the
//! master passes.

mod handle;

pub use handle::{scalars, Handle};

use crate::instance::{CallResult, Fail};
use libc::{c_char, size_t};
use std::ffi::{CStr, CString};
use std::fmt::Debug;

/// A C string without interior NULs.
pub fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NULs replaced")
}

pub(crate) fn panic_text(payload: Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// The `logCalls` line of a call: its name and arguments (pointers as
/// addresses, as the C headers' reference implementations print them).
pub fn call_text(name: &str, args: &[(&str, &dyn Debug)]) -> String {
    let args: Vec<String> = args.iter().map(|(n, v)| format!("{n}={v:?}")).collect();
    format!("{name}({})", args.join(", "))
}

/// Read an optional C string.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that outlives `'a`.
pub unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_str().unwrap_or("<invalid UTF-8>"))
    }
}

/// An input array `p[n]`; NULL is accepted only for an empty array.
///
/// # Safety
/// If `n > 0` and `p` is not NULL, `p` points to `n` valid elements that
/// are not written while `'a` lasts.
pub unsafe fn array_in<'a, T>(p: *const T, n: size_t, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Fail::error(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: non-NULL with `n` elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// An output array `p[n]`; NULL is accepted only for an empty array.
///
/// # Safety
/// If `n > 0` and `p` is not NULL, `p` points to `n` writable elements that
/// nothing else accesses while `'a` lasts.
pub unsafe fn array_out<'a, T>(p: *mut T, n: size_t, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Fail::error(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: non-NULL with `n` writable elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A required out-argument; NULL is refused.
///
/// # Safety
/// `p` is NULL or points to a writable `T` that nothing else accesses
/// while `'a` lasts.
pub unsafe fn out<'a, T>(p: *mut T, what: &str) -> CallResult<&'a mut T> {
    // SAFETY: NULL or writable by the caller's contract.
    unsafe { p.as_mut() }.ok_or_else(|| Fail::error(format!("{what} is NULL")))
}

/// An out-argument that may be NULL (the call is then a no-op).
///
/// # Safety
/// As [`out`].
pub unsafe fn out_or_null<'a, T>(p: *mut T, _what: &str) -> CallResult<Option<&'a mut T>> {
    // SAFETY: NULL or writable by the caller's contract.
    Ok(unsafe { p.as_mut() })
}

/// An array of `n` C strings, none NULL.
///
/// # Safety
/// `p` holds `n` entries (if `n > 0`), each NULL or a C string that
/// outlives `'a`.
pub unsafe fn strings_in<'a>(p: *const *const c_char, n: size_t, what: &str) -> CallResult<Vec<&'a str>> {
    // SAFETY: `n` entries by the caller's contract.
    let list = unsafe { array_in(p, n, what) }?;
    list.iter()
        // SAFETY: each entry is NULL or a C string by the caller's contract.
        .map(|&s| unsafe { opt_str(s) }.ok_or_else(|| Fail::error(format!("an entry of {what} is NULL"))))
        .collect()
}

/// A C boolean of either standard (`fmi2Boolean` is `int`, `fmi3Boolean`
/// a byte); any non-zero value is true.
pub trait CBool: Copy {
    fn from_bool(b: bool) -> Self;
    fn is_true(self) -> bool;
}

impl CBool for i32 {
    fn from_bool(b: bool) -> Self {
        b as i32
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

impl CBool for u8 {
    fn from_bool(b: bool) -> Self {
        b as u8
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

#[macro_use]
mod generate;
