//! Errors of the terminal library.

use thiserror::Error;

/// What went wrong in a call into the terminal.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum KsmError {
    /// The pixel buffer handed to a render call has the wrong size.
    #[error(
        "KSM render: the pixel buffer holds {actual} bytes, but the 800 x 275 picture needs \
         exactly {expected} (one byte per pixel, row-major)"
    )]
    BufferSize {
        /// Bytes the picture needs.
        expected: usize,
        /// Bytes the buffer has.
        actual: usize,
    },
    /// A picture row number outside 0-24 was asked for.
    #[error(
        "KSM render: picture row {row} does not exist; row 0 is the status line and rows \
         1-24 are the user rows"
    )]
    RowOutOfRange {
        /// The row asked for.
        row: usize,
    },
}
