//! The RAFOS-like monitor layer on its own: boot, KMON, requests from small guest programs
//! assembled here, error paths. No ../shared data needed.

use dvk_tests::rafos_session::Session;

#[test]
fn boots_to_the_prompt() {
    let mut s = Session::boot(rafos::Config::default());
    s.expect("RAFOS-like monitor", 5);
    s.expect("\r\n.", 5);
    s.send("SHOW\r");
    s.expect("NL   null device", 5);
    s.send("FOO\r");
    s.expect("?KMON-F-Invalid command FOO", 5);
}

/// A fresh empty folder in the temporary directory.
fn folder(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("dvk-rafos-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn kmon_commands_without_the_utilities() {
    let dk = folder("kmon");
    std::fs::write(dk.join("A.TXT"), b"LINE ONE\r\nLINE TWO\r\n").unwrap();
    std::fs::write(dk.join("CMD.COM"), b"TYPE B.TXT\r\nDATE\r\n").unwrap();
    std::fs::write(dk.join("long-name.text"), b"not an RT-11 name").unwrap();
    std::fs::write(dk.join("lower.txt"), b"found as LOWER.TXT").unwrap();
    let lp = dk.join("printer.out");
    let vol = rafos::volume::Volume::open_folder(&dk).unwrap();
    let mut s = Session::boot(rafos::Config {
        volumes: vec![("DK".into(), vol)],
        lp: Some(lp.clone()),
        clock: Some((rafos::date_word(1990, 3, 12), 50 * 3600 * 13)),
        ..Default::default()
    });
    s.at("\r\n.", "DATE");
    s.expect("12-Mar-90\r\n", 5);
    s.at(".", "TIME");
    s.expect("13:00:0", 5);
    s.at(".", "TYPE A.TXT");
    s.expect("LINE ONE\r\nLINE TWO\r\n", 5);
    s.at(".", "COPY A.TXT B.TXT");
    s.at(".", "RENAME A.TXT C.TXT");
    s.at(".", "DIR");
    let dir = s.expect("Free blocks", 5);
    assert!(
        dir.contains("B     .TXT     1") && dir.contains("C     .TXT     1"),
        "{dir}"
    );
    assert!(
        !dir.contains("LONG") && !dir.contains("PRINTE"),
        "names that are not RAD50 6.3 stay hidden: {dir}"
    );
    assert!(
        dir.contains("LOWER .TXT     1"),
        "host names match without case: {dir}"
    );
    s.at(".", "TYPE LOWER.TXT");
    s.expect("found as LOWER.TXT", 5);
    s.at(".", "DELETE C.TXT");
    s.at(".", "TYPE C.TXT");
    s.expect("?KMON-F-File not found C.TXT", 5);
    s.at(".", "PRINT B.TXT");
    s.at(".", "ASSIGN DK: IN:");
    s.at(".", "TYPE IN:B.TXT");
    s.expect("LINE TWO\r\n", 5);
    s.at(".", "SHOW");
    s.expect("IN: = DK:", 5);
    s.at(".", "@CMD");
    s.expect("LINE TWO\r\n", 5);
    s.expect("12-Mar-90", 5);
    s.at(".", "DATE 01-JAN-91");
    s.at(".", "DATE");
    s.expect("01-Jan-91", 5);
    s.at(".", "HELP");
    s.expect("@file", 5);
    s.at(".", "RE X.TXT Y.TXT");
    s.expect("?KMON-F-Ambiguous command RE", 5);
    s.expect(".", 5);
    s.finish();
    assert!(!dk.join("A.TXT").exists() && !dk.join("C.TXT").exists());
    let b = std::fs::read(dk.join("B.TXT")).unwrap();
    assert!(b.starts_with(b"LINE ONE\r\nLINE TWO\r\n"), "{b:?}");
    assert!(
        b[20..].iter().all(|&c| c == 0),
        "padded to the block with NULs"
    );
    let printed = std::fs::read(&lp).unwrap();
    assert!(
        printed.starts_with(b"LINE ONE\r\nLINE TWO\r\n"),
        "{printed:?}"
    );
    assert_eq!(
        std::fs::read(dk.join("long-name.text")).unwrap(),
        b"not an RT-11 name"
    );
}

/// The request programs' result rows: the first three octal words of each line, blank
/// lines skipped.
fn octal_rows(out: &str) -> Vec<[u16; 3]> {
    out.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let w: Vec<u16> = l
                .split_whitespace()
                .map(|x| u16::from_str_radix(x, 8).expect("octal"))
                .collect();
            [w[0], w[1], w[2]]
        })
        .collect()
}

/// tests/guest/reqs.mac as a .SAV file in `dir`.
fn reqs_program(dir: &std::path::Path) -> std::path::PathBuf {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("guest/reqs.mac");
    let asm = macro11::assemble_file(&src, &Default::default()).expect("reqs.mac assembles");
    let p = dir.join("REQS.SAV");
    std::fs::write(&p, asm.to_sav().unwrap()).unwrap();
    p
}

