//! CPU state, the run loop, traps, interrupts and HALT-mode entry.
//!
//! Facts relied on (hardware.md §1.2-1.4, after UKNCBTL's Processor.cpp):
//! - PS bit 8 (0400) is the HALT-mode flag; HALT mode has its own address space.
//! - HALT-mode entry reads the new PC/PS from `(SEL & 177400) | vector` in HALT space and
//!   loads all nine PS bits; the old PC/PS are kept in CPC/CPS, not pushed.
//! - USER-mode traps push PS then PC and load PC and the PS low byte from the vector.
//!   A trap or interrupt taken while in HALT mode (an interrupt when the HALT-mode code has
//!   cleared PS bit 7) does the same with the current PC and the whole nine-bit PS: the
//!   frame goes to the USER stack (USER space), the vector is read from USER space, the
//!   handler runs in USER mode, and CPC/CPS are left alone. Its RTI pops a PC of 160000 or
//!   above (HALT RAM) and so reloads the HALT bit, back into the HALT-mode code. This is
//!   what the 1801VM2 gate-level model does (../shared/vm2-model; the run is quoted in
//!   tests/guest/haltmode.mac); ROM 279 relies on it while its FIS emulator runs with the
//!   user's priority. The trap instructions (EMT, TRAP, IOT, BPT) in HALT mode differ: the
//!   model pushes CPC and CPS, so the USER handler's RTI goes back to USER mode where
//!   HALT mode was entered (tools/vm2-halt.py, tests/vm2_halt.rs).
//! - Service order at an instruction boundary: bus error, illegal JMP/JSR mode, reserved
//!   instruction (these are taken at once, inside the failing instruction), then the T bit,
//!   then the EVNT line, then device interrupts (VIRQ). Trap instructions (BPT, IOT, EMT,
//!   TRAP, HALT, FIS) are taken at once as well, which gives the same order.
//! - Only PS bit 7 masks EVNT and VIRQ; priority bits 5-6 do not.
//! - A bus error raised before the next successful instruction fetch after another bus
//!   error, or one raised while pushing a trap frame, is a double bus error: HALT vector 174.
//!   So is an instruction fetch with no reply in HALT mode, which also saves PC and PS in
//!   CPC/CPS (the gate-level model, tools/vm2-halt.py; [`Cpu::fetch_fault`]).
//! - STEP, and an RTT whose popped PS has T, skip the trap and interrupt check before the
//!   next instruction (UKNCBTL's `m_stepmode`).
//!
//! - Inputs: the EVNT pin (vector 100, the VM2's own, latched on the pulse, cleared when
//!   taken or by RESET) and VIRQ (the bus's request line; the device nearest the CPU on
//!   the acknowledge chain gives its vector). Both arrive through [`Bus::irq_state`]; the
//!   order among devices is the bus's business (the board's line table).
//!
//! The run loop never polls devices per instruction. The CPU re-reads the bus's interrupt
//! state only when something may have changed it: an access to the I/O page (160000 and
//! up in USER space), a PS change, a trap, or the machine telling it ([`Cpu::notify`]).

use crate::timing;

/// PS bits.
pub mod psw {
    /// Carry.
    pub const C: u16 = 0o1;
    /// Overflow.
    pub const V: u16 = 0o2;
    /// Zero.
    pub const Z: u16 = 0o4;
    /// Negative.
    pub const N: u16 = 0o10;
    /// Trace trap.
    pub const T: u16 = 0o20;
    /// Bit 7: masks the EVNT line and device interrupts.
    pub const MASK: u16 = 0o200;
    /// HALT mode.
    pub const HALT: u16 = 0o400;
}

/// No device answered the bus cycle (no RPLY).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("bus error: no reply at {addr:06o}")]
pub struct BusError {
    /// The address of the failed cycle.
    pub addr: u16,
}

/// The VM2's interrupt inputs as the bus drives them: its own EVNT pin and the bus's
/// VIRQ line with the vector the requesting device would give in the acknowledge cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IrqState {
    /// An EVNT pulse arrived that the CPU has not latched yet. The CPU latches it (its
    /// [`Cpu::evnt`] request) and tells the bus with [`Bus::latch_evnt`].
    pub evnt: bool,
    /// The vector of the device request nearest the CPU on the VIRQ chain, if any.
    pub virq: Option<u16>,
}

