//! Real RT-11 programs from ../shared/disks/rt11-utils.dsk under the RAFOS-like monitor
//! layer, headless, on temporary copies of the image.

use dvk_tests::rafos_session::{Session, scratch_copy};
use dvk_tests::shared_dir;
use rafos::volume::Volume;
use rt11::{Entry, Kind};
use std::path::PathBuf;

fn utils_disk() -> Option<PathBuf> {
    let p = shared_dir()?.join("disks/rt11-utils.dsk");
    if p.is_file() {
        Some(p)
    } else {
        dvk_tests::skip(&format!("{} is absent", p.display()));
        None
    }
}

macro_rules! need_disk {
    () => {
        match utils_disk() {
            Some(p) => p,
            None => return,
        }
    };
}

fn file_bytes(img: &[u8], name: &str) -> Option<Vec<u8>> {
    let vol = rt11::Volume::from_bytes(img.to_vec()).ok()?;
    vol.read_file(&name.parse().ok()?).ok()
}

/// The directory entries of an image, in order.
fn entries(img: &[u8]) -> Vec<Entry> {
    rt11::Volume::from_bytes(img.to_vec())
        .expect("an RT-11 volume")
        .entries()
        .to_vec()
}

fn is_file(e: &Entry) -> bool {
    e.kind() == Kind::Permanent
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn dir_lists_the_volume() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "dir");
    let mut s = Session::with_volumes(&[("SY", &sy)]);
    s.at("\r\n.", "R DIR");
    s.at("*", "*.*");
    let listing = s.expect("Free blocks", 60);
    let img = std::fs::read(&sy).unwrap();
    let dir = entries(&img);
    let files: Vec<_> = dir.iter().filter(|e| is_file(e)).collect();
    for e in &files {
        let (n, t) = (e.name.name(), e.name.ext());
        let want = format!("{n:<6}.{t:<3}{:>6}", e.length);
        assert!(
            listing.contains(&want),
            "{want:?} missing from the listing:\n{listing}"
        );
    }
    let used: u32 = files.iter().map(|e| e.length as u32).sum();
    assert!(
        listing.contains(&format!(" {} Files, {used} Blocks", files.len())),
        "{} files, {used} blocks:\n{listing}",
        files.len()
    );
    // DIR counts empty and tentative (unclosed) areas as free; this volume has one of each.
    let free: u32 = dir
        .iter()
        .filter(|e| !is_file(e))
        .map(|e| e.length as u32)
        .sum();
    assert!(
        listing.contains(&format!(" {free} Free blocks")),
        "{listing}"
    );
    // The KMON command runs the same program with the line translated.
    s.expect("*", 30);
    s.send("\x03");
    s.expect("^C\r\n.", 10);
    s.send("DIR *.SAV\r");
    let l2 = s.expect("Free blocks", 60);
    assert!(
        l2.contains("PIP   .SAV") && !l2.contains("SYSMAC.SML"),
        "{l2}"
    );
    // With no file named it lists DK: (here SY:), as R DIR with *.* does; an empty line
    // would make DIR.SAV print only its version.
    s.at("\r\n.", "DIR");
    let l3 = s.expect("Free blocks", 60);
    let totals = listing.lines().find(|l| l.contains("Files,")).unwrap();
    assert!(
        l3.contains(totals),
        "DIR gave:\n{l3}\nR DIR gave:\n{listing}"
    );
    let m = s.finish();
    drop(m);
    assert_eq!(std::fs::read(&sy).unwrap(), img, "DIR changes nothing");
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn pip_copies_between_volumes() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "pip-sy");
    let my1 = scratch_copy(&disk, "pip-my1");
    let mut s = Session::with_volumes(&[("SY", &sy), ("MY1", &my1)]);
    s.at("\r\n.", "R PIP");
    s.at("*", "MY1:COPY.SAV=SY:DUMP.SAV");
    s.expect("*", 30);
    s.send("\x03");
    s.expect("^C\r\n.", 10);
    s.send("COPY SY:DIR.SAV MY1:D2.SAV\r");
    s.expect("D2.SAV\r\n", 10);
    s.expect(".", 30);
    let console = s.seen.clone();
    s.finish();
    let a = std::fs::read(&sy).unwrap();
    let b = std::fs::read(&my1).unwrap();
    let copy = file_bytes(&b, "COPY.SAV");
    assert!(copy.is_some(), "no COPY.SAV; console:\n{console}");
    assert!(copy == file_bytes(&a, "DUMP.SAV"), "PIP's copy differs");
    assert!(
        file_bytes(&b, "D2.SAV") == file_bytes(&a, "DIR.SAV"),
        "COPY's copy differs; console:\n{console}"
    );
    assert!(
        a == std::fs::read(&disk).unwrap(),
        "the source volume is unchanged"
    );
    Volume::open_image(&my1, true).expect("the copy's volume is still valid");
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn dup_squeezes_a_volume_and_check_is_clean() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "dup-sy");
    let my1 = scratch_copy(&disk, "dup-my1");
    let before = entries(&std::fs::read(&my1).unwrap());
    let free_before: u32 = before
        .iter()
        .filter(|e| !is_file(e))
        .map(|e| e.length as u32)
        .sum();
    assert!(
        before.iter().filter(|e| !is_file(e)).count() > 1,
        "the volume has more than one free area to squeeze"
    );
    let mut s = Session::with_volumes(&[("SY", &sy), ("MY1", &my1)]);
    s.at("\r\n.", "R DUP");
    s.at("*", "MY1:/S");
    s.at("Are you sure?", "Y");
    s.expect("*", 60);
    let console = s.seen.clone();
    s.finish();
    assert!(!console.contains("?DUP-"), "{console}");
    let img = std::fs::read(&my1).unwrap();
    // What `dvk disk check` runs.
    let problems = rt11::check(&rt11::device::MemDevice::new(img.clone()).unwrap()).unwrap();
    assert!(problems.is_empty(), "{problems:?}\nconsole:\n{console}");
    let after = entries(&img);
    let free: Vec<_> = after.iter().filter(|e| !is_file(e)).collect();
    assert_eq!(free.len(), 1, "one free area after the squeeze");
    assert_eq!(free[0].length as u32, free_before, "no block lost");
    assert_eq!(
        after.last().map(is_file),
        Some(false),
        "the free area is at the end"
    );
    let before_img = std::fs::read(&disk).unwrap();
    for e in before.iter().filter(|e| is_file(e)) {
        let n = e.name.to_string();
        assert!(
            file_bytes(&img, &n) == file_bytes(&before_img, &n),
            "{n} moved with its contents"
        );
    }
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn dump_prints_a_block() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "dump");
    let img = std::fs::read(&sy).unwrap();
    let mut s = Session::with_volumes(&[("SY", &sy)]);
    s.at("\r\n.", "R DUMP");
    s.at("*", "TT:=SY:/O:1");
    let out = s.expect("\r\n*", 60);
    s.finish();
    assert!(out.contains("BLOCK NUMBER  000001"), "{out}");
    // Each line: offset/ eight octal words; check them against the image's block 1.
    let mut lines = 0;
    for line in out.lines() {
        let Some((off, rest)) = line.split_once("/ ") else {
            continue;
        };
        let Ok(off) = usize::from_str_radix(off.trim(), 8) else {
            continue;
        };
        let words: Vec<u16> = rest
            .split_whitespace()
            .take(8)
            .map(|w| u16::from_str_radix(w, 8).unwrap())
            .collect();
        for (i, w) in words.iter().enumerate() {
            let a = 512 + off + 2 * i;
            assert_eq!(
                *w,
                u16::from_le_bytes([img[a], img[a + 1]]),
                "word at {off:o}+{i}"
            );
        }
        lines += 1;
    }
    assert_eq!(lines, 32, "32 lines of 8 words:\n{out}");
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn macro_assembles_link_links_and_the_program_runs() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "macro");
    let src = sy.parent().unwrap().join("src");
    std::fs::create_dir_all(&src).unwrap();
    let source = "\t.TITLE\tHELLO\r\n\t.MCALL\t.PRINT,.EXIT\r\nSTART:\t.PRINT\t#MSG\r\n\
                  \t.EXIT\r\nMSG:\t.ASCIZ\t/HELLO FROM MACRO/\r\n\t.EVEN\r\n\t.END\tSTART\r\n";
    std::fs::write(src.join("HELLO.MAC"), source).unwrap();
    let mut s = Session::with_volumes(&[("SY", &sy), ("DK", &src)]);
    s.at("\r\n.", "R MACRO");
    s.at("*", "HELLO,HELLO=HELLO");
    s.expect("*", 120);
    s.send("\x03");
    s.at("\r\n.", "R LINK");
    s.at("*", "HELLO=HELLO");
    s.expect("*", 120);
    s.send("\x03");
    s.at("\r\n.", "RUN HELLO");
    s.expect("HELLO FROM MACRO\r\n.", 10);
    let console = s.seen.clone();
    s.finish();
    assert!(!console.contains("-F-"), "{console}");
    assert_eq!(
        std::fs::read(src.join("HELLO.MAC")).unwrap(),
        source.as_bytes(),
        "the source keeps its bytes"
    );
    let lst = String::from_utf8_lossy(&std::fs::read(src.join("HELLO.LST")).unwrap()).into_owned();
    assert!(lst.contains("Errors detected:  0"), "{lst}");
    assert!(lst.contains("MSG     000010R"), "{lst}");
    let obj = std::fs::read(src.join("HELLO.OBJ")).unwrap();
    assert_eq!(
        &obj[..2],
        &[1, 0],
        "an object module starts with a formatted binary block"
    );
    let sav = std::fs::read(src.join("HELLO.SAV")).unwrap();
    let start = u16::from_le_bytes([sav[0o40], sav[0o41]]);
    assert!(start >= 0o1000, "start address {start:o}");
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn kmon_commands_run_pip_and_dir_on_a_host_folder() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "kmon-pip");
    let dk = sy.parent().unwrap().join("dk");
    std::fs::create_dir_all(&dk).unwrap();
    std::fs::write(dk.join("A.TXT"), b"HELLO THERE\r\n").unwrap();
    let lp = sy.parent().unwrap().join("lp.out");
    let vols = vec![
        ("SY".to_string(), Volume::open_image(&sy, false).unwrap()),
        ("DK".to_string(), Volume::open_folder(&dk).unwrap()),
    ];
    let mut s = Session::boot(rafos::Config {
        volumes: vols,
        lp: Some(lp.clone()),
        ..Default::default()
    });
    s.at("\r\n.", "TYPE A.TXT");
    s.expect("HELLO THERE\r\n", 30);
    s.at(".", "RENAME A.TXT B.TXT");
    s.at(".", "PRINT B.TXT");
    s.at(".", "COPY B.TXT C.TXT");
    s.at(".", "DELETE B.TXT");
    // DIR.SAV reads the folder's directory through a whole-device .LOOKUP.
    s.at(".", "DIR DK:");
    let dir = s.expect("Free blocks", 30);
    let console = s.seen.clone();
    s.finish();
    assert!(!console.contains("-F-"), "{console}");
    assert!(
        dir.contains("C     .TXT     1") && dir.contains(" 1 Files, 1 Blocks"),
        "{dir}"
    );
    assert!(!dk.join("A.TXT").exists() && !dk.join("B.TXT").exists());
    let c = std::fs::read(dk.join("C.TXT")).unwrap();
    assert!(c.starts_with(b"HELLO THERE\r\n"), "{c:?}");
    assert!(std::fs::read(&lp).unwrap().starts_with(b"HELLO THERE\r\n"));
    assert_eq!(
        std::fs::read(&sy).unwrap(),
        std::fs::read(&disk).unwrap(),
        "SY: unchanged"
    );
}

