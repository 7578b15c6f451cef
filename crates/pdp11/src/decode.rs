//! The decode table: one 65,536-entry table, built once, mapping every instruction word to
//! its [`Op`] and the cycles its form costs ([`Entry`]). The executor and the disassembler
//! both index it, so they cannot disagree about what an opcode is, and the executor never
//! looks at the addressing modes to find a cost: [`crate::timing::base_cost`] did that
//! once per opcode when the table was built.
//!
//! The opcode map is the K1801VM2's (hardware.md §1.1): the base PDP-11 set, EIS, XOR, SOB,
//! MARK, SXT, MTPS/MFPS, RTT, the HALT-mode-only group 000010-000037 and the FIS group
//! 075000-075037. Everything else (MFPT 000007, SPL 00023N, MFPI/MTPI/MFPD/MTPD, FPP 17xxxx,
//! 000210-000227, 007000-007777, 075040-076777) is [`Op::Reserved`] and traps to 10.

use std::sync::OnceLock;

/// Instruction kinds. Operand fields stay in the instruction word; the executor extracts
/// them.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Op {
    Reserved,
    // Double operand, word and byte.
    Mov,
    Cmp,
    Bit,
    Bic,
    Bis,
    Add,
    Movb,
    Cmpb,
    Bitb,
    Bicb,
    Bisb,
    Sub,
    // EIS and the other register-source group.
    Mul,
    Div,
    Ash,
    Ashc,
    Xor,
    Sob,
    Fis,
    // Single operand.
    Clr,
    Com,
    Inc,
    Dec,
    Neg,
    Adc,
    Sbc,
    Tst,
    Ror,
    Rol,
    Asr,
    Asl,
    Clrb,
    Comb,
    Incb,
    Decb,
    Negb,
    Adcb,
    Sbcb,
    Tstb,
    Rorb,
    Rolb,
    Asrb,
    Aslb,
    Swab,
    Sxt,
    Mtps,
    Mfps,
    // Control.
    Jmp,
    Jsr,
    Rts,
    Mark,
    Br,
    Bne,
    Beq,
    Bge,
    Blt,
    Bgt,
    Ble,
    Bpl,
    Bmi,
    Bhi,
    Blos,
    Bvc,
    Bvs,
    Bcc,
    Bcs,
    Emt,
    Trap,
    Bpt,
    Iot,
    Halt,
    Wait,
    Rti,
    Rtt,
    Reset,
    /// 000240-000277: clear (bit 4 = 0) or set (bit 4 = 1) the condition codes in bits 3-0.
    Ccc,
    // HALT-mode only (reserved-instruction trap in USER mode).
    Start,
    Step,
    Rsel,
    Mfus,
    Rcpc,
    Rcps,
    /// 000030: an undocumented HALT-mode shift/normalise operation.
    Op30,
    Mtus,
    Wcpc,
    Wcps,
}

/// One decode-table entry: what the word is and what its form costs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// The instruction.
    pub op: Op,
    /// CPU cycles of the form at zero wait states ([`crate::timing::base_cost`]): what the
    /// executor charges before any data-dependent extra (a taken branch, shift counts).
    pub cost: u16,
    /// The run loop's fast-path handler for the word, its operand modes resolved
    /// (`crate::fast::kind`; 0: the fast path's general match, which may hand the word
    /// on to the executor).
    pub kind: u8,
}

impl Entry {
    /// The word's [`Fast`] form, or 0: the executor's general path.
    #[inline(always)]
    pub fn fast(&self) -> u8 {
        crate::fast::kind::fast_form(self.kind)
    }
}

/// The forms the executor runs without its addressing-mode dispatch: the word
/// double-operand instructions whose operands are both `R` or `(R)` with R0-R6 (most of
/// any program's arithmetic, and the benchmark loops).
#[derive(Debug)]
pub struct Fast;

impl Fast {
    /// MOV.
    pub const MOV: u8 = 1;
    /// CMP.
    pub const CMP: u8 = 2;
    /// BIT.
    pub const BIT: u8 = 3;
    /// BIC.
    pub const BIC: u8 = 4;
    /// BIS.
    pub const BIS: u8 = 5;
    /// ADD.
    pub const ADD: u8 = 6;
    /// SUB.
    pub const SUB: u8 = 7;

    /// The fast form of word `w` decoded as `op`, or 0.
    pub fn of(op: Op, w: u16) -> u8 {
        let (sm, sr, dm, dr) = ((w >> 9) & 7, (w >> 6) & 7, (w >> 3) & 7, w & 7);
        if sm > 1 || dm > 1 || sr == 7 || dr == 7 {
            return 0;
        }
        match op {
            Op::Mov => Self::MOV,
            Op::Cmp => Self::CMP,
            Op::Bit => Self::BIT,
            Op::Bic => Self::BIC,
            Op::Bis => Self::BIS,
            Op::Add => Self::ADD,
            Op::Sub => Self::SUB,
            _ => 0,
        }
    }
}

/// The word single-operand instructions, in opcode order (005000-006377 by 000100).
pub(crate) const SINGLE: [Op; 12] = [
    Op::Clr,
    Op::Com,
    Op::Inc,
    Op::Dec,
    Op::Neg,
    Op::Adc,
    Op::Sbc,
    Op::Tst,
    Op::Ror,
    Op::Rol,
    Op::Asr,
    Op::Asl,
];

/// Their byte forms, in the same order (105000-106377).
pub(crate) const SINGLE_B: [Op; 12] = [
    Op::Clrb,
    Op::Comb,
    Op::Incb,
    Op::Decb,
    Op::Negb,
    Op::Adcb,
    Op::Sbcb,
    Op::Tstb,
    Op::Rorb,
    Op::Rolb,
    Op::Asrb,
    Op::Aslb,
];