/// Each programmed request of tests/guest/reqs.mac against rt11.md 1.2-1.5: R0 after the
/// request (or the value the program read), the C bit, byte 52.
#[test]
fn programmed_requests_answer_as_rt11_md_says() {
    let dk = folder("reqs");
    let prog = reqs_program(&folder("reqs-prog"));
    let ticks: u64 = 50 * 3600 * 13;
    let date = rafos::date_word(1990, 3, 12);
    let mut s = Session::boot(rafos::Config {
        volumes: vec![(
            "DK".into(),
            rafos::volume::Volume::open_folder(&dk).unwrap(),
        )],
        one_shot: Some((prog, String::new())),
        clock: Some((date, ticks)),
        ..Default::default()
    });
    while s.m.service.as_ref().and_then(|x| x.exit_code()).is_none() {
        s.expect("\r\n", 10);
    }
    let out = s.seen.clone();
    assert_eq!(s.m.service.as_ref().unwrap().exit_code(), Some(0), "{out}");
    s.finish();
    let rows = octal_rows(&out);
    assert_eq!(rows.len(), 33, "{out}");
    // Only the C bit and byte 52 of rows whose R0 the request leaves alone.
    let ok = |r: usize, r0: u16| assert_eq!(rows[r - 1], [r0, 0, 0], "row {r}:\n{out}");
    let err = |r: usize, code: u16| assert_eq!(rows[r - 1][1..], [1, code], "row {r}:\n{out}");
    assert_eq!(rows[0][1..], [0, 0]);
    assert_eq!(rows[0][0] & 0o41, 0o40, ".GVAL CONFIG: SJ, 50 Hz clock");
    ok(2, 0o177560); // .GVAL TTKS
    err(3, 0); // .GVAL past the table
    ok(4, 0o156000); // .PEEK @#54: RMON
    ok(5, 5); // .POKE: the old value
    ok(6, 7); // ... and the new one in place
    ok(7, date); // .DATE
    assert_eq!(rows[7], [(ticks >> 16) as u16, 0, 0], ".GTIM high word");
    let lo = rows[8][0].wrapping_sub(ticks as u16);
    assert!(lo < 50, ".GTIM low word: {lo} ticks after boot");
    ok(10, 0o155776); // .SETTOP #-2: all memory below the monitor
    ok(11, 0o155776); // ... also in word 50
    err(12, 1); // .LOOKUP of a missing file
    ok(13, 2); // .ENTER 2 blocks
    ok(14, 0o400); // .WRITW 256. words
    err(19, 0); // .READW past the end
    err(20, 2); // .READW on a closed channel
    ok(16, 1); // .LOOKUP: 1 block
    ok(17, 0o400); // .READW
    ok(18, 0o123456); // the word written
    assert_eq!(rows[20][1..], [0, 0], ".RENAME");
    err(22, 1); // .DELETE of a missing file
    assert_eq!(rows[22][0] & 0o377, 4, ".DSTATUS TT: device code 4");
    err(24, 0); // .DSTATUS of no device
    ok(25, 1); // .TRPSET: trap 4 with C clear
    err(26, 0o370); // .SERR: invalid channel is -10 in byte 52
    assert_eq!(rows[26][1..], [0, 0], ".CDFN");
    err(28, 2); // the new channel 20 exists, not open
    ok(29, 2 * 14); // .QSET: 7 words an element
    ok(30, 0o123); // .MRKT's routine ran with R0 = id during .TWAIT
    ok(31, 1); // version-1 .LOOKUP
    assert_eq!(rows[31][1..], [0, 0], ".SDTTM");
    ok(33, 0o20452); // .DATE after .SDTTM
    let old = std::fs::read(dk.join("OLD.TXT")).unwrap();
    assert_eq!(old.len(), 512);
    assert_eq!(&old[..4], &[1, 0, 0o56, 0o247], "the block written");
    assert!(!dk.join("NEW.TXT").exists());
}

