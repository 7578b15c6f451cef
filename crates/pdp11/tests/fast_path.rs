//! The run loop's fast path against the general executor: random programs (weighted
//! towards the forms the fast path handles, with every addressing mode, SP and PC
//! operands, odd addresses, I/O-page addresses that bus-error or answer, traps and
//! reserved words mixed in; word and byte forms on R, (R) and #n among them) run once with
//! [`Cpu::run`] and once with [`Cpu::run_general`], with zero and with three wait states
//! per bus transfer; registers, PS, clock, instruction count, stop reason, memory and the
//! bus's transfer counts must agree.

mod common;

use common::TestBus;
use pdp11::{Bus, BusError, Cpu, HaltPolicy, IrqState};
use proptest::prelude::*;

/// [`TestBus`] with `W` wait states per transfer.
struct Waits<const W: u64>(TestBus);

impl<const W: u64> Bus for Waits<W> {
    const WAIT_STATES: u64 = W;
    fn read_word(&mut self, addr: u16, halt: bool, now: u64) -> Result<u16, BusError> {
        self.0.read_word(addr, halt, now)
    }
    fn read_byte(&mut self, addr: u16, halt: bool, now: u64) -> Result<u8, BusError> {
        self.0.read_byte(addr, halt, now)
    }
    fn write_word(&mut self, addr: u16, v: u16, halt: bool, now: u64) -> Result<(), BusError> {
        self.0.write_word(addr, v, halt, now)
    }
    fn write_byte(&mut self, addr: u16, v: u8, halt: bool, now: u64) -> Result<(), BusError> {
        self.0.write_byte(addr, v, halt, now)
    }
    fn irq_state(&self) -> IrqState {
        self.0.irq_state()
    }
    fn ack_irq(&mut self, vector: u16) {
        self.0.ack_irq(vector)
    }
    fn reset(&mut self, now: u64) {
        self.0.reset(now)
    }
    fn sel(&self) -> u16 {
        self.0.sel()
    }
    fn next_event(&self) -> u64 {
        self.0.next_event()
    }
}

/// Where the program starts.
const CODE: u16 = 0o10000;
/// Every trap vector points here, at a HALT (which stops the run).
const HANDLER: u16 = 0o700;

/// One instruction word, weighted towards the fast path's forms.
fn word() -> impl Strategy<Value = u16> {
    let double = (
        prop::sample::select(vec![
            1u16, 2, 3, 4, 5, 6, 0o11, 0o12, 0o13, 0o14, 0o15, 0o16,
        ]),
        0u16..0o10000,
    )
        .prop_map(|(op, low)| (op << 12) | low);
    let reg_double = (
        prop::sample::select(vec![1u16, 2, 3, 4, 5, 6, 0o16]),
        0u16..2,
        0u16..8,
        0u16..2,
        0u16..8,
    )
        .prop_map(|(op, sm, sr, dm, dr)| op << 12 | sm << 9 | sr << 6 | dm << 3 | dr);
    // Word and byte double-operand words whose operands are each in a mode without
    // deferral, on any register: R, (R), #n and the relative A are the fast path's
    // immediate and byte handlers, the other modes its general arm.
    let operand =
        || (prop::sample::select(vec![0u16, 1, 2, 4, 6]), 0u16..8).prop_map(|(m, r)| m << 3 | r);
    let simple_double = (
        prop::sample::select(vec![
            1u16, 2, 3, 4, 5, 6, 0o11, 0o12, 0o13, 0o14, 0o15, 0o16,
        ]),
        operand(),
        operand(),
    )
        .prop_map(|(op, ss, dd)| op << 12 | ss << 6 | dd);
    let single = (0o50u16..0o64, 0u16..0o100, any::<bool>())
        .prop_map(|(op, dd, byte)| (if byte { 0o100000 } else { 0 }) | op << 6 | dd);
    let branch = (0u16..16, any::<u8>()).prop_map(|(c, off)| {
        let base = [
            0o000400, 0o001000, 0o001400, 0o002000, 0o002400, 0o003000, 0o003400, 0o100000,
            0o100400, 0o101000, 0o101400, 0o102000, 0o102400, 0o103000, 0o103400, 0o000400,
        ][c as usize];
        base | off as u16
    });
    let control = prop_oneof![
        (0u16..8, 0u16..0o100).prop_map(|(r, dd)| 0o004000 | r << 6 | dd),
        (0u16..8).prop_map(|r| 0o000200 | r),
        (0u16..0o100).prop_map(|dd| 0o000100 | dd),
        (0u16..8, 0u16..0o100).prop_map(|(r, n)| 0o077000 | r << 6 | n),
        (0u16..0o40).prop_map(|c| 0o000240 | c),
        (0u16..0o100).prop_map(|n| 0o006400 | n),
        (0u16..0o100).prop_map(|dd| 0o106700 | dd),
        (0u16..0o100).prop_map(|dd| 0o074000 | dd),
        // SWAB and SXT: flags from a byte of the result, and N read back.
        (0u16..0o100).prop_map(|dd| 0o000300 | dd),
        (0u16..0o100).prop_map(|dd| 0o006700 | dd),
    ];
    prop_oneof![
        4 => double,
        3 => reg_double,
        2 => simple_double,
        3 => single,
        3 => branch,
        3 => control,
        1 => any::<u16>(),
    ]
}

