//! HALT-mode entry and exit against the K1801VM2 gate-level model.
//!
//! `tests/data/vm2-halt.txt` (written by `tools/vm2-halt.py measure`) holds scenarios run on
//! the model with the project's testbench tools/vm2_halt_tb.v, which answers the HALT
//! address space: per scenario the start-up register, the memory before the run and the
//! model's output lines ("MARK V cyc=N" for a USER write of 177714, "HMARK V cyc=N" for a
//! HALT-space one, "END cyc=N" for the write of 177676 that ends the run). This test
//! runs the same memory on the core from power-up (HALT vector 000 at the start-up
//! register's base) with a bus laid out as the testbench ([`HaltBus`]) and zero wait
//! states, and requires the same lines with the same values, each interval between two
//! consecutive lines within one `clk_f1` cycle of the model's.
//!
//! The scenario "HALT line" is skipped: the core has no HALT line input (no DVK board
//! drives one); the model's figure is in tools/vm2-halt.tsv.

use pdp11::{Bus, BusError, Cpu, IrqState, timing};

const RECORD: &str = include_str!("data/vm2-halt.txt");

/// The testbench's memory: USER RAM 000000-037777 and the registers 177560, 177564,
/// 177566 (console), 177714 (mark), 177710 (the HALT line), 177676 (end); HALT RAM
/// 140000-177777 with 177714 and 177676 as registers; no reply anywhere else.
struct HaltBus {
    user: Vec<u16>,
    halt: Vec<u16>,
    sel: u16,
    /// (HALT space, value, CPU cycle) of every mark and of the end write.
    log: Vec<(bool, u16, u64)>,
    end: Option<u64>,
}

impl HaltBus {
    fn reg(halt: bool, addr: u16) -> bool {
        if halt {
            matches!(addr, 0o177714 | 0o177676)
        } else {
            matches!(
                addr,
                0o177560 | 0o177564 | 0o177566 | 0o177714 | 0o177710 | 0o177676
            )
        }
    }

    /// The RAM word index for `addr` in the space, or a bus error.
    fn slot(&self, halt: bool, addr: u16) -> Result<Option<usize>, BusError> {
        let a = addr & !1;
        if Self::reg(halt, a) {
            Ok(None)
        } else if halt && a >= 0o140000 {
            Ok(Some(((a - 0o140000) / 2) as usize))
        } else if !halt && a < 0o40000 {
            Ok(Some((a / 2) as usize))
        } else {
            Err(BusError { addr })
        }
    }

    fn mem(&mut self, halt: bool) -> &mut Vec<u16> {
        if halt { &mut self.halt } else { &mut self.user }
    }

    fn write_reg(&mut self, halt: bool, addr: u16, v: u16, now: u64) {
        match addr {
            0o177714 => self.log.push((halt, v, now)),
            0o177676 => {
                // The model's END line does not say the space (nor the value).
                self.log.push((false, 0, now));
                self.end = Some(now);
            }
            _ => {}
        }
    }

    fn read_reg(addr: u16) -> u16 {
        match addr {
            0o177560 => 0o200,
            0o177564 => 0o200,
            _ => 0,
        }
    }
}

impl Bus for HaltBus {
    fn read_word(&mut self, addr: u16, halt: bool, _now: u64) -> Result<u16, BusError> {
        Ok(match self.slot(halt, addr)? {
            Some(i) => self.mem(halt)[i],
            None => Self::read_reg(addr & !1),
        })
    }
    fn read_byte(&mut self, addr: u16, halt: bool, now: u64) -> Result<u8, BusError> {
        let w = self.read_word(addr, halt, now)?;
        Ok((w >> (8 * (addr & 1))) as u8)
    }
    fn write_word(&mut self, addr: u16, v: u16, halt: bool, now: u64) -> Result<(), BusError> {
        match self.slot(halt, addr)? {
            Some(i) => self.mem(halt)[i] = v,
            None => self.write_reg(halt, addr & !1, v, now),
        }
        Ok(())
    }
    fn write_byte(&mut self, addr: u16, v: u8, halt: bool, now: u64) -> Result<(), BusError> {
        match self.slot(halt, addr)? {
            Some(i) => {
                let w = &mut self.mem(halt)[i];
                *w = if addr & 1 != 0 {
                    (*w & 0o377) | (v as u16) << 8
                } else {
                    (*w & 0o177400) | v as u16
                };
            }
            None => self.write_reg(halt, addr & !1, v as u16, now),
        }
        Ok(())
    }
    fn irq_state(&self) -> IrqState {
        IrqState::default()
    }
    fn ack_irq(&mut self, _vector: u16) {}
    fn reset(&mut self, _now: u64) {}
    fn sel(&self) -> u16 {
        self.sel
    }
    fn next_event(&self) -> u64 {
        u64::MAX
    }
}

/// One scenario of the record.
#[derive(Default)]
struct Scenario {
    name: String,
    sel: u16,
    user: Vec<(u16, Vec<u16>)>,
    halt: Vec<(u16, Vec<u16>)>,
    /// (HALT space, value, clk_f1 cycle); the END line has value 0 and space false.
    model: Vec<(bool, u16, i64)>,
    figures: Vec<(String, i64)>,
}

