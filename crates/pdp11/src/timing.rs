//! Instruction timing, measured on the K1801VM2 gate-level model.
//!
//! # What a cycle is
//!
//! One **cycle** is one period of the chip's CLC input clock: 8 MHz on the MS 1201.02
//! (`dvk::board::CPU_HZ`). Every figure the emulator prints (`Cpu::cycles`, the benchmark's
//! cycles per dot, emulated seconds) is in this unit. The gate-level model (the 1801BM1
//! replica in ../shared/vm2-model) counts `clk_f1` cycles, and f1 is the pin clock divided
//! by two (the replica's vm2_qbus.v), so one model cycle is [`CLC_PER_F1`] = 2 cycles here;
//! every table entry is doubled when the decode table is built.
//!
//! # Where the numbers come from
//!
//! `tools/vm2-timing.py` runs every form (each opcode group x source and destination mode,
//! PC modes included, branches taken and not taken, traps, RTI/RTT, the bus-error path)
//! on the model between console writes, once and twice, and takes the difference; it
//! writes [`crate::timing_vm2`] (clk_f1 cycles) from its measurements, and the programs it
//! ran (tests/data/vm2-forms.txt), so that `tests/vm2_timing.rs` replays them on this core
//! and checks every measured form within one clk_f1 cycle. MOV, CMP, ADD, MOVB, XOR, the
//! EIS group, CLR, TST, INC, MTPS, MFPS, SUB and the control forms are measured in every
//! mode; the other classes on a sample (source R, (R), @X(R), #n by destination R, (R),
//! @X(R); single-operand R, (R), @X(R)), and take the rest from the measured class with the same
//! bus transfers (`tools/vm2_table.py` SIBLING; the generated file says which). Every
//! sampled form agreed with its sibling; `vm2-timing.py measure double-bit ...` measures
//! the rest and the table step then uses the measured figures (SUB, measured in all 144
//! forms since, equals ADD in every one).
//!
//! # The chip and the board
//!
//! The model's RAM answers at once (RPLY 2 ns after DIN/DOUT): the tables are the chip alone,
//! with zero wait states. A board's memory stretches each bus transfer (each DIN or DOUT
//! answered by RPLY: an instruction fetch, an index word, a pointer, an operand read, an
//! operand write; a read-modify-write is two). [`crate::Cpu::bus_wait`] adds that many
//! cycles per transfer; the board says how many (`dvk::board::BUS_WAIT`).
//!
//! RESET (the INIT pulse included) and MARK are measured forms. WAIT is charged as a NOP
//! and its wake-up as the measured interrupt entry: the model's form "WAIT woken by the
//! console transmitter" (tools/vm2-timing.py, group `wait`) agrees with that within one
//! clk_f1 cycle. EVNT's entry is not measured (charged as the measured device interrupt
//! entry). The T-bit trap entry comes from the differential runs ([`TRACE_ENTRY`]).
//!
//! # HALT mode
//!
//! The model's own testbench stops at the HALT vector fetch; `tools/vm2-halt.py` runs the
//! model with a testbench of the project's (tools/vm2_halt_tb.v) that answers the HALT
//! address space (RAM at 140000-177777, the start-up register 140000 on the addressless
//! read), and measures, from the fetch of the instruction to the first fetch after it
//! (clk_f1): HALT in USER mode to HALT mode 33 ([`HALT_ENTRY`]); START 14, STEP 12; FIS to
//! HALT vector 010 42 ([`FIS_HALT_ENTRY`]), FIS to the USER trap 10 52
//! ([`FIS_TRAP_EXTRA`]); TST @#100000 in HALT mode to HALT vector 004 94
//! ([`HALT_BUS_ERROR`]); EMT with a push that gets no reply to HALT vector 174 169
//! ([`TRAP_PUSH_ERROR`]); RTI to a PC below 160000 (it stays in HALT mode) and the fetch
//! with no reply to HALT vector 174 179 ([`HALT_FETCH_ERROR`]); RSEL 9, RCPC RCPS WCPC WCPS
//! 4 each, MFUS and MTUS 10; EMT, IOT and BPT in HALT mode to their USER handler 43, a
//! USER trap's figure; the HALT line's entry 29 after the instruction it lets finish (the
//! core has no HALT input). `tests/vm2_halt.rs` replays the scenarios with the model's
//! output quoted. Not measured: HALT in HALT mode and power-up (charged as
//! [`HALT_ENTRY`]), 000030 (a NOP's figure).

use crate::decode::Op;
use crate::timing_vm2 as m;

/// CPU cycles (CLC periods) per model `clk_f1` cycle.
pub const CLC_PER_F1: u16 = 2;

/// Model cycles to CPU cycles.
#[inline]
const fn clc(f1: u8) -> u16 {
    f1 as u16 * CLC_PER_F1
}

