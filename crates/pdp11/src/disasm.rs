//! Disassembler in MACRO-11 syntax, with octal numbers, driven by the same decode table
//! as the executor.
//!
//! PC-relative operands are shown as their target address (`MOV 001234,R0` for mode 67),
//! immediate and absolute PC modes as `#n` and `@#n`, branch and SOB targets as
//! addresses. Reserved opcodes are shown as `.WORD n`.

use crate::decode::{Op, decode};

/// One disassembled instruction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Disassembly {
    /// The text, e.g. `MOV #000001,R0`.
    pub text: String,
    /// How many words the instruction occupies (1-3).
    pub words: usize,
}

const REG: [&str; 8] = ["R0", "R1", "R2", "R3", "R4", "R5", "SP", "PC"];

/// The mnemonic of an [`Op`] (without operands).
pub fn mnemonic(op: Op) -> &'static str {
    use Op::*;
    match op {
        Reserved => ".WORD",
        Mov => "MOV",
        Cmp => "CMP",
        Bit => "BIT",
        Bic => "BIC",
        Bis => "BIS",
        Add => "ADD",
        Movb => "MOVB",
        Cmpb => "CMPB",
        Bitb => "BITB",
        Bicb => "BICB",
        Bisb => "BISB",
        Sub => "SUB",
        Mul => "MUL",
        Div => "DIV",
        Ash => "ASH",
        Ashc => "ASHC",
        Xor => "XOR",
        Sob => "SOB",
        Fis => "FIS",
        Clr => "CLR",
        Com => "COM",
        Inc => "INC",
        Dec => "DEC",
        Neg => "NEG",
        Adc => "ADC",
        Sbc => "SBC",
        Tst => "TST",
        Ror => "ROR",
        Rol => "ROL",
        Asr => "ASR",
        Asl => "ASL",
        Clrb => "CLRB",
        Comb => "COMB",
        Incb => "INCB",
        Decb => "DECB",
        Negb => "NEGB",
        Adcb => "ADCB",
        Sbcb => "SBCB",
        Tstb => "TSTB",
        Rorb => "RORB",
        Rolb => "ROLB",
        Asrb => "ASRB",
        Aslb => "ASLB",
        Swab => "SWAB",
        Sxt => "SXT",
        Mtps => "MTPS",
        Mfps => "MFPS",
        Jmp => "JMP",
        Jsr => "JSR",
        Rts => "RTS",
        Mark => "MARK",
        Br => "BR",
        Bne => "BNE",
        Beq => "BEQ",
        Bge => "BGE",
        Blt => "BLT",
        Bgt => "BGT",
        Ble => "BLE",
        Bpl => "BPL",
        Bmi => "BMI",
        Bhi => "BHI",
        Blos => "BLOS",
        Bvc => "BVC",
        Bvs => "BVS",
        Bcc => "BCC",
        Bcs => "BCS",
        Emt => "EMT",
        Trap => "TRAP",
        Bpt => "BPT",
        Iot => "IOT",
        Halt => "HALT",
        Wait => "WAIT",
        Rti => "RTI",
        Rtt => "RTT",
        Reset => "RESET",
        Ccc => "CCC",
        Start => "START",
        Step => "STEP",
        Rsel => "RSEL",
        Mfus => "MFUS",
        Rcpc => "RCPC",
        Rcps => "RCPS",
        Op30 => ".WORD",
        Mtus => "MTUS",
        Wcpc => "WCPC",
        Wcps => "WCPS",
    }
}

/// Formats one operand (`mode`, `reg`), consuming index words from `next`.
fn operand(mode: u16, reg: usize, next: &mut impl FnMut() -> (u16, u16)) -> String {
    let r = REG[reg];
    if reg == 7 {
        match mode {
            2 => return format!("#{:06o}", next().0),
            3 => return format!("@#{:06o}", next().0),
            6 => {
                let (x, after) = next();
                return format!("{:06o}", after.wrapping_add(x));
            }
            7 => {
                let (x, after) = next();
                return format!("@{:06o}", after.wrapping_add(x));
            }
            _ => {}
        }
    }
    match mode {
        0 => r.to_string(),
        1 => format!("({r})"),
        2 => format!("({r})+"),
        3 => format!("@({r})+"),
        4 => format!("-({r})"),
        5 => format!("@-({r})"),
        6 => format!("{:06o}({r})", next().0),
        _ => format!("@{:06o}({r})", next().0),
    }
}

