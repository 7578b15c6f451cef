#![allow(dead_code)]

use macro11::{AsmError, Assembly, Diagnostic, ErrorLetter, Options, assemble_str};

/// Assembles `src` followed by `.END`, panicking with the diagnostics on failure.
pub fn asm(src: &str) -> Assembly {
    let text = format!("{src}\n\t.END\n");
    match assemble_str("t.mac", text.as_bytes(), &Options::default()) {
        Ok(a) => a,
        Err(e) => panic!("assembly failed:\n{e}"),
    }
}

/// The words placed from address 0 (the source must place an even number of bytes).
pub fn words(src: &str) -> Vec<u16> {
    words_at(src, 0)
}

pub fn words_at(src: &str, base: u16) -> Vec<u16> {
    let img = asm(src).to_image(base);
    img.chunks(2)
        .map(|c| c[0] as u16 | (*c.get(1).unwrap_or(&0) as u16) << 8)
        .collect()
}

pub fn bytes(src: &str) -> Vec<u8> {
    asm(src).to_image(0)
}

/// Diagnostics of a source that must fail (`.END` appended).
pub fn errors(src: &str) -> Vec<Diagnostic> {
    let text = format!("{src}\n\t.END\n");
    raw_errors(&text)
}

pub fn raw_errors(text: &str) -> Vec<Diagnostic> {
    match assemble_str("t.mac", text.as_bytes(), &Options::default()) {
        Ok(_) => panic!("assembly unexpectedly succeeded"),
        Err(AsmError::Source { diagnostics, .. }) => diagnostics,
        Err(e) => panic!("unexpected error {e}"),
    }
}

pub fn letters(src: &str) -> Vec<ErrorLetter> {
    errors(src).iter().map(|d| d.letter).collect()
}
