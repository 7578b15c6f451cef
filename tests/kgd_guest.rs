//! A guest program (tests/kgd/pattern.mac, assembled by the project's assembler) draws
//! through the KGD registers; its video RAM must equal the pattern computed here.

use dvk::run::{Exit, Load, OnHalt, RunConfig, run};
use std::path::PathBuf;

#[test]
fn guest_draws_through_kgd_registers() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("kgd/pattern.mac");
    let asm = macro11::assemble_file(&src, &macro11::Options::default()).expect("assembles");
    let lda = std::env::temp_dir().join(format!("kgd-pattern-{}.lda", std::process::id()));
    std::fs::write(&lda, asm.to_lda()).unwrap();
    let cfg = RunConfig {
        loads: vec![Load::Lda(lda)],
        on_halt: Some(OnHalt::Stop),
        max_cycles: Some(200_000_000),
        ..RunConfig::default()
    };
    let out = run(&cfg, &mut std::io::sink(), None).unwrap();
    assert!(matches!(out.exit, Exit::Halted(_)), "{:?}", out.exit);
    let kgd = &out.machine.board.kgd;
    assert_eq!(kgd.cr, 0o100000);
    let mut want = vec![0u8; 16384];
    for (n, b) in want.iter_mut().enumerate() {
        *b = ((n * 5 + n / 50) & 0o377) as u8;
    }
    for line in (0..286).step_by(8) {
        want[line * 50..line * 50 + 50].fill(0o377);
    }
    let got = &kgd.vram[..];
    let first_bad = got.iter().zip(&want).position(|(a, b)| a != b);
    assert_eq!(first_bad, None, "first differing byte");
}
