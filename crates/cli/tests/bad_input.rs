//! The bad-input contract, as a table: each kind of bad input to `dvk run`, `asm`,
//! `disasm`, `trace`, `demo`, `bench` and `disk`, with the exact one-line message on
//! stderr and the exit code (1: bad input; 2 is reserved for the runner's cycle limit).
//! Each case runs the real binary in a folder of small fixture files, with no stdin; a
//! case that does not answer within 30 s fails (a hang is a bug too).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// One case: the arguments, and the one line expected on stderr.
struct Case {
    args: &'static [&'static str],
    message: &'static str,
}

const fn case(args: &'static [&'static str], message: &'static str) -> Case {
    Case { args, message }
}

/// 1000: MOV #110,R0 (three words of a program; enough to load).
const HELLO: [u8; 6] = [0o300, 0o25, 0o110, 0, 0, 0];

/// The fixture folder: every file a case names.
fn fixtures() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("bad-input-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("adir")).unwrap();
    let w = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    w("hello.bin", &HELLO);
    w("odd3.bin", &[1, 2, 3]);
    w("k1.bin", &[0; 1024]);
    w("big.bin", &vec![0; 70_000]);
    w("one.lda", &[1]);
    w("badsum.lda", &[1, 0, 8, 0, 0, 2, 0, 0, 1]);
    // An end block (start 1000) twice: two tapes joined.
    let end = [1u8, 0, 6, 0, 0, 2, 0o367];
    w("joined.lda", &[end, end].concat());
    // A data block and no end block.
    let data = [1u8, 0, 8, 0, 0, 2, 0, 0];
    let sum = data.iter().fold(0u8, |s, &b| s.wrapping_sub(b));
    w("noend.lda", &[&data[..], &[sum]].concat());
    w("short.sav", &[0; 100]);
    w("small.rom", &[0; 100]);
    w("ok.mac", b"X: .WORD 1\n .END\n");
    w("small.dsk", &[0; 100]);
    dir
}

/// Runs `dvk args` in `dir`; returns the exit code and stderr.
fn dvk(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dvk"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dvk runs");
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("dvk {args:?} did not answer within 30 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    (status.code(), reader.join().unwrap())
}

