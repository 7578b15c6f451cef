mod common;
use common::*;
use macro11::ErrorLetter;

#[test]
fn positional_keyword_and_default_arguments() {
    let def = ".MACRO PUSH A,B=#0\nMOV A,-(SP)\nMOV B,-(SP)\n.ENDM\n";
    assert_eq!(words(&format!("{def}PUSH R1")), [0o010146, 0o012746, 0]);
    assert_eq!(words(&format!("{def}PUSH R1,R2")), [0o010146, 0o010246]);
    assert_eq!(words(&format!("{def}PUSH B=R3,A=R4")), [0o010446, 0o010346]);
    assert_eq!(words(&format!("{def}PUSH R1 R2")), [0o010146, 0o010246]);
}

#[test]
fn bracketed_and_caret_arguments() {
    let def = ".MACRO W X\n.WORD X\n.ENDM\n";
    assert_eq!(words(&format!("{def}W <1,2>")), [1, 2]);
    assert_eq!(words(&format!("{def}W ^/3,4/")), [3, 4]);
    assert_eq!(words(&format!("{def}W <<1+1>*2>")), [4]);
}

#[test]
fn value_arguments_use_the_current_radix() {
    let def = ".MACRO L N\nLAB'N: .WORD N\n.ENDM\n";
    let a = asm(&format!("{def}X=12\nL \\X\n.RADIX 10\nL \\X"));
    assert_eq!(a.symbol("LAB12"), Some(0));
    assert_eq!(a.symbol("LAB10"), Some(2));
    assert_eq!(a.to_image(0), [0o12, 0, 0o12, 0]);
}

#[test]
fn apostrophe_concatenates() {
    let def = ".MACRO J A,B\nA'B=1\n.WORD A'B\n.ENDM\n";
    let a = asm(&format!("{def}J FO,O"));
    assert_eq!(a.symbol("FOO"), Some(1));
}

#[test]
fn created_local_symbols_start_at_30000() {
    let def = ".MACRO WAIT ?L\nL: TSTB @#177564\nBPL L\n.ENDM\n";
    let a = asm(&format!(".LIST ME\n{def}WAIT\nWAIT\nWAIT 10$"));
    let w: Vec<u16> = (0..7).map(|i| a.word(i * 2).unwrap()).collect();
    assert_eq!(
        w,
        [
            0o105737, 0o177564, 0o100375, 0o105737, 0o177564, 0o100375, 0o105737
        ]
    );
    assert!(a.listing().contains("30000$:"), "{}", a.listing());
    assert!(a.listing().contains("30001$:"));
    // An explicit argument is used as given.
    assert_eq!(a.word(0o16), Some(0o177564));
    assert_eq!(a.word(0o20), Some(0o100375));
    assert_eq!(a.symbols().len(), 0);
}

#[test]
fn narg_nchr_ntype() {
    let def = ".MACRO M A,B,C\n.NARG N\n.NCHR K,<A>\n.NTYPE T,A\n.WORD N,K,T\n.ENDM\n";
    assert_eq!(words(&format!("{def}M (R3)+,X")), [2, 5, 0o23]);
    assert_eq!(words(&format!("{def}M #5")), [1, 2, 0o27]);
    assert_eq!(words(&format!("{def}M @10(R2)")), [1, 7, 0o72]);
    assert_eq!(words(".NCHR L,<HELLO>\n.WORD L"), [5]);
    assert_eq!(letters(".NARG X"), [ErrorLetter::O]);
}

#[test]
fn mexit_leaves_the_expansion() {
    let def = ".MACRO M N\n.WORD 1\n.IF EQ N\n.MEXIT\n.ENDC\n.WORD 2\n.ENDM\n";
    assert_eq!(words(&format!("{def}M 0\nM 1")), [1, 1, 2]);
}

#[test]
fn nested_and_recursive_macros() {
    let def = ".MACRO COUNT N\n.IF GT N\n.WORD N\nCOUNT \\<N-1>\n.ENDC\n.ENDM\n";
    assert_eq!(words(&format!("{def}COUNT 3")), [3, 2, 1]);
    let outer = ".MACRO OUTER\n.MACRO INNER\n.WORD 7\n.ENDM\n.ENDM\nOUTER\nINNER";
    assert_eq!(words(outer), [7]);
}

#[test]
fn runaway_recursion_is_reported() {
    let d = errors(".MACRO R\nR\n.ENDM\nR");
    assert!(d.iter().any(|x| x.letter == ErrorLetter::O), "{d:?}");
}

#[test]
fn macro_overrides_an_opcode() {
    assert_eq!(words(".MACRO NOP\n.WORD 1\n.ENDM\nNOP"), [1]);
}

#[test]
fn rept_repeats() {
    assert_eq!(words(".REPT 3\n.WORD 5\n.ENDR"), [5, 5, 5]);
    assert_eq!(words(".REPT 0\n.WORD 5\n.ENDR\n.WORD 1"), [1]);
    assert_eq!(words("N=0\n.REPT 2\nN=N+1\n.WORD N\n.ENDM"), [1, 2]);
}

#[test]
fn irp_and_irpc() {
    assert_eq!(
        words(".IRP R,<R0,R1,R2>\nCLR R\n.ENDR"),
        [0o005000, 0o005001, 0o005002]
    );
    assert_eq!(bytes(".IRPC C,<XY>\n.BYTE ''C\n.ENDR"), b"XY");
    assert_eq!(words(".IRP X,<>\n.WORD X\n.ENDR\n.WORD 11"), [9]);
}

#[test]
fn unterminated_macro_is_error_e() {
    let d = errors(".MACRO M\nNOP");
    assert!(d.iter().any(|x| x.letter == ErrorLetter::E), "{d:?}");
}

#[test]
fn bad_dummy_argument_is_error_a() {
    assert_eq!(letters(".MACRO M A,A\n.ENDM"), [ErrorLetter::A]);
}

#[test]
fn too_many_arguments_is_error_q() {
    assert_eq!(letters(".MACRO M A\n.ENDM\nM 1,2"), [ErrorLetter::Q]);
}