/// Blocks a program writes reach the image file as the requests return, before the run
/// ends; the directory names the file only from its .CLOSE on.
#[test]
fn image_writes_go_through_block_by_block() {
    let dir = folder("through");
    let img = dir.join("VOL.DSK");
    let blank = rt11::Volume::init(
        rt11::MemDevice::zeroed(400).unwrap(),
        &rt11::InitOptions::default(),
    )
    .unwrap();
    std::fs::write(&img, blank.into_device().into_bytes()).unwrap();
    let src = "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#AREA,R0\n\tEMT\t375\n\
               \tMOV\t#WAREA,R0\n\tEMT\t375\n\tEMT\t340\n\tBCS\t.-2\n\
               \tMOV\t#3000,R0\n\tEMT\t374\n\tEMT\t340\n\tBCS\t.-2\n\tEMT\t350\n\
               AREA:\t.WORD\t1000,NAME,4,0\nWAREA:\t.WORD\t4400,0,BUF,400,0\n\
               NAME:\t.RAD50\t/DK DATA  BIN/\nBUF:\t.ASCII\t/MARKER/\n\t.BLKW\t375\n\t.END\tSTART\n";
    let asm = macro11::assemble_str("through.mac", src.as_bytes(), &Default::default()).unwrap();
    let prog = dir.join("THRU.SAV");
    std::fs::write(&prog, asm.to_sav().unwrap()).unwrap();
    let mut s = Session::boot(rafos::Config {
        volumes: vec![(
            "DK".into(),
            rafos::volume::Volume::open_image(&img, false).unwrap(),
        )],
        one_shot: Some((prog, String::new())),
        ..Default::default()
    });
    let named = |bytes: &[u8]| {
        rt11::Volume::from_bytes(bytes.to_vec())
            .unwrap()
            .find(&"DATA.BIN".parse().unwrap())
            .is_some()
    };
    let has_marker = |bytes: &[u8]| bytes.windows(6).any(|w| w == b"MARKER");
    // Waiting for a key after the .WRITW: the block is in the file, the directory as before.
    for _ in 0..20 {
        s.m.run_for(80_000);
    }
    let now = std::fs::read(&img).unwrap();
    assert!(has_marker(&now), "the written block reached the file");
    assert!(!named(&now), "a tentative file is not in the directory");
    s.send("x\r");
    for _ in 0..20 {
        s.m.run_for(80_000);
    }
    let now = std::fs::read(&img).unwrap();
    assert!(named(&now), "after .CLOSE the directory names the file");
    s.send("x\r");
    s.finish();
    let v = rafos::volume::Volume::open_image(&img, true).unwrap();
    assert!(named(v.image().unwrap()));
}

/// A program in a loop: one ^C does nothing, ^C^C ends it and KMON prompts; rubout and
/// ^U edit the KMON line.
#[test]
fn ctrl_c_twice_aborts_a_program_and_line_editing_works() {
    let dir = folder("ctrlc");
    let asm = macro11::assemble_str(
        "loop.mac",
        b"\t.ASECT\n\t. = 1000\nSTART:\tBR\tSTART\n\t.END\tSTART\n",
        &Default::default(),
    )
    .unwrap();
    std::fs::write(dir.join("LOOP.SAV"), asm.to_sav().unwrap()).unwrap();
    let mut s = Session::with_volumes(&[("DK", &dir)]);
    s.at("\r\n.", "R LOOP");
    s.expect("R LOOP\r\n", 5);
    s.send("\x03");
    for _ in 0..50 {
        s.m.run_for(80_000);
    }
    s.expect("^C", 5);
    assert!(s.m.service.as_ref().unwrap().exit_code().is_none());
    let pc = s.m.cpu.r[7];
    assert!((0o1000..0o1002).contains(&pc), "still looping at {pc:o}");
    s.send("\x03");
    s.expect("^C\r\n.", 5);
    // XYZ, rubout twice, ^U, then SHOW.
    s.send("XYZ\x7f\x7f\x15SHOW\r");
    s.expect("\x08 \x08\x08 \x08^U\r\n", 5);
    s.expect("NL   null device", 5);
}

/// A whole-device .LOOKUP of a host folder reads a directory listing its files; writing
/// to it is a hard error (err 1), and the folder is unchanged.
#[test]
fn a_folder_read_as_a_device_shows_its_files() {
    let dk = folder("view");
    std::fs::write(dk.join("ONE.DAT"), vec![7u8; 700]).unwrap();
    // The segment's first entry (header 5 words): status, name, length.
    let src = "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#LOOK,R0\n\tEMT\t375\n\
               \tMOV\t#READ,R0\n\tEMT\t375\n\tBCS\tBAD\n\
               \tCMP\tSEG+12,#2000\n\tBNE\tBAD\n\tCMP\tSEG+14,ONE\n\tBNE\tBAD\n\
               \tCMP\tSEG+22,#2\n\tBNE\tBAD\n\
               \tMOV\t#WRITE,R0\n\tEMT\t375\n\tBCC\tBAD\n\
               \tCMPB\t@#52,#1\n\tBNE\tBAD\n\tMOV\t#OK,R0\n\tEMT\t351\n\tEMT\t350\n\
               BAD:\tMOV\t#NO,R0\n\tEMT\t351\n\tEMT\t350\n\
               LOOK:\t.WORD\t1000,DEV,0\nREAD:\t.WORD\t4000,6,SEG,1000,0\n\
               WRITE:\t.WORD\t4400,6,SEG,400,0\nDEV:\t.RAD50\t/DK /\n\t.WORD\t0,0,0\n\
               ONE:\t.RAD50\t/ONE/\nOK:\t.ASCIZ\t/OK/\nNO:\t.ASCIZ\t/NO/\n\t.EVEN\n\
               SEG:\t.BLKW\t1000\n\t.END\tSTART\n";
    let asm = macro11::assemble_str("view.mac", src.as_bytes(), &Default::default()).unwrap();
    let prog = folder("view-prog").join("VIEW.SAV");
    std::fs::write(&prog, asm.to_sav().unwrap()).unwrap();
    let mut s = Session::boot(rafos::Config {
        volumes: vec![(
            "DK".into(),
            rafos::volume::Volume::open_folder(&dk).unwrap(),
        )],
        one_shot: Some((prog, String::new())),
        ..Default::default()
    });
    s.expect("OK\r\n", 5);
    s.finish();
    assert_eq!(
        std::fs::read_dir(&dk).unwrap().count(),
        1,
        "nothing was written to the folder"
    );
}

