//! Random instructions of every form: the assembled words must match an encoding computed
//! here from the instruction's fields.
mod common;
use common::*;
use proptest::prelude::*;

#[derive(Debug, Clone)]
struct Opnd {
    mode: u16,
    reg: u16,
    value: u16,
    imm: Option<bool>,
}

impl Opnd {
    fn text(&self) -> String {
        let r = match self.reg {
            6 if self.value & 1 == 0 => "SP".to_string(),
            6 => "%6".to_string(),
            7 if self.value & 1 == 0 => "PC".to_string(),
            7 => "%7".to_string(),
            n => format!("R{n}"),
        };
        match self.imm {
            Some(false) => return format!("#{:o}", self.value),
            Some(true) => return format!("@#{:o}", self.value),
            None => {}
        }
        let v = self.value;
        match self.mode {
            0 => r,
            1 => {
                if v & 1 == 0 {
                    format!("({r})")
                } else {
                    format!("@{r}")
                }
            }
            2 => format!("({r})+"),
            3 => format!("@({r})+"),
            4 => format!("-({r})"),
            5 => format!("@-({r})"),
            6 => format!("{v:o}({r})"),
            _ => format!("@{v:o}({r})"),
        }
    }
    fn field(&self) -> u16 {
        match self.imm {
            Some(false) => 0o27,
            Some(true) => 0o37,
            None => self.mode << 3 | self.reg,
        }
    }
    fn extra(&self) -> Option<u16> {
        if self.imm.is_some() || self.mode >= 6 {
            Some(self.value)
        } else {
            None
        }
    }
}

fn opnd() -> impl Strategy<Value = Opnd> {
    (
        0u16..8,
        0u16..8,
        any::<u16>(),
        prop_oneof![Just(None), Just(Some(false)), Just(Some(true))],
    )
        .prop_map(|(mode, reg, value, imm)| Opnd {
            mode,
            reg,
            value,
            imm,
        })
}

const DOUBLE: &[(&str, u16)] = &[
    ("MOV", 0o010000),
    ("MOVB", 0o110000),
    ("CMP", 0o020000),
    ("CMPB", 0o120000),
    ("BIT", 0o030000),
    ("BITB", 0o130000),
    ("BIC", 0o040000),
    ("BICB", 0o140000),
    ("BIS", 0o050000),
    ("BISB", 0o150000),
    ("ADD", 0o060000),
    ("SUB", 0o160000),
];

const SINGLE: &[(&str, u16)] = &[
    ("CLR", 0o005000),
    ("CLRB", 0o105000),
    ("COM", 0o005100),
    ("INCB", 0o105200),
    ("DEC", 0o005300),
    ("NEG", 0o005400),
    ("ADCB", 0o105500),
    ("SBC", 0o005600),
    ("TST", 0o005700),
    ("TSTB", 0o105700),
    ("ROR", 0o006000),
    ("ROLB", 0o106100),
    ("ASR", 0o006200),
    ("ASL", 0o006300),
    ("SWAB", 0o000300),
    ("SXT", 0o006700),
    ("MTPS", 0o106400),
    ("MFPS", 0o106700),
];

const BRANCH: &[(&str, u16)] = &[
    ("BR", 0o000400),
    ("BNE", 0o001000),
    ("BEQ", 0o001400),
    ("BGE", 0o002000),
    ("BLT", 0o002400),
    ("BGT", 0o003000),
    ("BLE", 0o003400),
    ("BPL", 0o100000),
    ("BMI", 0o100400),
    ("BHI", 0o101000),
    ("BLOS", 0o101400),
    ("BVC", 0o102000),
    ("BVS", 0o102400),
    ("BCC", 0o103000),
    ("BCS", 0o103400),
];

