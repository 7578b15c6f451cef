//! The KSM terminal card of the DVK-3 (контроллер символьного монитора) as a library.
//!
//! The KSM is an 8080-based MPI card that takes only power from the bus: it talks to the CPU
//! through the console serial line (1801VP1-065 at 177560), shows 80 x 24 user rows plus a
//! status line at the top on the MS 6105 monitor, speaks VT52 with DVK extras, and reads the
//! MS 7004 keyboard (hardware.md section 5).
//!
//! Modules:
//! - [`koi7`]: KOI-7 character tables, a streaming decoder to UTF-8 and an encoder back.
//! - [`cell`]: one screen position (code + character set) and the graphics set.
//! - [`font`]: the project's own 7 x 8 font.
//!
//! All codes in this crate are written in octal, as in the DVK documents.

pub mod koi7;
pub mod cell;
pub mod font;
pub mod error;
pub mod keyboard;
pub mod terminal;

pub use cell::{Cell, CharSet};
pub use error::KsmError;
pub use keyboard::{Key, KeypadKey, Keyboard, ToggleCodes, Typist};
pub use koi7::{Koi7Decoder, Koi7Encoder, Shift};
pub use terminal::{Charset, Setup, Terminal};
