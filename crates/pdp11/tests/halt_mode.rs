//! The K1801VM2's HALT ("пультовый") mode.
//!
//! Facts checked (hardware.md §1.1, §1.2, §1.4, §1.6): HALT mode entry reads PC and PS
//! from `(SEL & 177400) | vector` in HALT space and loads all nine PS bits, keeping the
//! old PC/PS in CPC/CPS; HALT in USER mode enters through 170; FIS enters through 010
//! when SEL bit 7 is 0 and traps to 10 when it is 1; START/STEP return to CPC/CPS (STEP
//! skips the trace check once); RSEL, MFUS, MTUS, RCPC/RCPS/WCPC/WCPS; a bus error in
//! HALT mode enters through 004; `HaltPolicy::Stop` reports instead of entering; a HALT
//! vector that does not answer is `Stop::DeadHaltVector`. Cycle counts: HALT 156 + 1,
//! RCPC/RCPS/WCPC/WCPS 16 + 1, MFUS/MTUS MOV[0][2] + 1 = 35.

mod common;

use common::*;
use pdp11::{Cpu, HaltPolicy, Stop, psw};

/// A CPU in HALT mode at 150000 (HALT-space ROM area) running `code`, PS 740,
/// with CPC = 3000 and CPS = 17 as if it had entered from USER mode.
fn in_halt(code: &[u16]) -> (Cpu, TestBus) {
    let mut bus = TestBus::new();
    bus.hcode(0o150000, code);
    let mut cpu = Cpu::new();
    cpu.set_ps(0o740);
    cpu.r[7] = 0o150000;
    cpu.r[6] = 0o170000;
    cpu.cpc = 0o3000;
    cpu.cps = 0o17;
    (cpu, bus)
}

#[test]
fn halt_instruction_enters_through_170() {
    for sel in [0o140001, 0o160000, 0o177400] {
        let (mut cpu, mut bus) = setup(&[0o000000], 0o357 & !psw::T);
        bus.sel = sel;
        bus.halt_vector(0o170, 0o150000, 0o757);
        let c = step(&mut cpu, &mut bus);
        assert!(cpu.halt_mode(), "SEL {sel:06o}");
        assert_eq!(
            cpu.pc(),
            0o150000,
            "SEL {sel:06o}: PC from (SEL & 177400) | 170"
        );
        assert_eq!(
            cpu.ps, 0o757,
            "SEL {sel:06o}: all nine PS bits from the vector"
        );
        assert_eq!(cpu.cpc, 0o2002, "CPC = the PC after HALT");
        assert_eq!(cpu.cps, 0o357 & !psw::T, "CPS = the old PS");
        assert_eq!(cpu.r[6], 0o1000, "nothing is pushed");
        // The model (tools/vm2-halt.py, scenario "HALT, START"): 33 clk_f1 from the HALT's
        // fetch to the first fetch in HALT mode.
        assert_eq!(c, 66, "HALT and its HALT-mode entry: 33 clk_f1");
    }
}

#[test]
fn start_returns_to_cpc_cps() {
    let (mut cpu, mut bus) = setup(&[0o000000, 0o000240], 0o13);
    bus.halt_vector(0o170, 0o150000, 0o740);
    bus.hcode(0o150000, &[0o000010]); // START
    step(&mut cpu, &mut bus);
    assert!(cpu.halt_mode());
    step(&mut cpu, &mut bus);
    assert!(!cpu.halt_mode());
    assert_eq!(cpu.pc(), 0o2002);
    assert_eq!(cpu.ps, 0o13);
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o2004, "the USER program goes on");
}

#[test]
fn start_with_t_in_cps_traps_at_once_step_runs_one_instruction() {
    // START loads CPS like RTI: with T set, the trace trap comes before any instruction.
    let (mut cpu, mut bus) = in_halt(&[0o000010]);
    bus.code(0o3000, &[0o000240]);
    bus.vector(0o14, 0o4000, 0);
    cpu.cps = psw::T;
    cpu.r[6] = 0o1000;
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o3000);
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o4000);
    assert_eq!(bus.r(cpu.r[6]), 0o3000);

    // STEP: the instruction at CPC runs first, then the trap.
    let (mut cpu, mut bus) = in_halt(&[0o000014]);
    bus.code(0o3000, &[0o000240]);
    bus.vector(0o14, 0o4000, 0);
    cpu.cps = psw::T;
    cpu.r[6] = 0o1000;
    step(&mut cpu, &mut bus);
    assert!(!cpu.halt_mode());
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o3002);
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o4000);
    assert_eq!(bus.r(cpu.r[6]), 0o3002);
}

#[test]
fn step_skips_the_interrupt_check_once() {
    let (mut cpu, mut bus) = in_halt(&[0o000014]);
    bus.code(0o3000, &[0o000240, 0o000240]);
    bus.vector(0o100, 0o4000, 0);
    cpu.cps = 0;
    cpu.r[6] = 0o1000;
    cpu.raise_evnt();
    step(&mut cpu, &mut bus);
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o3002, "one instruction runs before the EVNT");
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o4000);
}

