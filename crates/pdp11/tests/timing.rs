//! Cycle counts over every addressing mode, against the tables of hardware.md §1.6
//! (UKNCBTL's measurements, decimal), copied here by hand from the document so that a slip
//! in `timing.rs` or in the executor's table indexing shows. Each instruction costs its
//! table entry + 1 (UKNCBTL idles `T` clock calls after the one that executed it).

mod common;

use common::*;

const MOV: [[u64; 8]; 8] = [
    [11, 34, 34, 51, 34, 55, 51, 67],
    [32, 49, 55, 67, 59, 71, 67, 84],
    [32, 55, 55, 67, 59, 71, 67, 83],
    [37, 67, 67, 79, 71, 84, 79, 96],
    [32, 55, 55, 67, 59, 71, 67, 83],
    [37, 67, 67, 79, 71, 84, 79, 96],
    [41, 57, 63, 76, 63, 76, 75, 92],
    [53, 69, 76, 87, 76, 87, 87, 104],
];
const MOVB: [[u64; 8]; 8] = [
    [11, 37, 43, 55, 47, 59, 59, 71],
    [24, 53, 59, 71, 63, 76, 75, 87],
    [25, 59, 59, 71, 64, 75, 76, 87],
    [37, 71, 71, 84, 75, 87, 87, 99],
    [25, 59, 59, 71, 64, 75, 76, 87],
    [37, 71, 71, 84, 75, 87, 87, 99],
    [41, 61, 67, 79, 67, 79, 84, 95],
    [53, 73, 79, 91, 79, 91, 95, 108],
];
const CMP: [[u64; 8]; 8] = [
    [11, 28, 29, 41, 33, 45, 53, 65],
    [24, 45, 45, 57, 49, 61, 69, 81],
    [25, 45, 45, 57, 49, 61, 69, 81],
    [37, 57, 57, 69, 61, 73, 81, 94],
    [25, 45, 45, 57, 49, 61, 69, 81],
    [37, 57, 57, 69, 61, 73, 81, 94],
    [41, 53, 53, 65, 53, 65, 77, 90],
    [53, 65, 65, 78, 65, 78, 90, 101],
];
const CLR: [u64; 8] = [11, 28, 35, 47, 35, 47, 47, 63];
const TST: [u64; 8] = [11, 24, 25, 37, 25, 37, 49, 61];
const MTPS: [u64; 8] = [24, 41, 41, 53, 41, 53, 65, 77];
const XOR: [u64; 8] = [11, 37, 43, 55, 47, 59, 59, 71];
const ASH: [u64; 8] = [41, 61, 61, 73, 65, 77, 85, 98];
const ASHC: [u64; 8] = [57, 78, 77, 90, 81, 93, 102, 114];
const MUL: [u64; 8] = [96, 199, 199, 212, 202, 216, 225, 236];
const DIV: [u64; 8] = [128, 232, 231, 244, 235, 248, 256, 269];
const JMP: [u64; 8] = [0, 45, 45, 61, 45, 61, 49, 65];
const JSR: [u64; 8] = [0, 69, 69, 86, 69, 86, 73, 89];

/// Runs `code` with R1 = 4000 (source) and R2 = 4400 (destination) in a field of words
/// 3000-5000 that all hold 6000, so every deferred mode finds a valid, even pointer and
/// every shift count read is 0.
fn cost(code: &[u16]) -> u64 {
    let (_, _, c) = one(code, 0, |cpu, bus| {
        bus.fill(0o3000, 0o5000, 0o6000);
        cpu.r[1] = 0o4000;
        cpu.r[2] = 0o4400;
    });
    c
}

/// The instruction words for `op` with source (mode `s`, R1) and destination (mode `d`,
/// R2), with index words 10 for modes 6 and 7.
fn double(op: u16, s: u16, d: u16) -> Vec<u16> {
    let mut code = vec![op | (s << 9) | (1 << 6) | (d << 3) | 2];
    if s >= 6 {
        code.push(0o10);
    }
    if d >= 6 {
        code.push(0o10);
    }
    code
}

/// `op` with a destination (mode `d`, R2) in the low six bits.
fn single(op: u16, d: u16) -> Vec<u16> {
    let mut code = vec![op | (d << 3) | 2];
    if d >= 6 {
        code.push(0o10);
    }
    code
}

#[test]
fn double_operand_tables() {
    let groups: &[(&str, u16, &[[u64; 8]; 8])] = &[
        ("MOV", 0o010000, &MOV),
        ("BIC", 0o040000, &MOV),
        ("BIS", 0o050000, &MOV),
        ("MOVB", 0o110000, &MOVB),
        ("BICB", 0o140000, &MOVB),
        ("BISB", 0o150000, &MOVB),
        ("ADD", 0o060000, &MOVB),
        ("SUB", 0o160000, &MOVB),
        ("CMP", 0o020000, &CMP),
        ("CMPB", 0o120000, &CMP),
        ("BIT", 0o030000, &CMP),
        ("BITB", 0o130000, &CMP),
    ];
    for &(name, op, table) in groups {
        for s in 0..8 {
            for d in 0..8 {
                let c = cost(&double(op, s, d));
                let want = table[s as usize][d as usize] + 1;
                assert_eq!(c, want, "{name} source mode {s}, destination mode {d}");
            }
        }
    }
}

