//! The `dvk` command run as a user runs it: arguments in, exit code and output checked.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// Runs `dvk` with `args`; a run that takes longer than a minute is killed and fails the
/// test, so a regression cannot hang the suite.
fn dvk(args: &[&str]) -> Output {
    run_with_timeout(Command::new(env!("CARGO_BIN_EXE_dvk")).args(args))
}

fn run_with_timeout(cmd: &mut Command) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dvk runs");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    // Read the pipes on threads so a chatty child cannot block on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).ok();
        v
    });
    let t_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).ok();
        v
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if std::time::Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!(
                "dvk {:?} did not finish within 60 s",
                cmd.get_args().collect::<Vec<_>>()
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    Output {
        status,
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
    }
}

/// ../shared beside the checkout (or the folder `DVK_SHARED` names); absent, the caller
/// skips with a printed reason, except under `CI=true`, where a missing data folder must
/// fail the run.
fn shared() -> Option<PathBuf> {
    let dir = std::env::var_os("DVK_SHARED").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
        PathBuf::from,
    );
    let present = dir.join("testroms").is_dir();
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    assert!(
        present || !ci,
        "{} is absent and CI=true: the tests that need it cannot run",
        dir.display()
    );
    present.then_some(dir)
}

fn tmp(name: &str) -> PathBuf {
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A tiny program: print "HI" on the console, then HALT.
fn hello_image() -> Vec<u8> {
    let code: [u16; 12] = [
        0o012700, 0o001030, // 1000: MOV #1030,R0
        0o105737, 0o177564, // 1004: TSTB @#177564
        0o100375, //           1010: BPL 1004
        0o112037, 0o177566, // 1012: MOVB (R0)+,@#177566
        0o105710, //           1016: TSTB (R0)
        0o001371, //           1020: BNE 1004
        0o000000, //           1022: HALT
        0o000000, 0o000000,
    ];
    let mut bytes: Vec<u8> = code.iter().flat_map(|w| w.to_le_bytes()).collect();
    bytes.truncate(0o30);
    bytes.extend_from_slice(b"HI\0\0");
    bytes
}

#[test]
fn headless_run_prints_and_halts_with_exit_3() {
    let img = tmp("hello.bin");
    std::fs::write(&img, hello_image()).unwrap();
    let spec = format!("{}@1000", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--regs",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "HI");
    let err = text(&out.stderr);
    assert!(err.contains("HALT instruction"), "{err}");
    assert!(err.contains("PC=001024"), "{err}");
    assert!(err.contains("no ROM loaded"), "{err}");
    assert!(err.contains("R0=001032"), "{err}");
}

#[test]
fn until_stops_with_exit_0_and_max_cycles_with_exit_2() {
    let img = tmp("hello2.bin");
    std::fs::write(&img, hello_image()).unwrap();
    let spec = format!("{}@1000", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--until",
        "HI",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--max-cycles",
        "100",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("cycle limit"));
}

#[test]
fn typed_keys_reach_the_program() {
    // 1000: TSTB @#177560; BPL 1000; MOVB @#177562,R0; CMPB R0,#'Q; BNE 1000; HALT
    let code: [u16; 10] = [
        0o105737, 0o177560, 0o100375, 0o113700, 0o177562, 0o120027, 0o000121, 0o001367, 0o000000, 0,
    ];
    let img = tmp("keys.bin");
    std::fs::write(
        &img,
        code.iter()
            .flat_map(|w| w.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let spec = format!("{}@1000", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--type",
        "ab\\121",
        "--max-cycles",
        "10000000",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
}

#[test]
fn bad_input_gets_one_line_errors_and_exit_1() {
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--load".into(),
                "/nonexistent/x.bin".into(),
                "--start".into(),
                "200".into(),
            ],
            "/nonexistent/x.bin",
        ),
        (vec!["--start".into(), "208".into()], "not an octal number"),
        (
            vec![
                "--on-halt".into(),
                "monitor".into(),
                "--start".into(),
                "0".into(),
            ],
            "needs a ROM",
        ),
        (vec![], "nothing to start"),
        (
            vec!["--type".into(), "\\q".into(), "--start".into(), "0".into()],
            "unknown escape",
        ),
        (
            vec!["--ps".into(), "400".into(), "--start".into(), "0".into()],
            "low byte",
        ),
    ];
    for (extra, expect) in cases {
        let mut args = vec![
            "run".to_string(),
            "--headless".to_string(),
            "--no-rom".to_string(),
        ];
        args.extend(extra.clone());
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = dvk(&argv);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{extra:?}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(err.contains(expect), "{extra:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{extra:?}: one line: {err}"
        );
    }
}

#[test]
fn malformed_lda_and_oversized_image_are_reported() {
    let lda = tmp("bad.lda");
    // One block at 1000 with 2 data bytes and a wrong checksum.
    std::fs::write(&lda, [1u8, 0, 8, 0, 0, 2, 1, 2, 0o77]).unwrap();
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--lda",
        lda.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("bad.lda") && err.contains("checksum"), "{err}");
    let big = tmp("big.bin");
    std::fs::write(&big, vec![0u8; 0o160002]).unwrap();
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        big.to_str().unwrap(),
        "--start",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("big.bin") && err.contains("a raw image fits in USER RAM"),
        "{err}"
    );
}

