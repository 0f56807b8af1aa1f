//! The system description reader under random and mutated files: it never
//! panics, and every error starts with the file (and the line, where the
//! fault has one).

mod common;

use master::system::System;
use proptest::prelude::*;

fn check(name: &str, text: &str) -> Result<(), TestCaseError> {
    let (path, _dir) = common::system_file(name, text);
    let result = std::panic::catch_unwind(|| System::load(&path).map(|_| ()));
    match result {
        Err(_) => Err(TestCaseError::fail(format!("panic on {text:?}"))),
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => {
            let e = format!("{e:#}");
            prop_assert!(e.starts_with(&path.display().to_string()), "error does not name the file: {e}");
            Ok(())
        }
    }
}

/// Replace a few ranges of the mission (by character) with short pieces
/// of TOML punctuation: a splice can cut a key, a string or a table header.
fn splice(base: &str, cuts: &[(usize, usize, String)]) -> String {
    let mut chars: Vec<char> = base.chars().collect();
    for (at, len, piece) in cuts {
        let start = at % (chars.len() + 1);
        let end = (start + len % 4).min(chars.len());
        chars.splice(start..end, piece.chars());
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        check("random", &text)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn mutated_missions_never_panic(cuts in prop::collection::vec((any::<usize>(), any::<usize>(), "[=\"\\[\\].\nx0\\- ]{0,2}"), 1..5)) {
        check("mutated", &splice(&common::paper(), &cuts))?;
    }
}
