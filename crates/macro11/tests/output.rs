mod common;
use common::*;
use macro11::SavError;

#[test]
fn image_from_base_with_zero_gaps() {
    let a = asm(".=1000\n.WORD 1\n.=1010\n.BYTE 2");
    assert_eq!(a.to_image(0o1000), [1, 0, 0, 0, 0, 0, 0, 0, 2]);
    assert_eq!(a.to_image(0o1004), [0, 0, 0, 0, 2]);
    assert_eq!(a.to_image(0o2000), Vec::<u8>::new());
    assert_eq!(a.to_image(0).len(), 0o1011);
    assert_eq!(a.range(), Some((0o1000, 0o1010)));
}

fn checksum_ok(rec: &[u8]) -> bool {
    rec.iter().fold(0u8, |s, &b| s.wrapping_add(b)) == 0
}

#[test]
fn lda_records_and_start_block() {
    let a = asm(".=1000\nGO: MOV #1,R0\n.=2000\n.BYTE 7\n.END GO");
    let t = a.to_lda();
    // First record: 4 data bytes at 1000.
    assert_eq!(&t[..6], &[1, 0, 10, 0, 0o000, 0o002]);
    assert_eq!(&t[6..10], &[0o300, 0o025, 1, 0]);
    assert!(checksum_ok(&t[..11]));
    // Second record: 1 byte at 2000.
    let r2 = &t[11..];
    assert_eq!(&r2[..7], &[1, 0, 7, 0, 0o000, 0o004, 7]);
    assert!(checksum_ok(&r2[..8]));
    // Start record.
    let r3 = &r2[8..];
    assert_eq!(r3.len(), 7);
    assert_eq!(&r3[..6], &[1, 0, 6, 0, 0o000, 0o002]);
    assert!(checksum_ok(r3));
}

#[test]
fn lda_without_start_ends_with_odd_address_and_splits_long_runs() {
    let a = asm(".BLKB 0\n.REPT 200.\n.BYTE 1\n.ENDR");
    let t = a.to_lda();
    assert_eq!(&t[..6], &[1, 0, 134, 0, 0, 0]);
    let r2 = &t[135..];
    assert_eq!(&r2[..6], &[1, 0, 78, 0, 128, 0]);
    let last = &t[t.len() - 7..];
    assert_eq!(&last[..6], &[1, 0, 6, 0, 1, 0]);
}

#[test]
fn sav_block_zero_and_bitmap() {
    let a = asm(".=1000\nGO: HALT\n.=3000\n.WORD 5\n.END GO");
    let s = a.to_sav().unwrap();
    assert_eq!(s.len(), 4 * 512);
    let w = |o: usize| s[o] as u16 | (s[o + 1] as u16) << 8;
    assert_eq!(w(0o40), 0o1000);
    assert_eq!(w(0o42), 0o1000);
    assert_eq!(w(0o44), 0);
    assert_eq!(w(0o50), 0o3002);
    // Blocks 0, 1 and 3 (the word at 3000 is in block 3).
    assert_eq!(s[0o360], 0b1101_0000);
    assert!(s[0o361..0o400].iter().all(|&b| b == 0));
    assert_eq!(w(0o3000), 5);
}

#[test]
fn sav_keeps_program_stack_and_jsw() {
    let a = asm(".=42\n.WORD 2000,20000\n.=1000\nGO: HALT\n.END GO");
    let s = a.to_sav().unwrap();
    assert_eq!(s[0o42] as u16 | (s[0o43] as u16) << 8, 0o2000);
    assert_eq!(s[0o44] as u16 | (s[0o45] as u16) << 8, 0o20000);
}

#[test]
fn sav_errors() {
    assert_eq!(asm(".=1000\nHALT").to_sav(), Err(SavError::NoStart));
    assert_eq!(
        asm(".=370\n.WORD 1\n.END 370").to_sav(),
        Err(SavError::BitmapOverlap(0o370))
    );
    assert_eq!(
        asm(".=160000\nX: HALT\n.END X").to_sav(),
        Err(SavError::IoPage(0o160000))
    );
    let msg = SavError::NoStart.to_string();
    assert!(msg.contains(".END"));
}

#[test]
fn listing_shows_octal_and_symbols() {
    let a = asm(".TITLE T\nCR=15\n.=1000\nSTART: MOV #CR,R0\n.ASCII /AB/");
    let l = a.listing();
    assert!(l.contains("001000 012700 000015"), "{l}");
    assert!(l.contains("001004    101    102"), "{l}");
    assert!(l.contains("SYMBOL TABLE"));
    assert!(l.contains("CR     000015="), "{l}");
    assert!(l.contains("START  001000"), "{l}");
    assert!(l.contains("ERRORS DETECTED:  0"));
}

#[test]
fn listing_continues_long_code_on_extra_lines() {
    let a = asm(".WORD 1,2,3,4,5");
    let l = a.listing();
    assert!(l.contains("000000 000001 000002 000003"), "{l}");
    assert!(l.contains("000006 000004 000005"), "{l}");
}