/// A data word: mostly an even address in the data area, sometimes anything.
fn data() -> impl Strategy<Value = u16> {
    prop_oneof![
        6 => (0o2000u16..0o6000).prop_map(|a| a & !1),
        2 => 0o2000u16..0o6000,
        1 => any::<u16>(),
    ]
}

#[derive(Debug, Clone)]
struct Case {
    code: Vec<u16>,
    /// Words of the data area 2000-5776, and the registers R0-R5.
    fill: Vec<u16>,
    regs: [u16; 6],
    sp: u16,
    ps: u16,
    limit: u64,
    /// The I/O page answers (as RAM) instead of bus-erroring.
    open_io: bool,
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(word(), 1..48),
        prop::collection::vec(data(), 0o1000),
        prop::array::uniform6(data()),
        prop_oneof![Just(0o1000u16), 0o1000u16..0o2000, any::<u16>()],
        0u16..0o20,
        200u64..20_000,
        any::<bool>(),
    )
        .prop_map(|(code, fill, regs, sp, ps, limit, open_io)| Case {
            code,
            fill,
            regs,
            sp,
            ps,
            limit,
            open_io,
        })
}

fn machine(c: &Case) -> (Cpu, TestBus) {
    let mut bus = TestBus::new();
    bus.open_io = c.open_io;
    for v in (0..0o400).step_by(4) {
        bus.vector(v, HANDLER, 0o340);
    }
    bus.w(HANDLER, 0); // HALT
    for (i, &w) in c.fill.iter().enumerate() {
        bus.w(0o2000 + 2 * i as u16, w);
    }
    bus.code(CODE, &c.code);
    let mut cpu = Cpu::new();
    cpu.halt_policy = HaltPolicy::Stop;
    cpu.r[..6].copy_from_slice(&c.regs);
    cpu.r[6] = c.sp;
    cpu.start_user(CODE, c.ps);
    (cpu, bus)
}

/// Runs the case both ways on a bus with `W` wait states; returns what differs.
fn compare<const W: u64>(c: &Case) -> Result<(), String> {
    let (mut a, bus) = machine(c);
    let mut fast = Waits::<W>(bus);
    let (mut b, bus) = machine(c);
    let mut general = Waits::<W>(bus);
    // In slices, as the machine runs it (a batch ends at the next device event).
    let mut limit = 0;
    while limit < c.limit {
        limit = (limit + 997).min(c.limit);
        a.run(&mut fast, limit);
        b.run_general(&mut general, limit);
        let state = |cpu: &Cpu| {
            (
                cpu.r,
                cpu.ps,
                cpu.cycles,
                cpu.instructions,
                cpu.stop,
                cpu.waiting,
                cpu.attention(),
            )
        };
        if state(&a) != state(&b) {
            return Err(format!(
                "at limit {limit}: fast {:?}, general {:?}",
                state(&a),
                state(&b)
            ));
        }
        let (fa, ga) = (&fast.0, &general.0);
        if (fa.reads, fa.writes) != (ga.reads, ga.writes) {
            return Err(format!(
                "at limit {limit}: transfers fast {:?}, general {:?}",
                (fa.reads, fa.writes),
                (ga.reads, ga.writes)
            ));
        }
        if let Some(i) = (0..fa.user.len()).find(|&i| fa.user[i] != ga.user[i]) {
            return Err(format!("at limit {limit}: memory differs at {i:06o}"));
        }
        if a.stop.is_some() {
            break;
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn fast_path_matches_the_general_executor(c in case()) {
        prop_assert_eq!(compare::<0>(&c), Ok(()));
        prop_assert_eq!(compare::<3>(&c), Ok(()));
    }
}

/// The benchmark loops, which stay on the fast path throughout: the same state after
/// thousands of iterations (and the fast path does run them: no attention is raised).
#[test]
fn loops_agree() {
    for code in [
        &[0o060302u16, 0o077002, 0o000000][..],
        &[0o061302, 0o010214, 0o077003, 0o000000][..],
        // MOVB (R3),R2; CMPB #7,(R4); INCB R1; BICB R2,(R4); SOB R0: the byte handlers.
        &[
            0o111302, 0o122714, 0o000007, 0o105201, 0o140214, 0o077006, 0o000000,
        ][..],
    ] {
        let c = Case {
            code: code.to_vec(),
            fill: vec![0o1234; 0o1000],
            regs: [5000, 0, 0o2000, 0o2000, 0o2002, 0],
            sp: 0o1000,
            ps: 0,
            limit: 1_000_000,
            open_io: false,
        };
        assert_eq!(compare::<0>(&c), Ok(()));
        let (mut cpu, mut bus) = machine(&c);
        cpu.run(&mut bus, u64::MAX);
        assert_eq!(cpu.r[0], 0, "the loop ran to its end");
        assert!(cpu.stop.is_some(), "and stopped at its HALT");
    }
}

/// The decode table's fast-path handlers keep the executor's own fast forms: every word
/// whose `fast()` is set is a word `Fast::of` names, and no other.
#[test]
fn decode_table_keeps_the_executor_fast_forms() {
    let t = pdp11::decode::table();
    for w in 0..=u16::MAX {
        let e = t[w as usize];
        assert_eq!(e.fast(), pdp11::decode::Fast::of(e.op, w), "word {w:06o}");
    }
}
