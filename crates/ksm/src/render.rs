//! Drawing the terminal into a pixel buffer: 25 rows of 10 x 11 cells, 800 x 275 pixels.
//!
//! Facts relied on (hardware.md section 5, MAME dvk_ksm.cpp): the usable raster is
//! 800 x 275 pixels, 80 x 25 cells of 10 x 11; the status line is the top row; the glyph
//! takes the first 7 pixels of the first 8 scan lines of a cell; the cursor is shown on the
//! 3 extra scan lines below the glyph.
//!
//! Choices: the cursor is a bar under the glyph, 7 pixels wide and 3 lines high (scan lines
//! 8-10 of the cell), drawn only when the caller says it is in the visible phase of its
//! blink; the caller owns the blink timing. The status line has no cursor.
//!
//! The buffer is one byte per pixel, 0 dark and 1 lit, row-major, 800 bytes per line.

use crate::cell::Cell;
use crate::error::KsmError;
use crate::font::{CELL_HEIGHT, CELL_WIDTH, GLYPH_HEIGHT, GLYPH_WIDTH, cell_glyph, glyph_dot};
use crate::terminal::{COLUMNS, PICTURE_ROWS, Terminal};

/// Picture width in pixels.
pub const PIXEL_WIDTH: usize = COLUMNS * CELL_WIDTH;
/// Picture height in scan lines.
pub const PIXEL_HEIGHT: usize = PICTURE_ROWS * CELL_HEIGHT;
/// Bytes of a picture buffer.
pub const PIXEL_COUNT: usize = PIXEL_WIDTH * PIXEL_HEIGHT;

/// First scan line of the cursor bar inside a cell.
const CURSOR_FIRST_LINE: usize = GLYPH_HEIGHT;

fn check_buffer(pixels: &[u8]) -> Result<(), KsmError> {
    if pixels.len() == PIXEL_COUNT {
        Ok(())
    } else {
        Err(KsmError::BufferSize {
            expected: PIXEL_COUNT,
            actual: pixels.len(),
        })
    }
}

/// Draws one row of cells into `band`, the 11 scan lines of that row.
fn draw_row(cells: &[Cell], cursor_col: Option<usize>, band: &mut [u8]) {
    band.fill(0);
    for (col, &cell) in cells.iter().enumerate() {
        let glyph = cell_glyph(cell);
        let x0 = col * CELL_WIDTH;
        for y in 0..GLYPH_HEIGHT {
            if glyph[y] == 0 {
                continue;
            }
            let line = &mut band[y * PIXEL_WIDTH + x0..y * PIXEL_WIDTH + x0 + GLYPH_WIDTH];
            for (x, px) in line.iter_mut().enumerate() {
                *px = u8::from(glyph_dot(&glyph, x, y));
            }
        }
    }
    if let Some(col) = cursor_col {
        let x0 = col * CELL_WIDTH;
        for y in CURSOR_FIRST_LINE..CELL_HEIGHT {
            band[y * PIXEL_WIDTH + x0..y * PIXEL_WIDTH + x0 + GLYPH_WIDTH].fill(1);
        }
    }
}

impl Terminal {
    /// Draws the whole picture (status line on top) into an 800 x 275 buffer; the cursor
    /// bar is drawn when `cursor_on`. Does not touch the dirty mask.
    pub fn render(&self, pixels: &mut [u8], cursor_on: bool) -> Result<(), KsmError> {
        check_buffer(pixels)?;
        for row in 0..PICTURE_ROWS {
            self.draw_picture_row(row, pixels, cursor_on);
        }
        Ok(())
    }

    /// Draws picture row `row` (0 the status line, 1-24 the user rows) into its 11 scan
    /// lines of an 800 x 275 buffer, leaving the other lines alone.
    pub fn render_row(
        &self,
        row: usize,
        pixels: &mut [u8],
        cursor_on: bool,
    ) -> Result<(), KsmError> {
        check_buffer(pixels)?;
        if row >= PICTURE_ROWS {
            return Err(KsmError::RowOutOfRange { row });
        }
        self.draw_picture_row(row, pixels, cursor_on);
        Ok(())
    }

    /// Draws the rows changed since the last call (and the cursor row when `cursor_on`
    /// differs from the previous call's), clears the dirty mask and returns the rows drawn
    /// (bit n = picture row n). The buffer is expected to hold this terminal's previous
    /// picture; after a new buffer, call [`Terminal::mark_all_dirty`] first.
    pub fn render_dirty(&mut self, pixels: &mut [u8], cursor_on: bool) -> Result<u32, KsmError> {
        check_buffer(pixels)?;
        if self.last_cursor_on() != Some(cursor_on) {
            self.mark_cursor_row();
            self.set_last_cursor_on(cursor_on);
        }
        let mask = self.take_dirty();
        for row in 0..PICTURE_ROWS {
            if mask & (1 << row) != 0 {
                self.draw_picture_row(row, pixels, cursor_on);
            }
        }
        Ok(mask)
    }

