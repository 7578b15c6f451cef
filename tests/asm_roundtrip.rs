//! Disassembler / assembler round trip: random machine words of every instruction form are
//! disassembled with `pdp11::disassemble`, the text is assembled by `macro11` at the same
//! address (`. = pc`), and the assembled words must equal the original ones.
//!
//! Forms covered: double-operand (word and byte), single-operand (word and byte, SWAB,
//! SXT, MTPS, MFPS, JMP), EIS register-source forms (MUL DIV ASH ASHC), XOR, JSR, RTS, SOB
//! with in-range targets, MARK, all branches with in-range targets, EMT and TRAP codes,
//! CCC/SCC combinations, the no-operand group, the HALT-mode group, FIS, and every
//! addressing mode including the PC modes (`#n`, `@#a`, `a`, `@a`) with random index and
//! immediate words. A last strategy takes any random word and its two following words.
//!
//! Words with no unique textual form are left out, because no text can give them back:
//! - the HALT-mode aliases 000010, 000011, 000013 (START), 000014, 000015, 000017 (STEP),
//!   000023 (RCPC), 000025-000027 (RCPS), 000033 (WCPC) and 000035-000037 (WCPS): the
//!   disassembler names them like the canonical codes 000012, 000016, 000022, 000024,
//!   000032 and 000034, which are what the assembler emits for those names;
//! - 000260 (SCC group with no flag bits), which is shown as `NOP` = 000240;
//! - JMP and JSR with a register destination (mode 0): MACRO-11 rejects them (error Z),
//!   and the CPU traps on them.
//!
//! Reserved codes (MFPT, SPL, MFPI/MTPI/MFPD/MTPD, FPP, 000030, ...) are shown as
//! `.WORD n`, which the assembler gives back exactly, so they stay in.

use pdp11::disassemble;
use proptest::prelude::*;

/// Instruction words that the text cannot give back (see the module docs).
fn ambiguous(w: u16) -> bool {
    matches!(
        w,
        0o10 | 0o11 | 0o13 | 0o14 | 0o15 | 0o17 | 0o23 | 0o25..=0o27 | 0o33 | 0o35..=0o37 | 0o260
    ) || (w & 0o177770 == 0o000100)
        || (w & 0o177070 == 0o004000)
}

/// How many index/immediate words an operand field (mode << 3 | reg) takes.
fn extra_words(field: u16) -> usize {
    let mode = field >> 3;
    let reg = field & 7;
    usize::from(mode >= 6 || (reg == 7 && (mode == 2 || mode == 3)))
}

/// One instruction: the opcode with its operand fields, plus the words its operands need.
fn with_operands(op: u16, fields: &[u16], extra: &[u16]) -> Vec<u16> {
    let n: usize = fields.iter().map(|&f| extra_words(f)).sum();
    let mut words = vec![op];
    words.extend_from_slice(&extra[..n]);
    words
}

fn field() -> impl Strategy<Value = u16> {
    0u16..0o100
}

fn reg() -> impl Strategy<Value = u16> {
    0u16..8
}

fn extras() -> impl Strategy<Value = [u16; 2]> {
    any::<[u16; 2]>()
}

/// Double-operand instructions, word and byte.
fn double() -> impl Strategy<Value = Vec<u16>> {
    const OPS: [u16; 12] = [
        0o010000, 0o020000, 0o030000, 0o040000, 0o050000, 0o060000, 0o110000, 0o120000, 0o130000,
        0o140000, 0o150000, 0o160000,
    ];
    (prop::sample::select(&OPS[..]), field(), field(), extras())
        .prop_map(|(op, s, d, x)| with_operands(op | s << 6 | d, &[s, d], &x))
}

/// Single-operand instructions, word and byte, SWAB, SXT, MTPS, MFPS, JMP.
fn single() -> impl Strategy<Value = Vec<u16>> {
    let mut ops: Vec<u16> = (0o005000..=0o006300).step_by(0o100).collect();
    ops.extend((0o105000..=0o106300).step_by(0o100));
    ops.extend([0o000300, 0o006700, 0o106400, 0o106700, 0o000100]);
    (prop::sample::select(ops), field(), extras()).prop_filter_map(
        "JMP with a register destination has no assembler form",
        |(op, d, x)| (op != 0o000100 || d >> 3 != 0).then(|| with_operands(op | d, &[d], &x)),
    )
}

/// MUL DIV ASH ASHC (`OP src,R`), XOR (`XOR R,dst`), JSR (`JSR R,dst`).
fn register_source() -> impl Strategy<Value = Vec<u16>> {
    const OPS: [u16; 6] = [0o070000, 0o071000, 0o072000, 0o073000, 0o074000, 0o004000];
    (prop::sample::select(&OPS[..]), reg(), field(), extras()).prop_filter_map(
        "JSR with a register destination has no assembler form",
        |(op, r, d, x)| {
            (op != 0o004000 || d >> 3 != 0).then(|| with_operands(op | r << 6 | d, &[d], &x))
        },
    )
}

