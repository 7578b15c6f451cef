//! The MS 6105 picture: KGD graphics and KSM text mixed as the monitor shows them
//! (hardware.md §4.2-4.3). One composition serves the window and headless screenshots.
//!
//! - The picture is 800 x 286 pixels: the KGD's 286 lines of 400 dots, each dot two pixels
//!   wide, and the KSM's 25 text rows of 11 lines (275 lines, status line on top), bottom-
//!   aligned with the graphics, so the top 11 lines are graphics only. The exact vertical
//!   offset on real hardware is UNCONFIRMED; old MAME and the FPGA remake both align the
//!   bottoms, which is what `TEXT_TOP` encodes.
//! - pixel = (CR15 and dot) or (not CR14 and text): 100000 graphics over text, 140000
//!   graphics alone, 000000 text alone, 040000 blank.
//!
//! Redraw is incremental: only lines whose KGD bytes or text rows changed are composed
//! again.

use crate::kgd::{CR_GRAPHICS, CR_TEXT_OFF, HEIGHT, Kgd, LINE_BYTES};
use ksm::Terminal;
use ksm::render::{PIXEL_COUNT as TEXT_COUNT, PIXEL_HEIGHT as TEXT_HEIGHT};
use std::path::Path;

/// Picture width in pixels.
pub const WIDTH: usize = 800;
/// Picture height in lines.
pub const LINES: usize = HEIGHT;
/// First picture line of the text (status) row.
pub const TEXT_TOP: usize = LINES - TEXT_HEIGHT;
/// Text scan lines per row.
const ROW_LINES: usize = 11;

/// The composed picture with its caches.
#[derive(Debug, Clone)]
pub struct Screen {
    /// 800 x 286 bytes, 1 = lit.
    pub pixels: Vec<u8>,
    text: Vec<u8>,
    cr: u16,
    cursor_on: bool,
    fresh: bool,
    changed: [bool; LINES],
}

impl Default for Screen {
    fn default() -> Self {
        Self::new()
    }
}

impl Screen {
    /// A blank picture that will be fully composed on the first update.
    pub fn new() -> Self {
        Screen {
            pixels: vec![0; WIDTH * LINES],
            text: vec![0; TEXT_COUNT],
            cr: 0,
            cursor_on: false,
            fresh: true,
            changed: [false; LINES],
        }
    }

    /// Brings the picture up to date; returns true if any pixel may have changed.
    pub fn update(&mut self, kgd: &mut Kgd, term: &mut Terminal, cursor_on: bool) -> bool {
        let mut lines = [false; LINES];
        let all = self.fresh || kgd.cr != self.cr;
        if all {
            self.fresh = false;
            self.cr = kgd.cr;
            term.mark_all_dirty();
            lines = [true; LINES];
        }
        for (y, dirty) in kgd.take_dirty_lines().into_iter().enumerate() {
            lines[y] |= dirty;
        }
        if cursor_on != self.cursor_on {
            self.cursor_on = cursor_on;
            let (row, _) = term.cursor();
            mark_row(&mut lines, row + 1);
        }
        // Errors here would mean a buffer of the wrong size, which `new` rules out.
        let mask = term
            .render_dirty(&mut self.text, cursor_on)
            .unwrap_or(u32::MAX);
        if all {
            let _ = term.render(&mut self.text, cursor_on);
        }
        for row in 0..25 {
            if mask & (1 << row) != 0 {
                mark_row(&mut lines, row);
            }
        }
        for (y, &dirty) in lines.iter().enumerate() {
            if dirty {
                compose_line(
                    kgd,
                    &self.text,
                    y,
                    &mut self.pixels[y * WIDTH..(y + 1) * WIDTH],
                );
            }
        }
        self.changed = lines;
        lines.iter().any(|&d| d)
    }
}

impl Screen {
    /// The lines the last [`Screen::update`] composed again.
    pub fn changed_lines(&self) -> &[bool; LINES] {
        &self.changed
    }
}

fn mark_row(lines: &mut [bool; LINES], row: usize) {
    let first = TEXT_TOP + row * ROW_LINES;
    for l in lines.iter_mut().skip(first).take(ROW_LINES) {
        *l = true;
    }
}

/// Composes picture line `y` from VRAM and the rendered text.
fn compose_line(kgd: &Kgd, text: &[u8], y: usize, out: &mut [u8]) {
    let graphics = kgd.cr & CR_GRAPHICS != 0;
    let text_on = kgd.cr & CR_TEXT_OFF == 0 && y >= TEXT_TOP;
    let vram = &kgd.vram[y * LINE_BYTES..(y + 1) * LINE_BYTES];
    let trow = if text_on {
        &text[(y - TEXT_TOP) * WIDTH..(y - TEXT_TOP + 1) * WIDTH]
    } else {
        &[][..]
    };
    for (x, px) in out.iter_mut().enumerate() {
        let dot = x / 2;
        let g = graphics && vram[dot / 8] >> (dot % 8) & 1 != 0;
        let t = text_on && trow[x] != 0;
        *px = u8::from(g || t);
    }
}

/// The whole picture at once, for screenshots.
pub fn compose(kgd: &Kgd, term: &Terminal, cursor_on: bool) -> Vec<u8> {
    let mut text = vec![0; TEXT_COUNT];
    let _ = term.render(&mut text, cursor_on);
    let mut pixels = vec![0; WIDTH * LINES];
    for y in 0..LINES {
        compose_line(kgd, &text, y, &mut pixels[y * WIDTH..(y + 1) * WIDTH]);
    }
    pixels
}

