//! Names: the interfaces' `modelIdentifier` (a C name, since it names the
//! binary and prefixes its functions) and the variables' names under the
//! document's `variableNamingConvention`.

use super::{quoted, Context};

/// The reader's own test of a C name (one definition, also what the
/// archive and the engine refuse by).
pub use crate::read::description::is_c_identifier;

pub(super) fn check(c: &mut Context<'_>) {
    interfaces(c);
    let structured = c.root.attr("variableNamingConvention").map(str::trim) == Some("structured");
    let faults: Vec<_> = c
        .variables()
        .filter_map(|(_, v, e)| {
            let at = e.own.attr_at("name").map_or(e.own.at, |a| a.at);
            let fault = if structured {
                structured_name_fault(&v.name)
                    .map(|f| format!("not a structured name (variableNamingConvention=\"structured\"): {f}"))
            } else {
                flat_name_fault(&v.name)
            };
            fault.map(|f| (at, format!("variable {}: {f}", quoted(&v.name))))
        })
        .collect();
    for (at, message) in faults {
        c.problem(at, message);
    }
}

/// Each interface's `modelIdentifier` is a C name; at least one
/// interface.
fn interfaces(c: &mut Context<'_>) {
    let mut any = false;
    for name in ["ModelExchange", "CoSimulation", "ScheduledExecution"] {
        let Some(i) = c.root.child(name) else { continue };
        any = true;
        let Some(a) = i.attr_at("modelIdentifier") else { continue };
        if !is_c_identifier(&a.value) {
            let message = format!(
                "<{name}> modelIdentifier {}: not a C identifier ([A-Za-z_][A-Za-z0-9_]*), as the name of the \
                 binary and the prefix of its functions must be",
                quoted(&a.value.escape_debug().to_string())
            );
            c.problem(a.at, message);
        }
    }
    if !any {
        let what =
            if c.fmi3 { "ModelExchange, CoSimulation or ScheduledExecution" } else { "ModelExchange or CoSimulation" };
        c.problem(c.root.at, format!("no interface: the model description has no {what} element"));
    }
}

/// What is wrong with a flat name (the default convention): none at all,
/// or a carriage return, line feed or tab in it, which FMI 2.0 (section
/// 2.2.9) and 3.0 forbid.
fn flat_name_fault(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("the name is empty".into());
    }
    let bad = name.chars().find(|c| matches!(c, '\r' | '\n' | '\t'))?;
    Some(format!("the name holds the character {bad:?}, which a name under variableNamingConvention=\"flat\" may not"))
}

/// Why `name` is not a structured name, or `None` if it is: the grammar of
/// FMI 2.0 section 2.2.9 (3.0's section 2.4.7.5.1 is the same).
///
/// ```text
/// name         = identifier | "der(" identifier ["," unsignedInteger] ")"
/// identifier   = B-name [arrayIndices] {"." B-name [arrayIndices]}
/// B-name       = nondigit {digit | nondigit} | Q-name
/// nondigit     = "_" | "a".."z" | "A".."Z"
/// Q-name       = "'" (Q-char | escape) {Q-char | escape} "'"
/// Q-char       = nondigit | digit | one of !#$%&()*+,-./:;<>=?@[]^{}|~ and space
/// escape       = "\'" | "\"" | "\?" | "\\" | "\a" | "\b" | "\f" | "\n" | "\r" | "\t" | "\v"
/// arrayIndices = "[" unsignedInteger {"," unsignedInteger} "]"
/// ```
///
/// Written by hand (a scanner, without recursion): no crate reads this
/// grammar, and fmpy (lark) and fmusim (bison) generate their parsers.
pub fn structured_name_fault(name: &str) -> Option<String> {
    let chars: Vec<char> = name.chars().collect();
    let mut p = Scanner { chars: &chars, at: 0 };
    let der = p.eat_str("der(");
    if let Err(e) = p.identifier() {
        return Some(e);
    }
    if der {
        if p.eat(',') && p.unsigned().is_err() {
            return Some(p.expected("an unsigned integer (the order of the derivative)"));
        }
        if !p.eat(')') {
            return Some(p.expected("\")\" closing der("));
        }
    }
    if p.at < chars.len() {
        return Some(p.expected("the end of the name"));
    }
    None
}

struct Scanner<'a> {
    chars: &'a [char],
    at: usize,
}

