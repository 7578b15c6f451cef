//! `Machine`: the one entry type. It owns the CPU, the board and the KSM terminal on the
//! console line, and advances them together: the CPU runs a batch of instructions up to
//! the nearest device event, then the devices whose time has come run, and the CPU is told
//! to look at its interrupt lines again. A request written to the monitor-layer service
//! port (module `service`) ends a batch too, and is handed to the attached layer.
//!
//! It is also the one way the host sets up and inspects a guest program: load an image,
//! an .LDA tape or a .SAV file, poke and peek words and bytes in either address space,
//! start in USER mode, then run by instruction ([`Machine::step`]), by cycles
//! ([`Machine::run_for`], [`Machine::run_until`]) or by 50 Hz video frame
//! ([`Machine::run_frame`]). Every write here tells the CPU ([`pdp11::Cpu::notify`]), so a
//! change to memory or to a device register is seen before the next instruction.

use crate::board::{Board, CPU_HZ, EVNT_PERIOD};
use crate::loader::{self, LoadError, SavStart};
use crate::service::Service;
use pdp11::{Bus, BusError, Cpu, HaltPolicy, Stop};

/// CPU cycles in one video frame: the raster is 50 frames a second (hardware.md 4.3), the
/// rate of the board's EVNT clock (3.2), so one frame is one EVNT period (20 ms).
pub const FRAME_CYCLES: u64 = EVNT_PERIOD;

/// Which address space a host access goes to (hardware.md 2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Space {
    /// USER space: RAM 000000-157777 and the I/O page.
    User,
    /// HALT space: the monitor ROM 140000-157777 and HALT RAM 160000-177777.
    Halt,
}

impl Space {
    fn halt(self) -> bool {
        self == Space::Halt
    }
}

/// A DVK-3: K1801VM2 on an MS 1201.02 board.
#[derive(Debug, Clone, Default)]
pub struct Machine {
    /// The processor.
    pub cpu: Cpu,
    /// Memory and devices.
    pub board: Board,
    /// The KSM terminal at the other end of the console line.
    pub terminal: ksm::Terminal,
    /// The monitor layer's host side, when one is attached (see `service`).
    pub service: Option<Box<dyn Service>>,
}

impl Machine {
    /// A machine with no ROM, all RAM zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// A machine with no ROM running a bare-metal program: `image` loaded at `base` in
    /// USER RAM, started in USER mode at `start` with `ps`; HALT-mode entry stops the run
    /// (no ROM answers in HALT space).
    pub fn with_program(image: &[u8], base: u16, start: u16, ps: u16) -> Result<Self, LoadError> {
        let mut m = Self::new();
        m.load_image(image, base)?;
        m.cpu.halt_policy = HaltPolicy::Stop;
        m.start_user(start, ps, None);
        Ok(m)
    }

    /// Copies a raw image into USER RAM at `addr`.
    pub fn load_image(&mut self, data: &[u8], addr: u16) -> Result<(), LoadError> {
        loader::load_image(&mut self.board.mem[..], data, addr)?;
        self.cpu.notify();
        Ok(())
    }

    /// Loads an absolute-loader tape into USER RAM; returns its start address, if any.
    pub fn load_lda(&mut self, data: &[u8]) -> Result<Option<u16>, LoadError> {
        let start = loader::load_lda(&mut self.board.mem[..], data)?;
        self.cpu.notify();
        Ok(start)
    }

    /// Loads an RT-11 save image into USER RAM; returns its start address and stack.
    pub fn load_sav(&mut self, data: &[u8]) -> Result<SavStart, LoadError> {
        let start = loader::load_sav(&mut self.board.mem[..], data)?;
        self.cpu.notify();
        Ok(start)
    }

    /// Writes a word as the CPU would (device registers see the write); bit 0 of `addr`
    /// is ignored, as the VM2 ignores it.
    pub fn poke_word(&mut self, space: Space, addr: u16, value: u16) -> Result<(), BusError> {
        let now = self.cpu.cycles;
        let done = self.board.write_word(addr & !1, value, space.halt(), now);
        self.cpu.notify();
        done
    }

    /// Writes consecutive words from `addr`.
    pub fn poke_words(&mut self, space: Space, addr: u16, words: &[u16]) -> Result<(), BusError> {
        for (k, &w) in words.iter().enumerate() {
            self.poke_word(space, addr.wrapping_add(2 * k as u16), w)?;
        }
        Ok(())
    }

