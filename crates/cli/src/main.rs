//! `dvk`: the DVK-3 emulator's command line.
//!
//! `dvk run --headless ...` runs without a window (scripts, tests, CI); `dvk disasm`
//! disassembles a memory image; `dvk bench` measures the emulator's speed.

mod bench;
mod disasm;
mod run;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// DVK-3 (K1801VM2, MS 1201.02) emulator.
#[derive(Parser)]
#[command(name = "dvk", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the machine (headless with --headless).
    Run(run::RunArgs),
    /// Disassemble a raw memory image in MACRO-11 syntax.
    Disasm(disasm::DisasmArgs),
    /// Run fixed workloads and print emulated MIPS and cycles per host second.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run::main(args),
        Some(Command::Disasm(args)) => disasm::main(args).map(|()| 0),
        Some(Command::Bench(args)) => bench::main(args).map(|()| 0),
        None => run::main(run::RunArgs::default()),
    };
    match result {
        Ok(code) => ExitCode::from(code as u8),
        Err(e) => {
            eprintln!("dvk: {e:#}");
            ExitCode::from(1)
        }
    }
}