/// Memory and devices, as seen by the CPU. `halt` selects the HALT-mode address space.
/// `now` is the CPU clock at the access, for devices that keep time.
/// Word addresses arrive with bit 0 already cleared (the VM2 ignores it).
pub trait Bus {
    /// Wait states: cycles the board's memory and devices add to every bus transfer (each
    /// DIN or DOUT answered by RPLY). 0 is the chip alone, as the timing tables were
    /// measured (see [`crate::timing`]). A constant of the bus type, so that the hot loop
    /// pays nothing for it.
    const WAIT_STATES: u64 = 0;
    /// Reads a word.
    fn read_word(&mut self, addr: u16, halt: bool, now: u64) -> Result<u16, BusError>;
    /// Reads a byte.
    fn read_byte(&mut self, addr: u16, halt: bool, now: u64) -> Result<u8, BusError>;
    /// Writes a word.
    fn write_word(&mut self, addr: u16, value: u16, halt: bool, now: u64) -> Result<(), BusError>;
    /// Writes a byte.
    fn write_byte(&mut self, addr: u16, value: u8, halt: bool, now: u64) -> Result<(), BusError>;
    /// The current interrupt inputs. Read only when the CPU has been told that something
    /// may have changed (see the module docs), so it should be cheap, not a poll.
    fn irq_state(&self) -> IrqState;
    /// The CPU took the VIRQ interrupt with this vector (interrupt acknowledge).
    fn ack_irq(&mut self, vector: u16);
    /// The CPU latched the EVNT pulse [`IrqState::evnt`] reported; the bus drops it.
    fn latch_evnt(&mut self) {}
    /// The RESET instruction (the INIT signal).
    fn reset(&mut self, now: u64);
    /// The start-up register, read by RSEL and for the HALT vector base.
    fn sel(&self) -> u16;
    /// The cycle of the next device event; the CPU ends its batch there.
    fn next_event(&self) -> u64;
}

/// What the machine wants when the CPU is about to enter HALT mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HaltPolicy {
    /// Enter HALT mode as the chip does (a monitor ROM handles it).
    Enter,
    /// Do not enter: stop the run and report [`Stop::HaltMode`].
    Stop,
}

/// Why the CPU stopped running by itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Stop {
    /// HALT-mode entry under [`HaltPolicy::Stop`]. `pc` is the PC that would have been saved
    /// in CPC (after a HALT instruction, the address following it).
    HaltMode {
        /// HALT vector (170 HALT instruction, 010 FIS, 004 bus error in HALT mode, 174
        /// double bus error, 000 power-up).
        vector: u16,
        /// The PC at entry.
        pc: u16,
    },
    /// A bus error while reading a HALT-mode vector: nothing can handle it.
    DeadHaltVector {
        /// The vector address that gave no reply.
        addr: u16,
    },
}

impl Stop {
    /// A one-line description.
    pub fn describe(&self) -> String {
        match *self {
            Stop::HaltMode { vector, pc } => {
                let why = match vector {
                    0o170 => "HALT instruction",
                    0o010 => "FIS instruction",
                    0o004 => "bus error in HALT mode",
                    0o174 => "double bus error",
                    0o000 => "power-up",
                    0o274 => "interrupt error",
                    _ => "HALT-mode entry",
                };
                format!("{why} (HALT vector {vector:03o}) at PC={pc:06o}")
            }
            Stop::DeadHaltVector { addr } => {
                format!("bus error reading HALT-mode vector at {addr:06o}: no ROM answers")
            }
        }
    }
}

/// Why an instruction did not complete.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fault {
    /// No reply on the bus.
    Bus,
    /// Reserved instruction, or a HALT-mode instruction in USER mode: trap 10.
    Reserved,
    /// JMP/JSR with a register destination: trap 4.
    Illegal,
}

impl From<BusError> for Fault {
    fn from(_: BusError) -> Self {
        Fault::Bus
    }
}

