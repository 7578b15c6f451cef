//! The MS 1201.02 board: memory map, start-up register, the EVNT clock, and the devices on
//! the bus (hardware.md §2.1-2.2, §3).
//!
//! USER space: DRAM at 000000-157777 (56 KB); the I/O page 160000-177777, where only the
//! devices fitted answer (console UART 177560-177566, printer port 177514-177516, KGD
//! 176640-176646, and the MX 177130-177132 and MY 172140-172142 floppy controllers when
//! an image is attached to one of their drives); any other address is a bus error.
//! A controller with no image attached is taken as not fitted (a bus error at its CSR,
//! which the monitor's `B` reports as "device not available"): a choice, so that
//! booting from a drive that was never given a disk fails at once instead of waiting
//! for an index pulse that never comes.
//! HALT space: nothing at 000000-137777 (bus error); the monitor ROM at 140000-157777 (bus
//! error when none is fitted); private RAM at 160000-177777. That RAM is the upper 8 KB of
//! the board's 64 KB DRAM, which USER space cannot reach (the I/O page covers it), so
//! both share one flat 64 KB array here. HALT RAM range: the FPGA remake and the 1801VP1-013
//! documentation give 160000-177777, MAME 170000-177777 (UNCONFIRMED); the wider one is
//! modelled.
//!
//! Start-up register: 140000 | mode (bits 2-0 = the mode jumpers; bit 7 = 0, so FIS traps
//! to HALT mode). There is no SEL1 at 177716 and no clock CSR at 177546 on this board.
//!
//! EVNT: a 50 Hz pulse on the CPU's EVNT input, vector 100, no CSR, gated by the board's
//! timer switch (MAME's DIP SA0 "Timer interrupt", the FPGA remake's on/off button).
//! The switch is OFF by default here: bare-metal diagnostics (791401, VKAAC0, ...) point
//! every unused vector at a HALT and lower the priority to 0, so a line clock they did not
//! ask for stops them, as it would on a bench board. Software that needs the clock (the
//! monitor layer, RT-11) runs with `clock_enabled` set (`--clock on`).
//!
//! Interrupts: every request, EVNT included, is a line of [`crate::irq::LINES`]; the board
//! keeps which are raised in [`Board::irq`], refreshed from a device each time it touches
//! it (a register access, a due event, RESET, an acknowledge), and that is what the CPU
//! reads. Devices: each is a [`Device`] with named registers; [`Board::register`] finds
//! `uart.rcsr` and the like for the debugger, [`Board::register_at`] names an address for
//! the trace.

use crate::device::{Device, NamedRegister};
use crate::disk::{Controller, DiskError, DiskSpec, Image};
use crate::irq::{Line, Lines};
use crate::kgd::Kgd;
use crate::mx::Mx;
use crate::my::My;
use crate::printer::Printer;
use crate::service::{SERVICE_ADDR, ServicePort};
use crate::uart::Uart;
use pdp11::{Bus, BusError, IrqState};

/// CPU clock, periods per second (hardware.md §1.5: CLC = 8 MHz, UNCONFIRMED, MAME's and
/// UKNCBTL's figure).
pub const CPU_HZ: u64 = 8_000_000;
/// Wait states of the board's memory and devices: CPU cycles added to every bus transfer
/// (each DIN or DOUT answered by RPLY), on top of the chip's own cycles, which the timing
/// tables give with zero wait (`pdp11::timing`).
///
/// UNCONFIRMED: the MS 1201.02's DRAM timing is not documented (hardware.md §1.6, §6), so
/// the default is 0, the chip alone. For a figure with memory: the UKNC (the same chip,
/// with DRAM shared with its video) measured on real hardware exceeds the gate-level
/// model's zero-wait ADD table by 5.6 CLC periods per bus transfer (`tools/vm2-timing.py
/// uknc`: least squares through 0 over 81 forms, residual rms 2.9); 6 here would model a
/// DVK as slow as a UKNC.
pub const BUS_WAIT: u64 = 0;
/// EVNT period: 20 ms.
pub const EVNT_PERIOD: u64 = CPU_HZ / 50;
/// First address of the I/O page / HALT RAM.
pub const IO_PAGE: u16 = 0o160000;
/// First address of the HALT-mode ROM.
pub const ROM_BASE: u16 = 0o140000;
/// Size of the HALT-mode ROM.
pub const ROM_SIZE: usize = 0o20000;