impl Scanner<'_> {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.at).copied()
    }

    fn eat(&mut self, c: char) -> bool {
        let yes = self.peek() == Some(c);
        self.at += usize::from(yes);
        yes
    }

    fn eat_str(&mut self, s: &str) -> bool {
        let n = s.chars().count();
        let yes = self.chars.len() >= self.at + n && self.chars[self.at..self.at + n].iter().copied().eq(s.chars());
        if yes {
            self.at += n;
        }
        yes
    }

    /// `at character N ('c'): expected …`.
    fn expected(&self, what: &str) -> String {
        match self.peek() {
            Some(c) => format!("at character {} ({c:?}), expected {what}", self.at + 1),
            None => format!("at its end, expected {what}"),
        }
    }

    fn identifier(&mut self) -> Result<(), String> {
        loop {
            self.b_name()?;
            if self.eat('[') {
                loop {
                    self.unsigned().map_err(|()| self.expected("an unsigned integer (an array index)"))?;
                    if !self.eat(',') {
                        break;
                    }
                }
                if !self.eat(']') {
                    return Err(self.expected("\",\" or \"]\""));
                }
            }
            if !self.eat('.') {
                return Ok(());
            }
        }
    }

    fn b_name(&mut self) -> Result<(), String> {
        let nondigit = |c: char| c.is_ascii_alphabetic() || c == '_';
        match self.peek() {
            Some(c) if nondigit(c) => {
                while self.peek().is_some_and(|c| nondigit(c) || c.is_ascii_digit()) {
                    self.at += 1;
                }
                Ok(())
            }
            Some('\'') => self.q_name(),
            _ => Err(self.expected("a letter, \"_\" or \"'\" (the start of a name)")),
        }
    }

    fn q_name(&mut self) -> Result<(), String> {
        let start = self.at;
        self.at += 1;
        let q_char = |c: char| c.is_ascii_alphanumeric() || "_!#$%&()*+,-./:;<>=?@[]^{}|~ ".contains(c);
        loop {
            match self.peek() {
                Some('\'') if self.at > start + 1 => {
                    self.at += 1;
                    return Ok(());
                }
                Some('\\') => {
                    self.at += 1;
                    if !self.peek().is_some_and(|c| "'\"?\\abfnrtv".contains(c)) {
                        return Err(self.expected("an escape (\\' \\\" \\? \\\\ \\a \\b \\f \\n \\r \\t \\v)"));
                    }
                    self.at += 1;
                }
                Some(c) if q_char(c) => self.at += 1,
                _ => return Err(self.expected("a character of a quoted name, or \"'\" closing it")),
            }
        }
    }

    fn unsigned(&mut self) -> Result<(), ()> {
        let start = self.at;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.at += 1;
        }
        if self.at > start {
            Ok(())
        } else {
            Err(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_identifiers() {
        for good in ["a", "_", "BouncingBall", "x_1", "_9"] {
            assert!(is_c_identifier(good), "{good}");
        }
        for bad in ["", "1a", "a-b", "../x", "a/b", "a\\b", "a\0", "a.b", "é", "a b"] {
            assert!(!is_c_identifier(bad), "{bad:?}");
        }
    }

    #[test]
    fn the_structured_grammar() {
        // fmusim's own cases (fmi-rs tests/validation_tests.rs), and more
        for good in [
            "_",
            "der(x)",
            "a.b.c",
            "v[1]",
            "v[1,2]",
            "'quoted.name'",
            "der('quoted name'[1])",
            "der(a[1].b[2,3].c)",
            "der(x,2)",
            "'a\\'b'",
            "x9_",
        ] {
            assert_eq!(structured_name_fault(good), None, "{good}");
        }
        for (bad, at) in [
            ("1x", "at character 1 ('1')"),
            ("a..b", "at character 3 ('.')"),
            ("a[1", "at its end"),
            ("a[1,2", "at its end"),
            ("a[1]b", "at character 5 ('b')"),
            ("der(a[1].b[2].c", "at its end"),
            ("der(x,)", "at character 7 (')')"),
            ("''", "at character 2 ('\\'')"),
            ("'a", "at its end"),
            ("a b", "at character 2 (' ')"),
            ("a[]", "at character 3 (']')"),
            ("", "at its end"),
        ] {
            let fault = structured_name_fault(bad).unwrap_or_else(|| panic!("{bad:?} accepted"));
            assert!(fault.starts_with(at), "{bad:?}: {fault}");
        }
    }
}