/// Disassembles the instruction `words[0]` located at `pc`. Missing index words (past
/// the end of `words`) are shown as 0.
pub fn disassemble(words: &[u16], pc: u16) -> Disassembly {
    let w = words.first().copied().unwrap_or(0);
    let op = decode(w);
    let mut used = 1usize;
    let mut next = || {
        let x = words.get(used).copied().unwrap_or(0);
        used += 1;
        (x, pc.wrapping_add(2 * used as u16))
    };
    let dm = (w >> 3) & 7;
    let dr = (w & 7) as usize;
    let sm = (w >> 9) & 7;
    let sr = ((w >> 6) & 7) as usize;
    let m = mnemonic(op);
    use Op::*;
    let text = match op {
        Reserved | Op30 => format!(".WORD {w:06o}"),
        Mov | Cmp | Bit | Bic | Bis | Add | Movb | Cmpb | Bitb | Bicb | Bisb | Sub => {
            let s = operand(sm, sr, &mut next);
            let d = operand(dm, dr, &mut next);
            format!("{m} {s},{d}")
        }
        Mul | Div | Ash | Ashc => {
            let s = operand(dm, dr, &mut next);
            format!("{m} {s},{}", REG[sr])
        }
        Xor | Jsr => {
            let d = operand(dm, dr, &mut next);
            format!("{m} {},{d}", REG[sr])
        }
        Sob => {
            let target = pc.wrapping_add(2).wrapping_sub((w & 0o77) * 2);
            format!("SOB {},{target:06o}", REG[sr])
        }
        Fis => {
            let name = ["FADD", "FSUB", "FMUL", "FDIV"][((w >> 3) & 3) as usize];
            format!("{name} {}", REG[dr])
        }
        Clr | Com | Inc | Dec | Neg | Adc | Sbc | Tst | Ror | Rol | Asr | Asl | Clrb | Comb
        | Incb | Decb | Negb | Adcb | Sbcb | Tstb | Rorb | Rolb | Asrb | Aslb | Swab | Sxt
        | Mtps | Mfps | Jmp => {
            let d = operand(dm, dr, &mut next);
            format!("{m} {d}")
        }
        Rts => {
            if dr == 7 {
                "RTS PC".to_string()
            } else {
                format!("RTS {}", REG[dr])
            }
        }
        Mark => format!("MARK {:o}", w & 0o77),
        Br | Bne | Beq | Bge | Blt | Bgt | Ble | Bpl | Bmi | Bhi | Blos | Bvc | Bvs | Bcc | Bcs => {
            let off = (w as u8 as i8 as i16 as u16).wrapping_mul(2);
            format!("{m} {:06o}", pc.wrapping_add(2).wrapping_add(off))
        }
        Emt | Trap => format!("{m} {:o}", w & 0o377),
        Ccc => ccc_text(w),
        Start | Step | Rsel | Mfus | Rcpc | Rcps | Mtus | Wcpc | Wcps | Bpt | Iot | Halt | Wait
        | Rti | Rtt | Reset => m.to_string(),
    };
    Disassembly { text, words: used }
}

/// CCC/SCC group: NOP, the single-flag names, CCC/SCC, or a combination joined by `!`.
fn ccc_text(w: u16) -> String {
    let set = w & 0o20 != 0;
    let bits = w & 0o17;
    if bits == 0 {
        return "NOP".to_string();
    }
    if bits == 0o17 {
        return if set { "SCC" } else { "CCC" }.to_string();
    }
    let names = if set {
        ["SEC", "SEV", "SEZ", "SEN"]
    } else {
        ["CLC", "CLV", "CLZ", "CLN"]
    };
    let parts: Vec<&str> = (0..4)
        .filter(|i| bits & (1 << i) != 0)
        .map(|i| names[i])
        .collect();
    parts.join("!")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(words: &[u16], pc: u16) -> String {
        disassemble(words, pc).text
    }

    #[test]
    fn forms() {
        assert_eq!(d(&[0o012700, 0o000001], 0), "MOV #000001,R0");
        assert_eq!(d(&[0o013737, 0o1000, 0o2000], 0), "MOV @#001000,@#002000");
        assert_eq!(d(&[0o016700, 0o000010], 0o1000), "MOV 001014,R0");
        assert_eq!(d(&[0o077002], 0o1000), "SOB R0,000776");
        assert_eq!(d(&[0o000777], 0o1000), "BR 001000");
        assert_eq!(d(&[0o004767, 0o000100], 0o1000), "JSR PC,001104");
        assert_eq!(d(&[0o000207], 0), "RTS PC");
        assert_eq!(d(&[0o070102], 0), "MUL R2,R1");
        assert_eq!(d(&[0o074031], 0), "XOR R0,@(R1)+");
        assert_eq!(d(&[0o000241], 0), "CLC");
        assert_eq!(d(&[0o000263], 0), "SEC!SEV");
        assert_eq!(d(&[0o000240], 0), "NOP");
        assert_eq!(d(&[0o104377], 0), "EMT 377");
        assert_eq!(d(&[0o075012], 0), "FSUB R2");
        assert_eq!(d(&[0o000007], 0), ".WORD 000007");
        assert_eq!(d(&[0o006403], 0), "MARK 3");
        assert_eq!(disassemble(&[0o016767, 1, 2], 0).words, 3);
    }
}
