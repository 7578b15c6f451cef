//! Model of the KGD video RAM and the three drawing modes.
//!
//! Hardware facts relied on (hardware.md section 4, seed article of Vildanov and Matsokin):
//! the KGD holds 16384 bytes of VRAM, of which 286 lines of 50 bytes (14300 bytes) are shown;
//! byte 0 is the top-left corner, bit 0 of a byte is its leftmost dot and a 1 bit is a lit
//! dot. With the origin at the lower left, dot (i, j), 0 <= i <= 399, 0 <= j <= 285, is bit
//! `i mod 8` of byte `(285 - j) * 50 + i div 8`. Both MAME and the FPGA remake agree with the
//! seed's formula.

use crate::GkError;

/// Visible dots per line.
pub const WIDTH: i16 = 400;
/// Visible lines.
pub const HEIGHT: i16 = 286;
/// Bytes per scan line.
pub const BYTES_PER_LINE: usize = 50;
/// Size of the KGD VRAM in bytes.
pub const VRAM_SIZE: usize = 16384;
/// Bytes shown on the screen (286 lines of 50 bytes); the rest of VRAM is never displayed.
pub const VISIBLE_BYTES: usize = 14300;

/// How a drawing routine changes each dot it visits (`SETMOD` argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// `SETMOD(0)`: the dot is cleared (bit set to 0).
    Clear = 0,
    /// `SETMOD(1)`: the dot is lit (bit set to 1). The mode after `Kernel::new`.
    Set = 1,
    /// `SETMOD(2)`: the dot is inverted, so drawing the same figure twice restores the frame.
    Xor = 2,
}

impl Mode {
    /// The mode for a `SETMOD` argument, or `None` for a number that is not a mode.
    pub fn from_code(code: i16) -> Option<Mode> {
        match code {
            0 => Some(Mode::Clear),
            1 => Some(Mode::Set),
            2 => Some(Mode::Xor),
            _ => None,
        }
    }

    /// The `SETMOD` argument of this mode.
    pub fn code(self) -> i16 {
        self as i16
    }
}

/// Byte address and bit number of dot (i, j), or `None` when the dot is off the screen.
pub fn dot_address(i: i16, j: i16) -> Option<(usize, u8)> {
    if !(0..WIDTH).contains(&i) || !(0..HEIGHT).contains(&j) {
        return None;
    }
    let (i, j) = (i as usize, j as usize);
    Some(((285 - j) * BYTES_PER_LINE + i / 8, (i % 8) as u8))
}

/// The 16384 bytes of KGD VRAM.
#[derive(Clone, PartialEq, Eq)]
pub struct Frame {
    bytes: Box<[u8; VRAM_SIZE]>,
}

impl std::fmt::Debug for Frame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let lit: u32 = self.bytes.iter().map(|b| b.count_ones()).sum();
        f.debug_struct("Frame").field("lit_bits", &lit).finish()
    }
}

impl Default for Frame {
    fn default() -> Self {
        Self::new()
    }
}

impl Frame {
    /// A frame with every byte zero (all dots dark).
    pub fn new() -> Frame {
        Frame {
            bytes: Box::new([0; VRAM_SIZE]),
        }
    }

    /// A frame holding a copy of `bytes`, which must be exactly 16384 bytes long.
    pub fn from_bytes(bytes: &[u8]) -> Result<Frame, GkError> {
        let arr: [u8; VRAM_SIZE] = bytes
            .try_into()
            .map_err(|_| GkError::FrameSize { len: bytes.len() })?;
        Ok(Frame {
            bytes: Box::new(arr),
        })
    }

    /// The VRAM contents, byte 0 first, as the KGD's AR/DR registers address them.
    pub fn as_bytes(&self) -> &[u8; VRAM_SIZE] {
        &self.bytes
    }

    /// Whether dot (i, j) is lit; dots off the screen read as dark.
    pub fn dot(&self, i: i16, j: i16) -> bool {
        dot_address(i, j).is_some_and(|(n, m)| self.bytes[n] >> m & 1 == 1)
    }