#[test]
fn fis_enters_halt_mode_through_010_or_traps_to_10() {
    for word in [0o075000, 0o075012, 0o075025, 0o075037] {
        let (mut cpu, mut bus) = setup(&[word], 0o4);
        bus.halt_vector(0o010, 0o151000, 0o740);
        let c = step(&mut cpu, &mut bus);
        assert!(cpu.halt_mode(), "{word:06o} with SEL bit 7 = 0");
        assert_eq!(cpu.pc(), 0o151000);
        assert_eq!((cpu.cpc, cpu.cps), (0o2002, 0o4));
        // The model (tools/vm2-halt.py, "FIS to HALT mode"): 42 clk_f1.
        assert_eq!(c, 84, "FIS to HALT vector 010: 42 clk_f1");

        let (mut cpu, mut bus) = setup(&[word], 0o4);
        bus.sel = 0o140201;
        bus.vector(0o10, 0o4000, 0);
        let c = step(&mut cpu, &mut bus);
        assert!(!cpu.halt_mode(), "{word:06o} with SEL bit 7 = 1");
        assert_eq!(cpu.pc(), 0o4000);
        assert_eq!(bus.r(cpu.r[6]), 0o2002);
        // The model (tools/vm2-halt.py, "FIS to trap 10"): 52 clk_f1, 9 over EMT's trap.
        assert_eq!(c, 104, "FIS to the USER trap 10: 52 clk_f1");
    }
}

#[test]
fn rsel_reads_the_startup_register() {
    let (mut cpu, mut bus) = in_halt(&[0o000020]);
    bus.sel = 0o140123;
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.r[0], 0o140123);
    assert!(cpu.halt_mode());
}

#[test]
fn mfus_and_mtus_reach_user_space() {
    let (mut cpu, mut bus) = in_halt(&[0o000021]);
    bus.w(0o3000, 0o1234);
    cpu.r[5] = 0o3000;
    let c = step(&mut cpu, &mut bus);
    assert_eq!(
        (cpu.r[0], cpu.r[5], c),
        (0o1234, 0o3002, 20),
        "MFUS: R0 <- user(R5)+"
    );

    let (mut cpu, mut bus) = in_halt(&[0o000031]);
    cpu.r[0] = 0o4321;
    cpu.r[5] = 0o3002;
    let c = step(&mut cpu, &mut bus);
    assert_eq!(bus.r(0o3000), 0o4321, "MTUS: user -(R5) <- R0");
    assert_eq!(
        (cpu.r[5], c),
        (0o3000, 20),
        "MTUS: charged as the model's MOV R,(R)+"
    );
    assert_eq!(bus.hr(0o170000), 0, "HALT space untouched");

    // A USER address that does not answer is a bus error in HALT mode: HALT vector 4.
    let (mut cpu, mut bus) = in_halt(&[0o000021]);
    bus.halt_vector(0o004, 0o152000, 0o740);
    cpu.r[5] = 0o170000;
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o152000);
}

#[test]
fn copy_registers() {
    let run = |word: u16, r0: u16| {
        let (mut cpu, mut bus) = in_halt(&[word]);
        cpu.r[0] = r0;
        let c = step(&mut cpu, &mut bus);
        (cpu, c)
    };
    // The model: 4 clk_f1 each (tools/vm2-halt.py, "HALT-mode forms"; a NOP's 6 before).
    let (cpu, c) = run(0o000022, 0);
    assert_eq!((cpu.r[0], c), (0o3000, 8), "RCPC");
    let (cpu, c) = run(0o000024, 0);
    assert_eq!((cpu.r[0], c), (0o17, 8), "RCPS");
    let (cpu, c) = run(0o000032, 0o4444);
    assert_eq!((cpu.cpc, c), (0o4444, 8), "WCPC");
    let (cpu, c) = run(0o000034, 0o1357);
    assert_eq!((cpu.cps, c), (0o357, 8), "WCPS keeps nine bits");
}

#[test]
fn mtps_in_halt_mode_can_set_t() {
    let (mut cpu, mut bus) = in_halt(&[0o106427, 0o000020]);
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.ps, 0o420);
    assert!(cpu.halt_mode(), "MTPS does not touch bit 8");
}

#[test]
fn bus_error_in_halt_mode_enters_through_004() {
    let (mut cpu, mut bus) = in_halt(&[0o013700, 0o100000]);
    bus.halt_vector(0o004, 0o152000, 0o741);
    let c = step(&mut cpu, &mut bus);
    assert!(cpu.halt_mode());
    assert_eq!(cpu.pc(), 0o152000);
    assert_eq!(cpu.ps, 0o741);
    assert_eq!(
        (cpu.cpc, cpu.cps),
        (0o3000, 0o17),
        "CPC/CPS keep the USER state"
    );
    assert_eq!(cpu.r[6], 0o170000, "nothing is pushed");
    // The model (tools/vm2-halt.py, "bus error in HALT mode"): TST @#100000 in HALT mode
    // 94 clk_f1 to the vector 004 handler's first fetch; MOV @#a,R costs what TST @#a
    // does (15).
    assert_eq!(c, 188);
}