#[test]
fn single_operand_tables() {
    let groups: &[(&str, u16, &[u64; 8])] = &[
        ("CLR", 0o005000, &CLR),
        ("COM", 0o005100, &CLR),
        ("INC", 0o005200, &CLR),
        ("DEC", 0o005300, &CLR),
        ("NEG", 0o005400, &CLR),
        ("ADC", 0o005500, &CLR),
        ("SBC", 0o005600, &CLR),
        ("ROR", 0o006000, &CLR),
        ("ROL", 0o006100, &CLR),
        ("ASR", 0o006200, &CLR),
        ("ASL", 0o006300, &CLR),
        ("CLRB", 0o105000, &CLR),
        ("COMB", 0o105100, &CLR),
        ("INCB", 0o105200, &CLR),
        ("DECB", 0o105300, &CLR),
        ("NEGB", 0o105400, &CLR),
        ("ADCB", 0o105500, &CLR),
        ("SBCB", 0o105600, &CLR),
        ("RORB", 0o106000, &CLR),
        ("ROLB", 0o106100, &CLR),
        ("ASRB", 0o106200, &CLR),
        ("ASLB", 0o106300, &CLR),
        ("SXT", 0o006700, &CLR),
        ("MFPS", 0o106700, &CLR),
        ("TST", 0o005700, &TST),
        ("TSTB", 0o105700, &TST),
        ("MTPS", 0o106400, &MTPS),
        // EIS: register R4 (R4:R5 for DIV and ASHC), source operand on R2.
        ("XOR", 0o074400, &XOR),
        ("ASH", 0o072400, &ASH),
        ("ASHC", 0o073400, &ASHC),
        ("MUL", 0o070400, &MUL),
        ("DIV", 0o071400, &DIV),
    ];
    for &(name, op, table) in groups {
        for d in 0..8 {
            let c = cost(&single(op, d));
            assert_eq!(c, table[d as usize] + 1, "{name} mode {d}");
        }
    }
}

#[test]
fn swab_uses_the_mov_diagonal() {
    for d in 0..8 {
        let c = cost(&single(0o000300, d));
        assert_eq!(c, MOV[d as usize][d as usize] + 1, "SWAB mode {d}");
    }
}

#[test]
fn jmp_and_jsr_tables() {
    for d in 1..8 {
        let c = cost(&single(0o000100, d));
        assert_eq!(c, JMP[d as usize] + 1, "JMP mode {d}");
        let c = cost(&single(0o004700, d));
        assert_eq!(c, JSR[d as usize] + 1, "JSR PC mode {d}");
    }
}

#[test]
fn shifts_cost_8_per_bit() {
    for count in [0u16, 1, 5, 15, 16, 31, 0o77, 0o60, 0o40] {
        let bits = if count & 0o40 != 0 {
            0o100 - count
        } else {
            count
        } as u64;
        let (_, _, c) = one(&[0o072002], 0, |cpu, _| {
            cpu.r[0] = 0o1234;
            cpu.r[2] = count;
        });
        assert_eq!(c, ASH[0] + 1 + 8 * bits, "ASH by {count:02o}");
        let (_, _, c) = one(&[0o073002], 0, |cpu, _| {
            cpu.r[0] = 0o1234;
            cpu.r[2] = count;
        });
        assert_eq!(c, ASHC[0] + 1 + 8 * bits, "ASHC by {count:02o}");
    }
}

#[test]
fn fixed_costs() {
    // (words, name, cycles = table + 1)
    let cases: &[(&[u16], &str, u64)] = &[
        (&[0o000240], "NOP", 17),
        (&[0o000257], "CCC", 17),
        (&[0o000277], "SCC", 17),
        (&[0o000400], "BR", 38),
        (&[0o001400], "BEQ not taken", 17),
        (&[0o000207], "RTS PC", 50),
        (&[0o000002], "RTI", 90),
        (&[0o000006], "RTT", 90),
        (&[0o006400], "MARK 0", 66),
        (&[0o000003], "BPT", 149),
        (&[0o000004], "IOT", 157),
        (&[0o104000], "EMT", 157),
        (&[0o104400], "TRAP", 157),
        (&[0o000005], "RESET", 1074),
        (&[0o000001], "WAIT", 1),
        (&[0o000000], "HALT", 157),
    ];
    for &(code, name, cycles) in cases {
        let (_, _, c) = one(code, 0, |cpu, bus| {
            bus.fill(0o700, 0o1000, 0o2000);
            cpu.r[5] = 0o2000;
        });
        assert_eq!(c, cycles, "{name}");
    }
}

#[test]
fn cycles_accumulate_over_a_loop() {
    // MOV #3,R0 / SOB R0,. : 33 + 2 * 46 + 26.
    let (mut cpu, mut bus) = setup(&[0o012700, 3, 0o077001], 0);
    let start = cpu.cycles;
    for _ in 0..4 {
        step(&mut cpu, &mut bus);
    }
    assert_eq!(cpu.pc(), 0o2006);
    assert_eq!(cpu.cycles - start, 33 + 2 * 46 + 26);
    assert_eq!(cpu.instructions, 4);
}