/// The shared decode table.
pub fn table() -> &'static [Entry; 0o200000] {
    static TABLE: OnceLock<Box<[Entry; 0o200000]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let ops = build();
        let mut t = Box::new(
            [Entry {
                op: Op::Reserved,
                cost: 0,
                kind: 0,
            }; 0o200000],
        );
        for (w, e) in t.iter_mut().enumerate() {
            let op = ops[w];
            *e = Entry {
                op,
                cost: crate::timing::base_cost(op, w as u16),
                kind: crate::fast::kind::of(op, w as u16),
            };
        }
        t
    })
}

/// Decodes one instruction word.
#[inline]
pub fn decode(word: u16) -> Op {
    table()[word as usize].op
}

fn build() -> Box<[Op; 0o200000]> {
    let mut t = Box::new([Op::Reserved; 0o200000]);
    let mut set = |from: u32, to: u32, op: Op| {
        for w in from..=to {
            t[w as usize] = op;
        }
    };
    set(0o000000, 0o000000, Op::Halt);
    set(0o000001, 0o000001, Op::Wait);
    set(0o000002, 0o000002, Op::Rti);
    set(0o000003, 0o000003, Op::Bpt);
    set(0o000004, 0o000004, Op::Iot);
    set(0o000005, 0o000005, Op::Reset);
    set(0o000006, 0o000006, Op::Rtt);
    set(0o000010, 0o000013, Op::Start);
    set(0o000014, 0o000017, Op::Step);
    set(0o000020, 0o000020, Op::Rsel);
    set(0o000021, 0o000021, Op::Mfus);
    set(0o000022, 0o000023, Op::Rcpc);
    set(0o000024, 0o000027, Op::Rcps);
    set(0o000030, 0o000030, Op::Op30);
    set(0o000031, 0o000031, Op::Mtus);
    set(0o000032, 0o000033, Op::Wcpc);
    set(0o000034, 0o000037, Op::Wcps);
    set(0o000100, 0o000177, Op::Jmp);
    set(0o000200, 0o000207, Op::Rts);
    set(0o000240, 0o000277, Op::Ccc);
    set(0o000300, 0o000377, Op::Swab);
    let branches = [
        (0o000400, Op::Br),
        (0o001000, Op::Bne),
        (0o001400, Op::Beq),
        (0o002000, Op::Bge),
        (0o002400, Op::Blt),
        (0o003000, Op::Bgt),
        (0o003400, Op::Ble),
        (0o100000, Op::Bpl),
        (0o100400, Op::Bmi),
        (0o101000, Op::Bhi),
        (0o101400, Op::Blos),
        (0o102000, Op::Bvc),
        (0o102400, Op::Bvs),
        (0o103000, Op::Bcc),
        (0o103400, Op::Bcs),
    ];
    for (base, op) in branches {
        set(base, base + 0o377, op);
    }
    set(0o004000, 0o004777, Op::Jsr);
    for (i, (&w, &b)) in SINGLE.iter().zip(SINGLE_B.iter()).enumerate() {
        let base = 0o005000 + 0o100 * i as u32;
        set(base, base + 0o77, w);
        set(base + 0o100000, base + 0o100077, b);
    }
    set(0o006400, 0o006477, Op::Mark);
    set(0o006700, 0o006777, Op::Sxt);
    let double = [Op::Mov, Op::Cmp, Op::Bit, Op::Bic, Op::Bis, Op::Add];
    let double_b = [Op::Movb, Op::Cmpb, Op::Bitb, Op::Bicb, Op::Bisb, Op::Sub];
    for (i, (&w, &b)) in double.iter().zip(double_b.iter()).enumerate() {
        let base = 0o010000 * (i as u32 + 1);
        set(base, base + 0o7777, w);
        set(base + 0o100000, base + 0o107777, b);
    }
    set(0o070000, 0o070777, Op::Mul);
    set(0o071000, 0o071777, Op::Div);
    set(0o072000, 0o072777, Op::Ash);
    set(0o073000, 0o073777, Op::Ashc);
    set(0o074000, 0o074777, Op::Xor);
    set(0o075000, 0o075037, Op::Fis);
    set(0o077000, 0o077777, Op::Sob);
    set(0o104000, 0o104377, Op::Emt);
    set(0o104400, 0o104777, Op::Trap);
    set(0o106400, 0o106477, Op::Mtps);
    set(0o106700, 0o106777, Op::Mfps);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_checks() {
        assert_eq!(decode(0o010203), Op::Mov);
        assert_eq!(decode(0o110203), Op::Movb);
        assert_eq!(decode(0o160203), Op::Sub);
        assert_eq!(
            decode(0o000007),
            Op::Reserved,
            "MFPT is not a VM2 instruction"
        );
        assert_eq!(decode(0o000230), Op::Reserved, "SPL traps");
        assert_eq!(decode(0o006500), Op::Reserved, "MFPI traps");
        assert_eq!(decode(0o106500), Op::Reserved, "MFPD traps");
        assert_eq!(decode(0o170000), Op::Reserved, "FPP traps");
        assert_eq!(decode(0o075040), Op::Reserved);
        assert_eq!(decode(0o075037), Op::Fis);
        assert_eq!(decode(0o007000), Op::Reserved);
        assert_eq!(decode(0o000240), Op::Ccc);
        assert_eq!(decode(0o077101), Op::Sob);
        assert_eq!(decode(0o104377), Op::Emt);
        assert_eq!(decode(0o104400), Op::Trap);
        assert_eq!(decode(0o006427), Op::Mark);
        assert_eq!(decode(0o000210), Op::Reserved);
    }
}