    /// Changes dot (i, j) by `mode`; a dot off the screen is left alone.
    pub fn apply(&mut self, i: i16, j: i16, mode: Mode) {
        if let Some((n, m)) = dot_address(i, j) {
            let bit = 1u8 << m;
            match mode {
                Mode::Clear => self.bytes[n] &= !bit,
                Mode::Set => self.bytes[n] |= bit,
                Mode::Xor => self.bytes[n] ^= bit,
            }
        }
    }

    /// Sets every one of the 16384 bytes to zero, the invisible tail included.
    pub fn clear(&mut self) {
        self.bytes.fill(0);
    }

    /// Number of lit dots on the screen (the invisible tail is not counted).
    pub fn lit_dots(&self) -> u32 {
        self.bytes[..VISIBLE_BYTES]
            .iter()
            .map(|b| b.count_ones())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_follow_the_seed_formula() {
        assert_eq!(dot_address(0, 285), Some((0, 0)));
        assert_eq!(dot_address(7, 285), Some((0, 7)));
        assert_eq!(dot_address(8, 285), Some((1, 0)));
        assert_eq!(dot_address(399, 285), Some((49, 7)));
        assert_eq!(dot_address(0, 0), Some((285 * 50, 0)));
        assert_eq!(dot_address(399, 0), Some((VISIBLE_BYTES - 1, 7)));
        assert_eq!(dot_address(123, 45), Some(((285 - 45) * 50 + 15, 3)));
    }

    #[test]
    fn off_screen_dots_have_no_address() {
        for (i, j) in [(-1, 0), (400, 0), (0, -1), (0, 286), (i16::MIN, i16::MAX)] {
            assert_eq!(dot_address(i, j), None, "({i}, {j})");
        }
    }

    #[test]
    fn modes_set_clear_and_invert() {
        let mut f = Frame::new();
        f.apply(10, 20, Mode::Set);
        assert!(f.dot(10, 20));
        assert_eq!(f.as_bytes()[(285 - 20) * 50 + 1], 0b100);
        f.apply(10, 20, Mode::Set);
        assert!(f.dot(10, 20));
        f.apply(10, 20, Mode::Xor);
        assert!(!f.dot(10, 20));
        f.apply(10, 20, Mode::Xor);
        assert!(f.dot(10, 20));
        f.apply(10, 20, Mode::Clear);
        assert!(!f.dot(10, 20));
        assert_eq!(f, Frame::new());
    }

    #[test]
    fn off_screen_apply_changes_nothing() {
        let mut f = Frame::new();
        f.apply(400, 0, Mode::Set);
        f.apply(-1, 5, Mode::Xor);
        f.apply(3, 286, Mode::Set);
        assert_eq!(f, Frame::new());
    }

    #[test]
    fn from_bytes_round_trips_and_rejects_wrong_sizes() {
        let mut raw = vec![0u8; VRAM_SIZE];
        raw[0] = 0o201;
        raw[VRAM_SIZE - 1] = 0o377;
        let f = Frame::from_bytes(&raw).unwrap();
        assert_eq!(&f.as_bytes()[..], &raw[..]);
        assert!(f.dot(0, 285) && f.dot(7, 285) && !f.dot(1, 285));
        assert_eq!(f.lit_dots(), 2);
        assert_eq!(
            Frame::from_bytes(&raw[..100]),
            Err(GkError::FrameSize { len: 100 })
        );
    }

    #[test]
    fn clear_zeroes_the_invisible_tail_too() {
        let mut f = Frame::from_bytes(&[0o377; VRAM_SIZE]).unwrap();
        f.clear();
        assert_eq!(f, Frame::new());
    }

    #[test]
    fn mode_codes_round_trip() {
        for m in [Mode::Clear, Mode::Set, Mode::Xor] {
            assert_eq!(Mode::from_code(m.code()), Some(m));
        }
        assert_eq!(Mode::from_code(3), None);
        assert_eq!(Mode::from_code(-1), None);
    }
}