/// Branches (any 8-bit offset), SOB (any 6-bit offset), RTS, MARK, EMT, TRAP, FIS.
fn control() -> impl Strategy<Value = Vec<u16>> {
    let mut branches: Vec<u16> = (0o000400..=0o003400).step_by(0o400).collect();
    branches.extend((0o100000..=0o103400).step_by(0o400));
    prop_oneof![
        (prop::sample::select(branches), any::<u8>()).prop_map(|(op, off)| vec![op | off as u16]),
        (reg(), 0u16..0o100).prop_map(|(r, off)| vec![0o077000 | r << 6 | off]),
        reg().prop_map(|r| vec![0o000200 | r]),
        (0u16..0o100).prop_map(|n| vec![0o006400 | n]),
        any::<u8>().prop_map(|n| vec![0o104000 | n as u16]),
        any::<u8>().prop_map(|n| vec![0o104400 | n as u16]),
        (0u16..0o40).prop_map(|f| vec![0o075000 | f]),
    ]
}

/// The no-operand group (incl. MFPT, which shows as `.WORD`), the canonical HALT-mode
/// codes and 000030, and the CCC/SCC group.
fn no_operand() -> impl Strategy<Value = Vec<u16>> {
    prop_oneof![
        prop::sample::select(
            &[
                0o0, 0o1, 0o2, 0o3, 0o4, 0o5, 0o6, 0o7, 0o12, 0o16, 0o20, 0o21, 0o22, 0o24, 0o30,
                0o31, 0o32, 0o34,
            ][..]
        )
        .prop_map(|w| vec![w]),
        (0o000240u16..0o000300)
            .prop_filter("000260 shows as NOP", |&w| w != 0o260)
            .prop_map(|w| vec![w]),
    ]
}

/// Any word with two random following words; the disassembler decides how many are used.
fn any_word() -> impl Strategy<Value = Vec<u16>> {
    (any::<u16>(), extras())
        .prop_filter("no unique text", |(w, _)| !ambiguous(*w))
        .prop_map(|(w, x)| {
            let all = [w, x[0], x[1]];
            all[..disassemble(&all, 0o1000).words].to_vec()
        })
}

/// Disassembles `words` at `pc`, assembles the text at `pc`, and compares.
fn round_trip(words: &[u16], pc: u16) -> Result<(), TestCaseError> {
    let d = disassemble(words, pc);
    prop_assert_eq!(
        d.words,
        words.len(),
        "{:06o} at {:06o}: disassembler used {} words for {:?}",
        words[0],
        pc,
        d.words,
        d.text
    );
    let source = format!("\t.ASECT\n\t. = {pc:o}\n\t{}\n\t.END\n", d.text);
    let asm = macro11::assemble_str("roundtrip.mac", source.as_bytes(), &Default::default())
        .map_err(|e| {
            TestCaseError::fail(format!(
                "{:06o} at {pc:06o}: {:?} does not assemble: {e}",
                words[0], d.text
            ))
        })?;
    let got: Vec<Option<u16>> = (0..words.len())
        .map(|i| asm.word(pc.wrapping_add(2 * i as u16)))
        .collect();
    let want: Vec<Option<u16>> = words.iter().map(|&w| Some(w)).collect();
    prop_assert_eq!(
        &got,
        &want,
        "{:?} at {:06o} assembled to other words",
        d.text,
        pc
    );
    let placed = asm.memory().len();
    prop_assert_eq!(
        placed,
        2 * words.len(),
        "{:?} at {:06o}: assembler placed {} bytes",
        d.text,
        pc,
        placed
    );
    Ok(())
}

/// An even address far enough from both ends of memory for any branch target.
fn pc() -> impl Strategy<Value = u16> {
    (0o1000u16..0o156000).prop_map(|a| a & !1)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn double_operand(words in double(), pc in pc()) {
        round_trip(&words, pc)?;
    }

    #[test]
    fn single_operand(words in single(), pc in pc()) {
        round_trip(&words, pc)?;
    }

    #[test]
    fn register_source_forms(words in register_source(), pc in pc()) {
        round_trip(&words, pc)?;
    }

    #[test]
    fn control_forms(words in control(), pc in pc()) {
        round_trip(&words, pc)?;
    }

    #[test]
    fn no_operand_forms(words in no_operand(), pc in pc()) {
        round_trip(&words, pc)?;
    }

    #[test]
    fn any_instruction_word(words in any_word(), pc in pc()) {
        round_trip(&words, pc)?;
    }
}

/// Every PC addressing mode once, with index words that make the targets wrap around.
#[test]
fn pc_modes_wrap() {
    for (words, pc) in [
        (vec![0o016767, 0o177000, 0o000400], 0o1000),
        (vec![0o017777, 0o170000, 0o010000], 0o150000),
        (vec![0o012737, 0o177777, 0o177776], 0o2000),
        (vec![0o013727, 0o000001, 0o100000], 0o2000),
    ] {
        round_trip(&words, pc).unwrap_or_else(|e| panic!("{e}"));
    }
}
