//! `dvk bench`: fixed workloads, emulated MIPS and emulated cycles per host second.
//!
//! (a) `ADD R3,R2 / SOB R0,.-2` register loop; (b) `ADD (R3),R2 / MOV R2,(R4) / SOB R0`
//! memory loop; (c) the 791401 factory test for N passes, when ../shared is present;
//! (d) the guest graphics kernel's LINE: emulated cycles per dot and vectors per second;
//! (e) loop (a) for a tenth of the instructions under the debugger with one breakpoint
//! set where the loop never goes, so the machine goes one instruction at a time with
//! every check (what `break` costs a running guest).
//! Cycle counting is always on: it is part of every instruction. `--only LETTERS` runs a
//! subset (e.g. `--only c` for 791401 alone, for profiling).
//!
//! `--compare PATH` runs (a) and (b) on SIMH's `pdp11` too (Debian's `simh` package), with
//! the same program, registers and loop counts, right after ours, and prints both and the
//! ratio. Speeds are per CPU second of the emulating thread (ours from
//! /proc/thread-self/schedstat, SIMH's from the shell's `times`), so that other load on the
//! host does not tilt the ratio; the wall-clock seconds are printed beside them.
//!
//! `--rounds N` runs (a) and (b) N times each, ours and SIMH's in turn, and ends each with a
//! line of the best round of each (the most MIPS) and their ratio, with the median of the
//! rounds' ratios beside it: a shared host's speed drifts by a quarter within a minute, and
//! the best of several alternating rounds is what each program can do when nothing slows it.
//! With `--compare` the default is 3 rounds, without it 1.