/// The board. Serialisable without its ROM: a snapshot records which ROM was fitted
/// and refuses a machine with another.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Board {
    /// USER RAM 000000-157777 and HALT RAM 160000-177777.
    #[serde(with = "crate::serde_array")]
    pub mem: Box<[u8; 0o200000]>,
    /// The HALT-mode ROM image, when fitted.
    #[serde(skip)]
    pub rom: Option<Box<[u8; ROM_SIZE]>>,
    /// Start-up register.
    pub sel: u16,
    /// Console UART.
    pub uart: Uart,
    /// Graphics controller.
    pub kgd: Kgd,
    /// Printer port.
    pub printer: Printer,
    /// MX floppy controller, when fitted.
    pub mx: Option<Mx>,
    /// MY floppy controller, when fitted.
    pub my: Option<My>,
    /// 50 Hz EVNT clock switch.
    pub clock_enabled: bool,
    /// Cycle of the next EVNT pulse.
    pub next_evnt: u64,
    /// The interrupt-request lines raised now.
    pub irq: Lines,
    /// The monitor-layer service port (answers only while a layer is attached).
    pub service: ServicePort,
}

/// The devices on the I/O page, one per slot; [`Board::slot`] maps addresses to them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Uart,
    Printer,
    Kgd,
    Mx,
    My,
    Service,
}

impl Slot {
    const ALL: [Slot; 6] = [
        Slot::Uart,
        Slot::Printer,
        Slot::Kgd,
        Slot::Mx,
        Slot::My,
        Slot::Service,
    ];
}

/// A register name the board does not know, or an address that is not a register.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no device register {0:?} on this board (known: {1})")]
pub struct UnknownRegister(pub String, pub String);

impl Default for Board {
    fn default() -> Self {
        Self::new()
    }
}

impl Board {
    /// A board with no ROM, start-up mode 1, timer switch off.
    pub fn new() -> Self {
        Board {
            mem: Box::new([0; 0o200000]),
            rom: None,
            sel: ROM_BASE | 1,
            uart: Uart::new(),
            kgd: Kgd::new(),
            printer: Printer::new(),
            mx: None,
            my: None,
            clock_enabled: false,
            next_evnt: EVNT_PERIOD,
            irq: Lines::new(),
            service: ServicePort::default(),
        }
    }

    /// Sets the start-up mode jumpers (0-7).
    pub fn set_boot_mode(&mut self, mode: u8) {
        self.sel = ROM_BASE | (mode as u16 & 7);
    }

    /// Reads a word of USER space without side effects (for the debugger and tests);
    /// `None` where a read would be a bus error.
    pub fn peek_user(&self, addr: u16) -> Option<u16> {
        let a = (addr & !1) as usize;
        if addr < IO_PAGE {
            Some(u16::from_le_bytes([self.mem[a], self.mem[a + 1]]))
        } else {
            self.slot(addr)
                .and_then(|s| self.device(s))
                .map(|d| d.peek(addr & !1))
        }
    }

    /// Reads a word of either address space without side effects (the debugger, the
    /// instruction trace); `None` where a read would be a bus error.
    pub fn peek(&self, addr: u16, halt: bool) -> Option<u16> {
        if halt {
            self.halt_word(addr & !1).ok()
        } else {
            self.peek_user(addr)
        }
    }

    /// The cycle of the next device event.
    pub fn next_event_at(&self) -> u64 {
        if self.service.pending.is_some() {
            // A service request ends the CPU batch at once.
            return 0;
        }
        let mx = self.mx.as_ref().map_or(u64::MAX, Mx::next_event);
        let my = self.my.as_ref().map_or(u64::MAX, My::next_event);
        self.uart
            .next_event()
            .min(self.printer.next_event())
            .min(mx)
            .min(my)
            .min(self.next_evnt)
    }

    /// Puts an image in a drive, fitting its controller if it is not yet.
    pub fn attach(&mut self, spec: &DiskSpec) -> Result<(), DiskError> {
        let image = Image::open(&spec.path, spec.controller, spec.read_only)?;
        let unit = spec.unit as usize;
        match spec.controller {
            Controller::Mx => self.mx.get_or_insert_with(Mx::new).drives[unit] = Some(image),
            Controller::My => self.my.get_or_insert_with(My::new).drives[unit] = Some(image),
        }
        Ok(())
    }