fn octal(s: &str) -> u16 {
    u16::from_str_radix(s, 8).unwrap_or_else(|e| panic!("vm2-halt.txt: {s:?}: {e}"))
}

fn words(rest: &str) -> (u16, Vec<u16>) {
    let mut it = rest.split_whitespace().map(octal);
    let addr = it.next().expect("an address");
    (addr, it.collect())
}

fn cycle(s: &str) -> i64 {
    let c = s.rsplit_once("cyc=").expect("cyc=").1;
    c.trim()
        .parse()
        .unwrap_or_else(|e| panic!("vm2-halt.txt: {s:?}: {e}"))
}

fn parse() -> Vec<Scenario> {
    let mut out: Vec<Scenario> = Vec::new();
    for line in RECORD.lines() {
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        let (key, rest) = line.split_once(' ').expect("a keyword and its data");
        if key == "scenario" {
            out.push(Scenario {
                name: rest.to_string(),
                ..Default::default()
            });
            continue;
        }
        let s = out.last_mut().expect("a scenario line first");
        match key {
            "sel" => s.sel = octal(rest),
            "user" => s.user.push(words(rest)),
            "halt" => s.halt.push(words(rest)),
            "model" => {
                let (kind, tail) = rest.split_once(' ').expect("a model line");
                match kind {
                    "MARK" | "HMARK" => {
                        let v = octal(tail.split_whitespace().next().expect("a value"));
                        s.model.push((kind == "HMARK", v, cycle(tail)));
                    }
                    "END" => s.model.push((false, 0, cycle(tail))),
                    _ => panic!("vm2-halt.txt: model line {rest:?}"),
                }
            }
            "figure" => {
                let (name, f1) = rest.split_once('\t').expect("figure NAME\\tF1");
                s.figures
                    .push((name.to_string(), f1.parse().expect("clk_f1")));
            }
            _ => panic!("vm2-halt.txt: unknown line {line:?}"),
        }
    }
    out
}

/// The core's lines for the scenario, in clk_f1 cycles.
fn run_core(s: &Scenario) -> Vec<(bool, u16, i64)> {
    let mut bus = HaltBus {
        user: vec![0; 0o20000],
        halt: vec![0; 0o20000],
        sel: s.sel,
        log: Vec::new(),
        end: None,
    };
    for (space, base, runs) in [(false, 0u16, &s.user), (true, 0o140000, &s.halt)] {
        for (addr, ws) in runs {
            for (i, &w) in ws.iter().enumerate() {
                let at = ((addr - base) / 2) as usize + i;
                if space {
                    bus.halt[at] = w;
                } else {
                    bus.user[at] = w;
                }
            }
        }
    }
    let mut cpu = Cpu::new();
    cpu.power_up(&mut bus);
    let mut n = 0;
    while bus.end.is_none() && cpu.stop.is_none() && n < 100_000 {
        cpu.step(&mut bus);
        n += 1;
    }
    assert!(
        bus.end.is_some(),
        "{}: the core did not reach the end ({:?}, {} lines)",
        s.name,
        cpu.stop,
        bus.log.len()
    );
    bus.log
        .iter()
        .map(|&(h, v, c)| (h, v, (c / timing::CLC_PER_F1 as u64) as i64))
        .collect()
}

#[test]
fn halt_mode_scenarios_agree_with_the_model() {
    let scenarios = parse();
    assert!(
        scenarios.len() >= 8,
        "vm2-halt.txt holds {}",
        scenarios.len()
    );
    let mut bad = Vec::new();
    let mut intervals = 0;
    for s in scenarios.iter().filter(|s| s.name != "HALT line") {
        let core = run_core(s);
        let values = |l: &[(bool, u16, i64)]| l.iter().map(|&(h, v, _)| (h, v)).collect::<Vec<_>>();
        assert_eq!(values(&core), values(&s.model), "{}: the lines", s.name);
        for i in 1..core.len() {
            let dm = s.model[i].2 - s.model[i - 1].2;
            let dc = core[i].2 - core[i - 1].2;
            intervals += 1;
            if (dm - dc).abs() > 1 {
                bad.push(format!(
                    "{}: line {i}: model {dm} clk_f1, core {dc}",
                    s.name
                ));
            }
        }
    }
    assert!(intervals > 40, "{intervals} intervals compared");
    assert!(
        bad.is_empty(),
        "{} intervals differ by more than one clk_f1:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// The figures the tool derived are the differences of the model's own lines (a check
/// of the record, so that a hand edit of either shows).
#[test]
fn the_recorded_figures_follow_from_the_model_lines() {
    let scenarios = parse();
    let start = scenarios
        .iter()
        .find(|s| s.name == "HALT, START")
        .expect("HALT, START");
    let iv = |i: usize| start.model[i + 1].2 - start.model[i].2;
    let fig = |n: &str| start.figures.iter().find(|f| f.0 == n).expect(n).1;
    assert_eq!(fig("HALT"), iv(1) - iv(0));
    assert_eq!(fig("START"), iv(2) - iv(0));
}
