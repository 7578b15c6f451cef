mod common;
use common::*;
use macro11::ErrorLetter;

#[test]
fn radixes_and_decimal_point() {
    assert_eq!(words(".WORD 10,10.,177777"), [8, 10, 0o177777]);
    assert_eq!(words(".RADIX 10\n.WORD 10\n.RADIX 8\n.WORD 10"), [10, 8]);
    assert_eq!(words(".RADIX 16\n.WORD 1F\n.RADIX\n.WORD 17"), [0x1F, 0o17]);
    assert_eq!(words(".RADIX 2\n.WORD 101"), [5]);
}

#[test]
fn up_arrow_operators() {
    assert_eq!(words(".WORD ^B1010,^O17,^D99,^X7F"), [10, 0o17, 99, 0x7F]);
    assert_eq!(words(".WORD ^C0,^C177400"), [0o177777, 0o377]);
    assert_eq!(
        words(".WORD ^RABC,^R$.0"),
        [0o003223, 0o33 * 0o3100 + 0o34 * 0o50 + 0o36]
    );
    assert_eq!(
        words(".WORD ^F1.0,^F-2.5,^F0.5"),
        [0o040200, 0o140440, 0o040000]
    );
    assert_eq!(words(".WORD ^D<10+10>"), [20]);
}

#[test]
fn characters() {
    assert_eq!(words(".WORD 'A,\"AB"), [0o101, 0o102 << 8 | 0o101]);
    assert_eq!(words("MOV #' ,R0"), [0o012700, 0o40]);
}

#[test]
fn operators_left_to_right_without_precedence() {
    assert_eq!(words(".WORD 1+2*3"), [9]);
    assert_eq!(words(".WORD 1+<2*3>"), [7]);
    assert_eq!(words(".WORD 17&5!10"), [0o15]);
    assert_eq!(words(".WORD 10/3,-10/2"), [2, 0o177774]);
    assert_eq!(words(".WORD -1,--1,- 2"), [0o177777, 1, 0o177776]);
    assert_eq!(words(".WORD 1 + 2"), [3]);
}

#[test]
fn location_counter() {
    assert_eq!(words(".=100\n.WORD .,.+2"), {
        let mut v = vec![0; 0o40];
        v.extend([0o100, 0o104]);
        v
    });
    assert_eq!(words_at(".=200\nA: .WORD A-.", 0o200), [0]);
}

#[test]
fn assignment_and_global_assignment() {
    let a = asm("A=5\nB==A+1\nA=A+10\n.WORD A,B");
    assert_eq!(a.symbol("A"), Some(0o15));
    assert_eq!(a.symbol("B"), Some(6));
    assert!(a.symbols().iter().any(|s| s.name == "B" && s.global));
    assert_eq!(a.to_image(0), [0o15, 0, 6, 0]);
}

#[test]
fn forward_references_resolve_in_pass_two() {
    assert_eq!(words(".WORD X,Y\nX=3\nY: .WORD 0"), [3, 4, 0]);
}

#[test]
fn symbols_have_six_significant_characters() {
    assert_eq!(words("ABCDEFG=5\n.WORD ABCDEFH"), [5]);
}

#[test]
fn register_symbols() {
    assert_eq!(words("RX=%2\nMOV RX,@RX"), [0o010212]);
}

#[test]
fn local_labels_scoped_by_labels() {
    let src = "A: 1$: BR 1$\nB: 1$: BR 1$\n";
    assert_eq!(words(src), [0o000777, 0o000777]);
    let d = errors("A: BR 1$\nB: 1$: NOP");
    assert_eq!(d[0].letter, ErrorLetter::U);
}

#[test]
fn lsb_extends_local_block_across_labels() {
    let src = ".ENABL LSB\nA: BR 1$\nB: 1$: NOP\n.DSABL LSB";
    assert_eq!(words(src), [0o000400, 0o240]);
}

#[test]
fn undefined_symbol_is_error_u_with_place() {
    let d = errors("NOP\n.WORD NOSUCH");
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].letter, ErrorLetter::U);
    assert_eq!(d[0].line, 2);
    assert_eq!(d[0].file, "t.mac");
    assert!(d[0].message.contains("NOSUCH"));
}

#[test]
fn digit_8_in_octal_is_error_n() {
    assert_eq!(letters(".WORD 18"), [ErrorLetter::N]);
}

#[test]
fn number_too_big_is_error_t() {
    assert_eq!(letters(".WORD 200000"), [ErrorLetter::T]);
    assert_eq!(letters(".BYTE 400"), [ErrorLetter::T]);
}

#[test]
fn bad_syntax_is_error_q() {
    assert_eq!(letters(".WORD <1+2"), [ErrorLetter::Q]);
    assert_eq!(letters(".WORD 1+"), [ErrorLetter::Q]);
}

#[test]
fn control_character_is_error_i() {
    assert_eq!(letters(".WORD 1\u{1}"), [ErrorLetter::I]);
}

#[test]
fn division_by_zero_is_error_a() {
    assert_eq!(letters(".WORD 1/0"), [ErrorLetter::A]);
}
