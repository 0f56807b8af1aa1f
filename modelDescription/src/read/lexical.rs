//! The lexical spaces of the XSD built-in types the FMI schemas name, and
//! the patterns of their simple types: what a simple value may be, and the
//! typed reason it is not; the schema check's refusals
//! ([`SchemaError`]).

use super::tree::Pos;
use std::collections::HashMap;
use std::sync::OnceLock;

/// Why a simple value (an attribute's, or a simple element's text) is not
/// of its type; `value` as the document gives it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValueFault {
    #[error("`{value}` is none of the union's types")]
    Union { value: String },
    #[error("`{value}` is not one of {}", allowed.join(", "))]
    NotEnumerated { value: String, allowed: Vec<String> },
    #[error("`{value}` does not match the pattern {pattern}")]
    Pattern { value: String, pattern: String },
    #[error("`{value}` is not an integer")]
    NotInteger { value: String },
    /// An integer outside the range of the built-in type `ty`.
    #[error("`{value}` is not an integer within {lo}..{hi} ({ty})")]
    IntegerRange { value: String, lo: i128, hi: i128, ty: String },
    #[error("`{value}` is not a boolean (true, false, 1 or 0)")]
    NotBoolean { value: String },
    #[error("`{value}` is not a number ({ty})")]
    NotNumber { value: String, ty: String },
    #[error("`{value}` is not hexBinary (pairs of hexadecimal digits)")]
    NotHexBinary { value: String },
    #[error("`{value}` is not a dateTime (YYYY-MM-DDThh:mm:ss, an optional zone)")]
    NotDateTime { value: String },
}

/// A refusal of the schema, with where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{at}: {fault}")]
pub struct SchemaError {
    pub at: Pos,
    /// Boxed: a model description's reader passes errors up by value.
    pub fault: Box<SchemaFault>,
}

/// What the schema refuses, naming the element (and attribute) at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SchemaFault {
    #[error("the root element is <{found}>, not one of <{}>", roots.join(">, <"))]
    Root { found: String, roots: Vec<String> },
    #[error("<{element}> holds text only, not <{child}>")]
    TextOnly { element: String, child: String },
    /// The text of a simple-typed element.
    #[error("<{element}>: {fault}")]
    Text { element: String, fault: ValueFault },
    #[error("<{element}> holds elements only, not the text `{text}`")]
    ElementsOnly { element: String, text: String },
    /// A child the content model does not allow there; `expected`: the
    /// element names it allows at that position, if any.
    #[error("<{element}> is not expected here in <{parent}>{}", expected_list(expected))]
    Unexpected { element: String, parent: String, expected: Vec<String> },
    #[error("<{element}> is incomplete{}", expected_list(expected))]
    Incomplete { element: String, expected: Vec<String> },
    #[error("<{element}> attribute `{attribute}`: {fault}")]
    Attribute { element: String, attribute: String, fault: ValueFault },
    #[error("<{element}> attribute `{attribute}` must be \"{fixed}\"")]
    Fixed { element: String, attribute: String, fixed: String },
    #[error("<{element}> has no attribute `{attribute}`")]
    UnknownAttribute { element: String, attribute: String },
    #[error("<{element}> lacks the required attribute `{attribute}`")]
    MissingAttribute { element: String, attribute: String },
}

/// `; expected <a> or <b>`, or nothing.
fn expected_list(names: &[String]) -> String {
    if names.is_empty() {
        return String::new();
    }
    let names: Vec<String> = names.iter().map(|n| format!("<{n}>")).collect();
    format!("; expected {}", names.join(" or "))
}

pub(super) fn fault<T>(at: Pos, fault: SchemaFault) -> Result<T, SchemaError> {
    Err(SchemaError { at, fault: Box::new(fault) })
}

