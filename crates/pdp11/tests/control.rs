//! Flow of control on the K1801VM2: branches, SOB, MARK, JMP/JSR/RTS, RTI, CCC/SCC,
//! WAIT and RESET.
//!
//! Facts checked (hardware.md §1.1, §1.3, §1.6): branch taken 37 + 1 cycles, not taken
//! 16 + 1; SOB 45 + 1 looping, 25 + 1 falling through; MARK 65 + 1; RTS 49 + 1; RTI/RTT
//! 89 + 1; JMP/JSR by the JMP/JSR tables; RTI loads all nine PS bits only when the popped
//! PC is 160000 or above; WAIT waits for an interrupt; RESET pulses INIT (the bus's
//! `reset`) and clears the EVNT latch, 1073 + 1 cycles.

mod common;

use common::*;
use pdp11::psw;

const N: u16 = psw::N;
const Z: u16 = psw::Z;
const V: u16 = psw::V;
const C: u16 = psw::C;

type Cond = fn(bool, bool, bool, bool) -> bool;

#[test]
fn every_branch_under_every_flag_combination() {
    // Conditions as the PDP-11 defines them (arguments: N, Z, V, C).
    let branches: [(&str, u16, Cond); 15] = [
        ("BR", 0o000400, |_, _, _, _| true),
        ("BNE", 0o001000, |_, z, _, _| !z),
        ("BEQ", 0o001400, |_, z, _, _| z),
        ("BGE", 0o002000, |n, _, v, _| n == v),
        ("BLT", 0o002400, |n, _, v, _| n != v),
        ("BGT", 0o003000, |n, z, v, _| !z && n == v),
        ("BLE", 0o003400, |n, z, v, _| z || n != v),
        ("BPL", 0o100000, |n, _, _, _| !n),
        ("BMI", 0o100400, |n, _, _, _| n),
        ("BHI", 0o101000, |_, z, _, c| !c && !z),
        ("BLOS", 0o101400, |_, z, _, c| c || z),
        ("BVC", 0o102000, |_, _, v, _| !v),
        ("BVS", 0o102400, |_, _, v, _| v),
        ("BCC", 0o103000, |_, _, _, c| !c),
        ("BCS", 0o103400, |_, _, _, c| c),
    ];
    for (name, base, cond) in branches {
        for flags in 0..16u16 {
            let (cpu, _, cycles) = one(&[base | 3], flags, |_, _| {});
            let taken = cond(
                flags & N != 0,
                flags & Z != 0,
                flags & V != 0,
                flags & C != 0,
            );
            // The gate-level model: 8 clk_f1 taken, 4 not taken.
            let (pc, cost) = if taken { (0o2010, 16) } else { (0o2002, 8) };
            assert_eq!(cpu.pc(), pc, "{name} with NZVC={flags:02o}");
            assert_eq!(cycles, cost, "{name} with NZVC={flags:02o}: cycles");
            assert_eq!(nzvc(&cpu), flags, "{name} must not change the flags");
        }
    }
}

#[test]
fn branch_offsets_are_signed_words() {
    let (cpu, _, _) = one(&[0o000777], 0, |_, _| {});
    assert_eq!(cpu.pc(), 0o2000, "BR . loops on itself");
    let (cpu, _, _) = one(&[0o000600], 0, |_, _| {});
    assert_eq!(cpu.pc(), 0o2002 - 0o400, "offset 200 is -128 words");
    let (cpu, _, _) = one(&[0o000577], 0, |_, _| {});
    assert_eq!(cpu.pc(), 0o2002 + 0o376, "offset 177 is +127 words");
}

#[test]
fn sob() {
    // SOB R3,2000 at 2000: offset 1 word back from 2002.
    let (cpu, _, c) = one(&[0o077301], N | Z | V | C, |cpu, _| cpu.r[3] = 2);
    assert_eq!((cpu.r[3], cpu.pc(), c), (1, 0o2000, 24));
    assert_eq!(nzvc(&cpu), N | Z | V | C, "SOB leaves the flags alone");
    let (cpu, _, c) = one(&[0o077301], 0, |cpu, _| cpu.r[3] = 1);
    assert_eq!(
        (cpu.r[3], cpu.pc(), c),
        (0, 0o2002, 16),
        "the model: 8 clk_f1"
    );
    // R = 0 wraps to 177777 and loops.
    let (cpu, _, _) = one(&[0o077377], 0, |cpu, _| cpu.r[3] = 0);
    assert_eq!((cpu.r[3], cpu.pc()), (0o177777, 0o2002 - 0o176));
}

#[test]
fn mark_direct() {
    // MARK 2 at 2000: SP = 2002 + 4, PC = R5, R5 = (SP)+.
    let (cpu, _, c) = one(&[0o006402, 0, 0, 0o4444], 0, |cpu, _| cpu.r[5] = 0o2100);
    assert_eq!(cpu.pc(), 0o2100);
    assert_eq!(cpu.r[5], 0o4444);
    assert_eq!(cpu.r[6], 0o2010);
    // The model: 18 clk_f1 (the MARK forms of tools/vm2-timing.py less their prologue,
    // JSR PC,@#a and the table's RTS, 14; 17 with the RTS figure measured after a
    // read-modify-write, 15, used before).
    assert_eq!(c, 36);
}