/// Vilnius BASIC, its disk build DBAS.SAV ("БЕЙСИК УК-НЦ ДИСКОВЫЙ"), which runs under the
/// layer. It is made for the UKNC too (at 006636 it writes 176640/176642, the KGD's
/// registers on a DVK, and it prints the UKNC's screen codes), but it calls nothing
/// through location 360 and uses no CPU-PPU channel. BASIC.SAV on this disk cannot run
/// on a DVK-3 (see [`basic_sav_is_the_uknc_build`]).
#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn basic_prints_2_plus_2() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "basic");
    let mut s = Session::with_volumes(&[("SY", &sy)]);
    s.at("\r\n.", "R DBAS");
    s.expect("Ok", 60);
    s.send("PRINT 2+2\r");
    s.expect("PRINT 2+2", 10);
    let out = s.expect("Ok", 30);
    assert!(out.contains(" 4 "), "{out:?}");
    s.finish();
    assert_eq!(
        std::fs::read(&sy).unwrap(),
        std::fs::read(&disk).unwrap(),
        "BASIC changes nothing on SY:"
    );
}

/// BASIC.SAV on this disk is "БЕЙСИК УК-НЦ, ВИЛЬНЮС, 1988.09.28", built for the UKNC (the
/// disk is a UKNC system disk: FMONSJ.SYS, MZ.SYS, the classroom-network MC.SYS, NETUK,
/// FTS9, and BASIC.COM runs FTS9 before BASIC). It cannot run on a DVK-3, under RAFOS or
/// this layer, for what it touches:
///
/// - 050710-051042, called on the way to the first prompt (from 014154): `MOV @#360,R2`,
///   `ADD -2(R2),R2`, `JSR PC,(R2)`, and so on for the offsets -10, -12, -14, -4: it
///   calls routines of a table whose address it expects at location 360. Neither RT-11
///   nor this layer puts one there, nor any DVK monitor the project knows of. After an
///   RT-11-style load (block 0 into 0-777 but for the monitor's vectors, rt11.md 2.1) 360
///   holds the file's load bitmap, 177607 (blocks 0 and 5-55: 1000-4777 is stack and
///   buffers), so `ADD -2(R2),R2` reads the odd address 177605: trap to 4, and BASIC's
///   handler (006176) prints `Стоп` and starts over, for ever. Had the loader left 360
///   alone, it would hold what was there before (0 after the layer's boot: `ADD -2(R2),R2`
///   adds the PS at 177776, 0 after the `MTPS #0` at 050712, and the call goes to location
///   0). Under the UKNC's monitor the program works, so there 360 must hold that table's
///   address (which routines it holds is not known here).
/// - 005624-005654, at every start: `MOV #070074,@#176640`, then reads and writes 176642
///   (`MOV #020300` and `MOV #000600`): the UKNC CPU's registers for the PPU's memory. On
///   a DVK-3 176640 is the KGD's control register and 176642 its data register: 070074
///   sets CR bit 14, which turns the terminal's text off (hardware.md 4.1), until the
///   RESET at 014162 that follows clears it; the data go into the KGD's video RAM.
/// - 020044-020052 and 020520-020526: `TSTB @#176664`/`MOV R0,@#176666` and
///   `TSTB @#176674`/`MOVB R1,@#176676`, the UKNC's CPU-PPU channels 1 and 2, which a
///   DVK-3 does not have.
/// - The console output: `ESC % ! 1`, `ESC P ... ESC /` (the function-key texts) and
///   `ESC Y` addressing for the UKNC's screen.
///
/// The test checks those words in the file and that under the layer it loops as said.
#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn basic_sav_is_the_uknc_build() {
    let disk = need_disk!();
    let img = std::fs::read(&disk).unwrap();
    let sav = file_bytes(&img, "BASIC.SAV").expect("BASIC.SAV on the disk");
    let words = |at: usize, n: usize| -> Vec<u16> {
        (0..n)
            .map(|i| u16::from_le_bytes([sav[at + 2 * i], sav[at + 2 * i + 1]]))
            .collect()
    };
    assert_eq!(words(0o360, 1), [0o177607], "the load bitmap");
    assert_eq!(
        words(0o50734, 5),
        [0o013702, 0o000360, 0o066202, 0o177776, 0o004712],
        "MOV @#360,R2; ADD -2(R2),R2; JSR PC,(R2)"
    );
    assert_eq!(words(0o14154, 2), [0o004767, 0o050710 - 0o14160]);
    assert_eq!(
        words(0o5624, 3),
        [0o012737, 0o070074, 0o176640],
        "MOV #070074,@#176640"
    );
    assert_eq!(words(0o20044, 2), [0o105737, 0o176664]);
    assert_eq!(words(0o20520, 2), [0o105737, 0o176674]);
    let sy = scratch_copy(&disk, "basic-uknc");
    let mut s = Session::with_volumes(&[("SY", &sy)]);
    s.at("\r\n.", "R BASIC");
    // KOI-7: SO, then "БЕЙСИК УК-НЦ" in the Cyrillic half.
    s.expect("\x0ebejsik uk-nc", 10);
    for _ in 0..3 {
        s.expect("\x0esTOP\x0f", 10);
    }
    s.finish();
}