/// The K1801VM2 processor state (serialisable whole, for machine snapshots).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Cpu {
    /// R0-R7 (R6 = SP, R7 = PC).
    pub r: [u16; 8],
    /// Processor status, nine bits (bit 8 = HALT mode).
    pub ps: u16,
    /// CPC: the PC saved at HALT-mode entry.
    pub cpc: u16,
    /// CPS: the PS saved at HALT-mode entry.
    pub cps: u16,
    /// CPU cycles (CLC periods, see [`crate::timing`]) since power-up.
    pub cycles: u64,
    /// Instructions executed.
    pub instructions: u64,
    /// What to do on HALT-mode entry.
    pub halt_policy: HaltPolicy,
    /// Set when the run stopped by itself; cleared by the caller.
    pub stop: Option<Stop>,
    /// In WAIT: no instructions until an interrupt.
    pub waiting: bool,
    /// EVNT request latch (the 50 Hz line clock); cleared when taken or by RESET.
    pub evnt: bool,
    /// Re-evaluate traps and interrupts before the next instruction.
    attention: bool,
    /// `instructions` when the last bus-error trap was taken: while it still equals
    /// `instructions`, no instruction has been fetched since (a double bus error). Kept as
    /// a count so that the hot loop does not clear a flag on every fetch.
    bus_error_at: u64,
    /// Skip the T-bit check once (after RTT and STEP).
    skip_trace: bool,
    /// The last instruction was an RTI whose PS has T: the trace trap that follows it
    /// costs [`timing::TRACE_ENTRY_AFTER_RTI`].
    pub(crate) trace_after_rti: bool,
    #[serde(skip, default = "crate::decode::table")]
    pub(crate) table: &'static [crate::decode::Entry; 0o200000],
}

impl Default for Cpu {
    fn default() -> Self {
        Self::new()
    }
}

impl Cpu {
    /// A CPU in USER mode with everything zero.
    pub fn new() -> Self {
        Cpu {
            r: [0; 8],
            ps: 0,
            cpc: 0,
            cps: 0,
            cycles: 0,
            instructions: 0,
            halt_policy: HaltPolicy::Enter,
            stop: None,
            waiting: false,
            evnt: false,
            attention: true,
            bus_error_at: u64::MAX,
            skip_trace: false,
            trace_after_rti: false,
            table: crate::decode::table(),
        }
    }

    /// The PC.
    #[inline(always)]
    pub fn pc(&self) -> u16 {
        self.r[7]
    }

    /// True in HALT mode.
    #[inline(always)]
    pub fn halt_mode(&self) -> bool {
        self.ps & psw::HALT != 0
    }

    /// Sets the whole PS (nine bits).
    #[inline]
    pub fn set_ps(&mut self, ps: u16) {
        self.ps = ps & 0o777;
        self.attention = true;
    }

    /// Tells the CPU that interrupt lines or device timing may have changed.
    #[inline]
    pub fn notify(&mut self) {
        self.attention = true;
    }

    /// Pulses the EVNT input directly, for a bus that does not drive it through
    /// [`IrqState::evnt`] (a bench without a board).
    pub fn raise_evnt(&mut self) {
        self.evnt = true;
        self.attention = true;
    }

    /// Power-up: enter HALT mode through vector 000 (hardware.md §2.2).
    pub fn power_up<B: Bus>(&mut self, bus: &mut B) {
        self.waiting = false;
        self.evnt = false;
        self.enter_halt(bus, 0o000);
    }

    /// Starts in USER mode at `pc` with `ps`, as if a monitor had done START.
    pub fn start_user(&mut self, pc: u16, ps: u16) {
        self.r[7] = pc & !1;
        self.set_ps(ps & 0o377);
        self.waiting = false;
    }

    /// Runs until `cycles >= limit`, the bus's next event, or a [`Stop`].
    pub fn run<B: Bus>(&mut self, bus: &mut B, limit: u64) {
        self.run_with(bus, limit, true);
    }

    /// [`Cpu::run`] without the fast path (module `fast`): every instruction through the
    /// general executor. The results and timing are the same; differential tests compare
    /// the two.
    pub fn run_general<B: Bus>(&mut self, bus: &mut B, limit: u64) {
        self.run_with(bus, limit, false);
    }

    fn run_with<B: Bus>(&mut self, bus: &mut B, limit: u64, fast: bool) {
        let mut limit = limit;
        loop {
            if self.stop.is_some() {
                return;
            }
            if self.attention {
                limit = limit.min(bus.next_event());
                let skipping_trace = self.skip_trace;
                self.service(bus);
                if self.stop.is_some() {
                    return;
                }
                if skipping_trace && !self.waiting {
                    // After RTT or STEP exactly one instruction runs before the T bit is
                    // checked again (as in `step`); `service` left `attention` set for
                    // the check after it.
                    self.step_instruction(bus);
                }
            }
            // Checked outside the `attention` branch: a run that starts in WAIT (the
            // previous run returned right after WAIT) must not execute instructions.
            if self.waiting {
                // Nothing happens until an event: jump to it.
                self.cycles = self.cycles.max(limit.min(bus.next_event()));
                return;
            }
            // The hot loop: only an instruction that raises `attention` leaves it early.
            if fast {
                self.run_batch(bus, limit);
            } else {
                while self.cycles < limit && !self.attention {
                    self.step_instruction(bus);
                }
            }
            if self.cycles >= limit {
                return;
            }
        }
    }