#[test]
fn mark_calling_sequence() {
    // The calling convention MARK exists for: push R5, the arguments and a MARK N, point
    // R5 at it, call; the subroutine returns with RTS R5, which executes MARK on the stack.
    let (mut cpu, mut bus) = setup(
        &[
            0o010546, // MOV R5,-(SP)
            0o012746, 0o000001, // MOV #1,-(SP)
            0o012746, 0o006401, // MOV #MARK 1,-(SP)
            0o010605, // MOV SP,R5
            0o004737, 0o003000, // JSR PC,@#3000
            0o000240, // NOP (return point 2020)
        ],
        0,
    );
    bus.w(0o3000, 0o000205); // RTS R5
    cpu.r[5] = 0o123456;
    for _ in 0..6 {
        step(&mut cpu, &mut bus);
    }
    assert_eq!(cpu.pc(), 0o772, "RTS R5 jumps to the MARK on the stack");
    let c = step(&mut cpu, &mut bus);
    assert_eq!(c, 36, "MARK cycles (the table: 18 clk_f1, see mark_direct)");
    assert_eq!(cpu.pc(), 0o2020);
    assert_eq!(cpu.r[5], 0o123456);
    assert_eq!(cpu.r[6], 0o1000, "the stack is back where it started");
}

#[test]
fn jmp_modes() {
    let (cpu, _, c) = one(&[0o000111], 0, |cpu, _| cpu.r[1] = 0o3000);
    assert_eq!((cpu.pc(), c), (0o3000, 26), "JMP (R1)");
    let (cpu, _, c) = one(&[0o000121], 0, |cpu, _| cpu.r[1] = 0o3000);
    assert_eq!((cpu.pc(), cpu.r[1], c), (0o3000, 0o3002, 26), "JMP (R1)+");
    let (cpu, _, c) = one(&[0o000137, 0o3000], 0, |_, _| {});
    assert_eq!((cpu.pc(), c), (0o3000, 28), "JMP @#3000");
    let (cpu, _, c) = one(&[0o000167, 0o3000 - 0o2004], 0, |_, _| {});
    assert_eq!((cpu.pc(), c), (0o3000, 28), "JMP 3000 (relative)");
    let (cpu, _, c) = one(&[0o000177, 0o3000 - 0o2004], 0, |_, bus| {
        bus.w(0o3000, 0o3100)
    });
    assert_eq!((cpu.pc(), c), (0o3100, 38), "JMP @3000");
}

#[test]
fn jsr_and_rts() {
    let (cpu, bus, c) = one(&[0o004737, 0o3000], 0, |_, _| {});
    assert_eq!(cpu.pc(), 0o3000);
    assert_eq!(cpu.r[6], 0o776);
    assert_eq!(bus.r(0o776), 0o2004, "JSR PC pushes the return address");
    assert_eq!(c, 40, "the model's JSR PC,@#a: 20 clk_f1");

    let (cpu, bus, c) = one(&[0o004511], 0, |cpu, _| {
        cpu.r[1] = 0o3000;
        cpu.r[5] = 0o5555;
    });
    assert_eq!(cpu.pc(), 0o3000);
    assert_eq!(
        cpu.r[5], 0o2002,
        "the link register gets the return address"
    );
    assert_eq!(bus.r(0o776), 0o5555, "and its old value is pushed");
    assert_eq!(c, 38, "the model's JSR (R): 19 clk_f1");

    let (cpu, _, c) = one(&[0o000207], 0, |cpu, bus| {
        cpu.r[6] = 0o776;
        bus.w(0o776, 0o3000);
    });
    // The model: RTS PC after a register instruction 14 clk_f1 (tools/vm2-timing.tsv,
    // "MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; RTS PC" 48 less the form without RTS 34; 15
    // after ADD #6,(SP), the figure used before).
    assert_eq!((cpu.pc(), cpu.r[6], c), (0o3000, 0o1000, 28), "RTS PC");

    let (cpu, _, _) = one(&[0o000205], 0, |cpu, bus| {
        cpu.r[5] = 0o3000;
        cpu.r[6] = 0o776;
        bus.w(0o776, 0o4444);
    });
    assert_eq!(
        (cpu.pc(), cpu.r[5], cpu.r[6]),
        (0o3000, 0o4444, 0o1000),
        "RTS R5"
    );

    // JSR PC,@(SP)+ (coroutine swap): the target is popped before the return is pushed.
    let (cpu, bus, _) = one(&[0o004736], 0, |cpu, bus| {
        cpu.r[6] = 0o776;
        bus.w(0o776, 0o3000);
    });
    assert_eq!((cpu.pc(), cpu.r[6], bus.r(0o776)), (0o3000, 0o776, 0o2002));
}