#[test]
fn lda_start_address_is_used() {
    // Block at 1000: HALT; end block with start 1000.
    let mut tape = vec![1u8, 0, 8, 0, 0, 2, 0, 0];
    let sum: u8 = tape.iter().fold(0u8, |s, &b| s.wrapping_add(b));
    tape.push(sum.wrapping_neg());
    let end = [1u8, 0, 6, 0, 0, 2];
    let sum: u8 = end.iter().fold(0u8, |s, &b| s.wrapping_add(b));
    tape.extend_from_slice(&end);
    tape.push(sum.wrapping_neg());
    let lda = tmp("halt.lda");
    std::fs::write(&lda, tape).unwrap();
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--lda",
        lda.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("PC=001002"));
}

#[test]
fn trace_writes_one_line_per_instruction() {
    let img = tmp("hello3.bin");
    std::fs::write(&img, hello_image()).unwrap();
    let trace = tmp("trace.txt");
    let spec = format!("{}@1000", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--max-cycles",
        "100000",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3));
    let t = std::fs::read_to_string(&trace).unwrap();
    let first = t.lines().next().unwrap();
    assert!(first.contains("001000 MOV #001030,R0"), "{first}");
    assert!(t.lines().any(|l| l.contains("MOVB (R0)+,@#177566")));
    assert!(
        t.lines()
            .filter(|l| l.contains("@#177566"))
            .all(|l| l.ends_with(" uart.xbuf")),
        "the trace names the device register"
    );
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn factory_test_791401_passes_from_the_command_line() {
    let Some(shared) = shared() else {
        println!("skipped: ../shared/testroms not found (DVK_SHARED names another folder)");
        return;
    };
    let rom = shared.join("testroms/791401.bin");
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        rom.to_str().unwrap(),
        "--start",
        "200",
        "--console",
        "raw",
        "--until",
        "k prohod",
        "--max-cycles",
        "400000000",
        "--on-halt",
        "stop",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("k prohod"));
}