/// Assembles `src` into `dir/NAME`.
fn put_program(dir: &std::path::Path, name: &str, src: &str) {
    let asm = macro11::assemble_str(name, src.as_bytes(), &Default::default()).unwrap();
    std::fs::write(dir.join(name), asm.to_sav().unwrap()).unwrap();
}

/// .CHAIN keeps 500-777 and sets JSW bit 8; .EXIT with JSW bit 5 passes the command
/// lines at 510 to the keyboard monitor; .SCCA turns ^C^C into a flag.
#[test]
fn chain_exit_lines_and_scca() {
    let dk = folder("chain");
    put_program(
        &dk,
        "A.SAV",
        "\t.ASECT\n\t. = 500\n\t.RAD50\t/DK B     SAV/\n\t. = 512\n\t.WORD\t123321\n\
         \t. = 1000\nSTART:\tMOV\t#4000,R0\n\tEMT\t374\n\tEMT\t350\n\t.END\tSTART\n",
    );
    put_program(
        &dk,
        "B.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tBIT\t#400,@#44\n\tBEQ\tBAD\n\tCMP\t@#512,#123321\n\
         \tBNE\tBAD\n\tMOV\t#OK,R0\n\tEMT\t351\n\tMOV\t#LINE,R0\n\tMOV\t#512,R1\n\
         1$:\tMOVB\t(R0)+,(R1)+\n\tCMP\tR0,#LEND\n\tBLO\t1$\n\tMOV\t#LEND-LINE,@#510\n\
         \tBIS\t#40,@#44\n\tCLR\tR0\n\tEMT\t350\nBAD:\tMOV\t#NO,R0\n\tEMT\t351\n\tEMT\t350\n\
         OK:\t.ASCIZ\t/CHAINED/\nNO:\t.ASCIZ\t/NOT CHAINED/\nLINE:\t.ASCIZ\t/R C/\nLEND:\n\
         \t.EVEN\n\t.END\tSTART\n",
    );
    put_program(
        &dk,
        "C.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#AREA,R0\n\tEMT\t375\n\tMOV\t#HI,R0\n\tEMT\t351\n\
         1$:\tTST\tFLAG\n\tBPL\t1$\n\tMOV\t#OK,R0\n\tEMT\t351\n\tEMT\t350\n\
         AREA:\t.WORD\t16400,FLAG\nFLAG:\t.WORD\t0\nHI:\t.ASCIZ\t/WAITING/\n\
         OK:\t.ASCIZ\t/CAUGHT/\n\t.EVEN\n\t.END\tSTART\n",
    );
    let mut s = Session::with_volumes(&[("DK", &dk)]);
    s.at("\r\n.", "RUN A");
    s.expect("CHAINED\r\n", 5);
    // B's .EXIT passed `R C` to the keyboard monitor.
    s.expect("WAITING\r\n", 5);
    s.send("\x03\x03");
    s.expect("CAUGHT\r\n", 5);
    s.expect(".", 5);
    assert!(!s.seen.contains("NOT CHAINED"), "{}", s.seen);
    s.finish();
}

/// tests/guest/`name` as a .SAV file in `dir`.
fn guest_program(dir: &std::path::Path, name: &str) -> std::path::PathBuf {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("guest")
        .join(name);
    let asm = macro11::assemble_file(&src, &Default::default()).expect("guest program assembles");
    let p = dir.join(name.replace(".mac", ".SAV").to_uppercase());
    std::fs::write(&p, asm.to_sav().unwrap()).unwrap();
    p
}

/// Runs a one-shot program that prints its table of R0, C bit, byte 52 (as
/// tests/guest/reqs.mac does) and returns the rows; the program must exit cleanly.
fn table_rows(cfg: rafos::Config) -> (Vec<[u16; 3]>, String) {
    let mut s = Session::boot(cfg);
    while s.m.service.as_ref().and_then(|x| x.exit_code()).is_none() {
        s.expect("\r\n", 10);
    }
    let out = s.seen.clone();
    assert_eq!(s.m.service.as_ref().unwrap().exit_code(), Some(0), "{out}");
    s.finish();
    let rows = octal_rows(&out);
    (rows, out)
}