/// DIR.SAV heads its listing with the monitor's date (`.DATE`, the RMON date word). This
/// DIR.SAV (its text says `DIR B03.00`) cannot show a year past 1999: it prints `-BAD-`
/// for a date word with the RT-11 V5.5 age bits (bits 14-15, the only way to say 2004 and
/// later), and the year as 72 plus bits 0-4 in decimal, so 2000-2003 come out as 100-103.
/// Hence the layer moves host years after 1999 back by 28 years
/// (`rafos::calendar_year`): 20-Dec-2026 is 20-Dec-98 on the monitor.
#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn dir_heads_its_listing_with_the_monitor_date_and_shows_no_year_past_1999() {
    let disk = need_disk!();
    let sy = scratch_copy(&disk, "dirdate");
    let listing = |word: u16| -> String {
        let mut s = Session::boot(rafos::Config {
            volumes: vec![("SY".into(), Volume::open_image(&sy, true).unwrap())],
            clock: Some((word, 0)),
            ..Default::default()
        });
        s.at("\r\n.", "R DIR");
        s.at("*", "DIR.SAV");
        let out = s.expect("Free blocks", 60);
        s.finish();
        out
    };
    let day = |y| rt11::Date::new(y, 12, 20).unwrap();
    // What the layer boots with on 20-Dec-2026.
    let shown = rafos::calendar_date(day(2026));
    assert_eq!(shown, day(1998));
    let out = listing(shown.to_word());
    assert!(out.contains(" 20-Dec-98\r\n"), "{out}");
    assert!(
        out.contains("07-Aug-87"),
        "file dates are the directory's: {out}"
    );
    // The evidence: the true words of 2026 (age 1) and 2003 (bits 0-4 = 31), and 1999.
    let out = listing(day(2026).to_word());
    assert!(out.contains("-BAD-"), "{out}");
    let out = listing(day(2003).to_word());
    assert!(out.contains(" 20-Dec-103\r\n"), "{out}");
    let out = listing(day(1999).to_word());
    assert!(out.contains(" 20-Dec-99\r\n"), "{out}");
}
