//! Bad input of any shape yields errors, never a panic.
use macro11::{Options, assemble_str};
use proptest::prelude::*;

const PIECES: &[&str] = &[
    "MOV", "#", "@", "(", ")", "+", "-", ",", "R0", "%7", "<", ">", "^", "'", "\"", ";", ":", "=",
    "==", ".", "1$", "10.", "777777", "X", ".MACRO", ".ENDM", ".REPT", ".ENDR", ".IRP", ".IRPC",
    ".IF", ".IFF", ".ENDC", ".IIF", "EQ", "DF", "B", ".WORD", ".BYTE", ".ASCII", "/", ".RAD50",
    ".BLKW", "177777", ".END", ".INCLUDE", ".PSECT", ".CSECT", ".LIST", ".NLIST", "ME", "BR",
    "SOB", ".MEXIT", ".NARG", ".NTYPE", "\\", "?", "\t", " ", "\n", "\u{1}", "\u{ff}", "^F", "^R",
    ".LIMIT", ".ENABL", "LSB", "AMA", ".RADIX", "16", "2",
];

fn source() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(0..PIECES.len(), 0..120).prop_map(|ix| {
        let mut s = String::new();
        for i in ix {
            s.push_str(PIECES[i]);
        }
        s.into_bytes()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(src in source()) {
        let _ = assemble_str("soup.mac", &src, &Options::default());
    }

    #[test]
    fn random_bytes_never_panic(src in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = assemble_str("bytes.mac", &src, &Options::default());
    }
}

#[test]
fn deep_brackets_are_an_error_not_a_stack_overflow() {
    let src = format!(".WORD {}1{}\n.END\n", "<".repeat(5000), ">".repeat(5000));
    let e = assemble_str("deep.mac", src.as_bytes(), &Options::default()).unwrap_err();
    assert!(e.to_string().contains("nested more than 64"), "{e}");
}

#[test]
fn huge_rept_is_refused() {
    let src = format!(".REPT 77777\n{}.ENDR\n.END\n", "NOP\n".repeat(40));
    let e = assemble_str("big.mac", src.as_bytes(), &Options::default()).unwrap_err();
    assert!(e.to_string().contains(": O: "), "{e}");
}

#[test]
fn runaway_nested_rept_stops_at_the_line_limit() {
    let src = ".REPT 77777\n.REPT 77777\nNOP\n.ENDR\n.ENDR\n.END\n";
    let e = assemble_str("run.mac", src.as_bytes(), &Options::default()).unwrap_err();
    assert!(e.to_string().contains("assembly stopped"), "{e}");
}
