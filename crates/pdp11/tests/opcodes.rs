//! Every instruction word, 000000-177777: it decodes, disassembles to text, and executes
//! on the test bus from a scrambled state (USER and HALT mode, random registers, memory
//! and PS, T bit included) without a panic: the core must survive any guest program.

mod common;

use common::*;
use pdp11::{Cpu, Op, decode, disassemble};

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn word(&mut self) -> u16 {
        (self.next() >> 32) as u16
    }
}

#[test]
fn every_opcode_decodes_disassembles_and_executes() {
    let mut rng = Rng(0x1801_0002_dead_beef);
    let mut bus = TestBus::new();
    for b in bus.user.iter_mut().chain(bus.halt.iter_mut()) {
        *b = rng.next() as u8;
    }
    let mut reserved = 0;
    for word in 0..=0o177777u16 {
        let op = decode(word);
        if op == Op::Reserved {
            reserved += 1;
        }
        let (x, y) = (rng.word(), rng.word());
        let pc = rng.word() & !1;
        let d = disassemble(&[word, x, y], pc);
        assert!(
            !d.text.trim().is_empty(),
            "{word:06o} disassembles to nothing"
        );
        assert!((1..=3).contains(&d.words), "{word:06o}: {} words", d.words);

        let mut cpu = Cpu::new();
        for r in 0..7 {
            cpu.r[r] = rng.word();
        }
        let halt = rng.next().is_multiple_of(4);
        let at = if halt { 0o150000 } else { 0o2000 };
        if halt {
            bus.hcode(at, &[word, x, y]);
        } else {
            bus.code(at, &[word, x, y]);
        }
        bus.sel = if rng.next().is_multiple_of(2) {
            0o140001
        } else {
            0o140201
        };
        bus.virq = if rng.next().is_multiple_of(8) {
            Some(rng.word())
        } else {
            None
        };
        cpu.cpc = rng.word();
        cpu.cps = rng.word();
        cpu.set_ps(rng.word() & 0o377 | if halt { 0o400 } else { 0 });
        cpu.r[7] = at;
        if rng.next().is_multiple_of(8) {
            cpu.raise_evnt();
        }
        for _ in 0..3 {
            let before = cpu.cycles;
            if !cpu.step(&mut bus) {
                break;
            }
            assert!(
                cpu.cycles > before,
                "{word:06o}: a step that did something cost nothing"
            );
            assert!(
                cpu.ps <= 0o777,
                "{word:06o}: PS {:o} has more than nine bits",
                cpu.ps
            );
        }
    }
    // Sanity check on the sweep itself: the VM2 leaves a large part of the map reserved.
    assert!(reserved > 4096, "only {reserved} reserved opcodes");
}

#[test]
fn reserved_opcodes_disassemble_as_words() {
    for word in [
        0o000007, 0o000210, 0o000237, 0o006500, 0o007000, 0o076777, 0o170000,
    ] {
        assert_eq!(decode(word), Op::Reserved, "{word:06o}");
        assert_eq!(disassemble(&[word], 0).text, format!(".WORD {word:06o}"));
    }
}
