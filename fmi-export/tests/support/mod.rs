//! Shared by the random-sequence tests: a panic counter (a hook that counts
//! even the panics `catch_unwind` contains) and a per-thread count of the
//! messages the FMU logged.
#![allow(dead_code)] // each test binary uses a part of the shared helpers

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::sync::atomic::{AtomicUsize, Ordering};

pub static PANICS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Messages logged on this thread: the logger runs on the caller's
    /// thread, so each test counts only its own FMU's messages.
    static MESSAGES: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

pub fn messages() -> usize {
    MESSAGES.with(|m| m.get())
}

pub fn count_message() {
    MESSAGES.with(|m| m.set(m.get() + 1));
}

pub fn panics() -> usize {
    PANICS.load(Ordering::SeqCst)
}

pub fn install_panic_counter() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            if !info.to_string().contains("Test failed") {
                PANICS.fetch_add(1, Ordering::SeqCst);
            }
        }))
    });
}

/// What every call of a random sequence must answer, FMI 2.0 and 3.0 alike
/// (their statuses are the same numbers): a status the call may return,
/// Error where the call was illegal, a logged reason with every Discard or
/// Error (`before`: the messages counted before the call), and no panic.
pub fn check_answer(op: &dyn std::fmt::Debug, status: i32, illegal: bool, before: usize) -> Result<(), TestCaseError> {
    const OK: i32 = 0;
    const DISCARD: i32 = 2;
    const ERROR: i32 = 3;
    prop_assert!((OK..=ERROR).contains(&status), "{op:?}: status {status}");
    if illegal {
        prop_assert_eq!(status, ERROR, "{:?} is illegal", op);
    }
    if status >= DISCARD {
        prop_assert!(messages() > before, "{op:?}: status {status} without a logged reason");
    }
    prop_assert_eq!(panics(), 0, "a panic in {:?}", op);
    Ok(())
}