/// Extra cycles of a taken conditional branch over a branch not taken.
pub const BRANCH_TAKEN_EXTRA: u16 = clc(m::BRANCH_TAKEN) - clc(m::BRANCH_NOT_TAKEN);
/// Cycles SOB saves when it falls through instead of looping.
pub const SOB_EXIT_SAVES: u16 = clc(m::SOB_LOOP) - clc(m::SOB_EXIT);
/// Trap entry: push PS and PC, read the vector. Charged for EMT, TRAP, IOT, a reserved
/// instruction, an illegal JMP/JSR mode, the T bit, EVNT and device interrupts.
pub const TRAP_ENTRY: u16 = clc(m::TRAP);
/// The T-bit trap entry, which has no instruction of its own: EMT's less the 4 clk_f1 of
/// a register instruction. Not measurable on the timing forms; the differential runs
/// (tools/vm2-diff.py, tests/vm2_diff.rs) show it: with EMT's figure every trace trap
/// came out 4 clk_f1 over the model.
pub const TRACE_ENTRY: u16 = clc(m::TRAP) - clc(4);
/// The T-bit trap taken right after an RTI that set T (RTT defers it by an instruction
/// and costs [`TRACE_ENTRY`]): 4 clk_f1 less again. From the differential runs: the
/// sequences with RTI to an instruction with T set came out 4 clk_f1 over the model;
/// the model, per program "push PS 20 and PC; RTI; INC R0" with the T handler BIC
/// #20,2(SP); RTI between two marks: 162 clk_f1 (RTT in its place: 166).
pub const TRACE_ENTRY_AFTER_RTI: u16 = TRACE_ENTRY - clc(4);
/// A device interrupt's entry (and EVNT's): measured on the model's console transmitter
/// interrupt, taken after MTPS #0.
pub const INTERRUPT_ENTRY: u16 = clc(m::INTERRUPT);
/// BPT's trap entry.
pub const BPT_ENTRY: u16 = clc(m::BPT);
/// What a bus error adds to the instruction that caused it before the trap entry: the
/// chip's reply timeout.
pub const BUS_TIMEOUT: u16 = clc(m::BUS_TIMEOUT);
/// Extra cycles per shift step of ASH ([`shift_steps`]).
pub const ASH_PER_SHIFT: u16 = clc(m::ASH_PER_SHIFT);
/// Extra cycles per shift step of ASHC ([`shift_steps`]).
pub const ASHC_PER_SHIFT: u16 = clc(m::ASHC_PER_SHIFT);
/// What DIV by 0 costs over a DIV that divides.
pub const DIV_BY_ZERO_EXTRA: u16 = clc(m::DIV_BY_ZERO_EXTRA);
/// DIV whose quotient does not fit (by a divisor other than 0): extra cycles (the model's
/// forms "DIV #2,R0" with and without overflow).
pub const DIV_OVERFLOW_EXTRA: u16 = clc(m::DIV_OVERFLOW_EXTRA);

/// The shift steps ASH and ASHC pay for a count field `n` (6 bits, two's complement): a
/// left shift by k costs k steps, a right shift by k costs k - 1 (the model: counts 77,
/// 70, 41 cost what left shifts by 0, 7 and 30 do).
#[inline]
pub const fn shift_steps(n: u16) -> u16 {
    let n = n & 0o77;
    if n & 0o40 != 0 { 0o100 - n - 1 } else { n }
}
/// RESET, measured on the model (the form "RESET" of tools/vm2-timing.py: 521 clk_f1 with
/// the INIT pulse; the figure kept before, UKNCBTL's 105 plus "ТО КМ1801ВМ2" p. 134's 968
/// CLC periods of INIT, was 1074).
pub const RESET: u16 = m::RESET * CLC_PER_F1;
/// The HALT instruction in USER mode with its HALT-mode entry (tools/vm2-halt.py, the
/// model with a testbench that answers the HALT space: 33 clk_f1 from the HALT's fetch to
/// the first fetch in HALT mode; charged as a trap entry before, 43). Also charged for the
/// entries not measured: HALT in HALT mode and power-up.
pub const HALT_ENTRY: u16 = clc(m::HALT);
/// FIS with start-up register bit 7 clear: the instruction and the HALT vector 010 entry
/// (42 clk_f1 on the model).
pub const FIS_HALT_ENTRY: u16 = clc(m::FIS_HALT);
/// FIS with start-up register bit 7 set takes the USER trap 10 as a reserved instruction
/// does, but 9 clk_f1 later (the model: 52 against EMT's 43); `fault` charges the trap
/// entry, the executor this extra.
pub const FIS_TRAP_EXTRA: u16 = clc(m::FIS_TRAP) - clc(m::TRAP);
/// A data access with no reply in HALT mode: the reply timeout and the HALT vector 004
/// entry, what the faulting instruction's own figure leaves (the model: TST @#100000 in
/// HALT mode 94 clk_f1, TST @#a 15).
pub const HALT_BUS_ERROR: u16 = clc(m::HALT_BUS_ERROR);
/// An instruction fetch with no reply in HALT mode: the model takes two timeouts and
/// enters through HALT vector 174, saving PC + 2 and the PS to CPC/CPS.
pub const HALT_FETCH_ERROR: u16 = clc(m::HALT_FETCH_ERROR);
/// A trap or interrupt whose push gets no reply (the double bus error): after the trap's
/// own figure, two timeouts and the HALT vector 174 entry (the model: EMT with SP at 140000,
/// 169 clk_f1, EMT 43).
pub const TRAP_PUSH_ERROR: u16 = clc(m::TRAP_PUSH_ERROR);