    fn draw_picture_row(&self, row: usize, pixels: &mut [u8], cursor_on: bool) {
        let Some(cells) = self.picture_row(row) else {
            return;
        };
        let cursor_col = (cursor_on && row == self.cursor_picture_row()).then(|| self.cursor().1);
        let band =
            &mut pixels[row * CELL_HEIGHT * PIXEL_WIDTH..(row + 1) * CELL_HEIGHT * PIXEL_WIDTH];
        draw_row(cells, cursor_col, band);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::CharSet;
    use crate::font::glyph;

    fn picture(t: &Terminal, cursor_on: bool) -> Vec<u8> {
        let mut px = vec![0u8; PIXEL_COUNT];
        t.render(&mut px, cursor_on).unwrap();
        px
    }

    fn cell_pixels(px: &[u8], picture_row: usize, col: usize) -> Vec<Vec<u8>> {
        (0..CELL_HEIGHT)
            .map(|y| {
                let start = (picture_row * CELL_HEIGHT + y) * PIXEL_WIDTH + col * CELL_WIDTH;
                px[start..start + CELL_WIDTH].to_vec()
            })
            .collect()
    }

    #[test]
    fn sizes() {
        assert_eq!((PIXEL_WIDTH, PIXEL_HEIGHT), (800, 275));
    }

    #[test]
    fn letter_a_lands_in_its_cell() {
        let mut t = Terminal::new();
        // Row 5, column 10: picture row 6, pixels x 100-109, lines 66-76.
        t.feed_bytes(&[0o33, b'Y', 0o40 + 5, 0o40 + 10, b'A']);
        let px = picture(&t, false);
        let cell = cell_pixels(&px, 6, 10);
        let expected = [
            "0011100000",
            "0100010000",
            "0100010000",
            "0111110000",
            "0100010000",
            "0100010000",
            "0100010000",
            "0000000000",
            "0000000000",
            "0000000000",
            "0000000000",
        ];
        for (y, want) in expected.iter().enumerate() {
            let got: String = cell[y].iter().map(|&p| char::from(b'0' + p)).collect();
            assert_eq!(&got, want, "scan line {y}");
        }
        // Nothing else on the user screen is lit.
        let lit: usize = px[CELL_HEIGHT * PIXEL_WIDTH..]
            .iter()
            .map(|&p| usize::from(p))
            .sum();
        let a_dots: u32 = glyph(b'A', CharSet::Latin)
            .iter()
            .map(|r| r.count_ones())
            .sum();
        assert_eq!(lit, a_dots as usize);
    }

    #[test]
    fn cyrillic_glyph_after_so() {
        let t = {
            let mut t = Terminal::new();
            t.feed_bytes(b"\x0ep");
            t
        };
        let px = picture(&t, false);
        let cell = cell_pixels(&px, 1, 0);
        let g = glyph(0o160, CharSet::Cyrillic);
        for y in 0..GLYPH_HEIGHT {
            for x in 0..GLYPH_WIDTH {
                assert_eq!(cell[y][x] == 1, glyph_dot(&g, x, y), "dot {x},{y}");
            }
        }
        assert_eq!(cell[0][1..6], [1, 1, 1, 1, 1]);
    }

    #[test]
    fn cursor_bar_under_the_cursor_cell() {
        let mut t = Terminal::new();
        t.feed_bytes(b"AB");
        let px = picture(&t, true);
        let cell = cell_pixels(&px, 1, 2);
        for y in 0..CURSOR_FIRST_LINE {
            assert!(cell[y].iter().all(|&p| p == 0));
        }
        for y in CURSOR_FIRST_LINE..CELL_HEIGHT {
            assert_eq!(cell[y], [1, 1, 1, 1, 1, 1, 1, 0, 0, 0]);
        }
        let off = picture(&t, false);
        assert!(cell_pixels(&off, 1, 2).iter().flatten().all(|&p| p == 0));
    }

    #[test]
    fn status_line_is_on_top() {
        let t = Terminal::new();
        let px = picture(&t, false);
        let k = glyph(b'K', CharSet::Latin);
        let cell = cell_pixels(&px, 0, 0);
        for y in 0..GLYPH_HEIGHT {
            for x in 0..GLYPH_WIDTH {
                assert_eq!(cell[y][x] == 1, glyph_dot(&k, x, y));
            }
        }
    }

    #[test]
    fn render_row_touches_only_its_band() {
        let mut t = Terminal::new();
        t.feed_bytes(b"X\r\nY");
        let mut px = vec![7u8; PIXEL_COUNT];
        t.render_row(2, &mut px, false).unwrap();
        let band = 2 * CELL_HEIGHT * PIXEL_WIDTH..3 * CELL_HEIGHT * PIXEL_WIDTH;
        assert!(px[..band.start].iter().all(|&p| p == 7));
        assert!(px[band.end..].iter().all(|&p| p == 7));
        assert!(px[band.clone()].iter().all(|&p| p <= 1));
        assert!(px[band].contains(&1));
    }

    #[test]
    fn render_dirty_redraws_changed_rows_and_blinks() {
        let mut t = Terminal::new();
        let mut px = vec![0u8; PIXEL_COUNT];
        assert_eq!(t.render_dirty(&mut px, true).unwrap(), (1 << 25) - 1);
        assert_eq!(px, picture(&t, true));
        assert_eq!(t.render_dirty(&mut px, true).unwrap(), 0);
        t.feed_bytes(b"\r\n\r\nHI");
        let drawn = t.render_dirty(&mut px, true).unwrap();
        assert_eq!(drawn, (1 << 1) | (1 << 2) | (1 << 3));
        assert_eq!(px, picture(&t, true));
        assert_eq!(t.render_dirty(&mut px, false).unwrap(), 1 << 3);
        assert_eq!(px, picture(&t, false));
    }

    #[test]
    fn bad_buffers_and_rows_are_errors() {
        let t = Terminal::new();
        let mut small = vec![0u8; 100];
        let err = t.render(&mut small, false).unwrap_err();
        assert_eq!(
            err,
            KsmError::BufferSize {
                expected: 220_000,
                actual: 100
            }
        );
        assert!(err.to_string().contains("800 x 275"));
        let mut px = vec![0u8; PIXEL_COUNT];
        assert_eq!(
            t.render_row(25, &mut px, false),
            Err(KsmError::RowOutOfRange { row: 25 })
        );
    }
}
