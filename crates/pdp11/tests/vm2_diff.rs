//! Random instruction sequences recorded on the K1801VM2 gate-level model, replayed on the
//! core (`tools/vm2-diff.py record` wrote them; its docs say how the sequences are built).
//!
//! `tests/data/vm2-diff.txt` quotes the model's output for each batch image
//! (`tests/data/vm2-diff-SEED.bin`): a `tty` line opens each sequence, and `MARK` lines
//! carry what the program stored (trap vectors and PCs from the handlers, then R0-R5, SP,
//! the PS and a checksum of the data area). The core must print the same values in the
//! same order, and the clk_f1 cycles between consecutive lines must agree within
//! [`slack`] (zero wait states on both).
//!
//! Why not exactly: the core charges each form its own measured figure, and the sum of
//! those is not always what the chip takes for the sequence. The model overlaps some pairs
//! (the README's loop MOV (R3)+,(R4)+; SOB takes 28 clk_f1 against 17 + 12 for the forms
//! alone), so the 16-word reload loop between two sequences comes out about 16 clk_f1 over;
//! inside the sequences most intervals agree exactly and the rest by 1-5 clk_f1 (not yet
//! traced to their forms).
//! Recorded: batches 1-4 of the tool's generator, 306 sequences (every value agrees; of
//! the 3064 intervals inside sequences 2944 agree exactly, 112 differ by 1 clk_f1, 8 by
//! 2-4; with RTS PC at 15 clk_f1, before it was measured after a register instruction,
//! 2912, 141 and 11). What is left is in `timing_vm2`'s module docs.

mod common;

use common::model_bus::{self, ModelBus};
use pdp11::{Cpu, HaltPolicy, timing};

const RECORD: &str = include_str!("data/vm2-diff.txt");

/// How far, in clk_f1 cycles, an interval of `model` cycles between two output lines may
/// differ: one cycle, plus 3% for the overlaps the core does not model.
fn slack(model: i64) -> i64 {
    1 + model * 3 / 100
}

/// (console line, value, clk_f1 cycle) per output line.
type Line = (bool, u16, i64);

fn parse(line: &str) -> Option<Line> {
    if let Some(rest) = line.strip_prefix("MARK ") {
        let (v, c) = rest.split_once(" cyc=")?;
        Some((
            false,
            u16::from_str_radix(v, 8).ok()?,
            c.trim().parse().ok()?,
        ))
    } else if let Some(rest) = line.strip_prefix("tty cyc=") {
        let (c, v) = rest.split_once(": ")?;
        let v = v.split_whitespace().next()?;
        Some((true, u16::from_str_radix(v, 8).ok()?, c.parse().ok()?))
    } else {
        None
    }
}

fn run_core(image: &[u8]) -> Vec<Line> {
    let mut bus = ModelBus::new();
    bus.ram[..image.len()].copy_from_slice(image);
    let mut cpu = Cpu::new();
    cpu.halt_policy = HaltPolicy::Stop;
    cpu.start_user(0o1000, 0o340);
    let mut steps = 0;
    while cpu.stop.is_none() && !bus.finished && steps < 10_000_000 {
        model_bus::step(&mut cpu, &mut bus);
        steps += 1;
    }
    assert!(
        bus.finished,
        "the batch did not reach its end after {steps} steps"
    );
    bus.log
        .iter()
        .filter(|w| w.addr != 0o177676)
        .map(|w| {
            (
                w.addr == 0o177566,
                w.value,
                (w.cycle / timing::CLC_PER_F1 as u64) as i64,
            )
        })
        .collect()
}

#[test]
fn recorded_sequences_agree_with_the_model() {
    let mut batches: Vec<(String, Vec<Line>)> = Vec::new();
    for line in RECORD.lines() {
        if let Some(b) = line.strip_prefix("batch ") {
            let seed = b.split_whitespace().next().unwrap().to_string();
            batches.push((seed, Vec::new()));
        } else if let Some(l) = parse(line) {
            batches.last_mut().expect("a batch line first").1.push(l);
        }
    }
    assert!(!batches.is_empty(), "vm2-diff.txt holds no batch");
    // Each sequence opens with a console write of 1 (the WAIT form writes other values).
    let sequences: usize = batches
        .iter()
        .map(|(_, l)| l.iter().filter(|&&(tty, v, _)| tty && v == 1).count())
        .sum();
    assert!(sequences >= 300, "vm2-diff.txt holds {sequences} sequences");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for (seed, model) in &batches {
        let path = dir.join(format!("vm2-diff-{seed}.bin"));
        let image = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let core = run_core(&image);
        let values = |l: &[Line]| l.iter().map(|&(t, v, _)| (t, v)).collect::<Vec<_>>();
        assert_eq!(
            values(&core),
            values(model),
            "batch {seed}: the values the program printed"
        );
        let mut bad = Vec::new();
        for i in 1..model.len() {
            let dm = model[i].2 - model[i - 1].2;
            let dc = core[i].2 - core[i - 1].2;
            if (dm - dc).abs() > slack(dm) {
                bad.push(format!("line {i}: model {dm} clk_f1, core {dc}"));
            }
        }
        assert!(
            bad.is_empty(),
            "batch {seed}: {} intervals differ in cycles:\n{}",
            bad.len(),
            bad.join("\n")
        );
    }
}
