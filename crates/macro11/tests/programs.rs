//! Whole programs: encodings checked against DEC listings and a HALT-mode fragment.
mod common;
use common::*;

#[test]
fn encodings_from_the_dec_sample_listing() {
    // MACRO-11 Language Reference Manual, appendix H (P3PRE), lines 294-318.
    assert_eq!(words("MOV (R3)+,(R0)+"), [0o012320]);
    assert_eq!(words("CLR (R0)"), [0o005010]);
    assert_eq!(words("TSTB -(R0)"), [0o105740]);
    assert_eq!(words("CLRB (R0)"), [0o105010]);
    assert_eq!(words("MOV R5,R0"), [0o010500]);
    assert_eq!(words("ADD (R3),R0"), [0o061300]);
    assert_eq!(words("CMP R0,R5"), [0o020005]);
    assert_eq!(words("TST (R3)+"), [0o005723]);
    assert_eq!(words(".RAD50 /$MA/"), [0o125311]);
    // Line 295: BEQ 30$ at 000550 with 30$ at 000642 assembles to 001434.
    assert_eq!(words_at(".=550\nBEQ 642", 0o550), [0o001434]);
}

const MONITOR: &str = r#"
        .TITLE  HMON
        .SBTTL  HALT-mode fragment
        .ENABL  LC
TPS     = 177564
TPB     = 177566
        .ASECT
        . = 140000
        .WORD   ENTRY, 340
        . = 140300
ENTRY:  MOV     #160000,SP
        RSEL
        BIC     #^C7,R0
        CMP     R0,#1
        BNE     BOOT
PROMPT: MOV     #'@,R1
        CALL    PUTC
        BR      PROMPT
BOOT:   HALT
; Print R1 on the console through MTUS.
PUTC:   MOV     R5,-(SP)
1$:     MOV     #TPS+2,R5
        MFUS
        TSTB    R0
        BPL     1$
        MOV     #TPB+2,R5
        MOV     R1,R0
        MTUS
        MOV     (SP)+,R5
        RETURN
MSG:    .ASCIZ  <15><12>/Монитор/
        .EVEN
        .END    ENTRY
"#;

#[test]
fn halt_mode_fragment_assembles() {
    let src = MONITOR.replace("        .END    ENTRY\n", "");
    let a = asm(&src);
    assert_eq!(a.word(0o140000), Some(0o140300));
    assert_eq!(a.word(0o140002), Some(0o340));
    let code = a.to_image(0o140300);
    let w: Vec<u16> = code[..0o54]
        .chunks(2)
        .map(|c| c[0] as u16 | (c[1] as u16) << 8)
        .collect();
    assert_eq!(
        w,
        [
            0o012706, 0o160000, // MOV #160000,SP
            0o000020, // RSEL
            0o042700, 0o177770, // BIC #^C7,R0
            0o020027, 0o000001, // CMP R0,#1
            0o001005, // BNE BOOT
            0o012701, 0o000100, // MOV #'@,R1
            0o004767, 0o000004, // CALL PUTC
            0o000773, // BR PROMPT
            0o000000, // HALT
            0o010546, // MOV R5,-(SP)
            0o012705, 0o177566, // MOV #TPS+2,R5
            0o000021, // MFUS
            0o105700, // TSTB R0
            0o100373, // BPL 1$
            0o012705, 0o177570, // MOV #TPB+2,R5
        ]
    );
    assert_eq!(a.symbol("PUTC"), Some(0o140334));
    let l = a.listing();
    assert!(l.starts_with("HMON\nHALT-mode fragment\n"), "{l}");
    assert!(l.contains("PROMPT 140320"), "{l}");
    // UTF-8 text in a string is kept byte for byte.
    let msg = a.symbol("MSG").unwrap();
    let tail = a.to_image(msg);
    assert_eq!(&tail[..2], &[0o15, 0o12]);
    assert_eq!(&tail[2..tail.len() - 1], "Монитор".as_bytes());
}

#[test]
fn monitor_fragment_to_every_format() {
    let a = macro11::assemble_str("hmon.mac", MONITOR.as_bytes(), &Default::default()).unwrap();
    assert_eq!(a.start(), Some(0o140300));
    let lda = a.to_lda();
    assert_eq!(
        &lda[lda.len() - 7..lda.len() - 1],
        &[1, 0, 6, 0, 0o300, 0o300]
    );
    let sav = a.to_sav().expect("program is below the I/O page");
    let (_, hi) = a.range().unwrap();
    assert_eq!(sav.len(), (hi as usize / 512 + 1) * 512);
    // Block 0 and block 140000/1000 = 140 (byte 360+14, bit 7).
    assert_eq!(sav[0o360], 0x80);
    assert_eq!(sav[0o360 + 0o140 / 8], 0x80);
    assert_eq!(sav[0o40] as u16 | (sav[0o41] as u16) << 8, 0o140300);
}