/// An empty RT-11 image of `blocks` blocks at `path`.
fn blank_image(path: &std::path::Path, blocks: u32) {
    let blank = rt11::Volume::init(
        rt11::MemDevice::zeroed(blocks).unwrap(),
        &rt11::InitOptions::default(),
    )
    .unwrap();
    std::fs::write(path, blank.into_device().into_bytes()).unwrap();
}

/// .SPFUN, .CSTAT, .GTJB, .CDFN and .SAVESTATUS/.REOPEN of tests/guest/chans.mac against
/// rt11.md 1.4 and the crate docs' choices, error paths included.
#[test]
fn channel_requests_answer_as_rt11_md_says() {
    let dk = folder("chans");
    std::fs::write(dk.join("HOST.TXT"), b"AB host file\r\n").unwrap();
    let dir = folder("chans-prog");
    let img = dir.join("MY0.DSK");
    blank_image(&img, 400);
    let prog = guest_program(&dir, "chans.mac");
    let (rows, out) = table_rows(rafos::Config {
        volumes: vec![
            (
                "DK".into(),
                rafos::volume::Volume::open_folder(&dk).unwrap(),
            ),
            (
                "MY0".into(),
                rafos::volume::Volume::open_image(&img, false).unwrap(),
            ),
        ],
        one_shot: Some((prog, String::new())),
        ..Default::default()
    });
    assert_eq!(rows.len(), 50, "{out}");
    let row = |r: usize| rows[r - 1];
    let ok = |r: usize, r0: u16| assert_eq!(row(r), [r0, 0, 0], "row {r}:\n{out}");
    let fine = |r: usize| assert_eq!(row(r)[1..], [0, 0], "row {r}:\n{out}");
    let err = |r: usize, code: u16| assert_eq!(row(r)[1..], [1, code], "row {r}:\n{out}");
    // .DSTATUS: MY0 random access with SPFUN$ (bit 10), code 42; TT without.
    fine(1);
    assert_eq!(
        row(1)[0] & 0o100377,
        0o100042,
        "MY0 status {:06o}",
        row(1)[0]
    );
    assert_ne!(row(1)[0] & 0o2000, 0, "MY0 takes .SPFUN");
    assert_eq!(row(2)[0] & 0o2000, 0, "TT has no .SPFUN");
    ok(3, 400); // whole-device .LOOKUP: the size
    fine(4); // .SPFUN 373
    ok(5, 400); // ... wrote the size
    err(6, 0); // an unknown function
    err(7, 2); // a closed channel
    err(8, 0); // TT: no special functions
    ok(9, 1); // the completion routine ran with R1 = channel 0
    ok(10, 3); // .ENTER 3 blocks
    ok(11, 0o400); // .WRITW
    fine(12); // .CLOSE
    ok(13, 1); // .LOOKUP: 1 block
    fine(14); // .CSTAT
    let start = row(16)[0];
    assert_eq!(
        row(15)[0] & 0o100001,
        0o100000,
        "CSW active: {:06o}",
        row(15)[0]
    );
    assert!((6..400).contains(&start), "start block {start}");
    ok(17, 1); // length
    ok(18, 0); // highest block written: none since the .LOOKUP
    ok(19, 0); // unit 0
    ok(20, 0o52450); // RAD50 MY
    err(21, 0); // .CSTAT of a closed channel
    fine(22); // .GTJB
    ok(23, 0); // job 0 (SJ)
    ok(24, 0o155776); // high limit
    ok(25, 0); // low limit
    ok(26, 0o156004); // channel area: RMON+4
    ok(27, 0o111111); // the 8-word form leaves word 8 alone
    ok(28, 0); // the 12-word form writes it
    fine(29); // .CDFN 20.
    ok(30, 0); // .GTJB word 3 = the .CDFN area
    assert_eq!(row(31)[0] & 0o100000, 0o100000, "channel 2 in the area");
    ok(32, start); // its start block there
    err(33, 0); // .CDFN with fewer channels
    fine(34); // .SAVESTATUS
    err(35, 0); // ... freed the channel
    fine(36); // .REOPEN
    ok(37, 0o400); // .READW through the reopened channel
    ok(38, 0o123456); // the word written
    ok(39, start); // the same file
    err(40, 0); // .REOPEN on an open channel
    err(41, 0); // .SAVESTATUS of a closed channel
    err(42, 1); // .SAVESTATUS of a tentative file
    ok(43, 1); // host-folder .LOOKUP
    fine(44); // .SAVESTATUS
    fine(45); // .REOPEN
    ok(46, 0o400); // .READW
    ok(47, u16::from_le_bytes(*b"AB")); // the folder file's first word
    err(48, 0); // a folder has no special functions
    ok(49, 0o156004); // .SRESET: back at RMON+4
    err(50, 0o370); // .SERR: invalid channel is -10
    // The tentative file was purged: the image holds DATA.BIN only.
    let v = rafos::volume::Volume::open_image(&img, true).unwrap();
    let d = rt11::Volume::from_bytes(v.image().unwrap().to_vec()).unwrap();
    assert!(d.find(&"DATA.BIN".parse().unwrap()).is_some());
    assert!(d.find(&"TENT.BIN".parse().unwrap()).is_none());
}