    /// Executes exactly one instruction (or one trap/interrupt entry), for the debugger
    /// and the tracer. Returns false if the CPU is waiting or stopped.
    pub fn step<B: Bus>(&mut self, bus: &mut B) -> bool {
        // A stopped CPU must not take the interrupt or trap that `service` would find.
        if self.stop.is_some() {
            return false;
        }
        if self.attention {
            let before = self.cycles;
            self.service(bus);
            if self.stop.is_some() {
                return false;
            }
            if self.cycles != before {
                return true;
            }
        }
        if self.waiting {
            return false;
        }
        self.step_instruction(bus);
        true
    }

    /// True if [`Cpu::step`] would take a trap or an interrupt before the next
    /// instruction (used by tracers to label the step).
    pub fn attention(&self) -> bool {
        self.attention
    }

    #[inline(always)]
    fn step_instruction<B: Bus>(&mut self, bus: &mut B) {
        let pc = self.r[7];
        let halt = self.halt_mode();
        self.cycles += B::WAIT_STATES;
        let word = match bus.read_word(pc & !1, halt, self.cycles) {
            Ok(w) => w,
            Err(_) => {
                self.fetch_fault(bus);
                return;
            }
        };
        if pc >= 0o160000 && !halt {
            self.attention = true;
        }
        self.r[7] = pc.wrapping_add(2);
        self.instructions += 1;
        if let Err(f) = self.execute(bus, word) {
            self.fault(bus, f);
        }
    }

    /// [`Cpu::step_instruction`] out of line, for the fast path's exits.
    #[inline(never)]
    pub(crate) fn step_general<B: Bus>(&mut self, bus: &mut B) {
        self.step_instruction(bus);
    }

    /// Executes word `w`, already fetched and counted, on the general executor.
    #[inline(never)]
    pub(crate) fn execute_general<B: Bus>(&mut self, bus: &mut B, w: u16) {
        if let Err(f) = self.execute(bus, w) {
            self.fault(bus, f);
        }
    }

    /// Traps and interrupts at an instruction boundary.
    fn service<B: Bus>(&mut self, bus: &mut B) {
        self.attention = false;
        let after_rti = std::mem::take(&mut self.trace_after_rti);
        let lines = bus.irq_state();
        if lines.evnt {
            // The latch catches the pulse whatever the PS; bit 7 only delays the trap.
            self.evnt = true;
            bus.latch_evnt();
        }
        if self.skip_trace {
            self.skip_trace = false;
            // The T bit is checked again before the instruction after next.
            self.attention = true;
            return;
        }
        if self.ps & psw::T != 0 && !self.waiting {
            self.cycles += if after_rti {
                timing::TRACE_ENTRY_AFTER_RTI
            } else {
                timing::TRACE_ENTRY
            } as u64;
            self.user_trap(bus, 0o14);
            return;
        }
        if self.ps & psw::MASK != 0 {
            return;
        }
        if self.evnt {
            self.evnt = false;
            self.waiting = false;
            self.cycles += timing::INTERRUPT_ENTRY as u64;
            self.user_trap(bus, 0o100);
            return;
        }
        if let Some(vector) = lines.virq {
            bus.ack_irq(vector);
            self.waiting = false;
            self.cycles += timing::INTERRUPT_ENTRY as u64;
            self.user_trap(bus, vector);
        }
    }

    /// Handles a fault raised inside an instruction.
    pub(crate) fn fault<B: Bus>(&mut self, bus: &mut B, f: Fault) {
        // The faulting instruction's own cycles were charged from the decode table (0 for a
        // reserved opcode and JMP/JSR R: the model's trap entry is the whole cost); a
        // bus error adds the chip's reply timeout.
        self.cycles += match f {
            // The timeout and the HALT vector 004 (or 174) entry, measured in HALT mode.
            Fault::Bus if self.halt_mode() => timing::HALT_BUS_ERROR,
            Fault::Bus => timing::BUS_TIMEOUT + timing::TRAP_ENTRY,
            _ => timing::TRAP_ENTRY,
        } as u64;
        match f {
            Fault::Bus => {
                if self.bus_error_at == self.instructions {
                    self.enter_halt(bus, 0o174);
                } else {
                    self.bus_error_at = self.instructions;
                    if self.halt_mode() {
                        self.enter_halt(bus, 0o004);
                    } else {
                        self.user_trap(bus, 0o004);
                    }
                }
            }
            Fault::Illegal => self.user_trap(bus, 0o004),
            Fault::Reserved => self.user_trap(bus, 0o010),
        }
    }

