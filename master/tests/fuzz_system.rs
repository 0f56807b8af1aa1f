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

fn mutate(base: &str, edits: &[(usize, u8, char)]) -> String {
    let mut chars: Vec<char> = base.chars().collect();
    for &(at, kind, c) in edits {
        let i = at % (chars.len() + 1);
        match kind % 3 {
            0 if i < chars.len() => chars[i] = c,
            1 => chars.insert(i, c),
            _ if i < chars.len() => {
                chars.remove(i);
            }
            _ => {}
        }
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
    fn mutated_missions_never_panic(edits in prop::collection::vec((any::<usize>(), any::<u8>(),
                                        prop::sample::select(vec!['=', '"', '[', ']', '.', '\n', 'x', '0', '-', ' '])), 1..5)) {
        check("mutated", &mutate(&common::paper(), &edits))?;
    }
}