const CASES: &[Case] = &[
    // dvk run: usage errors.
    case(
        &["run", "--boot-mode", "9"],
        "dvk: invalid value '9' for '--boot-mode <N>': 9 is not in 0..=7 (dvk run --help lists the options)",
    ),
    case(
        &["run", "--frobnicate"],
        "dvk: unexpected argument '--frobnicate' found (dvk run --help lists the options)",
    ),
    case(
        &["run", "--max-cycles", "-5"],
        "dvk: invalid value '-5' for '--max-cycles <N>': invalid digit found in string (dvk run --help lists the options)",
    ),
    case(
        &["run", "--headless", "--max-cycles", "abc"],
        "dvk: invalid value 'abc' for '--max-cycles <N>': invalid digit found in string (dvk run --help lists the options)",
    ),
    case(
        &["run", "--rom", "X", "--no-rom"],
        "dvk: the argument '--rom <FILE>' cannot be used with '--no-rom' (dvk run --help lists the options)",
    ),
    case(
        &["run", "--headless", "--console", "bogus"],
        "dvk: invalid value 'bogus' for '--console <CONSOLE>' (dvk run --help lists the options)",
    ),
    case(
        &["run", "--headless", "--type-delay", "2305843009213694"],
        "dvk: invalid value '2305843009213694' for '--type-delay <MS>': 2305843009213694 is not in 0..=60000 (dvk run --help lists the options)",
    ),
    // dvk run: numbers.
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1001",
        ],
        "dvk: cannot start: --start 1001: instructions start at even addresses",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "8",
        ],
        "dvk: --start address \"8\" is not an octal number",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "200000",
        ],
        "dvk: --start address 200000 is larger than 177777",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--start",
            "1000",
            "--ps",
            "77777777777",
        ],
        "dvk: --ps value 77777777777 is larger than 177777",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--start",
            "1000",
            "--ps",
            "400",
        ],
        "dvk: --ps 400: only the low byte (0-377) can be set for a USER-mode start",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--start",
            "1000",
            "--type",
            "\\400",
        ],
        "dvk: --type: escape \\400 is larger than a byte (377)",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--until",
            "",
        ],
        "dvk: cannot start: --until \"\": the text to stop at is empty (every output contains it)",
    ),
    // dvk run: options for the other mode.
    case(
        &["run", "--headless", "--speed", "max"],
        "dvk: --speed sets the window: it has no effect with --headless",
    ),
    case(
        &["run", "--headless", "--scale", "2"],
        "dvk: --scale sets the window: it has no effect with --headless",
    ),
    case(
        &["run", "--headless", "--phosphor", "green"],
        "dvk: --phosphor sets the window: it has no effect with --headless",
    ),
    case(
        &["run", "--max-cycles", "100"],
        "dvk: --max-cycles needs --headless (the window has F10 for a screenshot)",
    ),
    case(
        &["run", "--screenshot", "x.png"],
        "dvk: --screenshot needs --headless (the window has F10 for a screenshot)",
    ),
    case(
        &["run", "--until", "X"],
        "dvk: --until needs --headless (the window has F10 for a screenshot)",
    ),
    // dvk run: program files.
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "missing.bin",
            "--start",
            "0",
        ],
        "dvk: missing.bin: No such file or directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "adir",
            "--start",
            "0",
        ],
        "dvk: adir: is a directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "/dev/zero",
            "--start",
            "0",
        ],
        "dvk: cannot start: /dev/zero: more than 57344 bytes: a raw image fits in USER RAM (000000-157777)",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "big.bin",
            "--start",
            "0",
        ],
        "dvk: cannot start: big.bin: more than 57344 bytes: a raw image fits in USER RAM (000000-157777)",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "k1.bin@157000",
            "--start",
            "0",
        ],
        "dvk: cannot start: k1.bin: 1024 bytes at 157000 run past the end of user RAM (157777)",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1001",
            "--start",
            "1000",
        ],
        "dvk: cannot start: --load hello.bin@1001: a load address is even (words start at even addresses)",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@9",
            "--start",
            "1000",
        ],
        "dvk: --load hello.bin@9: load address \"9\" is not an octal number",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--load",
            "hello.bin@1002",
            "--start",
            "1000",
        ],
        "dvk: cannot start: hello.bin: bytes 001002-001005 overlap hello.bin loaded before it",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "/dev/urandom"],
        "dvk: cannot start: /dev/urandom: more than 4194304 bytes: too long for a paper tape",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "one.lda"],
        "dvk: cannot start: one.lda: offset 0: block of 6 bytes is truncated (file ends at 1)",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "badsum.lda"],
        "dvk: cannot start: badsum.lda: offset 0: bad checksum in block for address 001000",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "joined.lda"],
        "dvk: cannot start: joined.lda: offset 7: data after the end block at offset 0",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "noend.lda"],
        "dvk: cannot start: noend.lda: no end block (count 6) before the end of the file",
    ),
    case(
        &["run", "--headless", "--no-rom", "--lda", "missing.lda"],
        "dvk: missing.lda: No such file or directory",
    ),
    case(
        &["run", "--headless", "--no-rom", "--sav", "short.sav"],
        "dvk: cannot start: short.sav: 100 bytes: a save image has at least block 0 (512 bytes)",
    ),
    case(
        &["run", "--headless", "--no-rom", "--sav", "missing.sav"],
        "dvk: missing.sav: No such file or directory",
    ),
    case(
        &["run", "--headless", "hello.bin"],
        "dvk: hello.bin: a program to run is an .LDA tape or a .SAV image (dvk asm --format lda|sav writes one); load a raw image with --load FILE@ADDR --start ADDR",
    ),
    case(
        &["run", "--headless", "x.lda", "--until", "X"],
        "dvk: x.lda: the words after the program are its command line (--rafos): give --until before x.lda",
    ),
    case(
        &["run", "--headless", "x.lda", "more", "args"],
        "dvk: x.lda: a command line for the program needs --rafos",
    ),
    case(
        &["run", "--headless", "--no-rom"],
        "dvk: cannot start: nothing to start: give --start ADDR, an .LDA tape or .SAV file with a start address, or a ROM",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--on-halt",
            "monitor",
            "--start",
            "1000",
        ],
        "dvk: cannot start: --on-halt monitor needs a ROM (--rom FILE): with no ROM loaded, stop is the only possibility",
    ),
    // dvk run: ROMs, disks, outputs.
    case(
        &["run", "--headless", "--rom", "small.rom"],
        "dvk: cannot start: small.rom: ROM image is 100 bytes; a HALT-mode ROM is exactly 8192 bytes",
    ),
    case(
        &["run", "--headless", "--rom", "/dev/zero"],
        "dvk: cannot start: /dev/zero: more than 8193 bytes: a HALT-mode ROM is exactly 8192 bytes",
    ),
    case(
        &["run", "--headless", "--rom", "missing.rom"],
        "dvk: missing.rom: No such file or directory",
    ),
    case(
        &["run", "--headless", "--disk", "bogus"],
        "dvk: --disk \"bogus\": expected DRIVE=FILE, e.g. mx0=disk.img or my1=disk.img:ro",
    ),
    case(
        &["run", "--headless", "--disk", "mx0=missing.dsk"],
        "dvk: cannot start: missing.dsk: No such file or directory",
    ),
    case(
        &["run", "--headless", "--dir", "SY=adir"],
        "dvk: --dir and --lp need --rafos",
    ),
    case(
        &["run", "--headless", "--printer", "nodir/p.txt"],
        "dvk: nodir/p.txt: No such file or directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--screenshot",
            "adir",
        ],
        "dvk: adir: is a directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--screenshot",
            "nodir/x.png",
        ],
        "dvk: nodir/x.png: No such file or directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--kgd-dump",
            "nodir/x.bin",
        ],
        "dvk: nodir/x.bin: No such file or directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--trace",
            "nodir/x.txt",
        ],
        "dvk: nodir/x.txt: No such file or directory",
    ),
    case(
        &[
            "run",
            "--headless",
            "--no-rom",
            "--load",
            "hello.bin@1000",
            "--start",
            "1000",
            "--trace",
            "adir",
        ],
        "dvk: adir: is a directory",
    ),
    // dvk asm.
    case(
        &["asm"],
        "dvk: the following required arguments were not provided: <SOURCES>... (dvk asm --help lists the options)",
    ),
    case(
        &["asm", "ok.mac", "--format", "bogus"],
        "dvk: invalid value 'bogus' for '--format <FORMAT>' (dvk asm --help lists the options)",
    ),
    case(
        &["asm", "ok.mac"],
        "dvk: nothing to write: give -o OUT, --listing FILE and/or --symbols FILE",
    ),
    case(
        &["asm", "ok.mac", "-o", "ok.mac"],
        "dvk: -o ok.mac: this is the source file ok.mac; refusing to overwrite it",
    ),
    case(
        &["asm", "ok.mac", "--listing", "ok.mac"],
        "dvk: --listing ok.mac: this is the source file ok.mac; refusing to overwrite it",
    ),
    case(
        &["asm", "ok.mac", "-o", "nodir/x.bin"],
        "dvk: nodir/x.bin: No such file or directory",
    ),
    case(
        &["asm", "ok.mac", "-o", "adir"],
        "dvk: adir: is a directory",
    ),
    // dvk disasm.
    case(
        &["disasm"],
        "dvk: the following required arguments were not provided: <FILE> (dvk disasm --help lists the options)",
    ),
    case(
        &["disasm", "missing.bin"],
        "dvk: missing.bin: No such file or directory",
    ),
    case(&["disasm", "adir"], "dvk: adir: is a directory"),
    case(
        &["disasm", "odd3.bin"],
        "dvk: odd3.bin: 3 bytes is not a whole number of words",
    ),
    case(
        &["disasm", "k1.bin", "--base", "1001"],
        "dvk: --base 1001: instructions start at even addresses",
    ),
    case(
        &["disasm", "k1.bin", "--base", "9"],
        "dvk: --base address \"9\" is not an octal number",
    ),
    case(
        &["disasm", "big.bin"],
        "dvk: big.bin: longer than the 65536 bytes from 000000 to the end of the 64 KB address space",
    ),
    case(
        &["disasm", "k1.bin", "--base", "177000"],
        "dvk: k1.bin: longer than the 512 bytes from 177000 to the end of the 64 KB address space",
    ),
    case(
        &["disasm", "/dev/zero"],
        "dvk: /dev/zero: longer than the 65536 bytes from 000000 to the end of the 64 KB address space",
    ),
    // dvk trace.
    case(
        &["trace", "--headless", "--camera", "persp", "--fov", "151"],
        "dvk: camera: view parameter fov_deg = 151 is out of range: must lie between 1 and 150 degrees",
    ),
    case(
        &["trace", "--headless", "--camera", "persp", "--fov", "0"],
        "dvk: camera: view parameter fov_deg = 0 is out of range: must lie between 1 and 150 degrees",
    ),
    case(
        &["trace", "--headless", "--fov", "60"],
        "dvk: --fov 60: the field of view is for --camera persp; the ortho camera has none",
    ),
    case(
        &["trace", "--headless", "--zoom", "-1"],
        "dvk: camera: view parameter zoom = -1 is out of range: must lie in (0.01, 1000)",
    ),
    case(
        &["trace", "--headless", "--levels", "99"],
        "dvk: building scene \"sphere\": scene levels 99 is outside 1..=10",
    ),
    case(
        &["trace", "--headless", "--scene", "bogus"],
        "dvk: building scene \"bogus\": unknown scene \"bogus\": expected one of empty, full, voxel, sphere, terrain, boxes, fractal",
    ),
    case(
        &["trace", "--headless", "--res", "500"],
        "dvk: --res \"500\": give N or WxH with 1 <= W <= 400 and 1 <= H <= 286",
    ),
    case(
        &["trace", "--headless", "--dir", "0,0,0"],
        "dvk: --dir \"0,0,0\": give three integers X,Y,Z, not all zero",
    ),
    case(
        &["trace", "--headless", "--png", "nodir/x.png"],
        "dvk: nodir/x.png: No such file or directory",
    ),
    case(
        &["trace", "--png", "x.png"],
        "dvk: --png needs --headless (in the window, F10 writes a screenshot)",
    ),
    // dvk demo.
    case(
        &["demo"],
        "dvk: the following required arguments were not provided: <NAME> (dvk demo --help lists the options)",
    ),
    case(
        &["demo", "foo"],
        "dvk: invalid value 'foo' for '<NAME>' (dvk demo --help lists the options)",
    ),
    case(
        &["demo", "gk", "--headless", "--seconds", "1e30"],
        "dvk: --seconds 1e30: give emulated seconds from 0 to 3600",
    ),
    case(
        &["demo", "gk", "--headless", "--seconds", "-1"],
        "dvk: --seconds -1: give emulated seconds from 0 to 3600",
    ),
    case(
        &["demo", "gk", "--headless", "--seconds", "nan"],
        "dvk: --seconds NaN: give emulated seconds from 0 to 3600",
    ),
    case(
        &["demo", "gk", "--seconds", "5"],
        "dvk: --seconds needs --headless (the window runs until it is closed)",
    ),
    case(
        &["demo", "gk", "--headless", "--screenshot", "nodir/x.png"],
        "dvk: nodir/x.png: No such file or directory",
    ),
    // dvk bench, dvk disk, dvk itself.
    case(
        &["bench", "--instructions", "abc"],
        "dvk: invalid value 'abc' for '--instructions <INSTRUCTIONS>': invalid digit found in string (dvk bench --help lists the options)",
    ),
    case(
        &["bench", "--only", "ax"],
        "dvk: invalid value 'ax' for '--only <LETTERS>': 'x' is not a workload (the workloads are a b c d e) (dvk bench --help lists the options)",
    ),
    case(
        &["bench", "--testrom", "missing.bin"],
        "dvk: missing.bin: No such file or directory",
    ),
    case(
        &["disk", "ls", "missing.dsk"],
        "dvk: missing.dsk: no such image file",
    ),
    case(&["disk", "ls", "adir"], "dvk: adir: Is a directory"),
    case(
        &["disk", "ls", "small.dsk"],
        "dvk: small.dsk: 100 bytes is not a volume size: a multiple of 512 of 8 to 65535 blocks",
    ),
    case(
        &["disk", "bogus"],
        "dvk: unrecognized subcommand 'bogus' (dvk disk --help lists the options)",
    ),
    case(
        &["frob"],
        "dvk: unrecognized subcommand 'frob' (dvk --help lists the options)",
    ),
];

#[test]
fn every_bad_input_gets_its_one_line_and_exit_1() {
    let dir = fixtures();
    let mut wrong = Vec::new();
    for c in CASES {
        let (code, err) = dvk(&dir, c.args);
        let want = format!("{}\n", c.message);
        if code != Some(1) || err != want {
            wrong.push(format!(
                "dvk {:?}\n  want exit 1: {:?}\n  got exit {code:?}: {err:?}",
                c.args, c.message
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        wrong.is_empty(),
        "{} case(s) differ:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

#[test]
fn the_table_is_large_and_has_no_duplicates() {
    assert!(CASES.len() >= 60, "{} cases", CASES.len());
    let mut seen = std::collections::HashSet::new();
    for c in CASES {
        assert!(seen.insert(c.args), "case {:?} twice", c.args);
        assert!(!c.message.contains('\n'), "one line: {:?}", c.message);
    }
    for cmd in ["run", "asm", "disasm", "trace", "demo"] {
        assert!(
            CASES
                .iter()
                .filter(|c| c.args.first() == Some(&cmd))
                .count()
                >= 5,
            "dvk {cmd} has at least 5 cases"
        );
    }
}