    /// Device events due at `now`. Returns true if an EVNT pulse fired.
    pub fn tick(&mut self, now: u64) -> bool {
        self.uart.tick(now);
        self.sync(Slot::Uart);
        self.printer.tick(now);
        self.sync(Slot::Printer);
        if let Some(mx) = &mut self.mx {
            mx.tick(now);
        }
        if let Some(my) = &mut self.my {
            my.tick(now, &mut self.mem[..IO_PAGE as usize]);
            self.sync(Slot::My);
        }
        if now >= self.next_evnt {
            // Catch up without a burst of pulses after a long pause (one latch on the CPU).
            let periods = (now - self.next_evnt) / EVNT_PERIOD + 1;
            self.next_evnt += periods * EVNT_PERIOD;
            if self.clock_enabled {
                self.irq.set(Line::Evnt, true);
            }
            return self.clock_enabled;
        }
        false
    }

    /// The device answering at `addr` in USER space, if any.
    fn slot(&self, addr: u16) -> Option<Slot> {
        match addr {
            0o177560..=0o177567 => Some(Slot::Uart),
            0o177514..=0o177517 => Some(Slot::Printer),
            0o176640..=0o176647 => Some(Slot::Kgd),
            0o177130..=0o177133 if self.mx.is_some() => Some(Slot::Mx),
            0o172140..=0o172143 if self.my.is_some() => Some(Slot::My),
            a if a & !1 == SERVICE_ADDR && self.service.attached => Some(Slot::Service),
            _ => None,
        }
    }

    /// The device in `slot`, if fitted.
    fn device(&self, slot: Slot) -> Option<&dyn Device> {
        match slot {
            Slot::Uart => Some(&self.uart),
            Slot::Printer => Some(&self.printer),
            Slot::Kgd => Some(&self.kgd),
            Slot::Mx => self.mx.as_ref().map(|d| d as &dyn Device),
            Slot::My => self.my.as_ref().map(|d| d as &dyn Device),
            Slot::Service => Some(&self.service)
                .filter(|s| s.attached)
                .map(|d| d as &dyn Device),
        }
    }

    fn device_mut(&mut self, slot: Slot) -> Option<&mut dyn Device> {
        match slot {
            Slot::Uart => Some(&mut self.uart),
            Slot::Printer => Some(&mut self.printer),
            Slot::Kgd => Some(&mut self.kgd),
            Slot::Mx => self.mx.as_mut().map(|d| d as &mut dyn Device),
            Slot::My => self.my.as_mut().map(|d| d as &mut dyn Device),
            Slot::Service => Some(&mut self.service)
                .filter(|s| s.attached)
                .map(|d| d as &mut dyn Device),
        }
    }

    /// Copies every device's interrupt lines into [`Board::irq`]: after the host changed
    /// device registers directly (the monitor layer's services write the UART's and the
    /// controllers' registers as the guest's own code would), so that a request they
    /// raise reaches the CPU before its next instruction, as a bus write's would, and not
    /// at the next device event.
    pub fn refresh_lines(&mut self) {
        for slot in Slot::ALL {
            self.sync(slot);
        }
    }

    /// Copies a device's interrupt lines into [`Board::irq`].
    fn sync(&mut self, slot: Slot) {
        if let Some(d) = self.device(slot) {
            let (mask, requests) = (d.lines(), d.requests());
            self.irq.drive(mask, requests);
        }
    }