/// ^O (rt11.md 1.8): program output is dropped from the ^O on, until the next ^O,
/// `.RCTRLO`, or the return to the keyboard monitor; the monitor's echo still shows.
#[test]
fn ctrl_o_drops_output_until_reset() {
    let dk = folder("ctrlo");
    std::fs::write(dk.join("A.TXT"), b"FILE TEXT\r\n").unwrap();
    put_program(
        &dk,
        "O.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#HI,R0\n\tEMT\t351\n\tJSR\tPC,GETC\n\
         \tMOV\t#100.,R2\n1$:\tMOV\t#LOST,R0\n\tEMT\t351\n\tSOB\tR2,1$\n\
         \tJSR\tPC,GETC\n\tMOV\t#SHOWN,R0\n\tEMT\t351\n\tJSR\tPC,GETC\n\
         \tMOV\t#LOST,R0\n\tEMT\t351\n\tEMT\t355\n\tMOV\t#BACK,R0\n\tEMT\t351\n\
         \tJSR\tPC,GETC\n\tMOV\t#LOST,R0\n\tEMT\t351\n\tEMT\t350\n\
         GETC:\tEMT\t340\n\tBCS\tGETC\n\tCMPB\tR0,#12\n\tBNE\tGETC\n\tRTS\tPC\n\
         HI:\t.ASCIZ\t/READY/\nLOST:\t.ASCIZ\t/LOST/\nSHOWN:\t.ASCIZ\t/SHOWN/\n\
         BACK:\t.ASCIZ\t/BACK/\n\t.EVEN\n\t.END\tSTART\n",
    );
    let mut s = Session::with_volumes(&[("DK", &dk)]);
    s.at("\r\n.", "R O");
    s.expect("READY\r\n", 5);
    // ^O on: echoed; the 100 lines that follow the next line typed are dropped.
    s.send("\x0f");
    s.expect("^O\r\n", 5);
    s.send("A\r");
    s.expect("A\r\n", 5);
    for _ in 0..100 {
        s.m.run_for(80_000);
    }
    s.expect("", 1);
    // ^O off: the program's next line shows.
    s.send("\x0fB\r");
    s.expect("SHOWN\r\n", 5);
    // ^O on, then the program's .RCTRLO: its line after the request shows.
    s.send("\x0f");
    s.expect("^O\r\n", 5);
    s.send("C\r");
    s.expect("BACK\r\n", 5);
    // ^O on when the program exits: the keyboard monitor's output shows again.
    s.send("\x0f");
    s.expect("^O\r\n", 5);
    s.send("D\r");
    s.at("\r\n.", "TYPE A.TXT");
    s.expect("FILE TEXT\r\n", 5);
    assert!(!s.seen.contains("LOST"), "{}", s.seen);
    s.finish();
}

/// ^S holds all terminal output, and a program writing to the terminal then waits once
/// the monitor's queue is full; ^Q lets both go on (rt11.md 1.8).
#[test]
fn ctrl_s_holds_output_and_ctrl_q_resumes_it() {
    let dk = folder("ctrls");
    // Digits 0-9 over and over, counting the characters written in COUNT (at 2000).
    put_program(
        &dk,
        "S.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tCLR\t@#2000\n2$:\tMOV\t#60,R1\n1$:\tMOV\tR1,R0\n\
         \tEMT\t341\n\tBCS\t1$\n\tINC\t@#2000\n\tINC\tR1\n\tCMP\tR1,#72\n\tBLO\t1$\n\
         \tBR\t2$\n\t.END\tSTART\n",
    );
    let count = |s: &Session| u16::from_le_bytes([s.m.board.mem[0o2000], s.m.board.mem[0o2001]]);
    let pump = |s: &mut Session, slices: usize| {
        for _ in 0..slices {
            s.m.run_for(80_000);
            let out = s.m.pump_console();
            s.seen.extend(out.iter().map(|&b| b as char));
        }
    };
    let mut s = Session::with_volumes(&[("DK", &dk)]);
    s.at("\r\n.", "R S");
    s.expect("0123456789", 5);
    s.send("\x13");
    // What was on the line when ^S arrived goes out; then nothing.
    pump(&mut s, 20);
    let (shown, written) = (s.seen.len(), count(&s));
    pump(&mut s, 100);
    assert_eq!(s.seen.len(), shown, "output held by ^S");
    assert_eq!(
        count(&s),
        written,
        "the program waits while its output is held"
    );
    s.send("\x11");
    s.expect("0123456789", 5);
    pump(&mut s, 10);
    assert!(count(&s) > written, "the program runs on after ^Q");
    s.send("\x03\x03");
    s.expect("^C\r\n.", 5);
    s.finish();
}