/// Encodes a picture (one byte per pixel, 0 or 1) as a 1-bit greyscale PNG.
pub fn png_bytes(pixels: &[u8], width: usize, height: usize) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width as u32, height as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::One);
        // Writing into a Vec cannot fail for well-formed dimensions.
        if let Ok(mut w) = enc.write_header() {
            let stride = width.div_ceil(8);
            let mut packed = vec![0u8; stride * height];
            for (y, row) in pixels.chunks(width).enumerate().take(height) {
                for (x, &p) in row.iter().enumerate() {
                    if p != 0 {
                        packed[y * stride + x / 8] |= 0x80 >> (x % 8);
                    }
                }
            }
            let _ = w.write_image_data(&packed);
        }
    }
    out
}

/// Height of a screenshot: each picture line twice, as the window shows it, so that the
/// PNG has the monitor's proportions (a KGD dot is about twice as tall as it is wide on
/// the 4:3 MS 6105).
pub const SHOT_LINES: usize = LINES * 2;

/// A screenshot of a composed picture (800 x 286): 800 x 572, 1-bit greyscale PNG.
pub fn screenshot_png(pixels: &[u8]) -> Vec<u8> {
    let mut doubled = Vec::with_capacity(WIDTH * SHOT_LINES);
    for line in pixels.chunks(WIDTH).take(LINES) {
        doubled.extend_from_slice(line);
        doubled.extend_from_slice(line);
    }
    png_bytes(&doubled, WIDTH, SHOT_LINES)
}

/// Writes a screenshot of a composed picture, safely (temporary file and rename).
pub fn write_screenshot(path: &Path, pixels: &[u8]) -> std::io::Result<()> {
    crate::files::write_atomic(path, &screenshot_png(pixels))
}

/// Writes a picture as a PNG file, safely (temporary file and rename).
pub fn write_png(path: &Path, pixels: &[u8], width: usize, height: usize) -> std::io::Result<()> {
    crate::files::write_atomic(path, &png_bytes(pixels, width, height))
}

/// Decodes a 1-bit or 8-bit greyscale PNG into one byte per pixel (0 or 1), for golden
/// comparisons. Returns (width, height, pixels).
pub fn read_png(bytes: &[u8]) -> Result<(usize, usize, Vec<u8>), String> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| "PNG too large".to_string())?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let (w, h) = (info.width as usize, info.height as usize);
    if info.color_type != png::ColorType::Grayscale {
        return Err(format!(
            "PNG colour type {:?}, expected greyscale",
            info.color_type
        ));
    }
    let line = info.line_size;
    let mut pixels = vec![0; w * h];
    for y in 0..h {
        for x in 0..w {
            pixels[y * w + x] = u8::from(buf[y * line + x] >= 0x80);
        }
    }
    Ok((w, h, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Kgd, Terminal) {
        let mut kgd = Kgd::new();
        // Dot (0, 0) at the lower left: byte 285*50, bit 0.
        kgd.vram[285 * 50] = 1;
        let mut term = Terminal::new();
        term.feed_bytes(b"\x1bH\x1bJ");
        (kgd, term)
    }

    #[test]
    fn mixing_modes() {
        let (mut kgd, mut term) = setup();
        term.feed_bytes(b"\x1bY\x20\x20X");
        for (cr, graphics, text) in [
            (0o000000, false, true),
            (0o100000, true, true),
            (0o140000, true, false),
            (0o040000, false, false),
        ] {
            kgd.cr = cr;
            let p = compose(&kgd, &term, false);
            assert_eq!(
                p[285 * WIDTH] != 0 && p[285 * WIDTH + 1] != 0,
                graphics,
                "{cr:o}"
            );
            // Row 1, column 0 holds the X: lines TEXT_TOP+11 .. +19.
            let lit = (TEXT_TOP + 11..TEXT_TOP + 19)
                .any(|y| p[y * WIDTH..y * WIDTH + 7].iter().any(|&b| b != 0));
            assert_eq!(lit, text, "{cr:o}");
        }
    }

    #[test]
    fn incremental_update_matches_full_compose() {
        let (mut kgd, mut term) = setup();
        kgd.cr = 0o100000;
        let mut s = Screen::new();
        assert!(s.update(&mut kgd, &mut term, true));
        assert_eq!(s.pixels, compose(&kgd, &term, true));
        assert!(!s.update(&mut kgd, &mut term, true), "nothing changed");
        kgd.write(4, 100 * 50 + 3);
        kgd.write(2, 0o377);
        term.feed_bytes(b"hello");
        assert!(s.update(&mut kgd, &mut term, false));
        assert_eq!(s.pixels, compose(&kgd, &term, false));
    }

    #[test]
    fn screenshots_double_the_lines() {
        let (mut kgd, term) = setup();
        kgd.cr = 0o140000;
        let p = compose(&kgd, &term, false);
        let (w, h, back) = read_png(&screenshot_png(&p)).unwrap();
        assert_eq!((w, h), (WIDTH, SHOT_LINES));
        for y in 0..LINES {
            assert_eq!(
                &back[2 * y * WIDTH..(2 * y + 1) * WIDTH],
                &p[y * WIDTH..(y + 1) * WIDTH]
            );
            assert_eq!(
                &back[(2 * y + 1) * WIDTH..(2 * y + 2) * WIDTH],
                &p[y * WIDTH..(y + 1) * WIDTH]
            );
        }
    }

    #[test]
    fn png_round_trip() {
        let (mut kgd, term) = setup();
        kgd.cr = 0o140000;
        let p = compose(&kgd, &term, false);
        let png = png_bytes(&p, WIDTH, LINES);
        let (w, h, back) = read_png(&png).unwrap();
        assert_eq!((w, h), (WIDTH, LINES));
        assert_eq!(back, p);
    }
}
