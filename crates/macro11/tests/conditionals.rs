mod common;
use common::*;
use macro11::ErrorLetter;

fn cond(test: &str) -> bool {
    let w = words(&format!(".IF {test}\n.WORD 1\n.IFF\n.WORD 0\n.ENDC"));
    w == [1]
}

#[test]
fn arithmetic_conditions() {
    assert!(cond("EQ 0"));
    assert!(!cond("EQ 1"));
    assert!(cond("NE 1"));
    assert!(cond("GT 1"));
    assert!(!cond("GT 0"));
    assert!(!cond("GT -1"));
    assert!(cond("LT -1"));
    assert!(!cond("LT 0"));
    assert!(cond("GE 0"));
    assert!(!cond("GE -1"));
    assert!(cond("LE 0"));
    assert!(!cond("LE 1"));
    assert!(cond("EQ,2-2"));
    assert!(cond("Z 0"));
    assert!(cond("NZ 5"));
}

#[test]
fn definition_conditions() {
    assert!(words("A=1\n.IF DF A\n.WORD 1\n.ENDC\n.IF NDF A\n.WORD 2\n.ENDC") == [1]);
    assert!(!cond("DF NOSUCH"));
    assert!(cond("NDF NOSUCH"));
    assert_eq!(
        words("A=1\n.IF DF A&B\n.WORD 1\n.ENDC\n.IF DF A!B\n.WORD 2\n.ENDC"),
        [2]
    );
}

#[test]
fn blank_and_identity_conditions() {
    assert!(cond("B <>"));
    assert!(!cond("B X"));
    assert!(cond("NB X"));
    assert!(cond("IDN <AB>,<AB>"));
    assert!(!cond("IDN <AB>,<AC>"));
    assert!(cond("DIF <AB>,<AC>"));
    let m = ".MACRO M X\n.IF B X\n.WORD 0\n.IFF\n.WORD X\n.ENDC\n.ENDM\n";
    assert_eq!(words(&format!("{m}M\nM 7")), [0, 7]);
}

#[test]
fn subconditionals() {
    let src = ".IF EQ 0\n.WORD 1\n.IFF\n.WORD 2\n.IFT\n.WORD 3\n.IFTF\n.WORD 4\n.ENDC";
    assert_eq!(words(src), [1, 3, 4]);
    let src = ".IF NE 0\n.WORD 1\n.IFF\n.WORD 2\n.IFT\n.WORD 3\n.IFTF\n.WORD 4\n.ENDC";
    assert_eq!(words(src), [2, 4]);
}

#[test]
fn nested_conditionals_inside_false_blocks() {
    let src = ".IF EQ 1\n.IF EQ 0\n.WORD 1\n.ENDC\n.WORD 2\n.ENDC\n.WORD 3";
    assert_eq!(words(src), [3]);
    let src = ".IF EQ 1\n.IFF\n.IF EQ 0\n.WORD 1\n.ENDC\n.ENDC";
    assert_eq!(words(src), [1]);
}

#[test]
fn old_style_conditionals() {
    assert_eq!(
        words(".IFEQ 0\n.WORD 1\n.ENDC\n.IFNE 0\n.WORD 2\n.ENDC"),
        [1]
    );
    assert_eq!(
        words("X=1\n.IFDF X\n.WORD 3\n.ENDC\n.IFNDF X\n.WORD 4\n.ENDC"),
        [3]
    );
}

#[test]
fn immediate_conditional() {
    assert_eq!(words(".IIF EQ 0, .WORD 1\n.IIF NE 0, .WORD 2"), [1]);
    assert_eq!(words(".IIF NB X, LAB: .WORD LAB+2"), [2]);
}

#[test]
fn unknown_condition_is_error_a() {
    assert_eq!(letters(".IF FOO 1\n.ENDC"), [ErrorLetter::A]);
}

#[test]
fn unterminated_conditional_is_error_e() {
    let d = raw_errors(".IF EQ 0\nNOP\n.END\n");
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].letter, ErrorLetter::E);
}

#[test]
fn unsatisfied_lines_are_not_checked() {
    assert_eq!(words(".IF NE 0\nGARBAGE ((( !!\n.ENDC\n.WORD 1"), [1]);
}
