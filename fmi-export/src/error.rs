//! The export layer's own errors, typed: a resource location it cannot
//! use, an FMU state it cannot (de)serialize, a `RealBlock` that disagrees
//! with the table. A refused FMI call is an [`instance::Fail`] (the status
//! to return and the reason logged); these become its reason.
//!
//! [`instance::Fail`]: crate::instance::Fail

use std::fmt;

/// Why the export layer cannot do what it was asked.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `fmuResourceLocation` that does not parse as a URI.
    #[error("resource location `{uri}` is not a URI: {source}")]
    NotAUri { uri: String, source: url::ParseError },
    #[error("resource location `{uri}` is not a file: URI")]
    NotAFileUri { uri: String },
    #[error("resource location `{uri}` does not name a local path")]
    NotALocalPath { uri: String },
    /// postcard refused to write an FMU state.
    #[error("cannot serialize the FMU state: {0}")]
    SerializeState(#[source] postcard::Error),
    /// Bytes that are not a serialized FMU state of this model.
    #[error("serialized FMU state is not valid: {0}")]
    InvalidState(#[source] postcard::Error),
    /// A serialized FMU state of another FMU.
    #[error("serialized FMU state belongs to another FMU (GUID {found}, expected {expected})")]
    OtherFmu { found: String, expected: String },
    /// A [`RealBlock`](crate::RealBlock) whose slice is not `len` long.
    #[error("{at}: the slice has {len} elements")]
    BlockLength { at: BlockAt, len: usize },
    /// A block that holds a value reference of an earlier one.
    #[error("{at} overlaps block {other}")]
    BlockOverlap { at: BlockAt, other: usize },
    #[error("{at}: no Real variable has value reference {vr}")]
    BlockNoVariable { at: BlockAt, vr: u32 },
    /// The table's getter reads another value than the block holds.
    #[error("{at}: `{variable}` reads {reads} where the block holds {holds}")]
    BlockReads { at: BlockAt, variable: &'static str, reads: f64, holds: f64 },
    /// The table's setter changes the model otherwise than writing the block.
    #[error("{at}: setting `{variable}` changes the model otherwise than writing the block")]
    BlockSetter { at: BlockAt, variable: &'static str },
    /// The model cannot be serialized, to compare a block with the table.
    #[error(transparent)]
    ModelBytes(postcard::Error),
}

/// Where in `M::REAL_BLOCKS` a block disagrees with the table: the block's
/// index, its value references, the element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockAt {
    pub block: usize,
    pub first_vr: u32,
    pub last_vr: u32,
    pub element: u32,
}

impl fmt::Display for BlockAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let BlockAt { block, first_vr, last_vr, element } = self;
        write!(f, "block {block} (value references {first_vr}..={last_vr}), element {element}")
    }
}