#[test]
#[cfg_attr(
    shared_absent,
    ignore = "needs ../shared (absent here; DVK_SHARED may name it)"
)]
fn console_utf8_translates_koi7() {
    let Some(shared) = shared() else {
        println!("skipped: ../shared/testroms not found (DVK_SHARED names another folder)");
        return;
    };
    let rom = shared.join("testroms/791401.bin");
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        rom.to_str().unwrap(),
        "--start",
        "200",
        "--until",
        "К ПРОХОД",
        "--max-cycles",
        "400000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn disasm_prints_macro11() {
    let img = tmp("dis.bin");
    std::fs::write(&img, hello_image()).unwrap();
    let out = dvk(&["disasm", img.to_str().unwrap(), "--base", "1000"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(
        s.contains("001000  012700 001030        MOV #001030,R0"),
        "{s}"
    );
    assert!(s.contains("BPL 001004"), "{s}");
    let out = dvk(&["disasm", img.to_str().unwrap(), "--base", "1001"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn bench_prints_figures() {
    let out = dvk(&["bench", "--instructions", "200000", "--passes", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(
        s.contains("(a) ADD R3,R2 / SOB") && s.contains("MIPS"),
        "{s}"
    );
    assert!(s.contains("(b) ADD (R3),R2"), "{s}");
    assert!(s.contains("(e) (a) under a breakpoint"), "{s}");
}

#[test]
fn bench_only_runs_the_workloads_named() {
    let out = dvk(&["bench", "--instructions", "200000", "--only", "b"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("(b) ADD (R3),R2"), "{s}");
    for other in ["(a) ", "(c) ", "(d) ", "(e) "] {
        assert!(!s.contains(other), "{other} ran: {s}");
    }
}

#[test]
fn bench_compare_runs_simh_or_names_the_missing_program() {
    let out = dvk(&[
        "bench",
        "--instructions",
        "200000",
        "--passes",
        "0",
        "--compare",
        "/nonexistent/pdp11",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("/nonexistent/pdp11"),
        "{}",
        text(&out.stderr)
    );
    let simh = std::path::Path::new("/usr/bin/pdp11");
    if !simh.exists() {
        eprintln!("skipping the SIMH comparison: /usr/bin/pdp11 is missing (apt-get install simh)");
        return;
    }
    let out = dvk(&[
        "bench",
        "--instructions",
        "2000000",
        "--passes",
        "0",
        "--rounds",
        "1",
        "--compare",
        "/usr/bin/pdp11",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert_eq!(s.matches("ours/SIMH = ").count(), 2, "{s}");
    assert!(!s.contains("best of"), "one round has no best-of line: {s}");
    // With --compare, three rounds of (a) by default, ours and SIMH's in turn, then the best
    // of each.
    let out = dvk(&[
        "bench",
        "--only",
        "a",
        "--instructions",
        "2000000",
        "--compare",
        "/usr/bin/pdp11",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert_eq!(s.matches("    SIMH (a)").count(), 3, "{s}");
    let best = s
        .lines()
        .find(|l| l.starts_with("(a) best of 3 rounds: ours "))
        .unwrap_or_else(|| panic!("no best-of line: {s}"));
    assert!(
        best.contains("ours/SIMH = ") && best.contains("(median of the rounds "),
        "{best}"
    );
}

#[test]
fn bench_rounds_must_be_at_least_one() {
    let out = dvk(&["bench", "--only", "a", "--rounds", "0"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("--rounds"), "{err}");
}

#[test]
fn unknown_option_is_rejected() {
    let out = dvk(&["run", "--headless", "--no-rom", "--frobnicate"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "bad input; 2 is the cycle limit"
    );
    let err = text(&out.stderr);
    assert!(err.contains("--frobnicate"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}

#[test]
fn asm_builds_image_lda_and_sav_and_the_lda_runs() {
    let src = tmp("hello.mac");
    std::fs::write(
        &src,
        b"\t.TITLE\tHELLO\n\t.ENABL\tLC\n\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#MSG,R0\n1$:\tTSTB\t@#177564\n\tBPL\t1$\n\tMOVB\t(R0)+,@#177566\n\tTSTB\t(R0)\n\tBNE\t1$\n\tHALT\nMSG:\t.ASCIZ\t/Hi there/\n\t.END\tSTART\n",
    )
    .unwrap();
    let s = src.to_str().unwrap();
    let img = tmp("hello.img");
    let lda = tmp("hello.lda");
    let sav = tmp("hello.sav");
    let lst = tmp("hello.lst");
    let out = dvk(&[
        "asm",
        s,
        "-o",
        img.to_str().unwrap(),
        "--listing",
        lst.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let image = std::fs::read(&img).unwrap();
    assert_eq!(
        &image[..4],
        &[0o300, 0o25, 0o24, 0o2],
        "MOV #1024,R0 at 1000"
    );
    let listing = std::fs::read_to_string(&lst).unwrap();
    assert!(
        listing.contains("START") && listing.contains("MSG"),
        "{listing}"
    );
    let out = dvk(&["asm", s, "-o", lda.to_str().unwrap(), "--format", "lda"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = dvk(&["asm", s, "-o", sav.to_str().unwrap(), "--format", "sav"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let savb = std::fs::read(&sav).unwrap();
    assert_eq!(
        u16::from_le_bytes([savb[0o40], savb[0o41]]),
        0o1000,
        "start address"
    );
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--lda",
        lda.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "Hi there");
}

#[test]
fn sav_starts_at_its_start_address_with_its_stack() {
    let src = tmp("call.mac");
    std::fs::write(
        &src,
        b"\t.ENABL\tLC\n\t.ASECT\n\t. = 1000\nSTART:\tJSR\tPC,PR\n\tHALT\nPR:\tMOV\t#MSG,R0\n1$:\tTSTB\t@#177564\n\tBPL\t1$\n\tMOVB\t(R0)+,@#177566\n\tTSTB\t(R0)\n\tBNE\t1$\n\tRTS\tPC\nMSG:\t.ASCIZ\t/called/\n\t.END\tSTART\n",
    )
    .unwrap();
    let sav = tmp("call.sav");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        sav.to_str().unwrap(),
        "--format",
        "sav",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--regs",
        "--sav",
        sav.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "called");
    let err = text(&out.stderr);
    assert!(
        err.contains("SP=001000 PC=001006"),
        "stack from word 042: {err}"
    );
    let short = tmp("short.sav");
    std::fs::write(&short, [0u8; 100]).unwrap();
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--sav",
        short.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("short.sav") && err.contains("block 0") && err.trim().lines().count() == 1,
        "{err}"
    );
}

#[test]
fn asm_errors_name_file_and_line() {
    let src = tmp("bad.mac");
    std::fs::write(&src, b"\tMOV\tR0\n\tBR\tNOWHERE\n").unwrap();
    let lst = tmp("bad.lst");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        tmp("bad.img").to_str().unwrap(),
        "--listing",
        lst.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("bad.mac:1:"), "{err}");
    assert!(err.contains("bad.mac:2:"), "{err}");
    assert!(
        lst.exists(),
        "the listing is written even when assembly fails"
    );
    assert!(!tmp("bad.img").exists(), "no output on failure");
    let out = dvk(&[
        "asm",
        "/nonexistent.mac",
        "-o",
        tmp("x.img").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("/nonexistent.mac"));
}

#[test]
fn window_without_a_display_says_so_in_one_line() {
    let out = run_with_timeout(
        Command::new(env!("CARGO_BIN_EXE_dvk"))
            .args(["run", "--no-rom", "--start", "0"])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY"),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("--headless"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

#[test]
fn headless_screenshot_kgd_dump_and_screen_text() {
    // Draw one byte through the KGD (graphics over text), print "OK", halt.
    let src = tmp("kgd.mac");
    std::fs::write(
        &src,
        b"\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#100000,@#176640\n\tMOV\t#14250.,@#176644\n\tMOV\t#377,@#176642\n\tMOV\t#MSG,R0\n1$:\tTSTB\t@#177564\n\tBPL\t1$\n\tMOVB\t(R0)+,@#177566\n\tTSTB\t(R0)\n\tBNE\t1$\n\tHALT\nMSG:\t.ASCIZ\t/OK/\n\t.END\tSTART\n",
    )
    .unwrap();
    let lda = tmp("kgd.lda");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        lda.to_str().unwrap(),
        "--format",
        "lda",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let png = tmp("shot.png");
    let dump = tmp("vram.bin");
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--lda",
        lda.to_str().unwrap(),
        "--screenshot",
        png.to_str().unwrap(),
        "--kgd-dump",
        dump.to_str().unwrap(),
        "--screen-text",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let vram = std::fs::read(&dump).unwrap();
    assert_eq!(vram.len(), 16384);
    assert_eq!(vram[14250], 0o377);
    assert_eq!(vram.iter().filter(|&&b| b != 0).count(), 1);
    let (w, h, pixels) = dvk::screen::read_png(&std::fs::read(&png).unwrap()).unwrap();
    assert_eq!(
        (w, h),
        (800, 572),
        "each line twice, as the window shows it"
    );
    // Byte 14250 = line 285, bytes 0: dots 0-7, pixels 0-15 of the bottom line (shown
    // on screenshot lines 570 and 571).
    assert!(pixels[570 * 800..570 * 800 + 16].iter().all(|&p| p == 1));
    assert!(pixels[571 * 800..571 * 800 + 16].iter().all(|&p| p == 1));
    assert!(
        text(&out.stdout).lines().any(|l| l == "OK"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn default_machine_boots_the_builtin_monitor_to_its_prompt() {
    let out = dvk(&[
        "run",
        "--headless",
        "--until",
        "@",
        "--max-cycles",
        "20000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).ends_with('@'), "{:?}", text(&out.stdout));
}

#[test]
fn monitor_session_examines_deposits_and_runs() {
    // Deposit MOV #101,R0 ... a program that prints 'A' and halts, then run it with G.
    let typed = "1000/12700\n101\n105737\n177564\n100375\n110037\n177566\n0\r1000G";
    let out = dvk(&[
        "run",
        "--headless",
        "--type",
        &typed.replace('\n', "\\n").replace('\r', "\\r"),
        "--until",
        "001020",
        "--max-cycles",
        "200000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("1000/000000"), "{s:?}");
    assert!(s.contains('A'), "{s:?}");
}

#[test]
fn demo_gk_headless_writes_a_picture() {
    let png = tmp("demo.png");
    let out = dvk(&[
        "demo",
        "gk",
        "--headless",
        "--seconds",
        "3",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let (w, h, pixels) = dvk::screen::read_png(&std::fs::read(&png).unwrap()).unwrap();
    assert_eq!(
        (w, h),
        (800, 572),
        "each line twice, as the window shows it"
    );
    assert!(
        pixels.iter().filter(|&&p| p != 0).count() > 1000,
        "the test card is drawn"
    );
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn asm_assembles_the_monitor_rom_with_a_listing() {
    let src = repo().join("roms/monitor/monitor.mac");
    let img = tmp("monitor.bin");
    let lst = tmp("monitor.lst");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        img.to_str().unwrap(),
        "--listing",
        lst.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let image = std::fs::read(&img).unwrap();
    assert_eq!(image.len(), 8192, "the 8 KB HALT-mode ROM");
    assert_eq!(
        u16::from_le_bytes([image[0], image[1]]),
        0o140300,
        "power-up PC"
    );
    let listing = std::fs::read_to_string(&lst).unwrap();
    assert!(listing.contains("POWER"), "symbols in the symbol table");
}

#[test]
fn runner_starts_a_macro11_program_that_calls_the_graphics_kernel() {
    let src = repo().join("roms/gkdemo/gkdemo.mac");
    let lda = tmp("gkdemo.lda");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        lda.to_str().unwrap(),
        "--format",
        "lda",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let png = tmp("gkdemo.png");
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--lda",
        lda.to_str().unwrap(),
        "--ps",
        "0",
        "--clock",
        "on",
        "--max-cycles",
        "16000000",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "runs until the cycle limit: {}",
        text(&out.stderr)
    );
    let (_, _, pixels) = dvk::screen::read_png(&std::fs::read(&png).unwrap()).unwrap();
    assert!(
        pixels.iter().filter(|&&p| p != 0).count() > 1000,
        "the test card is drawn"
    );
}

#[test]
fn trace_guest_and_reference_pictures_are_identical() {
    // Face shading without shadows goes in object order where it can; lit frames (the
    // sphere's and the terrain's default depth-gradient shading, shadows) ray by ray.
    let cases: [(&str, &str, &[&str], &str); 4] = [
        ("sphere", "ortho", &["--shade", "face"], "object order"),
        ("terrain", "persp", &[], "ray by ray"),
        ("sphere", "ortho", &["--shadows"], "ray by ray"),
        (
            "boxes",
            "persp",
            &[
                "--shadows",
                "--light",
                "d:-1,3,1",
                "--shade",
                "depth-gradient",
            ],
            "ray by ray",
        ),
    ];
    for (scene, camera, extra, how) in cases {
        let guest = tmp(&format!("trace-{scene}-{camera}-guest.png"));
        let reference = tmp(&format!("trace-{scene}-{camera}-ref.png"));
        let mut common = vec![
            "trace",
            "--scene",
            scene,
            "--res",
            "32",
            "--levels",
            "5",
            "--camera",
            camera,
            "--headless",
        ];
        common.extend_from_slice(extra);
        common.push("--png");
        let mut args: Vec<&str> = common.clone();
        args.push(guest.to_str().unwrap());
        let out = dvk(&args);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert!(
            err.contains("emulated") && err.contains(how) && err.contains("ray"),
            "{err}"
        );
        // --rays: the same picture ray by ray.
        let rays = tmp(&format!("trace-{scene}-{camera}-rays.png"));
        let mut args: Vec<&str> = common.clone();
        args.push(rays.to_str().unwrap());
        args.push("--rays");
        let out = dvk(&args);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert!(
            err.contains("ray by ray") && err.contains("nodes/ray"),
            "{err}"
        );
        assert_eq!(
            std::fs::read(&guest).unwrap(),
            std::fs::read(&rays).unwrap(),
            "{scene} {camera}: --rays draws the same picture"
        );
        let mut args: Vec<&str> = common.clone();
        args.push(reference.to_str().unwrap());
        args.push("--reference");
        let out = dvk(&args);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        assert_eq!(
            std::fs::read(&guest).unwrap(),
            std::fs::read(&reference).unwrap(),
            "{scene} {camera}: the guest and the reference draw the same picture"
        );
    }
    let out = dvk(&["trace", "--scene", "nope", "--headless"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("unknown scene"));
    let out = dvk(&["trace", "--shade", "phong", "--headless"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("--shade"));
    for light in ["1,2", "10,10,10", "d:0,0,0"] {
        let out = dvk(&[
            "trace",
            "--levels",
            "5",
            "--shadows",
            "--light",
            light,
            "--headless",
        ]);
        assert_eq!(out.status.code(), Some(1), "--light {light}");
        assert!(text(&out.stderr).contains("light"), "--light {light}");
    }
}

/// Runs `dvk asm` on `src` (written to a fresh file named `name`) with `extra` arguments.
fn asm_case(name: &str, src: &[u8], extra: &[&str]) -> (Output, PathBuf) {
    let path = tmp(name);
    std::fs::write(&path, src).unwrap();
    let mut args = vec!["asm", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    (dvk(&args), path)
}

fn one_error_line(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    err
}

#[test]
fn asm_refuses_outputs_that_overwrite_the_source_or_each_other() {
    let src = b"NOP\n.END\n";
    let dir = tmp("");
    let (out, path) = asm_case("same.mac", src, &[]);
    assert_eq!(out.status.code(), Some(1));
    let s = path.to_str().unwrap();
    let out = dvk(&["asm", s, "-o", s]);
    let err = one_error_line(&out);
    assert!(err.contains("is the source file"), "{err}");
    // The same file through another spelling of the path.
    let other = format!(
        "{}/../{}/same.mac",
        dir.display(),
        dir.file_name().unwrap().to_str().unwrap()
    );
    let out = dvk(&["asm", s, "--listing", &other]);
    let err = one_error_line(&out);
    assert!(
        err.contains("--listing") && err.contains("is the source file"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&path).unwrap(),
        src,
        "the source is untouched"
    );
    let both = tmp("both.out");
    let out = dvk(&[
        "asm",
        s,
        "-o",
        both.to_str().unwrap(),
        "--listing",
        both.to_str().unwrap(),
    ]);
    let err = one_error_line(&out);
    assert!(err.contains("name the same file"), "{err}");
    assert!(!both.exists());
}

#[test]
fn asm_base_must_be_even_and_only_for_images() {
    let src = b".=1000\nNOP\n.END\n";
    let img = tmp("base.img");
    let o = img.to_str().unwrap();
    let (out, _) = asm_case("base.mac", src, &["-o", o, "--base", "1001"]);
    let err = one_error_line(&out);
    assert!(err.contains("--base 1001") && err.contains("odd"), "{err}");
    assert!(!img.exists());
    for format in ["lda", "sav"] {
        let (out, _) = asm_case(
            "base.mac",
            src,
            &["-o", o, "--base", "1000", "--format", format],
        );
        let err = one_error_line(&out);
        assert!(
            err.contains("--base applies to --format image only"),
            "{err}"
        );
    }
    let (out, _) = asm_case("base.mac", src, &["-o", o, "--base", "776"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&img).unwrap(), [0, 0, 0o240, 0]);
    // Without --base an image starts at an even address even when the first byte is odd.
    let (out, _) = asm_case("oddlow.mac", b".=1001\n.BYTE 7\n.END\n", &["-o", o]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&img).unwrap(), [0, 7]);
}

#[test]
fn asm_sav_with_an_odd_start_is_refused() {
    let sav = tmp("odd.sav");
    let (out, _) = asm_case(
        "odd.mac",
        b".=1000\nNOP\n.END 1001\n",
        &["-o", sav.to_str().unwrap(), "--format", "sav"],
    );
    let err = one_error_line(&out);
    assert!(
        err.contains("odd.sav") && err.contains("001001 is odd"),
        "{err}"
    );
    assert!(!sav.exists());
}

#[test]
fn asm_z_is_a_warning_unless_werror() {
    let img = tmp("z.img");
    let o = img.to_str().unwrap();
    let src = b"\xEF\xBB\xBFR0=%0\nPC=%7\n.=1000\nJMP R0\n.ASCII /k pPOXOd/\n.END\n";
    let (out, _) = asm_case("z.mac", src, &["-o", o]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("z.mac:4: Z:"), "{err}");
    assert!(err.contains("1 warning(s); output written"), "{err}");
    let image = std::fs::read(&img).unwrap();
    assert_eq!(&image[..2], &[0o100, 0], "JMP R0");
    assert_eq!(&image[2..10], b"k pPOXOd", "lower case kept");
    std::fs::remove_file(&img).unwrap();
    let (out, _) = asm_case("z.mac", src, &["-o", o, "--werror"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("z.mac:4: Z:"));
    assert!(!img.exists(), "no output with --werror");
}

#[test]
fn asm_prints_at_most_a_thousand_diagnostics() {
    let img = tmp("many.img");
    let (out, _) = asm_case(
        "many.mac",
        b".REPT 77777\n.WORD NOSUCH\n.ENDR\n.END\n",
        &["-o", img.to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1002, "{}", &err[..200]);
    assert_eq!(lines[1000], "dvk asm: ... and 31767 more not shown");
    assert_eq!(lines[1001], "dvk asm: 32767 error(s)");
}

#[test]
fn asm_include_of_a_directory_says_so() {
    let dir = tmp("incdir.mac");
    std::fs::create_dir_all(&dir).unwrap();
    let (out, _) = asm_case(
        "inc.mac",
        b".INCLUDE /incdir.mac/\n.END\n",
        &["-o", tmp("inc.img").to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("inc.mac:1: A:") && err.contains("is a directory"),
        "{err}"
    );
}

#[test]
fn asm_source_errors_are_one_line_and_bounded() {
    let out = dvk(&["asm", "/dev/zero", "-o", tmp("zero.img").to_str().unwrap()]);
    let err = one_error_line(&out);
    assert_eq!(
        err.trim_end(),
        "dvk: /dev/zero: cannot read source file: larger than 64 MiB; not a MACRO-11 source"
    );
    let out = dvk(&[
        "asm",
        "/nonexistent.mac",
        "-o",
        tmp("ne.img").to_str().unwrap(),
    ]);
    let err = one_error_line(&out);
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
}

#[test]
fn asm_include_dir_must_exist() {
    let (out, _) = asm_case(
        "incd.mac",
        b"NOP\n.END\n",
        &[
            "-o",
            tmp("incd.img").to_str().unwrap(),
            "-I",
            "/nonexistent-dir",
        ],
    );
    let err = one_error_line(&out);
    assert!(
        err.contains("-I /nonexistent-dir: not a directory"),
        "{err}"
    );
}

#[test]
fn disk_option_boots_with_the_monitor_and_refuses_bad_images() {
    let boot = tmp("boot.bin");
    let src = repo().join("tests/guest/boot.mac");
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        boot.to_str().unwrap(),
        "--base",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let mut image = std::fs::read(&boot).unwrap();
    image.resize(225_280, 0);
    let img = tmp("boot-mx.img");
    std::fs::write(&img, &image).unwrap();
    let spec = format!("mx1={}:ro", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--disk",
        &spec,
        "--type",
        "BMX1\\r",
        "--until",
        "BOOTED UNIT 1",
        "--max-cycles",
        "80000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("$MX1"), "{}", text(&out.stdout));

    let odd = tmp("odd.img");
    std::fs::write(&odd, [0u8; 100]).unwrap();
    let spec = format!("my0={}", odd.display());
    let out = dvk(&["run", "--headless", "--disk", &spec]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("odd.img") && err.contains("409600") && err.contains("819200"),
        "{err}"
    );
    let out = dvk(&["run", "--headless", "--disk", "mx9=x.img"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("mx0-mx3"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn printer_option_writes_what_the_guest_prints() {
    let code: [u16; 7] = [
        0o112737, 0o000120, 0o177516, // 1000: MOVB #'P,@#177516
        0o105737, 0o177514, //           1006: TSTB @#177514
        0o100375, //                     1012: BPL 1006
        0o000000, //                     1014: HALT
    ];
    let bytes: Vec<u8> = code.iter().flat_map(|w| w.to_le_bytes()).collect();
    let img = tmp("lp.bin");
    std::fs::write(&img, bytes).unwrap();
    let listing = tmp("lp.txt");
    let spec = format!("{}@1000", img.display());
    let out = dvk(&[
        "run",
        "--headless",
        "--no-rom",
        "--load",
        &spec,
        "--start",
        "1000",
        "--printer",
        listing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&listing).unwrap(), b"P");
}

/// The golden PNG `name` of tests/golden/ against the PNG at `got`; `UPDATE_GOLDEN=1`
/// re-records it (on purpose only, after looking at the picture).
fn check_golden_png(name: &str, got: &std::path::Path) {
    let path = repo().join("tests/golden").join(format!("{name}.png"));
    let got = std::fs::read(got).unwrap();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, &got).unwrap();
        println!("re-recorded {}", path.display());
        return;
    }
    let want = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; record it with UPDATE_GOLDEN=1 after checking the picture",
            path.display()
        )
    });
    let (want, got) = (
        dvk::screen::read_png(&want).unwrap(),
        dvk::screen::read_png(&got).unwrap(),
    );
    assert_eq!((want.0, want.1), (got.0, got.1), "{name}: picture size");
    let diff = want.2.iter().zip(&got.2).filter(|(a, b)| a != b).count();
    assert_eq!(
        diff,
        0,
        "{name}: {diff} pixels differ from {}",
        path.display()
    );
}

#[test]
fn trace_shadowed_sphere_and_terrain_match_their_goldens() {
    // The guest's pictures, shadows from a point light and depth-gradient shading, as a
    // user asks for them; the reference draws the same.
    for scene in ["sphere", "terrain"] {
        let guest = tmp(&format!("trace-shadowed-{scene}-guest.png"));
        let reference = tmp(&format!("trace-shadowed-{scene}-ref.png"));
        let common = [
            "trace",
            "--scene",
            scene,
            "--levels",
            "7",
            "--res",
            "256x200",
            "--dir",
            "-497,-500,-709",
            "--shadows",
            "--light",
            "-13,281,155",
            "--headless",
            "--png",
        ];
        let mut args = common.to_vec();
        args.push(guest.to_str().unwrap());
        let out = dvk(&args);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert!(
            err.contains("shadows from the point light -13,281,155")
                && err.contains("depth-gradient")
                && err.contains("secondary rays"),
            "{err}"
        );
        check_golden_png(&format!("trace_shadowed_{scene}"), &guest);
        let mut args = common.to_vec();
        args.push(reference.to_str().unwrap());
        args.push("--reference");
        let out = dvk(&args);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        check_golden_png(&format!("trace_shadowed_{scene}"), &reference);
    }
}

#[test]
fn asm_writes_an_object_module_that_links_and_runs() {
    let main = tmp("objmain.mac");
    std::fs::write(
        &main,
        b"\t.TITLE\tOBJM\n\t.GLOBL\tTYPE\nSTART:\tMOV\t#MSG,R0\n\tJSR\tPC,TYPE\n\tHALT\nMSG:\t.ASCIZ\t/LINKED/\n\t.END\tSTART\n",
    )
    .unwrap();
    let sub = tmp("objsub.mac");
    std::fs::write(
        &sub,
        b"\t.TITLE\tOBJS\n\t.PSECT\tLIB\nTYPE::\tTSTB\t@#177564\n\tBPL\tTYPE\n\tMOVB\t(R0)+,@#177566\n\tTSTB\t(R0)\n\tBNE\tTYPE\n\tRTS\tPC\n\t.END\n",
    )
    .unwrap();
    let mut objs = Vec::new();
    for (src, name) in [(&main, "objmain.obj"), (&sub, "objsub.obj")] {
        let o = tmp(name);
        let out = dvk(&[
            "asm",
            src.to_str().unwrap(),
            "--format",
            "obj",
            "-o",
            o.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        objs.push(std::fs::read(&o).unwrap());
    }
    let linked = macro11::object::link(&[objs[0].as_slice(), objs[1].as_slice()]).expect("links");
    assert_eq!(linked.start, Some(0o1000));
    let sav = tmp("objlinked.sav");
    std::fs::write(&sav, linked.to_sav()).unwrap();
    let out = dvk(&[
        "run",
        "--headless",
        "--sav",
        sav.to_str().unwrap(),
        "--until",
        "LINKED",
        "--max-cycles",
        "2000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = dvk(&[
        "asm",
        main.to_str().unwrap(),
        "--format",
        "obj",
        "--base",
        "1000",
        "-o",
        tmp("objbase.obj").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
}

/// The README's first program, run as the README writes it: the source from its first
/// fenced block, each `dvk` line of the second (the window line run headless-only is
/// skipped: no display here; its headless twin follows it).
#[test]
fn the_readme_first_program_works_as_written() {
    let readme =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .unwrap();
    let section = readme
        .split("## A first program")
        .nth(1)
        .expect("README has a first program")
        .split("\n## ")
        .next()
        .unwrap();
    let blocks: Vec<&str> = section.split("```").skip(1).step_by(2).collect();
    let (source, commands) = (blocks[0].trim_start_matches('\n'), blocks[1]);
    let dir = tmp("readme");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("hello.mac"), source).unwrap();
    let mut ran = 0;
    for line in commands.lines().filter(|l| l.starts_with("dvk ")) {
        // Words, with "double quotes" grouping.
        let mut words: Vec<String> = Vec::new();
        for (i, part) in line["dvk ".len()..].split('"').enumerate() {
            if i % 2 == 1 {
                words.push(part.to_string());
            } else {
                words.extend(part.split_whitespace().map(str::to_string));
            }
        }
        if words[0] == "run" && !words.iter().any(|w| w == "--headless") {
            continue;
        }
        let args: Vec<&str> = words.iter().map(String::as_str).collect();
        let out = run_with_timeout(
            Command::new(env!("CARGO_BIN_EXE_dvk"))
                .args(&args)
                .current_dir(&dir),
        );
        assert_eq!(out.status.code(), Some(0), "{line}: {}", text(&out.stderr));
        if words[0] == "run" {
            assert!(
                text(&out.stdout).contains("Hello from the DVK-3"),
                "{line}: {}",
                text(&out.stdout)
            );
        }
        ran += 1;
    }
    assert_eq!(ran, 2, "dvk asm and the headless dvk run");
}

#[test]
fn demo_smog_headless_screenshot_is_the_golden_last_picture() {
    let png = tmp("smog.png");
    let out = dvk(&[
        "demo",
        "smog",
        "--headless",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let (w, h, shot) = dvk::screen::read_png(&std::fs::read(&png).unwrap()).unwrap();
    assert_eq!(
        (w, h),
        (800, 572),
        "each line twice, as the window shows it"
    );
    // The golden pictures of tests/golden.rs are named smog_K_NAME.png; the default run
    // time ends on the last one.
    let mut goldens: Vec<_> = std::fs::read_dir(repo().join("tests/golden"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("smog_"))
        })
        .collect();
    goldens.sort();
    let last = goldens.last().expect("smog goldens in tests/golden");
    let (gw, gh, want) = dvk::screen::read_png(&std::fs::read(last).unwrap()).unwrap();
    assert_eq!((gw, gh), (800, 286));
    let undoubled: Vec<u8> = shot.chunks(800).step_by(2).flatten().copied().collect();
    assert!(
        undoubled == want,
        "the screenshot differs from {}",
        last.display()
    );
    let bad = dvk(&["demo", "smog", "--headless", "--seconds=-1"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(
        text(&bad.stderr).contains("seconds"),
        "{}",
        text(&bad.stderr)
    );
}

/// Assembles `src` (MACRO-11 text) with `dvk asm` into a .SAV file in the test folder.
fn sav(name: &str, src: &str) -> PathBuf {
    let mac = tmp(&format!("{name}.mac"));
    std::fs::write(&mac, src).unwrap();
    let out_path = tmp(&format!("{name}.sav"));
    let out = dvk(&[
        "asm",
        mac.to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
        "--format",
        "sav",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    out_path
}

#[test]
fn rafos_boots_to_the_prompt_and_takes_commands() {
    let out = dvk(&[
        "run",
        "--rafos",
        "--headless",
        "--type",
        "SHOW\\r",
        "--until",
        "NL   null device",
        "--max-cycles",
        "80000000",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let o = text(&out.stdout);
    assert!(
        o.contains("RAFOS-like monitor") && o.contains("\r\n."),
        "{o:?}"
    );
}

#[test]
fn rafos_one_shot_passes_the_line_and_exits_0() {
    // .GTLIN into BUF, .PRINT it, .EXIT.
    let p = sav(
        "gtlin",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#BUF,-(SP)\n\tMOV\t#1,-(SP)\n\tCLR\t-(SP)\n\
         \tCLR\t-(SP)\n\tEMT\t345\n\tMOV\t#BUF,R0\n\tEMT\t351\n\tEMT\t350\nBUF:\t.BLKB\t120\n\
         \t.END\tSTART\n",
    );
    let out = dvk(&[
        "run",
        "--rafos",
        "--headless",
        p.to_str().unwrap(),
        "OUT.LST=IN1,IN2/X",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "OUT.LST=IN1,IN2/X\r\n");
}

#[test]
fn rafos_one_shot_fis_goes_to_the_rom_and_the_program_goes_on() {
    // FADD (R1): 1.0 + 2.0 = 3.0 (high word 040500) by the built-in ROM's FIS emulation.
    let p = sav(
        "fis",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#NUM,R1\n\tFADD\tR1\n\tCMP\tNUM+4,#40500\n\
         \tBNE\tBAD\n\tMOV\t#OK,R0\n\tEMT\t351\n\tEMT\t350\nBAD:\tHALT\n\
         NUM:\t.WORD\t40200,0,40400,0\nOK:\t.ASCIZ\t/SUM OK/\n\t.EVEN\n\t.END\tSTART\n",
    );
    let out = dvk(&["run", "--rafos", "--headless", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "SUM OK\r\n");
}

#[test]
fn rafos_one_shot_errors_exit_1_with_the_message() {
    // A bus error: ?MON-F-Trap to 4 with the PC after the instruction.
    let trap = sav(
        "trap4",
        "\t.ASECT\n\t. = 1000\nSTART:\tTST\t@#177000\n\tEMT\t350\n\t.END\tSTART\n",
    );
    // Clears the resident monitor's first block and runs into it.
    let scribble = sav(
        "scribble",
        "\t.ASECT\n\t. = 1000\nSTART:\tMOV\t#156000,R0\n1$:\tCLR\t(R0)+\n\tCMP\tR0,#157000\n\
         \tBLO\t1$\n\tEMT\t350\n\t.END\tSTART\n",
    );
    let halt = sav(
        "halt",
        "\t.ASECT\n\t. = 1000\nSTART:\tHALT\n\t.END\tSTART\n",
    );
    for (p, want) in [
        (&trap, "?MON-F-Trap to 4 001004"),
        (&scribble, "?MON-F-Monitor overwritten at 156"),
        (&halt, "?MON-F-Program halted at 001002"),
    ] {
        let out = dvk(&["run", "--rafos", "--headless", p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{p:?}: {}", text(&out.stderr));
        assert!(
            text(&out.stdout).contains(want),
            "{p:?}: {}",
            text(&out.stdout)
        );
        let err = text(&out.stderr);
        assert!(
            err.starts_with(&format!("dvk: {want}")) && err.lines().count() == 1,
            "{p:?}: {err}"
        );
    }
}

#[test]
fn rafos_bad_programs_and_volumes_get_one_line_errors() {
    let good = sav(
        "short",
        "\t.ASECT\n\t. = 1000\nSTART:\tEMT\t350\n\t. = 2000\n\t.WORD\t1\n\t.END\tSTART\n",
    );
    let bytes = std::fs::read(&good).unwrap();
    assert!(bytes.len() > 512, "two blocks");
    let mut cut = bytes[..512].to_vec();
    cut[0o360] = 0o300; // the bitmap names blocks 0 and 1
    let cut_path = tmp("CUT.SAV");
    std::fs::write(&cut_path, &cut).unwrap();
    let out = dvk(&["run", "--rafos", "--headless", cut_path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("CUT.SAV") && err.contains("truncated"),
        "the host message names the file: {err}"
    );
    assert!(
        text(&out.stdout).contains("?MON-F-"),
        "{}",
        text(&out.stdout)
    );

    let missing = tmp("nothere.sav");
    let out = dvk(&["run", "--rafos", "--headless", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("nothere.sav"),
        "{}",
        text(&out.stderr)
    );

    let junk = tmp("junk.dsk");
    std::fs::write(&junk, vec![0o345u8; 512 * 20]).unwrap();
    let spec = format!("SY={}", junk.display());
    let out = dvk(&["run", "--rafos", "--headless", "--disk", &spec]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("junk.dsk") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert_eq!(
        std::fs::read(&junk).unwrap(),
        vec![0o345u8; 512 * 20],
        "a refused image is not touched"
    );

    let out = dvk(&["run", "--headless", "--dir", "DK=/tmp"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("need --rafos"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn rafos_my_drive_sees_the_layers_image() {
    rafos_drive_sees_the_layers_image("my");
}

#[test]
fn rafos_mx_drive_sees_the_layers_image() {
    rafos_drive_sees_the_layers_image("mx");
}

/// tests/guest/mylayer.mac or mxlayer.mac on `--disk CTL0=` a fresh image of the
/// controller's two-sided size: a file written through the layer read back through the
/// controller, a block written through the controller read back through the layer.
fn rafos_drive_sees_the_layers_image(ctl: &str) {
    let img = tmp(&format!("shared-{ctl}0.dsk"));
    let out = dvk(&[
        "disk",
        "init",
        "--force",
        "--size",
        ctl,
        img.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../tests/guest/{ctl}layer.mac"));
    let p = tmp(&format!("{ctl}layer.sav"));
    let out = dvk(&[
        "asm",
        src.to_str().unwrap(),
        "-o",
        p.to_str().unwrap(),
        "--format",
        "sav",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let spec = format!("{}0={}", ctl.to_ascii_uppercase(), img.display());
    let out = dvk(&[
        "run",
        "--rafos",
        "--headless",
        "--disk",
        &spec,
        p.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "SEE1\r\nSEE2\r\n");
    let out = dvk(&["disk", "check", img.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let out = dvk(&["disk", "ls", img.to_str().unwrap()]);
    assert!(text(&out.stdout).contains("A.DAT"), "{}", text(&out.stdout));
}