/// An XSD pattern, implicitly anchored, as the `regex` crate reads it
/// (the FMI schemas' patterns use only syntax the two share).
pub(super) fn pattern_matches(pattern: &str, value: &str) -> bool {
    static CACHE: OnceLock<std::sync::Mutex<HashMap<String, regex::Regex>>> = OnceLock::new();
    let mut cache = CACHE.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
    let re = cache
        .entry(pattern.to_string())
        .or_insert_with(|| regex::Regex::new(&format!("^(?:{pattern})$")).expect("schema: a pattern regex reads"));
    re.is_match(value)
}

/// A built-in XSD type's lexical space (values collapsed, as for every
/// type but the strings).
pub(super) fn builtin(t: &str, value: &str) -> Result<(), ValueFault> {
    let v = value.trim();
    let given = || value.to_string();
    let integer = |lo: i128, hi: i128| -> Result<(), ValueFault> {
        let digits = v.strip_prefix(['+', '-']).unwrap_or(v);
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(ValueFault::NotInteger { value: given() });
        }
        match v.parse::<i128>() {
            Ok(n) if n >= lo && n <= hi => Ok(()),
            _ if digits.len() > 38 && hi == i128::MAX => Ok(()),
            _ => Err(ValueFault::IntegerRange { value: given(), lo, hi, ty: t.to_string() }),
        }
    };
    match t {
        "string" | "normalizedString" | "token" | "anySimpleType" | "anyURI" | "NCName" | "Name" | "ID" | "IDREF" => {
            Ok(())
        }
        "boolean" => match v {
            "true" | "false" | "1" | "0" => Ok(()),
            _ => Err(ValueFault::NotBoolean { value: given() }),
        },
        "double" | "float" | "decimal" => {
            let special = matches!(v, "INF" | "-INF" | "+INF" | "NaN") && t != "decimal";
            let digits = v.bytes().all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
            let no_letters_but_e = t != "decimal" || !v.contains(['e', 'E']);
            if special || (digits && no_letters_but_e && !v.is_empty() && v.parse::<f64>().is_ok()) {
                Ok(())
            } else {
                Err(ValueFault::NotNumber { value: given(), ty: t.to_string() })
            }
        }
        "byte" => integer(i8::MIN.into(), i8::MAX.into()),
        "short" => integer(i16::MIN.into(), i16::MAX.into()),
        "int" => integer(i32::MIN.into(), i32::MAX.into()),
        "long" => integer(i64::MIN.into(), i64::MAX.into()),
        "unsignedByte" => integer(0, u8::MAX.into()),
        "unsignedShort" => integer(0, u16::MAX.into()),
        "unsignedInt" => integer(0, u32::MAX.into()),
        "unsignedLong" => integer(0, u64::MAX.into()),
        "nonNegativeInteger" => integer(0, i128::MAX),
        "integer" => integer(i128::MIN, i128::MAX),
        "hexBinary" => {
            if v.len().is_multiple_of(2) && v.bytes().all(|b| b.is_ascii_hexdigit()) {
                Ok(())
            } else {
                Err(ValueFault::NotHexBinary { value: given() })
            }
        }
        "dateTime" => {
            if pattern_matches(
                r"-?[0-9]{4,}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}(\.[0-9]+)?(Z|[+-][0-9]{2}:[0-9]{2})?",
                v,
            ) {
                Ok(())
            } else {
                Err(ValueFault::NotDateTime { value: given() })
            }
        }
        other => panic!("schema: the built-in type xs:{other} is not read by this checker"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_outside_its_type_says_which_and_why() {
        assert_eq!(builtin("int", " 12 "), Ok(()));
        let e = builtin("unsignedByte", "300").unwrap_err();
        assert!(matches!(&e, ValueFault::IntegerRange { lo: 0, hi: 255, ty, .. } if ty == "unsignedByte"), "{e:?}");
        assert_eq!(e.to_string(), "`300` is not an integer within 0..255 (unsignedByte)");
        let e = builtin("boolean", "yes").unwrap_err();
        assert!(matches!(&e, ValueFault::NotBoolean { value } if value == "yes"), "{e:?}");
        assert!(matches!(builtin("decimal", "1e3"), Err(ValueFault::NotNumber { .. })));
    }
}