/// Index into the model tables for an addressing mode: 0-7 the register modes, 8-11 the PC
/// modes #n, @#a, X(PC) and @X(PC). PC with modes 0, 1, 4, 5 costs what any register does.
#[inline]
pub const fn mode_index(mode: u16, reg: u16) -> usize {
    if reg == 7 {
        match mode {
            2 => return 8,
            3 => return 9,
            6 => return 10,
            7 => return 11,
            _ => {}
        }
    }
    mode as usize
}

/// MUL, DIV, ASH, ASHC by source mode index `d` (PC itself as the source register costs
/// [`m::EIS_PC_SOURCE`] more, added by [`base_cost`]).
const fn eis(op: Op, d: usize) -> u16 {
    match op {
        Op::Mul => clc(m::MUL[d]),
        Op::Div => clc(m::DIV[d]),
        Op::Ash => clc(m::ASH[d]),
        _ => clc(m::ASHC[d]),
    }
}

/// The cycles of instruction word `w` (decoded as `op`) at zero wait states, before the
/// data-dependent extras the executor adds (taken branch, SOB, shift counts, faults).
pub fn base_cost(op: Op, w: u16) -> u16 {
    let s = mode_index((w >> 9) & 7, (w >> 6) & 7);
    let d = mode_index((w >> 3) & 7, w & 7);
    let double = |class: usize| clc(m::DOUBLE[class][s][d]);
    let single = |class: usize| clc(m::SINGLE[class][d]);
    use Op::*;
    match op {
        Mov => double(0),
        Cmp => double(1),
        Bit => double(2),
        Bic => double(3),
        Bis => double(4),
        Add => double(5),
        Movb => double(6),
        Cmpb => double(7),
        Bitb => double(8),
        Bicb => double(9),
        Bisb => double(10),
        Sub => double(11),
        Clr => single(0),
        Com => single(1),
        Inc => single(2),
        Dec => single(3),
        Neg => single(4),
        Adc => single(5),
        Sbc => single(6),
        Tst => single(7),
        Ror => single(8),
        Rol => single(9),
        Asr => single(10),
        Asl => single(11),
        Swab => single(12),
        Sxt => single(13),
        Mtps => single(14),
        Mfps => single(15),
        Clrb => single(16),
        Comb => single(17),
        Incb => single(18),
        Decb => single(19),
        Negb => single(20),
        Adcb => single(21),
        Sbcb => single(22),
        Tstb => single(23),
        Rorb => single(24),
        Rolb => single(25),
        Asrb => single(26),
        Aslb => single(27),
        Xor => clc(m::XOR[d]),
        Mul | Div | Ash | Ashc if w & 0o77 == 0o07 => eis(op, d) + clc(m::EIS_PC_SOURCE),
        Mul | Div | Ash | Ashc => eis(op, d),
        // Mode 0 is the illegal-mode trap: `fault` charges the trap entry.
        Jmp if d == 0 => 0,
        Jsr if d == 0 => 0,
        Jmp => clc(m::JMP[d]),
        Jsr => clc(m::JSR[d]),
        Sob => clc(m::SOB_LOOP),
        Br | Bne | Beq | Bge | Blt | Bgt | Ble | Bpl | Bmi | Bhi | Blos | Bvc | Bvs | Bcc | Bcs => {
            clc(m::BRANCH_NOT_TAKEN)
        }
        Rts => clc(m::RTS),
        Rti => clc(m::RTI),
        Rtt => clc(m::RTT),
        Mark => clc(m::MARK),
        Ccc => clc(m::NOP),
        // The trap instructions cost their trap entry, charged with it.
        Emt | Trap | Iot => TRAP_ENTRY,
        Bpt => BPT_ENTRY,
        Halt => HALT_ENTRY,
        // The executor charges FIS's HALT-mode entry, or `fault` the reserved trap.
        Fis => 0,
        Reset => RESET,
        // The HALT-mode instructions, measured in HALT mode (tools/vm2-halt.py); in USER
        // mode the executor takes their cost back and `fault` charges the reserved trap.
        Start => clc(m::START),
        Step => clc(m::STEP),
        Rsel => clc(m::RSEL),
        Rcpc | Rcps | Wcpc | Wcps => clc(m::CPC_ACCESS),
        Mfus | Mtus => clc(m::MFUS_MTUS),
        // Not measured: 000030 (HALT mode only) and WAIT (its wake-up is the interrupt
        // entry): a NOP's cost.
        Wait | Op30 => clc(m::NOP),
        // A reserved instruction costs its trap entry, charged by `fault`.
        Reserved => 0,
    }
}