    /// An instruction fetch with no reply. In USER mode a bus error like any other. In HALT
    /// mode the model (tools/vm2-halt.py, scenario "HALT, RTI") times out twice and enters
    /// through HALT vector 174, saving the PC after the failed fetch and the PS in CPC/CPS
    /// although it is in HALT mode already (a data access with no reply in HALT mode goes
    /// to vector 004 and keeps CPC/CPS).
    pub(crate) fn fetch_fault<B: Bus>(&mut self, bus: &mut B) {
        if !self.halt_mode() {
            self.fault(bus, Fault::Bus);
            return;
        }
        self.r[7] = self.r[7].wrapping_add(2);
        self.cycles += timing::HALT_FETCH_ERROR as u64;
        self.cpc = self.r[7];
        self.cps = self.ps;
        self.bus_error_at = self.instructions;
        self.enter_halt(bus, 0o174);
    }

    /// A USER-mode trap through `vector`: push PS and PC, load PC and the PS low byte. From
    /// HALT mode the pushed PS keeps its HALT bit (see the module docs).
    pub(crate) fn user_trap<B: Bus>(&mut self, bus: &mut B, vector: u16) {
        let (old_pc, old_ps) = (self.r[7], self.ps);
        self.ps &= !psw::HALT;
        self.attention = true;
        // Two pushes and two vector reads.
        self.cycles += 4 * B::WAIT_STATES;
        let now = self.cycles;
        let result = (|| -> Result<(), BusError> {
            // The frame goes where JSR's push puts it: SP keeps its bit 0, but the word
            // writes drop it (hardware.md §1.4), so an odd SP pushes at even addresses and
            // never spills a byte past the word it names (SP = 160001 must not reach
            // HALT RAM at 160000).
            let sp = self.r[6].wrapping_sub(2);
            self.r[6] = sp;
            bus.write_word(sp & !1, old_ps, false, now)?;
            let sp = sp.wrapping_sub(2);
            self.r[6] = sp;
            bus.write_word(sp & !1, old_pc, false, now)?;
            // A device may supply any word as its vector: wrap, and drop bit 0 as for any
            // word access (hardware.md §1.4).
            let vector = vector & !1;
            let pc = bus.read_word(vector, false, now)?;
            let ps = bus.read_word(vector.wrapping_add(2), false, now)?;
            self.r[7] = pc;
            self.ps = ps & 0o377;
            Ok(())
        })();
        if result.is_err() {
            // The double bus error: the model's two timeouts and HALT vector 174 entry.
            self.cycles += timing::TRAP_PUSH_ERROR as u64;
            self.enter_halt(bus, 0o174);
        }
    }

    /// Enters HALT mode through `vector`, or stops if the policy says so.
    pub(crate) fn enter_halt<B: Bus>(&mut self, bus: &mut B, vector: u16) {
        if self.halt_policy == HaltPolicy::Stop {
            self.stop = Some(Stop::HaltMode {
                vector,
                pc: self.r[7],
            });
            // Leaves the run loop at once.
            self.attention = true;
            return;
        }
        if !self.halt_mode() {
            self.cpc = self.r[7];
            self.cps = self.ps;
        }
        self.waiting = false;
        self.attention = true;
        let addr = (bus.sel() & 0o177400) | vector;
        self.cycles += 2 * B::WAIT_STATES;
        let now = self.cycles;
        let pc = bus.read_word(addr, true, now);
        let ps = bus.read_word(addr + 2, true, now);
        match (pc, ps) {
            (Ok(pc), Ok(ps)) => {
                self.r[7] = pc;
                self.ps = ps & 0o777;
            }
            _ => self.stop = Some(Stop::DeadHaltVector { addr }),
        }
    }

    pub(crate) fn set_skip_trace(&mut self) {
        self.skip_trace = true;
        self.attention = true;
    }

    #[inline(always)]
    pub(crate) fn flag_io(&mut self, addr: u16) {
        if addr >= 0o160000 && !self.halt_mode() {
            self.attention = true;
        }
    }
}