/// A volume attached as MY0 is in the MY controller's drive 0 too: a program driving
/// the controller itself reads what the layer wrote and the layer reads what it wrote
/// (tests/guest/mylayer.mac); the image file gets both, once. An image of a size the
/// controller does not take stays the layer's, with a host message.
#[test]
fn the_my_controller_sees_the_layers_disk() {
    controller_sees_the_layers_disk("MY", 1600, "mylayer.mac");
}

/// The same for MX0 and the MX controller, which moves whole tracks (tests/guest/
/// mxlayer.mac reads a block's two sectors from track reads and writes each by writing
/// its track back), on the 80 x 2 disk.
#[test]
fn the_mx_controller_sees_the_layers_disk() {
    controller_sees_the_layers_disk("MX", 880, "mxlayer.mac");
}

/// Runs tests/guest/`prog` (layerdsk.mac's checks through controller `ctl`, "MX" or
/// "MY") once with a `blocks`-block image as `ctl`0 and a 400-block one, which neither
/// controller takes, as `ctl`1.
fn controller_sees_the_layers_disk(ctl: &str, blocks: u32, prog: &str) {
    let dir = folder(&format!("{ctl}drive"));
    let img = dir.join(format!("{ctl}0.DSK"));
    blank_image(&img, blocks);
    let small = dir.join(format!("{ctl}1.DSK"));
    blank_image(&small, 400);
    let prog = guest_program(&dir, prog);
    let mut s = Session::boot(rafos::Config {
        volumes: vec![
            (
                format!("{ctl}0"),
                rafos::volume::Volume::open_image(&img, false).unwrap(),
            ),
            (
                format!("{ctl}1"),
                rafos::volume::Volume::open_image(&small, false).unwrap(),
            ),
        ],
        one_shot: Some((prog, String::new())),
        ..Default::default()
    });
    s.expect("SEE1\r\n", 10);
    s.expect("SEE2\r\n", 10);
    let drives = match ctl {
        "MX" => s.m.board.mx.as_ref().map(|c| &c.drives),
        _ => s.m.board.my.as_ref().map(|c| &c.drives),
    };
    let drives = drives.expect("the controller");
    assert!(drives[0].is_some() && drives[1].is_none());
    let msgs =
        s.m.service
            .as_mut()
            .unwrap()
            .as_any()
            .downcast_mut::<rafos::Rafos>()
            .unwrap()
            .host_messages
            .clone();
    assert!(
        msgs.iter().any(|m| m.starts_with(&format!("{ctl}1: "))
            && m.ends_with("only the monitor layer reads and writes it")),
        "{msgs:?}"
    );
    s.finish();
    let bytes = std::fs::read(&img).unwrap();
    let d = rt11::Volume::from_bytes(bytes.clone()).unwrap();
    let e = d
        .find(&"A.DAT".parse().unwrap())
        .expect("A.DAT in the directory");
    let at = e.start as usize * 512;
    assert_eq!(
        [bytes[at], bytes[at + 1], bytes[at + 510], bytes[at + 511]],
        [0o115, 0o123, 0o143, 0o175],
        "the controller's block (051515 ... 076543) is in the file"
    );
}

/// A program that writes to the console's transmitter itself (polling XCSR bit 7, as
/// Vilnius BASIC does) shows its text after the keyboard monitor's output (rt11.md 1.8:
/// the echo goes out as the key is received, in order): typed ahead in one go, key by key
/// 50 ms apart (a person at the keyboard), and from an indirect file, whose line the
/// monitor shows in full just before it runs the program. The monitor's transmitter
/// interrupt is taken as READY rises, so the program's test of READY sees it only once
/// the monitor has nothing left to send. When that interrupt came late (at the board's
/// next device event), the program's own test of XCSR raised it, between the test and
/// the program's write: the monitor's next character went into the holding register and
/// the program's write replaced it (the 065's holding register, dvk::uart), and the CR
/// of the echo was lost or not depending on where the key fell against the clock.
#[test]
fn a_program_writing_to_the_transmitter_itself_comes_after_the_echo() {
    let dk = folder("polled");
    put_program(
        &dk,
        "POLL.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#MSG,R1\n1$:\tMOVB\t(R1)+,R0\n\tBEQ\t3$\n\
         2$:\tTSTB\t@#177564\n\tBPL\t2$\n\tMOVB\tR0,@#177566\n\tBR\t1$\n\
         3$:\tTSTB\t@#177564\n\tBPL\t3$\n\tEMT\t350\n\
         MSG:\t.ASCII\t/POLLED/\n\t.BYTE\t15,12,0\n\t.EVEN\n\t.END\tSTART\n",
    );
    std::fs::write(dk.join("CMD.COM"), b"R POLL\r\n").unwrap();
    for (line, gap, shown) in [
        ("R POLL\r", 0, "\r\n.R POLL\r\nPOLLED\r\n."),
        ("R POLL\r", 400_000, "\r\n.R POLL\r\nPOLLED\r\n."),
        ("@CMD\r", 0, "\r\n.@CMD\r\n.R POLL\r\nPOLLED\r\n."),
    ] {
        let mut s = Session::with_volumes(&[("DK", &dk)]);
        s.expect("\r\n.", 5);
        for k in line.chars() {
            s.send(&k.to_string());
            s.m.run_for(gap);
        }
        s.expect("POLLED", 5);
        s.expect("\r\n.", 5);
        assert!(s.seen.ends_with(shown), "{line:?}, gap {gap}: {:?}", s.seen);
        s.finish();
    }
}