use anyhow::Result;
use clap::Args;
use dvk::Machine;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `dvk bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Instructions per loop workload (default about 10^9).
    #[arg(long, default_value_t = 1_000_000_000)]
    instructions: u64,
    /// Passes of 791401 for workload (c).
    #[arg(long, default_value_t = 20)]
    passes: usize,
    /// The 791401 image (default: ../shared/testroms/791401.bin if it exists).
    #[arg(long, value_name = "FILE")]
    testrom: Option<PathBuf>,
    /// SIMH's PDP-11 simulator (e.g. /usr/bin/pdp11): run (a) and (b) on it too and print
    /// the ratios.
    #[arg(long, value_name = "PATH")]
    compare: Option<PathBuf>,
    /// The workloads to run, by letter (e.g. `--only ab`, `--only c`); all by default.
    #[arg(long, value_name = "LETTERS", value_parser = parse_only)]
    only: Option<String>,
    /// Rounds of (a) and (b), ours and SIMH's in turn, reported each and as the best round
    /// of each [default: 3 with --compare, else 1].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100))]
    rounds: Option<u32>,
}

/// `--only`: one or more of the workload letters a-e.
fn parse_only(s: &str) -> Result<String, String> {
    if s.is_empty() {
        return Err("give one or more of the workload letters a b c d e".into());
    }
    match s.chars().find(|c| !"abcde".contains(*c)) {
        Some(c) => Err(format!(
            "'{c}' is not a workload (the workloads are a b c d e)"
        )),
        None => Ok(s.to_string()),
    }
}

struct Figures {
    instructions: u64,
    cycles: u64,
    /// Wall-clock seconds.
    seconds: f64,
    /// CPU seconds of the emulating thread, when the host tells.
    cpu_seconds: Option<f64>,
}

impl Figures {
    /// The seconds speeds are computed from: CPU time when known, else wall-clock.
    fn basis(&self) -> f64 {
        self.cpu_seconds.unwrap_or(self.seconds)
    }

    fn mips(&self) -> f64 {
        self.instructions as f64 / self.basis() / 1e6
    }
}

fn report(name: &str, f: &Figures) -> Result<()> {
    let cpu = match f.cpu_seconds {
        Some(c) => format!("{c:>7.3} s CPU"),
        None => "    (no CPU time)".to_string(),
    };
    say(&format!(
        "{name:<34} {:>12} instr {:>13} cycles {:>7.3} s {cpu}  {:>7.1} MIPS  {:>6.1} Mcycles/s ({:.1}x real time)",
        f.instructions,
        f.cycles,
        f.seconds,
        f.mips(),
        f.cycles as f64 / f.basis() / 1e6,
        f.cycles as f64 / f.basis() / dvk::board::CPU_HZ as f64,
    ))
}

/// Prints a line on stdout; a closed or full stdout is an error, not a panic.
fn say(line: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .map_err(|e| anyhow::anyhow!("stdout: {}", dvk::files::io_text(&e)))
}

/// CPU time of the calling thread, in seconds (Linux: the first field of schedstat, ns).
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 / 1e9)
}

/// Measures `f`, wall-clock and thread CPU time.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let c0 = thread_cpu_seconds();
    let t = Instant::now();
    let r = f();
    let wall = t.elapsed().as_secs_f64();
    let cpu = c0.and_then(|c0| Some(thread_cpu_seconds()? - c0));
    (r, wall, cpu)
}

/// One loop workload: its code at 001000 and the registers it starts with.
struct Workload {
    name: &'static str,
    code: &'static [u16],
    per_iter: u64,
    regs: &'static [(usize, u16)],
}

// 1000: ADD R3,R2; SOB R0,1000; MOV #177777,R0; SOB R1,1000; HALT
const REG_LOOP: Workload = Workload {
    name: "(a) ADD R3,R2 / SOB",
    code: &[0o060302, 0o077002, 0o012700, 0o177777, 0o077105, 0o000000],
    per_iter: 2,
    regs: &[(3, 1)],
};
// 1000: ADD (R3),R2; MOV R2,(R4); SOB R0,1000; MOV #177777,R0; SOB R1,1000; HALT
const MEM_LOOP: Workload = Workload {
    name: "(b) ADD (R3),R2 / MOV R2,(R4) / SOB",
    code: &[
        0o061302, 0o010214, 0o077003, 0o012700, 0o177777, 0o077106, 0o000000,
    ],
    per_iter: 3,
    regs: &[(3, 0o2000), (4, 0o2002)],
};

/// The outer loop count (R1) for about `total` instructions: SOB counts 16 bits, so an
/// outer loop reloads R0, adding two instructions per 65535 iterations.
fn outer_count(w: &Workload, total: u64) -> u16 {
    (total / w.per_iter / 65535).clamp(1, 65535) as u16
}

/// Runs workload `w` on SIMH's pdp11 at `simh` with the same program, registers and loop
/// counts; `instructions` is the count our core executed for it.
fn simh_run(
    simh: &std::path::Path,
    w: &Workload,
    outer: u16,
    instructions: u64,
) -> Result<Figures> {
    use std::fmt::Write as _;
    let mut ini = String::new();
    for (i, word) in w.code.iter().enumerate() {
        writeln!(ini, "d {:o} {word:o}", 0o1000 + 2 * i)?;
    }
    for &(r, v) in w.regs {
        writeln!(ini, "d r{r} {v:o}")?;
    }
    writeln!(
        ini,
        "d r0 177777\nd r1 {outer:o}\nd psw 340\ngo 1000\ne r1\nq"
    )?;
    let dir = std::env::temp_dir().join(format!("dvk-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let script = dir.join("loop.ini");
    std::fs::write(&script, ini)?;
    // `times` in the shell reports the child's CPU time once it has ended.
    let t = Instant::now();
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("\"$0\" \"$1\" </dev/null; times")
        .arg(simh)
        .arg(&script)
        .output();
    let seconds = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let out = out.map_err(|e| anyhow::anyhow!("{}: cannot run: {e}", simh.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !text.contains("HALT instruction") {
        anyhow::bail!(
            "{}: SIMH did not reach the loop's HALT (is it SIMH's pdp11?): {}",
            simh.display(),
            text.lines()
                .chain(String::from_utf8_lossy(&out.stderr).lines())
                .take(6)
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    // The last line of `times`: the children's user and system time, "0m0.900s 0m0.008s".
    let cpu_seconds = text.lines().last().and_then(|l| {
        let secs = |f: &str| -> Option<f64> {
            let (m, s) = f.trim_end_matches('s').split_once('m')?;
            Some(m.parse::<f64>().ok()? * 60.0 + s.parse::<f64>().ok()?)
        };
        let mut it = l.split_whitespace();
        Some(secs(it.next()?)? + secs(it.next()?)?)
    });
    Ok(Figures {
        instructions,
        cycles: 0,
        seconds,
        cpu_seconds: cpu_seconds.filter(|&c| c > 0.0),
    })
}

fn report_simh(name: &str, ours: &Figures, simh: &Figures) -> Result<()> {
    let basis = simh.basis();
    say(&format!(
        "{:<34} {:>12} instr {:>13} {:>7.3} s {:>7.3} s CPU  {:>7.1} MIPS   ours/SIMH = {:.2}",
        format!("    SIMH {}", &name[..3]),
        simh.instructions,
        "",
        simh.seconds,
        basis,
        simh.mips(),
        ours.mips() / simh.mips(),
    ))
}

/// The best of the rounds' MIPS, ours and SIMH's (when compared), and the ratios.
fn report_best(name: &str, ours: &[f64], simh: &[f64]) -> Result<()> {
    let best = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let mut line = format!(
        "{name} best of {} rounds: ours {:.1} MIPS",
        ours.len(),
        best(ours)
    );
    if !simh.is_empty() {
        let mut ratios: Vec<f64> = ours.iter().zip(simh).map(|(o, s)| o / s).collect();
        ratios.sort_by(f64::total_cmp);
        let median = if ratios.len() % 2 == 1 {
            ratios[ratios.len() / 2]
        } else {
            (ratios[ratios.len() / 2 - 1] + ratios[ratios.len() / 2]) / 2.0
        };
        line += &format!(
            ", SIMH {:.1} MIPS, ours/SIMH = {:.2} (median of the rounds {median:.2})",
            best(simh),
            best(ours) / best(simh)
        );
    }
    say(&line)
}

/// Runs loop workload `w` for about `total` instructions on our core.
fn loop_bench(w: &Workload, total: u64) -> Figures {
    loop_bench_with(w, total, |m| m.run_until(u64::MAX))
}

/// [`loop_bench`] with the run done by `run`.
fn loop_bench_with(w: &Workload, total: u64, run: impl FnOnce(&mut Machine)) -> Figures {
    let image: Vec<u8> = w.code.iter().flat_map(|w| w.to_le_bytes()).collect();
    let mut m = Machine::with_program(&image, 0o1000, 0o1000, 0o340).expect("the loop fits in RAM");
    for &(r, v) in w.regs {
        m.cpu.r[r] = v;
    }
    m.cpu.r[1] = outer_count(w, total);
    m.cpu.r[0] = 65535;
    let ((), seconds, cpu_seconds) = timed(|| run(&mut m));
    Figures {
        instructions: m.cpu.instructions,
        cycles: m.cpu.cycles,
        seconds,
        cpu_seconds,
    }
}

/// Runs the benchmark.
pub fn main(args: BenchArgs) -> Result<()> {
    if let Some(simh) = &args.compare
        && !simh.is_file()
    {
        anyhow::bail!(
            "--compare {}: no such program (SIMH's pdp11: apt-get install simh)",
            simh.display()
        );
    }
    // A --testrom that cannot be read is found before the minutes of (a) and (b).
    if let Some(p) = &args.testrom {
        std::fs::File::open(p)
            .and_then(|f| match f.metadata()?.is_dir() {
                true => Err(std::io::Error::other("is a directory")),
                false => Ok(()),
            })
            .map_err(|e| anyhow::anyhow!("{}: {}", p.display(), dvk::files::io_text(&e)))?;
    }
    if cfg!(debug_assertions) {
        say("dvk bench: a debug build: figures are low (cargo run --release -- bench)")?;
    }
    let wanted = |c: char| args.only.as_ref().is_none_or(|o| o.contains(c));
    for (c, w) in [('a', &REG_LOOP), ('b', &MEM_LOOP)] {
        if !wanted(c) {
            continue;
        }
        let mut ours = Vec::new();
        let mut simhs = Vec::new();
        let rounds = args
            .rounds
            .unwrap_or(if args.compare.is_some() { 3 } else { 1 });
        for _ in 0..rounds {
            let f = loop_bench(w, args.instructions);
            report(w.name, &f)?;
            if let Some(simh) = &args.compare {
                let s = simh_run(simh, w, outer_count(w, args.instructions), f.instructions)?;
                report_simh(w.name, &f, &s)?;
                simhs.push(s.mips());
            }
            ours.push(f.mips());
        }
        if rounds > 1 {
            report_best(&format!("({c})"), &ours, &simhs)?;
        }
    }
    let rom = args.testrom.clone().or_else(|| {
        let p = PathBuf::from("../shared/testroms/791401.bin");
        p.exists().then_some(p)
    });
    match rom {
        _ if !wanted('c') => {}
        Some(path) => {
            let cfg = dvk::run::RunConfig {
                loads: vec![dvk::run::Load::Image(path, 0)],
                start: Some(0o200),
                on_halt: Some(dvk::run::OnHalt::Stop),
                ..Default::default()
            };
            let mut m = dvk::run::prepare(&cfg)?;
            let mut passes = 0;
            let mut seen = Vec::new();
            let ((), seconds, cpu_seconds) = timed(|| {
                while passes < args.passes && m.cpu.stop.is_none() {
                    m.run_for(1_000_000);
                    seen.extend(std::mem::take(&mut m.board.uart.output));
                    passes = seen.windows(8).filter(|w| w == b"k prohod").count();
                }
            });
            if let Some(stop) = m.cpu.stop {
                anyhow::bail!("791401 stopped after {passes} passes: {}", stop.describe());
            }
            let f = Figures {
                instructions: m.cpu.instructions,
                cycles: m.cpu.cycles,
                seconds,
                cpu_seconds,
            };
            report(&format!("(c) 791401, {passes} passes"), &f)?;
        }
        None => {
            say("(c) 791401: skipped, ../shared/testroms/791401.bin not found (--testrom FILE)")?
        }
    }
    if wanted('d') {
        say("(d) guest graphics kernel LINE (roms/gk), emulated cycles at 8 MHz:")?;
        say(crate::demo::gk_bench()?.trim_end())?;
    }
    if !wanted('e') {
        return Ok(());
    }
    let f = loop_bench_with(&REG_LOOP, args.instructions / 10, |m| {
        let mut dbg = dvk_debug::Debugger::new(dvk_debug::Symbols::new());
        let cmd = dvk_debug::parse("break 4000")
            .ok()
            .flatten()
            .expect("break 4000 parses");
        dbg.execute(m, &cmd).expect("a breakpoint can be set");
        while dbg.run_until(m, u64::MAX).is_none() {}
    });
    report("(e) (a) under a breakpoint", &f)
}