    /// Writes a byte as the CPU would.
    pub fn poke_byte(&mut self, space: Space, addr: u16, value: u8) -> Result<(), BusError> {
        let now = self.cpu.cycles;
        let done = self.board.write_byte(addr, value, space.halt(), now);
        self.cpu.notify();
        done
    }

    /// Writes consecutive bytes from `addr`.
    pub fn poke_bytes(&mut self, space: Space, addr: u16, bytes: &[u8]) -> Result<(), BusError> {
        for (k, &b) in bytes.iter().enumerate() {
            self.poke_byte(space, addr.wrapping_add(k as u16), b)?;
        }
        Ok(())
    }

    /// The word at `addr` (bit 0 ignored), read without side effects; `None` where a read
    /// would be a bus error or would disturb a device ([`Board::peek`]).
    pub fn peek_word(&self, space: Space, addr: u16) -> Option<u16> {
        self.board.peek(addr, space.halt())
    }

    /// The byte at `addr`, read without side effects, as [`Machine::peek_word`].
    pub fn peek_byte(&self, space: Space, addr: u16) -> Option<u8> {
        let [lo, hi] = self.peek_word(space, addr)?.to_le_bytes();
        Some(if addr & 1 == 0 { lo } else { hi })
    }

    /// Starts in USER mode at `pc` with `ps` (low byte), as a monitor's START does; `sp`,
    /// when given, is loaded into R6 first (a .SAV file's word 042).
    pub fn start_user(&mut self, pc: u16, ps: u16, sp: Option<u16>) {
        if let Some(sp) = sp {
            self.cpu.r[6] = sp;
        }
        self.cpu.start_user(pc, ps);
    }

    /// Power-up through HALT vector 000 (needs a ROM to do anything useful).
    pub fn power_up(&mut self) {
        let policy = self.cpu.halt_policy;
        self.cpu.halt_policy = HaltPolicy::Enter;
        self.cpu.power_up(&mut self.board);
        self.cpu.halt_policy = policy;
    }

    /// Runs until the CPU clock reaches `limit` or the CPU stops.
    pub fn run_until(&mut self, limit: u64) {
        while self.cpu.cycles < limit && self.cpu.stop.is_none() {
            let next = self.board.next_event_at().min(limit);
            self.cpu.run(&mut self.board, next);
            self.serve();
            self.events();
        }
    }

    /// Runs for `cycles` more CPU cycles.
    pub fn run_for(&mut self, cycles: u64) {
        let limit = self.cpu.cycles.saturating_add(cycles);
        self.run_until(limit);
    }

    /// Runs one video frame: [`FRAME_CYCLES`] scaled by `percent` (100 = real time, 200 =
    /// twice as fast), then moves console output to the terminal ([`Machine::pump_console`]),
    /// as the window does once a frame. Returns the bytes the CPU sent.
    pub fn run_frame(&mut self, percent: u32) -> Vec<u8> {
        self.run_for(FRAME_CYCLES * u64::from(percent) / 100);
        self.pump_console()
    }

    /// Executes one instruction (or one trap or interrupt entry), then due events.
    /// Returns false when the CPU is waiting or stopped.
    pub fn step(&mut self) -> bool {
        self.step_within(u64::MAX)
    }

    /// [`Machine::step`], but a WAIT idles no further than `limit` (the cycle limit a run
    /// holds, traced or not).
    pub fn step_within(&mut self, limit: u64) -> bool {
        let stepped = self.cpu.step(&mut self.board);
        self.serve();
        if !stepped && self.cpu.waiting {
            // Idle until the next event so that WAIT can end.
            let idle = self.board.next_event_at().min(limit);
            self.cpu.cycles = self.cpu.cycles.max(idle);
        }
        self.events();
        stepped
    }

    /// Attaches a monitor layer: its service port starts answering.
    pub fn attach_service(&mut self, service: Box<dyn Service>) {
        self.board.service.attached = true;
        self.service = Some(service);
        // Its boot may have set device registers already (the banner's transmitter
        // interrupt).
        self.board.refresh_lines();
        self.cpu.notify();
    }

    /// Hands a pending service request to the attached layer. The layer reaches the
    /// devices' registers directly, not through the bus, so the board's interrupt lines
    /// are refreshed after it: the transmitter interrupt it enables to send an echo is
    /// taken at once, as after the guest's own write to XCSR.
    fn serve(&mut self) {
        if let Some(code) = self.board.service.pending.take()
            && let Some(s) = self.service.as_mut()
        {
            s.call(code, &mut self.cpu, &mut self.board);
            self.board.refresh_lines();
            self.cpu.notify();
        }
        if self.cpu.halt_mode()
            && let Some(s) = self.service.as_mut()
        {
            s.halted(&mut self.cpu, &mut self.board);
            self.board.refresh_lines();
            self.cpu.notify();
        }
    }