    /// The devices fitted, in slot order.
    pub fn devices(&self) -> impl Iterator<Item = &dyn Device> + '_ {
        Slot::ALL.into_iter().filter_map(|s| self.device(s))
    }

    /// Every device register, `device.register` in slot order.
    pub fn registers(&self) -> impl Iterator<Item = NamedRegister> + '_ {
        self.devices().flat_map(|d| {
            let device = d.name();
            d.registers()
                .iter()
                .map(move |reg| NamedRegister { device, reg })
        })
    }

    /// The register called `name` (`uart.rcsr`; case does not matter).
    pub fn register(&self, name: &str) -> Result<NamedRegister, UnknownRegister> {
        self.registers()
            .find(|r| r.to_string().eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                let known: Vec<String> = self.registers().map(|r| r.to_string()).collect();
                UnknownRegister(name.to_string(), known.join(", "))
            })
    }

    /// The register at `addr` (word or byte address), for naming it in a trace.
    pub fn register_at(&self, addr: u16) -> Option<NamedRegister> {
        self.registers().find(|r| r.reg.addr == addr & !1)
    }

    /// The debugger's examine: the named register's value, without side effects.
    pub fn examine(&self, name: &str) -> Result<u16, UnknownRegister> {
        let r = self.register(name)?;
        Ok(self
            .peek_user(r.reg.addr)
            .expect("a listed register answers"))
    }

    /// The debugger's deposit: writes the named register as a CPU write would, side
    /// effects included. The CPU must be told ([`pdp11::Cpu::notify`]) before it runs on,
    /// since a line may have changed.
    pub fn deposit(&mut self, name: &str, value: u16, now: u64) -> Result<(), UnknownRegister> {
        let addr = self.register(name)?.reg.addr;
        self.io_write(addr, value, now)
            .expect("a listed register answers");
        Ok(())
    }

    fn io_read(&mut self, addr: u16, now: u64) -> Result<u16, BusError> {
        let slot = self.slot(addr).ok_or(BusError { addr })?;
        let d = self.device_mut(slot).ok_or(BusError { addr })?;
        let v = d.read(addr, now);
        self.sync(slot);
        Ok(v)
    }

    /// Side-effect-free register value, for merging byte writes.
    fn io_peek(&self, addr: u16) -> u16 {
        self.slot(addr)
            .and_then(|s| self.device(s))
            .map_or(0, |d| d.peek(addr))
    }

    fn io_write(&mut self, addr: u16, v: u16, now: u64) -> Result<(), BusError> {
        let slot = self.slot(addr).ok_or(BusError { addr })?;
        let d = self.device_mut(slot).ok_or(BusError { addr })?;
        d.write(addr, v, now);
        self.sync(slot);
        Ok(())
    }

    /// The word of the 64 KB DRAM at `addr` (bit 0 ignored), as one load.
    #[inline(always)]
    fn ram_word(&self, addr: u16) -> u16 {
        let a = (addr & !1) as usize;
        let mut b = [0; 2];
        b.copy_from_slice(&self.mem[a..a + 2]);
        u16::from_le_bytes(b)
    }

    #[inline(always)]
    fn halt_word(&self, addr: u16) -> Result<u16, BusError> {
        let a = addr as usize;
        if addr >= IO_PAGE {
            Ok(self.ram_word(addr))
        } else if addr >= ROM_BASE {
            match &self.rom {
                Some(rom) => {
                    let o = a - ROM_BASE as usize;
                    Ok(u16::from_le_bytes([rom[o], rom[o + 1]]))
                }
                None => Err(BusError { addr }),
            }
        } else {
            Err(BusError { addr })
        }
    }
}

impl Bus for Board {
    const WAIT_STATES: u64 = BUS_WAIT;

    #[inline(always)]
    fn read_word(&mut self, addr: u16, halt: bool, now: u64) -> Result<u16, BusError> {
        if !halt {
            if addr < IO_PAGE {
                Ok(self.ram_word(addr))
            } else {
                self.io_read(addr, now)
            }
        } else {
            self.halt_word(addr)
        }
    }

    #[inline(always)]
    fn read_byte(&mut self, addr: u16, halt: bool, now: u64) -> Result<u8, BusError> {
        if !halt && addr < IO_PAGE || halt && addr >= IO_PAGE {
            Ok(self.mem[addr as usize])
        } else {
            let w = if halt {
                self.halt_word(addr & !1)?
            } else {
                self.io_read(addr & !1, now)?
            };
            Ok(if addr & 1 != 0 {
                (w >> 8) as u8
            } else {
                w as u8
            })
        }
    }

    #[inline(always)]
    fn write_word(&mut self, addr: u16, value: u16, halt: bool, now: u64) -> Result<(), BusError> {
        if !halt && addr < IO_PAGE || halt && addr >= IO_PAGE {
            let a = (addr & !1) as usize;
            self.mem[a..a + 2].copy_from_slice(&value.to_le_bytes());
            Ok(())
        } else if halt {
            // The ROM answers reads only.
            Err(BusError { addr })
        } else {
            self.io_write(addr, value, now)
        }
    }

