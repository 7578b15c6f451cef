//! `dvk disasm FILE [--base ADDR]`: MACRO-11 disassembly of a raw image.

use anyhow::{Context, Result};
use clap::Args;
use dvk::run::parse_octal;
use std::io::Write;
use std::path::PathBuf;

/// Options of `dvk disasm`.
#[derive(Args, Debug)]
pub struct DisasmArgs {
    /// Raw memory image.
    file: PathBuf,
    /// Address of the image's first byte (octal).
    #[arg(long, value_name = "ADDR", default_value = "0")]
    base: String,
}

/// Prints one line per instruction: address, words, text.
pub fn main(args: DisasmArgs) -> Result<()> {
    let base = parse_octal(&args.base, "--base address").map_err(anyhow::Error::msg)?;
    let bytes = std::fs::read(&args.file).with_context(|| format!("{}", args.file.display()))?;
    if base & 1 != 0 {
        anyhow::bail!("--base {base:o}: instructions start at even addresses");
    }
    if bytes.len() % 2 != 0 {
        anyhow::bail!(
            "{}: {} bytes is not a whole number of words",
            args.file.display(),
            bytes.len()
        );
    }
    let words: Vec<u16> = bytes
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes([c[0], c[1]]))
        .collect();
    let out = std::io::stdout();
    let mut out = out.lock();
    let mut i = 0;
    while i < words.len() {
        let pc = base.wrapping_add(2 * i as u16);
        let d = pdp11::disassemble(&words[i..], pc);
        let n = d.words.min(words.len() - i);
        let raw: Vec<String> = words[i..i + n].iter().map(|w| format!("{w:06o}")).collect();
        if writeln!(out, "{pc:06o}  {:<20} {}", raw.join(" "), d.text).is_err() {
            break;
        }
        i += n;
    }
    Ok(())
}