    /// Tells the attached layer that the run is over (it flushes what it buffers).
    pub fn finish(&mut self) {
        if let Some(s) = self.service.as_mut() {
            s.finish(&mut self.board);
        }
    }

    fn events(&mut self) {
        let now = self.cpu.cycles;
        if now >= self.board.next_event_at() {
            // The devices' lines, EVNT's among them, reach the CPU through the bus's
            // interrupt state, which it reads when told.
            self.board.tick(now);
            self.cpu.notify();
        }
    }

    /// Moves what the CPU sent on the console line to the terminal, and the terminal's
    /// answers (ESC Z, ENQ) back to the receiver. Returns the bytes sent, for a host
    /// console.
    pub fn pump_console(&mut self) -> Vec<u8> {
        let sent = std::mem::take(&mut self.board.uart.output);
        if !sent.is_empty() {
            self.terminal.feed_bytes(&sent);
            let reply = self.terminal.take_reply();
            if !reply.is_empty() {
                self.board.uart.send_input(&reply);
                self.cpu.notify();
            }
        }
        sent
    }

    /// Queues keystrokes for the console receiver.
    pub fn type_keys(&mut self, bytes: &[u8]) {
        self.board.uart.send_input(bytes);
        self.cpu.notify();
    }

    /// The composed monitor picture (800 x 286, one byte per pixel).
    pub fn picture(&self) -> Vec<u8> {
        crate::screen::compose(&self.board.kgd, &self.terminal, true)
    }

    /// Takes the stop reason, if the CPU stopped.
    pub fn take_stop(&mut self) -> Option<Stop> {
        self.cpu.stop.take()
    }

    /// Emulated time in seconds.
    pub fn seconds(&self) -> f64 {
        self.cpu.cycles as f64 / CPU_HZ as f64
    }

    /// Registers, PS, mode and cycle count on one line.
    pub fn regs_line(&self) -> String {
        let c = &self.cpu;
        format!(
            "R0={:06o} R1={:06o} R2={:06o} R3={:06o} R4={:06o} R5={:06o} SP={:06o} PC={:06o} PS={:06o} {} cycles={}",
            c.r[0],
            c.r[1],
            c.r[2],
            c.r[3],
            c.r[4],
            c.r[5],
            c.r[6],
            c.r[7],
            c.ps,
            if c.halt_mode() { "HALT" } else { "USER" },
            c.cycles
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A layer whose one request enables the console transmitter's interrupt from the
    /// host side, as the monitor layer does when it queues an echo.
    #[derive(Debug, Clone)]
    struct EnableTx;

    impl Service for EnableTx {
        fn boot(&mut self, _cpu: &mut Cpu, _board: &mut Board) -> Result<(), String> {
            Ok(())
        }
        fn call(&mut self, _code: u16, cpu: &mut Cpu, board: &mut Board) {
            board.uart.write(0o177564, 0o100, cpu.cycles);
        }
        fn clone_box(&self) -> Box<dyn Service> {
            Box::new(self.clone())
        }
        fn as_any(&mut self) -> &mut dyn std::any::Any {
            self
        }
    }

    /// The transmitter is idle (READY), so the request is raised as IE goes on; the CPU
    /// takes it before the instruction after the service request, as after its own write
    /// to XCSR, not at the board's next device event.
    #[test]
    fn a_request_a_service_raises_is_taken_at_once() {
        let mut m = Machine::new();
        m.attach_service(Box::new(EnableTx));
        // 1000: MOV #1,@#177700; INC R0; BR .-2. The vector 64 handler at 2000: BR .
        m.poke_words(
            Space::User,
            0o1000,
            &[0o012737, 1, 0o177700, 0o005200, 0o000776],
        )
        .unwrap();
        m.poke_words(Space::User, 0o64, &[0o2000, 0o340]).unwrap();
        m.poke_words(Space::User, 0o2000, &[0o000777]).unwrap();
        m.start_user(0o1000, 0, Some(0o1000));
        for _ in 0..4 {
            m.step();
        }
        assert_eq!(m.cpu.r[7], 0o2000, "{}", m.regs_line());
        assert_eq!(m.cpu.r[0], 0, "no instruction ran before the interrupt");
    }
}