    #[inline(always)]
    fn write_byte(&mut self, addr: u16, value: u8, halt: bool, now: u64) -> Result<(), BusError> {
        if !halt && addr < IO_PAGE || halt && addr >= IO_PAGE {
            self.mem[addr as usize] = value;
            Ok(())
        } else if halt {
            Err(BusError { addr })
        } else {
            let w = addr & !1;
            let old = self.io_peek(w);
            let merged = if addr & 1 != 0 {
                (old & 0xff) | (value as u16) << 8
            } else {
                (old & 0xff00) | value as u16
            };
            self.io_write(w, merged, now)
        }
    }

    fn irq_state(&self) -> IrqState {
        self.irq.state()
    }

    fn ack_irq(&mut self, vector: u16) {
        let Some(line) = self.irq.acknowledged(vector) else {
            return;
        };
        let slot = Slot::ALL
            .into_iter()
            .find(|&s| self.device(s).is_some_and(|d| d.lines() & line.bit() != 0));
        if let Some(slot) = slot
            && let Some(d) = self.device_mut(slot)
        {
            d.acknowledge(line);
            self.sync(slot);
        }
    }

    fn latch_evnt(&mut self) {
        self.irq.set(Line::Evnt, false);
    }

    fn reset(&mut self, _now: u64) {
        self.uart.reset();
        self.kgd.reset();
        self.printer.reset();
        if let Some(mx) = &mut self.mx {
            mx.reset();
        }
        if let Some(my) = &mut self.my {
            my.reset();
        }
        // INIT clears the EVNT request as well as the CPU's latch.
        self.irq.set(Line::Evnt, false);
        for slot in Slot::ALL {
            self.sync(slot);
        }
    }

    fn sel(&self) -> u16 {
        self.sel
    }