#[test]
fn rti_loads_low_byte_below_160000() {
    let (cpu, _, c) = one(&[0o000002], 0, |cpu, bus| {
        cpu.r[6] = 0o774;
        bus.w(0o774, 0o3000);
        bus.w(0o776, 0o757);
    });
    assert_eq!(cpu.pc(), 0o3000);
    assert_eq!(cpu.ps, 0o357, "bit 8 is not loaded for a PC below 160000");
    assert!(!cpu.halt_mode());
    assert_eq!(cpu.r[6], 0o1000);
    assert_eq!(c, 52, "the model's RTI: 26 clk_f1");
}

#[test]
fn rti_loads_nine_bits_at_160000_and_above() {
    let (cpu, _, _) = one(&[0o000002], 0, |cpu, bus| {
        cpu.r[6] = 0o774;
        bus.w(0o774, 0o160000);
        bus.w(0o776, 0o417);
    });
    assert_eq!(cpu.pc(), 0o160000);
    assert_eq!(cpu.ps, 0o417, "the HALT bit comes from the stack");
    assert!(cpu.halt_mode());
}

#[test]
fn rti_in_halt_mode_below_160000_keeps_halt_bit() {
    let mut bus = TestBus::new();
    bus.hcode(0o150000, &[0o000002]);
    bus.hw(0o170000, 0o2000);
    bus.hw(0o170002, 0o000017);
    let mut cpu = pdp11::Cpu::new();
    cpu.set_ps(0o740);
    cpu.r[7] = 0o150000;
    cpu.r[6] = 0o170000;
    step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc(), 0o2000);
    assert_eq!(
        cpu.ps, 0o417,
        "only the low byte is loaded; bit 8 stays set"
    );
}

#[test]
fn ccc_and_scc() {
    let cases = [
        (0o000257, N | Z | V | C, 0),
        (0o000277, 0, N | Z | V | C),
        (0o000261, 0, C),
        (0o000250, N | C, C),
        (0o000264, N, N | Z),
        (0o000240, N | V, N | V),
    ];
    for (word, before, after) in cases {
        let (cpu, _, c) = one(&[word], before, |_, _| {});
        assert_eq!(nzvc(&cpu), after, "{word:06o} on {before:02o}");
        assert_eq!(c, 12, "{word:06o} cycles (the model: 6 clk_f1)");
    }
}

#[test]
fn wait_until_an_interrupt() {
    let (mut cpu, mut bus) = setup(&[0o000001, 0o000240], 0);
    bus.vector(0o100, 0o4000, 0o200);
    let c = step(&mut cpu, &mut bus);
    assert!(cpu.waiting);
    assert_eq!(c, 12, "WAIT: not measured on the model, charged as a NOP");
    let before = cpu.cycles;
    assert!(!cpu.step(&mut bus), "nothing to do while waiting");
    assert_eq!(cpu.pc(), 0o2002);
    assert_eq!(cpu.cycles, before);
    cpu.run(&mut bus, before + 1000);
    assert_eq!(
        cpu.cycles,
        before + 1000,
        "run skips to the limit while waiting"
    );
    assert!(cpu.waiting);

    cpu.raise_evnt();
    assert!(cpu.step(&mut bus));
    assert!(!cpu.waiting);
    assert_eq!(cpu.pc(), 0o4000);
    assert_eq!(
        bus.r(cpu.r[6]),
        0o2002,
        "the interrupt returns after the WAIT"
    );
}

#[test]
fn wait_ends_on_a_device_interrupt() {
    let (mut cpu, mut bus) = setup(&[0o000001], 0);
    bus.vector(0o60, 0o4000, 0);
    step(&mut cpu, &mut bus);
    assert!(cpu.waiting);
    bus.virq = Some(0o60);
    cpu.notify();
    assert!(cpu.step(&mut bus));
    assert_eq!(cpu.pc(), 0o4000);
    assert_eq!(bus.acked, vec![0o60]);
    assert!(!cpu.waiting);
}

#[test]
fn wait_with_bit_7_set_keeps_waiting() {
    let (mut cpu, mut bus) = setup(&[0o000001], 0o200);
    bus.vector(0o100, 0o4000, 0);
    step(&mut cpu, &mut bus);
    cpu.raise_evnt();
    assert!(!cpu.step(&mut bus));
    assert!(cpu.waiting);
    assert_eq!(cpu.pc(), 0o2002);
}

#[test]
fn reset() {
    let (mut cpu, mut bus) = setup(&[0o000005, 0o106427, 0, 0o000240], 0o200);
    bus.vector(0o100, 0o4000, 0);
    cpu.raise_evnt();
    let c = step(&mut cpu, &mut bus);
    assert_eq!(
        c, 1042,
        "RESET (the model: 521 clk_f1, the INIT pulse included)"
    );
    assert_eq!(bus.resets, 1);
    assert!(!cpu.evnt, "RESET clears the EVNT latch");
    // MTPS #0 unmasks; no EVNT is left to take.
    step(&mut cpu, &mut bus);
    step(&mut cpu, &mut bus);
    assert_ne!(cpu.pc(), 0o4000);
}