/// The keyboard monitor's echo leaves at once (rt11.md 1.8: echoed when received): the
/// transmitter's interrupt, which the layer enables from the host side when it queues
/// output, reaches the CPU at once, not at the board's next device event (up to a 20 ms
/// clock period later). From the key's arrival in the receiver to its echo's frame off
/// the line is one character time (11 bits at 9600 baud, 1.15 ms) and a little.
#[test]
fn the_echo_leaves_as_the_key_is_received() {
    let mut s = Session::boot(rafos::Config::default());
    s.expect("\r\n.", 5);
    for _ in 0..5 {
        s.m.run_for(80_000);
        let out = s.m.pump_console();
        assert!(out.is_empty(), "{out:?}");
        // Each key lands at another point of the clock's period.
        s.m.run_for(13_579);
        s.send("A");
        // From the moment the receiver has the key.
        while s.m.board.uart.pending_input() > 0 {
            s.m.run_for(10);
        }
        let mut t = 0;
        let mut out = Vec::new();
        while out.is_empty() && t < 400_000 {
            s.m.run_for(100);
            t += 100;
            out = s.m.pump_console();
        }
        assert_eq!(out, b"A");
        assert!(t <= 12_000, "the echo came {t} cycles after the key");
    }
}

/// One ^C ends a program that waits in a request (rt11.md 1.8, crate docs), also when it
/// comes as the program's waiting request is issued again: the monitor's WAIT ends at
/// every interrupt (here the clock's), and a key received just then interrupts the
/// guest at the EMT entry, before the request has answered that it waits. A window
/// runs the machine in 20 ms frames, the clock's period, and hands it the keys between
/// frames, so its keys can meet that instant again and again.
#[test]
fn one_ctrl_c_ends_a_waiting_program_when_it_comes_at_the_emt_entry() {
    let dk = folder("ctrlc-entry");
    // .TTYIN for ever.
    put_program(
        &dk,
        "IN.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tEMT\t340\n\tBR\tSTART\n\t.END\tSTART\n",
    );
    let mut s = Session::with_volumes(&[("DK", &dk)]);
    s.at("\r\n.", "R IN");
    s.expect("R IN\r\n", 5);
    s.m.run_for(400_000);
    assert_eq!(s.m.cpu.r[7], rafos::layout::EMTWT + 2, "waiting");
    // On to the instant the wait is over and the request is about to be issued again.
    while s.m.cpu.r[7] != rafos::layout::EMTENT {
        s.m.step();
    }
    s.send("\x03");
    s.expect("^C\r\n.", 5);
    assert!(s.m.service.as_ref().unwrap().exit_code().is_none());
    s.finish();
}

/// .HRESET is the RESET instruction and then .SRESET (rt11.md 1.2, SJ): bus INIT puts the
/// KGD back to text only (a program had turned the text off, CR 040000), and the console
/// goes on working, echo and output, with the monitor's interrupts on again.
#[test]
fn hreset_resets_the_bus_and_the_console_goes_on() {
    let dk = folder("hreset");
    put_program(
        &dk,
        "H.SAV",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#40000,@#176640\n\tMOV\t#M1,R0\n\tEMT\t351\n\
         \tEMT\t357\n\tMOV\t@#176640,R1\n\tMOV\t#M2,R0\n\tTST\tR1\n\tBEQ\t1$\n\tMOV\t#M3,R0\n\
         1$:\tEMT\t351\n\tEMT\t350\n\
         M1:\t.ASCIZ\t/BEFORE/\nM2:\t.ASCIZ\t/TEXT ON/\nM3:\t.ASCIZ\t/TEXT OFF/\n\t.EVEN\n\t.END\tSTART\n",
    );
    let mut s = Session::with_volumes(&[("DK", &dk)]);
    s.at("\r\n.", "R H");
    s.expect("\r\n.", 10);
    assert!(
        s.seen.ends_with(".R H\r\nBEFORE\r\nTEXT ON\r\n."),
        "{:?}",
        s.seen
    );
    assert_eq!(s.m.board.kgd.cr, 0);
    s.send("TYPE NONE.TXT\r");
    s.expect("\r\n.", 10);
    assert!(s.seen.contains(".TYPE NONE.TXT\r\n"), "{:?}", s.seen);
    s.finish();
}