    fn next_event(&self) -> u64 {
        self.next_event_at()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_map() {
        let mut b = Board::new();
        b.write_word(0o157776, 0o123456, false, 0).unwrap();
        assert_eq!(b.read_word(0o157776, false, 0), Ok(0o123456));
        assert!(b.read_word(0o160000, false, 0).is_err(), "empty I/O page");
        assert!(
            b.read_word(0o177546, false, 0).is_err(),
            "no KW11-L on this board"
        );
        assert!(
            b.read_word(0o177716, false, 0).is_err(),
            "no SEL1 on this board"
        );
        assert!(
            b.write_word(SERVICE_ADDR, 1, false, 0).is_err(),
            "no service port without a monitor layer"
        );
        b.service.attached = true;
        b.write_word(SERVICE_ADDR, 5, false, 0).unwrap();
        assert_eq!(b.service.pending, Some(5));
        assert_eq!(b.next_event(), 0, "a request ends the CPU batch");
        assert!(
            b.read_word(0o000000, true, 0).is_err(),
            "nothing low in HALT space"
        );
        assert!(b.read_word(0o140000, true, 0).is_err(), "no ROM fitted");
        b.write_word(0o170000, 0o000137, true, 0).unwrap();
        assert_eq!(b.read_word(0o170000, true, 0), Ok(0o000137));
        b.rom = Some(Box::new([0o252; ROM_SIZE]));
        assert_eq!(b.read_word(0o140000, true, 0), Ok(0o125252));
        assert!(
            b.write_word(0o140000, 0, true, 0).is_err(),
            "ROM is read-only"
        );
    }

    #[test]
    fn byte_access_to_device_registers() {
        let mut b = Board::new();
        b.write_byte(0o176641, 0o200, false, 0).unwrap();
        assert_eq!(b.kgd.cr, 0o100000);
        b.write_byte(0o176644, 7, false, 0).unwrap();
        b.write_byte(0o176642, 0o55, false, 0).unwrap();
        assert_eq!(b.kgd.vram[7], 0o55);
        assert_eq!(b.read_byte(0o176642, false, 0), Ok(0o55));
    }

    #[test]
    fn registers_by_name() {
        let mut b = Board::new();
        let names: Vec<String> = b.registers().map(|r| r.to_string()).collect();
        assert_eq!(
            names,
            [
                "uart.rcsr",
                "uart.rbuf",
                "uart.xcsr",
                "uart.xbuf",
                "printer.csr",
                "printer.data",
                "kgd.cr",
                "kgd.dr",
                "kgd.ar",
                "kgd.ct"
            ]
        );
        let r = b.register("UART.RBUF").unwrap();
        assert_eq!((r.reg.addr, r.reg.bits), (0o177562, 8));
        assert!(r.reg.on_read.is_some(), "reading RBUF clears DONE");
        assert_eq!(b.register_at(0o177567).unwrap().to_string(), "uart.xbuf");
        assert_eq!(b.register_at(0o177550), None);
        let err = b.register("uart.foo").unwrap_err().to_string();
        assert!(err.contains("uart.foo") && err.contains("kgd.ct"), "{err}");

        // Examine has no side effects; deposit has the CPU's.
        b.uart.send_input(b"k");
        b.tick(0);
        assert_eq!(b.examine("uart.rcsr").unwrap() & 0o200, 0o200);
        assert_eq!(b.examine("uart.rbuf").unwrap(), u16::from(b'k'));
        assert_eq!(b.examine("uart.rcsr").unwrap() & 0o200, 0o200, "DONE kept");
        b.deposit("kgd.ar", 0o177777, 0).unwrap();
        assert_eq!(b.examine("kgd.ar").unwrap(), 0o37777, "14 bits");
        b.deposit("uart.rcsr", 0o100, 0).unwrap();
        assert_eq!(b.irq.state().virq, Some(0o60), "IE with DONE requests");
        assert!(b.deposit("kgd.xx", 0, 0).is_err());
    }

    #[test]
    fn floppy_controllers_answer_only_when_fitted() {
        let mut b = Board::new();
        assert!(b.read_word(0o177130, false, 0).is_err(), "no MX");
        assert!(b.read_word(0o172140, false, 0).is_err(), "no MY");
        assert!(b.register("mx.csr").is_err());
        b.mx = Some(Mx::new());
        b.my = Some(My::new());
        assert_eq!(b.read_word(0o172140, false, 0), Ok(0o40), "MY idle: DONE");
        assert!(b.read_word(0o177130, false, 0).is_ok());
        assert_eq!(b.register_at(0o172142).unwrap().to_string(), "my.data");
        assert_eq!(b.examine("mx.csr").unwrap() & 0o4000, 0o4000, "TRK0");
        // MY with IE and DONE requests through vector 170, behind the printer port.
        b.write_word(0o172140, 0o100, false, 0).unwrap();
        b.write_word(0o177514, 0o100, false, 0).unwrap();
        assert_eq!(b.irq_state().virq, Some(0o200));
        b.ack_irq(0o200);
        assert_eq!(b.irq_state().virq, Some(0o170));
        b.ack_irq(0o170);
        assert_eq!(b.irq_state().virq, None);
    }

    #[test]
    fn device_lines_reach_the_cpu_inputs_and_are_acknowledged() {
        let mut b = Board::new();
        assert_eq!(b.irq_state(), IrqState::default());
        b.write_word(0o177564, 0o100, false, 0).unwrap();
        assert_eq!(b.irq_state().virq, Some(0o64), "READY and IE");
        b.uart.send_input(b"a");
        b.write_word(0o177560, 0o100, false, 0).unwrap();
        b.tick(0);
        assert_eq!(b.irq_state().virq, Some(0o60), "the receiver first");
        b.ack_irq(0o60);
        assert_eq!(b.irq_state().virq, Some(0o64));
        b.ack_irq(0o64);
        assert_eq!(b.irq_state().virq, None);

        b.clock_enabled = true;
        assert!(b.tick(EVNT_PERIOD));
        assert!(b.irq_state().evnt, "the pulse waits for the CPU's latch");
        b.latch_evnt();
        assert!(!b.irq_state().evnt);
        b.tick(2 * EVNT_PERIOD);
        Bus::reset(&mut b, 0);
        assert!(!b.irq_state().evnt, "INIT drops the request");
    }

    #[test]
    fn evnt_every_20_ms() {
        let mut b = Board::new();
        b.clock_enabled = true;
        assert_eq!(b.next_event(), EVNT_PERIOD);
        assert!(b.tick(EVNT_PERIOD));
        assert_eq!(b.next_evnt, 2 * EVNT_PERIOD);
        b.clock_enabled = false;
        assert!(!b.tick(2 * EVNT_PERIOD));
    }
}