fn expect(first: u16, ops: &[&Opnd]) -> Vec<u16> {
    let mut v = vec![first];
    v.extend(ops.iter().filter_map(|o| o.extra()));
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn double_operand(i in 0..DOUBLE.len(), s in opnd(), d in opnd()) {
        let (m, op) = DOUBLE[i];
        let src = format!("{m} {},{}", s.text(), d.text());
        prop_assert_eq!(words(&src), expect(op | s.field() << 6 | d.field(), &[&s, &d]), "{}", src);
    }

    #[test]
    fn single_operand(i in 0..SINGLE.len(), d in opnd()) {
        let (m, op) = SINGLE[i];
        let src = format!("{m} {}", d.text());
        prop_assert_eq!(words(&src), expect(op | d.field(), &[&d]), "{}", src);
    }

    #[test]
    fn jsr_xor_eis(r in 0u16..8, d in opnd(), which in 0usize..6) {
        let reg = format!("%{r}");
        let (src, first) = match which {
            0 => (format!("JSR {reg},{}", d.text()), 0o004000 | r << 6 | d.field()),
            1 => (format!("XOR {reg},{}", d.text()), 0o074000 | r << 6 | d.field()),
            2 => (format!("MUL {},{reg}", d.text()), 0o070000 | r << 6 | d.field()),
            3 => (format!("DIV {},{reg}", d.text()), 0o071000 | r << 6 | d.field()),
            4 => (format!("ASH {},{reg}", d.text()), 0o072000 | r << 6 | d.field()),
            _ => (format!("ASHC {},{reg}", d.text()), 0o073000 | r << 6 | d.field()),
        };
        prop_assume!(!(which == 0 && d.field() < 0o10));
        prop_assert_eq!(words(&src), expect(first, &[&d]), "{}", src);
    }

    #[test]
    fn branches(i in 0..BRANCH.len(), off in -128i32..128) {
        let (m, op) = BRANCH[i];
        // The branch sits at 400; its target is 402 + 2*off.
        let target = (0o402 + 2 * off) as u16;
        let src = format!(".=400\n{m} {target:o}");
        prop_assert_eq!(words_at(&src, 0o400), vec![op | (off as u16 & 0o377)], "{}", src);
    }

    #[test]
    fn sob(r in 0u16..8, back in 0u16..64) {
        let target = 0o1002 - 2 * back;
        let src = format!(".=1000\nSOB %{r},{target:o}");
        prop_assert_eq!(words_at(&src, 0o1000), vec![0o077000 | r << 6 | back]);
    }

    #[test]
    fn small_operands(n in 0u16..0o400, r in 0u16..8) {
        prop_assert_eq!(words(&format!("EMT {n:o}")), vec![0o104000 | n]);
        prop_assert_eq!(words(&format!("TRAP {n:o}")), vec![0o104400 | n]);
        prop_assert_eq!(words(&format!("MARK {:o}", n & 0o77)), vec![0o006400 | (n & 0o77)]);
        prop_assert_eq!(words(&format!("SPL {}", n & 7)), vec![0o000230 | (n & 7)]);
        prop_assert_eq!(words(&format!("RTS %{r}")), vec![0o000200 | r]);
        prop_assert_eq!(words(&format!("FMUL %{r}")), vec![0o075020 | r]);
    }

    #[test]
    fn relative_operands(target in (0u16..0o77777).prop_map(|t| t & !1), deferred in any::<bool>()) {
        // MOV X,R0 at 1000: the offset word is at 1002.
        let at = if deferred { "@" } else { "" };
        let src = format!(".=1000\nMOV {at}{target:o},R0");
        let mode = if deferred { 0o77 } else { 0o67 };
        let off = target.wrapping_sub(0o1004);
        prop_assert_eq!(words_at(&src, 0o1000), vec![0o010000 | mode << 6, off]);
    }

    #[test]
    fn data_words_round_trip(v in proptest::collection::vec(any::<u16>(), 1..8)) {
        let list: Vec<String> = v.iter().map(|x| format!("{x:o}")).collect();
        prop_assert_eq!(words(&format!(".WORD {}", list.join(","))), v);
    }
}
