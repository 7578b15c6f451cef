//! The project's own CPU test programs, written in MACRO-11 (tests/guest/*.mac), assembled
//! at test time by `macro11` and run on the emulated DVK-3 through the headless runner's
//! code path (`dvk::run::run`). They cover what the factory test ROMs do not: HALT mode,
//! the EVNT line clock, console interrupts, MARK, RTT and the T bit, bus errors and
//! reserved instructions, SXT, XOR, SOB, MTPS/MFPS.
//!
//! Protocol (tests/guest/defs.mac): every check in a program is numbered at assembly time
//! (symbol `NCHECK` ends as the count); the program prints `GUEST CPU OK nnnnnn` (the
//! number of the last check, octal) when all pass, or `GUEST CPU FAIL nnnnnn AT aaaaaa`
//! (the failing check and its address) / `GUEST CPU FAIL nnnnnn TRAP PC pppppp` (a trap
//! no check expected), then HALTs. The harness runs until the first CR LF, and requires
//! the OK line with the count equal to `NCHECK`.
//!
//! Programs are absolute (`.ASECT`, code from 001000, stack below it); the image is loaded
//! from 000000 and started in USER mode at the `.END` address with PS = 340 (the runner's
//! default); each program sets its own vectors at run time. Each run is limited to a few
//! million emulated cycles (well under a second of host time in a debug build).
//!
//! The HALT-mode program runs with its own small ROM (tests/guest/hrom.mac, assembled at
//! 140000 and padded to 8 KB) in the HALT address space, start-up mode 3, and the CPU's
//! HALT policy `Enter`; the others run without a ROM and would stop on any HALT-mode
//! entry (their final HALT comes after the signature line).
//!
//! Listings are written to `CARGO_TARGET_TMPDIR/guest-NAME.lst` so that the addresses in a
//! FAIL line can be looked up.

use dvk::run::{ConsoleMode, Exit, Load, OnHalt, Outcome, RomSource, RunConfig, run};
use macro11::Assembly;
use std::path::PathBuf;

fn guest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("guest")
}

/// Assembles tests/guest/`name`.mac, failing the test with every diagnostic.
fn assemble(name: &str) -> Assembly {
    let path = guest_dir().join(format!("{name}.mac"));
    macro11::assemble_file(&path, &Default::default())
        .unwrap_or_else(|e| panic!("{}: does not assemble:\n{e}", path.display()))
}

/// Where a program's image and listing go.
fn tmp_file(name: &str, ext: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("guest-{name}.{ext}"))
}

fn write(path: &PathBuf, bytes: &[u8]) {
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("{}: cannot write: {e}", path.display()));
}

/// Writes the program image where the runner can load it from, and its listing beside it
/// (the failure messages point to it: FAIL lines name addresses).
fn image_file(name: &str, asm: &Assembly) -> PathBuf {
    write(&tmp_file(name, "lst"), asm.listing().as_bytes());
    let path = tmp_file(name, "bin");
    write(&path, &asm.to_image(0));
    path
}

/// Assembles and runs the guest program `name`; `setup` adjusts the configuration.
fn run_guest(name: &str, setup: impl FnOnce(&mut RunConfig)) -> (Assembly, Outcome) {
    let asm = assemble(name);
    let start = asm
        .start()
        .unwrap_or_else(|| panic!("{name}.mac: no start address on .END"));
    let mut cfg = RunConfig {
        loads: vec![Load::Image(image_file(name, &asm), 0)],
        start: Some(start),
        ps: 0o340,
        console: ConsoleMode::Raw,
        on_halt: Some(OnHalt::Stop),
        until: Some("\r\n".into()),
        max_cycles: Some(4_000_000),
        ..RunConfig::default()
    };
    setup(&mut cfg);
    let outcome = run(&cfg, &mut std::io::sink(), None)
        .unwrap_or_else(|e| panic!("{name}: the run does not start: {e}"));
    (asm, outcome)
}

/// Requires the OK signature with the assembled number of checks.
fn expect_ok(name: &str, asm: &Assembly, outcome: &Outcome) {
    let text = String::from_utf8_lossy(&outcome.console);
    let checks = asm
        .symbol("NCHECK")
        .unwrap_or_else(|| panic!("{name}.mac: no NCHECK symbol (does it include defs.mac?)"));
    let want = format!("GUEST CPU OK {checks:06o}\r\n");
    assert!(
        outcome.exit == Exit::Matched && text.ends_with(&want),
        "{name}: expected {want:?} at the end of the console output; exit {:?}\nconsole: {text:?}\n{}\nlisting: {}",
        outcome.exit,
        outcome.machine.regs_line(),
        tmp_file(name, "lst").display(),
    );
}

fn run_and_check(name: &str, setup: impl FnOnce(&mut RunConfig)) -> Outcome {
    let (asm, outcome) = run_guest(name, setup);
    expect_ok(name, &asm, &outcome);
    outcome
}

#[test]
fn traps_bus_errors_and_reserved_instructions() {
    run_and_check("traps", |_| {});
}

#[test]
fn mark_sxt_xor_sob_mtps_mfps() {
    run_and_check("misc", |_| {});
}

#[test]
fn trace_bit_rti_rtt_bpt() {
    run_and_check("trace", |_| {});
}

#[test]
fn evnt_line_clock() {
    let outcome = run_and_check("clock", |c| {
        c.clock = true;
        c.max_cycles = Some(8_000_000);
    });
    // The first check waits for five ticks; at 50 Hz they cannot come sooner than this.
    assert!(
        outcome.machine.cpu.cycles >= 5 * dvk::board::EVNT_PERIOD,
        "five ticks in {} cycles: faster than 50 Hz",
        outcome.machine.cpu.cycles
    );
}

#[test]
fn console_interrupts() {
    let typed = b"DVK3";
    // The default key gap (50 ms) keeps the second key away until long after the
    // program has checked the first one.
    let outcome = run_and_check("console", |c| c.type_bytes = typed.to_vec());
    let text = String::from_utf8_lossy(&outcome.console);
    assert!(
        text.starts_with("INTERRUPT OUTPUT: DVK-3 GUEST CPU OK"),
        "console: the interrupt-driven message is missing: {text:?}"
    );
    assert_eq!(
        outcome.machine.board.uart.pending_input(),
        0,
        "every typed key was received"
    );
}

/// The HALT-mode ROM of haltmode.mac, assembled at 140000 and padded to 8 KB.
fn halt_rom() -> &'static [u8] {
    let asm = assemble("hrom");
    let mut image = asm.to_image(dvk::board::ROM_BASE);
    assert!(
        !image.is_empty() && image.len() <= dvk::board::ROM_SIZE,
        "hrom.mac: the ROM must lie in 140000-157777, it takes {} bytes",
        image.len()
    );
    image.resize(dvk::board::ROM_SIZE, 0);
    image.leak()
}

#[test]
fn halt_mode_instructions() {
    let rom = halt_rom();
    run_and_check("haltmode", |c| {
        c.rom = Some(RomSource::Builtin(rom));
        c.on_halt = Some(OnHalt::Monitor);
        c.boot_mode = 3;
    });
}
