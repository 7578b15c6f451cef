//! `dvk asm SRC... -o OUT [--format image|lda|sav] [--base ADDR] [--listing FILE]`:
//! the project's MACRO-11 assembler. Several sources assemble as one program, like
//! `MACRO A,B`. Errors print as `file:line: X: message`, one per line; the listing is
//! still written when assembly fails, so the error letters can be read in context.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use dvk::run::parse_octal;
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum, Debug, Default)]
enum Format {
    /// Raw memory image from --base (default: the lowest address placed), gaps zero.
    #[default]
    Image,
    /// Absolute-loader tape.
    Lda,
    /// RT-11 save image.
    Sav,
}

/// Options of `dvk asm`.
#[derive(Args, Debug)]
pub struct AsmArgs {
    /// MACRO-11 source files.
    #[arg(required = true)]
    sources: Vec<PathBuf>,
    /// Output file.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: Format,
    /// First address of a raw image (octal).
    #[arg(long, value_name = "ADDR")]
    base: Option<String>,
    /// Write the listing (octal, error letters, symbol table) to FILE.
    #[arg(long, value_name = "FILE")]
    listing: Option<PathBuf>,
    /// Extra directories searched by .INCLUDE.
    #[arg(short = 'I', long = "include", value_name = "DIR")]
    include: Vec<PathBuf>,
}

fn write(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    dvk::files::write_atomic(path, bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// Assembles; returns the exit code.
pub fn main(args: AsmArgs) -> Result<i32> {
    if args.output.is_none() && args.listing.is_none() {
        bail!("nothing to write: give -o OUT and/or --listing FILE");
    }
    let opts = macro11::Options {
        include_dirs: args.include.clone(),
        ..Default::default()
    };
    let asm = match macro11::assemble_files(&args.sources, &opts) {
        Ok(a) => a,
        Err(macro11::AsmError::Source {
            diagnostics,
            listing,
        }) => {
            for d in &diagnostics {
                eprintln!("{d}");
            }
            if let Some(l) = &args.listing {
                write(l, listing.as_bytes())?;
            }
            eprintln!("dvk asm: {} error(s)", diagnostics.len());
            return Ok(1);
        }
        Err(e) => return Err(e.into()),
    };
    if let Some(l) = &args.listing {
        write(l, asm.listing().as_bytes())?;
    }
    if let Some(out) = &args.output {
        let bytes = match args.format {
            Format::Image => {
                let base = match &args.base {
                    Some(b) => parse_octal(b, "--base address").map_err(anyhow::Error::msg)?,
                    None => asm.range().map_or(0, |(lo, _)| lo),
                };
                asm.to_image(base)
            }
            Format::Lda => asm.to_lda(),
            Format::Sav => asm
                .to_sav()
                .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?,
        };
        write(out, &bytes)?;
    }
    Ok(0)
}