#[test]
fn halt_policy_stop_reports_instead_of_entering() {
    let (mut cpu, mut bus) = setup(&[0o000000], 0o4);
    cpu.halt_policy = HaltPolicy::Stop;
    bus.halt_vector(0o170, 0o150000, 0o740);
    step(&mut cpu, &mut bus);
    assert_eq!(
        cpu.stop,
        Some(Stop::HaltMode {
            vector: 0o170,
            pc: 0o2002
        })
    );
    assert!(!cpu.halt_mode());
    assert_eq!(cpu.pc(), 0o2002);
    cpu.raise_evnt();
    bus.vector(0o100, 0o4000, 0);
    assert!(!cpu.step(&mut bus), "a stopped CPU does not step");
    assert_eq!(cpu.pc(), 0o2002, "nor take an interrupt");
    assert!(cpu.evnt);
    assert!(cpu.stop.unwrap().describe().contains("HALT instruction"));

    let (mut cpu, mut bus) = setup(&[0o075000], 0);
    cpu.halt_policy = HaltPolicy::Stop;
    step(&mut cpu, &mut bus);
    assert_eq!(
        cpu.stop,
        Some(Stop::HaltMode {
            vector: 0o010,
            pc: 0o2002
        })
    );
}

#[test]
fn dead_halt_vector_stops() {
    let (mut cpu, mut bus) = setup(&[0o000000], 0);
    bus.sel = 0o100000; // HALT space answers only from 140000 up
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.stop, Some(Stop::DeadHaltVector { addr: 0o100170 }));
    assert!(cpu.stop.unwrap().describe().contains("100170"));
    let before = cpu.cycles;
    cpu.run(&mut bus, before + 1000);
    assert_eq!(cpu.cycles, before, "run does nothing while stopped");
}

#[test]
fn power_up_enters_through_000() {
    let mut bus = TestBus::new();
    bus.halt_vector(0o000, 0o140300, 0o740);
    let mut cpu = Cpu::new();
    cpu.power_up(&mut bus);
    assert!(cpu.halt_mode());
    assert_eq!((cpu.pc(), cpu.ps), (0o140300, 0o740));
}

/// An interrupt taken in HALT mode once the HALT-mode code clears PS bit 7: the frame is
/// the current PC and the whole PS, on the USER stack in USER space; the vector comes from
/// USER space; the handler runs in USER mode; CPC/CPS stay; an RTI to a PC in HALT RAM
/// (160000 and up) restores the HALT bit. The 1801VM2 gate-level model's answer, run
/// quoted in tests/guest/haltmode.mac: after MTPS #0 at 001044 it pushed 000400 and 001050.
#[test]
fn interrupt_in_halt_mode_pushes_the_halt_mode_pc_and_ps() {
    let mut bus = TestBus::new();
    // HALT RAM: MTPS #0, NOP.
    bus.hcode(0o170010, &[0o106427, 0o000000, 0o000240]);
    bus.vector(0o64, 0o4000, 0o340);
    bus.code(0o4000, &[0o000002]); // RTI
    let mut cpu = Cpu::new();
    cpu.set_ps(0o740);
    cpu.r[7] = 0o170010;
    cpu.r[6] = 0o1000;
    cpu.cpc = 0o3000;
    cpu.cps = 0o17;
    bus.virq = Some(0o64);
    step(&mut cpu, &mut bus); // MTPS #0
    assert_eq!(cpu.ps, 0o400, "MTPS in HALT mode keeps the HALT bit");
    step(&mut cpu, &mut bus); // the interrupt
    assert_eq!(bus.acked, vec![0o64]);
    assert!(!cpu.halt_mode(), "the handler runs in USER mode");
    assert_eq!(cpu.pc(), 0o4000, "the vector is read in USER space");
    assert_eq!(cpu.ps, 0o340);
    assert_eq!(cpu.r[6], 0o774);
    assert_eq!(bus.r(0o774), 0o170014, "the HALT-mode PC after the MTPS");
    assert_eq!(bus.r(0o776), 0o400, "the whole PS, HALT bit included");
    assert_eq!(
        (cpu.cpc, cpu.cps),
        (0o3000, 0o17),
        "CPC and CPS are left alone"
    );
    step(&mut cpu, &mut bus); // RTI
    assert!(cpu.halt_mode(), "RTI to 170014 reloads the HALT bit");
    assert_eq!((cpu.pc(), cpu.ps, cpu.r[6]), (0o170014, 0o400, 0o1000));
}
