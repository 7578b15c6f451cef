//! Programmed requests (rt11.md 1.1-1.7): the EMT dispatch and the file requests.

use crate::layout::*;
use crate::volume::{VolError, Volume};
use crate::{Channel, Dev, Done, Rafos, Timer};
use dvk::Board;
use pdp11::Cpu;
use rt11::{BLOCK, FileName, rad50};

/// Fatal error codes (rt11.md 1.5), as the byte `.SERR` leaves in 52.
pub(crate) mod fatal {
    pub const NO_DEVICE: i8 = -2;
    pub const DIR_IO: i8 = -3;
    pub const OVERLAY: i8 = -5;
    pub const ADDRESS: i8 = -7;
    pub const CHANNEL: i8 = -8;
    pub const EMT: i8 = -9;
    pub const BAD_DIR: i8 = -12;
}

/// The unit word of a `.SAVESTATUS` block that holds a host-folder file.
const SAVED_HOST: u16 = 0o177772;

/// `.DSTATUS` status bit 10: the handler takes `.SPFUN` requests.
const SPFUN_BIT: u16 = 0o2000;

/// `.SPFUN` 373: the device's size in blocks, one word into the buffer (the code DEC's
/// DY, DU, DL and DW handlers take for it).
pub(crate) const SF_SIZE: u16 = 0o373;

/// The device status code of a device (rt11.md 1.2 `.DSTATUS`; see the crate docs).
fn dev_code(d: Dev, vol_name: &str) -> u16 {
    match d {
        Dev::Tt => 4,
        Dev::Lp => 3,
        Dev::Nl => 0o25,
        Dev::Vol(_) if vol_name.starts_with("MX") => 0o41,
        Dev::Vol(_) => 0o42,
    }
}

impl Rafos {
    pub(crate) fn emt(&mut self, cpu: &mut Cpu, b: &mut Board) {
        let sp = cpu.r[6];
        let pc = Self::rd(b, sp);
        let code = (Self::rd(b, pc.wrapping_sub(2)) & 0o377) as u8;
        let done = self.request(cpu, b, code, pc);
        self.finish_request(cpu, b, done);
    }

    pub(crate) fn finish_request(&mut self, cpu: &mut Cpu, b: &mut Board, done: Done) {
        match done {
            Done::Ok(n) => {
                Self::pop_args(cpu, b, n);
                Self::set_carry(cpu, b, false);
                Self::wb(b, syscom::ERRBYT, 0);
                self.csi_prompted = false;
            }
            Done::Err(n, code) => {
                Self::pop_args(cpu, b, n);
                Self::set_carry(cpu, b, true);
                Self::wb(b, syscom::ERRBYT, code);
                self.csi_prompted = false;
            }
            Done::Fatal(code, msg) => {
                if self.serr {
                    Self::set_carry(cpu, b, true);
                    Self::wb(b, syscom::ERRBYT, code as u8);
                } else {
                    let pc = Self::rd(b, cpu.r[6]).wrapping_sub(2);
                    self.abort(cpu, b, &format!("?MON-F-{msg} {pc:06o}"));
                }
            }
            // A ^C that came while the program was not yet at the monitor's WAIT (in its
            // own code, or at the EMT entry as a waiting request is issued again) counts
            // as one typed while it waits.
            Done::Wait if self.term.last_ctrl_c && self.scca == 0 => self.ctrl_c_exit(cpu, b),
            Done::Wait => cpu.r[7] = EMTWT,
            Done::Moved => {}
        }
        self.write_through(false);
        self.mirror_channels(b);
    }

    /// The argument word `i` under the trap frame (0 = the first one pushed last).
    fn arg(cpu: &Cpu, b: &Board, i: u16) -> u16 {
        Self::rd(b, cpu.r[6].wrapping_add(4 + 2 * i))
    }

    fn chan_ok(&self, c: usize) -> bool {
        c < self.chans.len()
    }

    fn request(&mut self, cpu: &mut Cpu, b: &mut Board, code: u8, pc: u16) -> Done {
        let r0 = cpu.r[0];
        match code {
            0o000..=0o337 => self.v1(cpu, b, code),
            0o340 => self.ttinr(cpu, b),
            0o341 => {
                let jsw = Self::jsw(b);
                if self.term.queued() >= crate::term::OUT_MAX {
                    return if jsw & jsw::TCBIT != 0 {
                        Done::Err(0, 0)
                    } else {
                        Done::Wait
                    };
                }
                self.term.print(&[r0 as u8]);
                Done::Ok(0)
            }
            0o342 => self.dstatus(cpu, b, r0, Self::arg(cpu, b, 0), 1),
            0o343 => {
                // .FETCH/.RELEAS: every handler is resident.
                let addr = Self::arg(cpu, b, 0);
                let dnam = Self::rd(b, r0);
                if self.device(dnam).is_none() {
                    return Done::Err(1, 0);
                }
                cpu.r[0] = addr;
                Done::Ok(1)
            }
            0o344 => self.csi(cpu, b, false),
            0o345 => self.csi(cpu, b, true),
            0o346 | 0o347 => Done::Ok(0),
            0o350 => self.exit_request(cpu, b),
            0o351 => {
                let s = self.read_print_string(b, r0);
                self.term.print(&s);
                Done::Ok(0)
            }
            0o352 => {
                self.program_sreset(b);
                Done::Ok(0)
            }
            0o353 => {
                // .QSET: the queue is not needed; R0 -> the first word after it.
                let addr = Self::arg(cpu, b, 0);
                cpu.r[0] = addr.wrapping_add(r0.wrapping_mul(14));
                Done::Ok(1)
            }
            0o354 => {
                let top = if r0 > USER_TOP { USER_TOP } else { r0 & !1 };
                Self::wr(b, syscom::USERTOP, top);
                cpu.r[0] = top;
                Done::Ok(0)
            }
            0o355 => {
                self.term.ctrl_o = false;
                Done::Ok(0)
            }
            0o356 => Done::Fatal(fatal::EMT, "Invalid EMT"),
            0o357 => {
                // SJ's .HRESET (rt11.md 1.2): the RESET instruction, that is bus INIT
                // (every device's interrupt enables off, the KGD back to text only, the
                // floppy controllers idle), then .SRESET, with the monitor's console
                // interrupts back on.
                pdp11::Bus::reset(b, cpu.cycles);
                self.console_on(cpu, b);
                self.program_sreset(b);
                Done::Ok(0)
            }
            0o374 => self.emt374(cpu, b, r0),
            0o375 => self.emt375(cpu, b, r0),
            0o376 => {
                // Inline error code after the EMT: skip it, then a fatal error.
                let inline = Self::rd(b, pc);
                Self::wr(b, cpu.r[6], pc.wrapping_add(2));
                let c = (inline >> 8) as i8;
                if c == fatal::OVERLAY {
                    Done::Fatal(c, "Overlay error")
                } else {
                    Done::Fatal(c, "Monitor error")
                }
            }
            0o377 => Done::Ok(0),
            _ => Done::Fatal(fatal::EMT, "Invalid EMT"),
        }
    }

    fn ttinr(&mut self, cpu: &mut Cpu, b: &mut Board) -> Done {
        let jsw = Self::jsw(b);
        match self.term.take_char() {
            Some(c) => {
                cpu.r[0] = c as u16;
                Done::Ok(0)
            }
            None if jsw & jsw::TCBIT != 0 => Done::Err(0, 0),
            None => Done::Wait,
        }
    }

    /// A `.PRINT` string: ends at 000 (CR LF follows) or 200 (nothing follows).
    pub(crate) fn read_print_string(&self, b: &Board, addr: u16) -> Vec<u8> {
        let mut out = Vec::new();
        let mut a = addr;
        for _ in 0..4096 {
            if a >= dvk::board::IO_PAGE {
                break;
            }
            let c = Self::rb(b, a);
            if c == 0 {
                out.extend(b"\r\n");
                break;
            }
            if c == 0o200 {
                break;
            }
            out.push(c);
            a = a.wrapping_add(1);
        }
        out
    }

    fn exit_request(&mut self, cpu: &mut Cpu, b: &mut Board) -> Done {
        let jsw = Self::jsw(b);
        // Command lines passed to the keyboard monitor (PRM 2.33).
        if jsw & (jsw::SPXIT | jsw::CHNIF) != 0 {
            let n = Self::rd(b, syscom::CHAIN_COUNT) as usize;
            let mut text = Vec::new();
            for i in 0..n.min(0o266) {
                text.push(Self::rb(b, syscom::CHAIN_TEXT + i as u16));
            }
            for line in text.split(|&c| c == 0) {
                if !line.is_empty() {
                    self.kmon_lines
                        .push_back(String::from_utf8_lossy(line).into_owned());
                }
            }
            Self::wr(b, syscom::CHAIN_COUNT, 0);
        }
        self.program_exit(cpu, b, 0);
        Done::Moved
    }

    /// The program ended: channels purged, images written, the keyboard monitor.
    pub(crate) fn program_exit(&mut self, cpu: &mut Cpu, b: &mut Board, code: i32) {
        self.sreset(b);
        self.flush_all();
        if self.cfg_one_shot.is_some() && self.kmon_lines.is_empty() {
            self.exit_when_drained = Some(code);
        }
        self.enter_kmon(cpu, b);
    }

    fn dstatus(&mut self, cpu: &mut Cpu, b: &mut Board, dnam: u16, ret: u16, pop: usize) -> Done {
        let w = Self::rd(b, dnam);
        let Some(d) = self.device(w) else {
            return Done::Err(pop, 0);
        };
        let name = rad50::decode(w);
        let name = if name.is_empty() { "DK".into() } else { name };
        let (status, size) = match d {
            Dev::Vol(i) => {
                let v = &self.vols[i];
                let real = self
                    .names
                    .iter()
                    .find(|(n, dv)| **dv == d && n.starts_with('M'))
                    .map(|(n, _)| n.clone())
                    .unwrap_or(name);
                let spfun = if v.is_folder() { 0 } else { SPFUN_BIT };
                (dev_code(d, &real) | 0o100000 | spfun, v.blocks())
            }
            _ => (dev_code(d, &name), 0),
        };
        let words = [status, 0, RMON + 0o644, size];
        for (i, v) in words.iter().enumerate() {
            Self::wr(b, ret.wrapping_add(2 * i as u16), *v);
        }
        cpu.r[0] = ret;
        Done::Ok(pop)
    }

    fn emt374(&mut self, cpu: &mut Cpu, b: &mut Board, r0: u16) -> Done {
        let code = r0 >> 8;
        let chan = (r0 & 0o377) as usize;
        match code {
            0 => {
                // .WAIT: I/O is done already.
                if !self.chan_ok(chan) || self.chans[chan].is_none() {
                    Done::Err(0, 0)
                } else {
                    Done::Ok(0)
                }
            }
            1 | 2 | 0o11 | 0o13 => Done::Ok(0),
            3 => {
                if self.chan_ok(chan) {
                    self.purge(chan);
                }
                Done::Ok(0)
            }
            4 => {
                self.serr = true;
                Done::Ok(0)
            }
            5 => {
                self.serr = false;
                Done::Ok(0)
            }
            6 => {
                if !self.chan_ok(chan) {
                    return Done::Fatal(fatal::CHANNEL, "Invalid channel");
                }
                match self.close(chan) {
                    Ok(()) => Done::Ok(0),
                    Err(e) if e.protected() => Done::Err(0, 3),
                    Err(_) => Done::Fatal(fatal::DIR_IO, "Directory I/O error"),
                }
            }
            7 => Done::Ok(0),
            0o10 => self.chain(cpu, b),
            0o12 => {
                cpu.r[0] = self.date;
                Done::Ok(0)
            }
            _ => Done::Fatal(fatal::EMT, "Invalid EMT"),
        }
    }

    fn emt375(&mut self, cpu: &mut Cpu, b: &mut Board, area: u16) -> Done {
        let w0 = Self::rd(b, area);
        let code = w0 >> 8;
        let chan = (w0 & 0o377) as usize;
        let a = |i: u16| Self::rd(b, area.wrapping_add(2 * i));
        let (a1, a2, a3, a4) = (a(1), a(2), a(3), a(4));
        let needs_chan = matches!(code, 0 | 1 | 2 | 4 | 5 | 6 | 0o10 | 0o11 | 0o27 | 0o32);
        if needs_chan && !self.chan_ok(chan) {
            return Done::Fatal(fatal::CHANNEL, "Invalid channel");
        }
        match code {
            0 => self.delete(b, chan, a1),
            1 => self.lookup(cpu, b, chan, a1),
            2 => self.enter(cpu, b, chan, a1, a2),
            3 => {
                self.trpset = a1;
                Done::Ok(0)
            }
            4 => self.rename(b, chan, a1),
            5 => self.savestatus(b, chan, a1),
            6 => self.reopen(b, chan, a1),
            0o10 => self.transfer(cpu, b, chan, a1, a2, a3, a4, false),
            0o11 => self.transfer(cpu, b, chan, a1, a2, a3, a4, true),
            0o15 => {
                // .CDFN: more channels, in the program's area; the open ones stay. Fewer
                // or as many as there are is error 0 (PRM 2.9).
                let n = a2 as usize;
                if n <= self.chans.len() || n > 255 {
                    return Done::Err(0, 0);
                }
                if a1 & 1 != 0 || a1 as u32 + 10 * n as u32 > RMON as u32 {
                    return Done::Fatal(fatal::ADDRESS, "Invalid address");
                }
                self.chans.resize(n, None);
                self.cdfn_area = Some(a1);
                Done::Ok(0)
            }
            0o20 => {
                let words: [u16; 12] = [
                    0,
                    USER_TOP,
                    0,
                    self.cdfn_area.unwrap_or(RMON + rmon::CHANNELS),
                    0,
                    0,
                    0,
                    0,
                    0,
                    0,
                    0,
                    0,
                ];
                let n = if a2 == 0o177775 { 8 } else { 12 };
                for (i, v) in words.iter().take(n).enumerate() {
                    Self::wr(b, a1.wrapping_add(2 * i as u16), *v);
                }
                cpu.r[0] = a1;
                Done::Ok(0)
            }
            0o21 => {
                Self::wr(b, a1, (self.ticks >> 16) as u16);
                Self::wr(b, a1.wrapping_add(2), self.ticks as u16);
                Done::Ok(0)
            }
            0o22 => {
                let t = ((Self::rd(b, a1) as u64) << 16) | Self::rd(b, a1.wrapping_add(2)) as u64;
                if self.timers.len() >= 16 {
                    return Done::Err(0, 0);
                }
                self.timers.push(Timer {
                    at: self.ticks + t.max(1),
                    crtn: a2,
                    id: a3,
                });
                Done::Ok(0)
            }
            0o23 => {
                let before = self.timers.len();
                self.timers.retain(|t| a1 != 0 && t.id != a1);
                if a1 != 0 && before == self.timers.len() {
                    Done::Err(0, 0)
                } else {
                    Done::Ok(0)
                }
            }
            0o24 => match self.twait_until {
                Some(t) if self.ticks >= t => {
                    self.twait_until = None;
                    Done::Ok(0)
                }
                Some(_) => Done::Wait,
                None => {
                    let t =
                        ((Self::rd(b, a1) as u64) << 16) | Self::rd(b, a1.wrapping_add(2)) as u64;
                    self.twait_until = Some(self.ticks + t);
                    Done::Wait
                }
            },
            0o27 => {
                let Some(c) = &self.chans[chan] else {
                    return Done::Err(0, 0);
                };
                let (idx, _) = self.dev_index(c.dev);
                let (dev, unit) = self.phys_name(c.dev);
                let [start, len, used] = c.status();
                let words = [0o100000 | (idx << 1), start, len, used, unit as u16, dev];
                for (i, v) in words.iter().enumerate() {
                    Self::wr(b, a1.wrapping_add(2 * i as u16), *v);
                }
                Done::Ok(0)
            }
            0o30 => {
                self.sfpa = a1;
                Done::Ok(0)
            }
            0o31 => Done::Err(0, 0),
            0o32 => self.spfun(cpu, b, chan, a2, a4 >> 8, a(5)),
            0o34 => match chan {
                0 | 2 => {
                    if a1 > rmon::END - 2 {
                        return Done::Err(0, 0);
                    }
                    let at = RMON + a1;
                    let old = Self::rd(b, at);
                    if chan == 2 {
                        Self::wr(b, at, a2);
                    }
                    cpu.r[0] = old;
                    Done::Ok(0)
                }
                1 | 3 => {
                    let old = match b.peek_user(a1) {
                        Some(v) => v,
                        None => return Done::Fatal(fatal::ADDRESS, "Invalid address"),
                    };
                    if chan == 3 {
                        if a1 >= dvk::board::IO_PAGE {
                            use pdp11::Bus;
                            let _ = b.write_word(a1 & !1, a2, false, cpu.cycles);
                        } else {
                            Self::wr(b, a1, a2);
                        }
                    }
                    cpu.r[0] = old;
                    Done::Ok(0)
                }
                _ => Done::Fatal(fatal::EMT, "Invalid EMT"),
            },
            0o35 => {
                self.scca = a1;
                Done::Ok(0)
            }
            0o40 => {
                let d = Self::rd(b, a1);
                let hi = Self::rd(b, a1.wrapping_add(2));
                let lo = Self::rd(b, a1.wrapping_add(4));
                if d != 0o177777 {
                    self.date = d;
                }
                if hi & 0o100000 == 0 {
                    self.ticks = ((hi as u64) << 16) | lo as u64;
                }
                self.update_time(b);
                Done::Ok(0)
            }
            0o42 | 0o43 => {
                if self.chans[chan.min(self.chans.len() - 1)].is_some() && chan < self.chans.len() {
                    return Done::Err(0, 0);
                }
                let (devw, name) = Self::dblk(b, a1);
                let Some(dev) = self.device(devw) else {
                    return Done::Fatal(fatal::NO_DEVICE, "No device");
                };
                let date = if a2 == 0 { self.date } else { a2 };
                let r = self.change_entry(dev, name, |fs| {
                    if code == 0o42 {
                        fs.set_date_word(&name, date)
                    } else {
                        fs.protect(&name, a2 & 0o377 != 0)
                    }
                });
                match r {
                    Ok(()) => Done::Ok(0),
                    Err(e) if e.not_found() => Done::Err(0, 1),
                    Err(_) => Done::Err(0, 2),
                }
            }
            _ => Done::Fatal(fatal::EMT, "Invalid EMT"),
        }
    }

    /// Changes a file's directory entry (`.SFDAT`, `.FPROT`); a folder keeps no dates.
    fn change_entry(
        &mut self,
        dev: Dev,
        name: FileName,
        f: impl FnOnce(&mut crate::volume::Fs<'_>) -> Result<(), rt11::Error>,
    ) -> Result<(), VolError> {
        let Dev::Vol(i) = dev else {
            return Err(VolError::Invalid("not file-structured"));
        };
        let v = self.vol_mut(i);
        if v.is_folder() {
            return v.folder_path(&name).map(|_| ()).ok_or(VolError::NotFound);
        }
        if v.read_only() {
            return Err(VolError::Invalid("read-only"));
        }
        f(&mut v.fs()?)?;
        v.flush(true).map_err(VolError::Host)
    }

    /// Version-1 requests: high nibble the function, low nibble the channel (rt11.md 1.4).
    fn v1(&mut self, cpu: &mut Cpu, b: &mut Board, code: u8) -> Done {
        let chan = (code & 0o17) as usize;
        let r0 = cpu.r[0];
        match code >> 4 {
            0 => self.delete(b, chan, r0),
            1 => self.lookup(cpu, b, chan, r0),
            2 => {
                let len = Self::arg(cpu, b, 0);
                match self.enter(cpu, b, chan, r0, len) {
                    Done::Ok(_) => Done::Ok(1),
                    Done::Err(_, c) => Done::Err(1, c),
                    d => d,
                }
            }
            4 => self.rename(b, chan, r0),
            5 => self.savestatus(b, chan, r0),
            6 => self.reopen(b, chan, r0),
            7 => {
                let _ = self.close(chan);
                Done::Ok(0)
            }
            8 | 9 => {
                let buf = Self::arg(cpu, b, 0);
                let wcnt = Self::arg(cpu, b, 1);
                let crtn = Self::arg(cpu, b, 2);
                match self.transfer(cpu, b, chan, r0, buf, wcnt, crtn, code >> 4 == 9) {
                    Done::Ok(_) => Done::Ok(3),
                    Done::Err(_, c) => Done::Err(3, c),
                    d => d,
                }
            }
            10 => Done::Ok(0),
            _ => Done::Fatal(fatal::EMT, "Invalid EMT"),
        }
    }

    fn dblk(b: &Board, a: u16) -> (u16, FileName) {
        (
            Self::rd(b, a),
            FileName {
                words: [
                    Self::rd(b, a.wrapping_add(2)),
                    Self::rd(b, a.wrapping_add(4)),
                    Self::rd(b, a.wrapping_add(6)),
                ],
            },
        )
    }

    fn new_channel(dev: Dev, name: FileName) -> Channel {
        Channel {
            dev,
            name,
            file: rt11::OpenFile::default(),
            host: None,
            whole: false,
            saved: false,
        }
    }

    pub(crate) fn lookup(&mut self, cpu: &mut Cpu, b: &mut Board, chan: usize, dblk: u16) -> Done {
        if self.chans[chan].is_some() {
            return Done::Err(0, 0);
        }
        let (devw, name) = Self::dblk(b, dblk);
        let Some(dev) = self.device(devw) else {
            return Done::Fatal(fatal::NO_DEVICE, "No device");
        };
        match self.open_file(dev, name) {
            Ok(c) => {
                cpu.r[0] = c.file.length as u16;
                self.chans[chan] = Some(c);
                Done::Ok(0)
            }
            Err(e) if e.bad_directory() => Done::Fatal(fatal::BAD_DIR, "Invalid directory"),
            Err(_) => Done::Err(0, 1),
        }
    }

    /// A channel on the whole of volume `v` (a name whose first word is 0): the image's
    /// blocks, or for a host folder a read-only snapshot of it as a volume.
    fn open_whole(v: &Volume, date: u16, mut c: Channel) -> Result<Channel, VolError> {
        c.whole = true;
        if v.is_folder() {
            let img = v
                .folder_view(date)
                .ok_or(VolError::Invalid("too many files for one RT-11 directory"))?;
            c.file = rt11::OpenFile::whole((img.len() / BLOCK) as u32);
            c.host = Some((img, false));
        } else {
            c.file = rt11::OpenFile::whole(v.blocks() as u32);
        }
        Ok(c)
    }

    /// Opens an existing file, or the whole device when the name's first word is 0
    /// (rt11.md 1.2: a non-file-structured .LOOKUP; the other words do not matter).
    pub(crate) fn open_file(&mut self, dev: Dev, name: FileName) -> Result<Channel, VolError> {
        let mut c = Self::new_channel(dev, name);
        let Dev::Vol(i) = dev else {
            return Ok(c);
        };
        let date = self.date;
        let v = &mut self.vols[i];
        if name.words[0] == 0 {
            return Self::open_whole(v, date, c);
        }
        if v.is_folder() {
            let path = v.folder_path(&name).ok_or(VolError::NotFound)?;
            let mut data = std::fs::read(&path).map_err(|e| VolError::Host(e.to_string()))?;
            let blocks = data.len().div_ceil(BLOCK);
            data.resize(blocks * BLOCK, 0);
            c.file.length = blocks.min(0o177777) as u32;
            c.host = Some((data, false));
            return Ok(c);
        }
        c.file = rt11::OpenFile::lookup(&v.fs()?, &name)?;
        Ok(c)
    }

    pub(crate) fn enter(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        chan: usize,
        dblk: u16,
        want: u16,
    ) -> Done {
        if self.chans[chan].is_some() {
            return Done::Err(0, 0);
        }
        let (devw, name) = Self::dblk(b, dblk);
        let Some(dev) = self.device(devw) else {
            return Done::Fatal(fatal::NO_DEVICE, "No device");
        };
        match self.create_file(dev, name, want, chan as u16) {
            Ok(c) => {
                cpu.r[0] = c.file.length as u16;
                self.chans[chan] = Some(c);
                Done::Ok(0)
            }
            Err(e) if e.protected() => Done::Err(0, 3),
            Err(e) if e.bad_directory() => Done::Fatal(fatal::BAD_DIR, "Invalid directory"),
            Err(_) => Done::Err(0, 1),
        }
    }

    /// Creates a tentative file of `want` blocks (rt11.md 1.4 `.ENTER`).
    pub(crate) fn create_file(
        &mut self,
        dev: Dev,
        name: FileName,
        want: u16,
        chan: u16,
    ) -> Result<Channel, VolError> {
        let mut c = Self::new_channel(dev, name);
        let Dev::Vol(i) = dev else {
            c.file.length = 0o177777;
            return Ok(c);
        };
        let date = self.date;
        let v = self.vol_mut(i);
        if name.words[0] == 0 {
            return Self::open_whole(v, date, c);
        }
        if v.read_only() {
            return Err(VolError::Invalid("read-only"));
        }
        if v.is_folder() {
            c.file.length = match want {
                0 | 0o177777 => 0o77777,
                n => n as u32,
            };
            c.host = Some((Vec::new(), true));
            c.file.tentative = true;
            return Ok(c);
        }
        let size = match want {
            0 => rt11::EnterSize::Default,
            0o177777 => rt11::EnterSize::Largest,
            n => rt11::EnterSize::Blocks(n as u32),
        };
        let date = rt11::Date::from_word(date).ok().flatten();
        c.file = rt11::OpenFile::enter(&mut v.fs()?, &name, size, 0, chan as u8, date)?;
        Ok(c)
    }

    /// `.CLOSE`: a tentative file becomes permanent (an older one of that name goes).
    pub(crate) fn close(&mut self, chan: usize) -> Result<(), VolError> {
        let Some(c) = self.chans[chan].take() else {
            return Ok(());
        };
        let Dev::Vol(i) = c.dev else { return Ok(()) };
        let v = self.vol_mut(i);
        if let Some((data, changed)) = &c.host {
            if *changed {
                let path = v
                    .folder_new_path(&c.name)
                    .ok_or(VolError::Invalid("not a folder"))?;
                let n = if c.file.tentative {
                    (c.file.used as usize * BLOCK).min(data.len())
                } else {
                    data.len()
                };
                dvk::files::write_atomic(&path, &data[..n])
                    .map_err(|e| VolError::Host(format!("{}: {e}", path.display())))?;
            }
            return Ok(());
        }
        if c.file.tentative {
            match c.file.close(&mut v.fs()?) {
                // The program rewrote the directory under its tentative file (a squeeze
                // through a whole-device channel): nothing to close.
                Ok(()) | Err(rt11::Error::NoTentative(_)) => {}
                Err(e) => return Err(e.into()),
            }
        }
        if let Err(e) = v.flush(true) {
            self.host_messages.push(e);
        }
        Ok(())
    }

    /// `.PURGE`: the channel is freed; a tentative file is dropped.
    pub(crate) fn purge(&mut self, chan: usize) {
        let Some(c) = self.chans.get_mut(chan).and_then(|c| c.take()) else {
            return;
        };
        // A tentative file is gone already when the program rewrote the directory under
        // it (see `close`).
        if let (Dev::Vol(i), true, None) = (c.dev, c.file.tentative, &c.host)
            && let Ok(mut fs) = self.vol_mut(i).fs()
        {
            let _ = c.file.purge(&mut fs);
        }
    }

    fn delete(&mut self, b: &mut Board, chan: usize, dblk: u16) -> Done {
        if self.chans[chan].is_some() {
            return Done::Err(0, 0);
        }
        let (devw, name) = Self::dblk(b, dblk);
        let Some(dev) = self.device(devw) else {
            return Done::Fatal(fatal::NO_DEVICE, "No device");
        };
        match self.delete_file(dev, name) {
            Ok(()) => Done::Ok(0),
            Err(e) if e.not_found() => Done::Err(0, 1),
            Err(e) if e.protected() => Done::Err(0, 3),
            Err(_) => Done::Err(0, 2),
        }
    }

    pub(crate) fn delete_file(&mut self, dev: Dev, name: FileName) -> Result<(), VolError> {
        let Dev::Vol(i) = dev else {
            return Err(VolError::Invalid("not file-structured"));
        };
        let v = self.vol_mut(i);
        if v.is_folder() {
            let p = v.folder_path(&name).ok_or(VolError::NotFound)?;
            return std::fs::remove_file(&p).map_err(|e| VolError::Host(e.to_string()));
        }
        if v.read_only() {
            return Err(VolError::Invalid("read-only"));
        }
        v.fs()?.delete(&name)?;
        v.flush(true).map_err(VolError::Host)
    }

    fn rename(&mut self, b: &mut Board, chan: usize, dblk: u16) -> Done {
        if self.chans[chan].is_some() {
            return Done::Err(0, 0);
        }
        let (devw, old) = Self::dblk(b, dblk);
        let (_, new) = Self::dblk(b, dblk.wrapping_add(8));
        let Some(dev) = self.device(devw) else {
            return Done::Fatal(fatal::NO_DEVICE, "No device");
        };
        match self.rename_file(dev, old, new) {
            Ok(()) => Done::Ok(0),
            Err(e) if e.not_found() => Done::Err(0, 1),
            Err(e) if e.protected() => Done::Err(0, 3),
            Err(_) => Done::Err(0, 2),
        }
    }

    pub(crate) fn rename_file(
        &mut self,
        dev: Dev,
        old: FileName,
        new: FileName,
    ) -> Result<(), VolError> {
        let Dev::Vol(i) = dev else {
            return Err(VolError::Invalid("not file-structured"));
        };
        let v = self.vol_mut(i);
        if v.is_folder() {
            let from = v.folder_path(&old).ok_or(VolError::NotFound)?;
            let to = v.folder_new_path(&new).ok_or(VolError::NotFound)?;
            return std::fs::rename(from, to).map_err(|e| VolError::Host(e.to_string()));
        }
        if v.read_only() {
            return Err(VolError::Invalid("read-only"));
        }
        v.fs()?.rename_replacing(&old, &new)?;
        v.flush(true).map_err(VolError::Host)
    }

    /// `.SPFUN` (rt11.md 1.4 code 32). An attached image takes function 373 (its size in
    /// blocks, one word at `buf`); a device with no special functions (TT, LP, NL, a host
    /// folder) and a function the device does not have get error 0, a closed channel
    /// error 2, as `.READ` (see the crate docs). A completion routine runs as for `.READ`.
    fn spfun(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        chan: usize,
        buf: u16,
        func: u16,
        crtn: u16,
    ) -> Done {
        let Some(c) = &self.chans[chan] else {
            return Done::Err(0, 2);
        };
        let size = match c.dev {
            Dev::Vol(i) if c.host.is_none() && !self.vols[i].is_folder() => self.vols[i].blocks(),
            _ => return Done::Err(0, 0),
        };
        if func != SF_SIZE {
            return Done::Err(0, 0);
        }
        if buf & 1 != 0 || buf >= RMON - 1 {
            return Done::Fatal(fatal::ADDRESS, "Invalid address");
        }
        Self::wr(b, buf, size);
        if crtn > 1 {
            Self::set_carry(cpu, b, false);
            Self::wb(b, syscom::ERRBYT, 0);
            self.call_routine(cpu, b, crtn, 0, chan as u16);
            return Done::Moved;
        }
        Done::Ok(0)
    }

    fn savestatus(&mut self, b: &mut Board, chan: usize, cblk: u16) -> Done {
        let Some(c) = &self.chans[chan] else {
            return Done::Err(0, 0);
        };
        if c.file.tentative {
            return Done::Err(0, 1);
        }
        let (idx, _) = self.dev_index(c.dev);
        let csw = 0o100000 | (idx << 1);
        let words = if c.host.is_some() {
            // A host-folder file has no blocks on a volume: the block remembers its slot
            // in the host's list of saved channels.
            let c = c.clone();
            self.saved_host.push(c);
            [csw, (self.saved_host.len() - 1) as u16, 0, 0, SAVED_HOST]
        } else {
            let dev = match c.dev {
                Dev::Vol(i) => i as u16,
                Dev::Tt => 0o177775,
                Dev::Lp => 0o177774,
                Dev::Nl => 0o177773,
            };
            let [start, len, used] = c.status();
            [csw | (c.whole as u16), start, len, used, dev]
        };
        for (i, v) in words.iter().enumerate() {
            Self::wr(b, cblk.wrapping_add(2 * i as u16), *v);
        }
        self.chans[chan] = None;
        Done::Ok(0)
    }

    fn reopen(&mut self, b: &mut Board, chan: usize, cblk: u16) -> Done {
        if self.chans[chan].is_some() {
            return Done::Err(0, 0);
        }
        let w: Vec<u16> = (0..5)
            .map(|i| Self::rd(b, cblk.wrapping_add(2 * i)))
            .collect();
        if w[4] == SAVED_HOST {
            return match self.saved_host.get(w[1] as usize) {
                Some(c) => {
                    self.chans[chan] = Some(c.clone());
                    Done::Ok(0)
                }
                None => Done::Err(0, 0),
            };
        }
        let dev = match w[4] {
            0o177775 => Dev::Tt,
            0o177774 => Dev::Lp,
            0o177773 => Dev::Nl,
            i if (i as usize) < self.vols.len() => Dev::Vol(i as usize),
            _ => return Done::Err(0, 0),
        };
        let mut c = Self::new_channel(dev, FileName::default());
        c.whole = w[0] & 1 != 0;
        c.file = rt11::OpenFile {
            start: w[1] as u32,
            length: w[2] as u32,
            used: w[3] as u32,
            tentative: false,
        };
        self.chans[chan] = Some(c);
        Done::Ok(0)
    }

    /// `.READ`/`.WRITE` in all three forms (rt11.md 1.4 code 10/11).
    #[allow(clippy::too_many_arguments)]
    fn transfer(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        chan: usize,
        blk: u16,
        buf: u16,
        wcnt: u16,
        crtn: u16,
        write: bool,
    ) -> Done {
        let Some(c) = self.chans.get(chan).and_then(|c| c.as_ref()) else {
            return Done::Err(0, 2);
        };
        let dev = c.dev;
        let words = wcnt as u32;
        if words > 0 && (buf as u32 + 2 * words > RMON as u32 || buf & 1 != 0) {
            return Done::Fatal(fatal::ADDRESS, "Invalid address");
        }
        let is_host = self.chans[chan].as_ref().is_some_and(|c| c.host.is_some());
        let result = match dev {
            _ if is_host => self.block_io(b, chan, 0, blk, buf, words, write),
            Dev::Tt => {
                if write {
                    let bytes: Vec<u8> = (0..2 * words)
                        .map(|k| Self::rb(b, buf.wrapping_add(k as u16)))
                        .filter(|&x| x != 0)
                        .collect();
                    self.term.print(&bytes);
                    Ok(words as u16)
                } else {
                    Err(0)
                }
            }
            Dev::Nl => {
                if write {
                    Ok(words as u16)
                } else {
                    Err(0)
                }
            }
            Dev::Lp => {
                if write {
                    let bytes: Vec<u8> = (0..2 * words)
                        .map(|k| Self::rb(b, buf.wrapping_add(k as u16)))
                        .filter(|&x| x != 0)
                        .collect();
                    if let Some(p) = &self.lp {
                        use std::io::Write;
                        let r = std::fs::OpenOptions::new()
                            .create(true)
                            .append(true)
                            .open(p)
                            .and_then(|mut f| f.write_all(&bytes));
                        if let Err(e) = r {
                            self.host_messages.push(format!("{}: {e}", p.display()));
                            return Done::Err(0, 1);
                        }
                    }
                    Ok(words as u16)
                } else {
                    Err(0)
                }
            }
            Dev::Vol(i) => self.block_io(b, chan, i, blk, buf, words, write),
        };
        match result {
            Ok(n) => {
                cpu.r[0] = n;
                if crtn > 1 {
                    let pop = 0;
                    Self::pop_args(cpu, b, pop);
                    Self::set_carry(cpu, b, false);
                    Self::wb(b, syscom::ERRBYT, 0);
                    self.call_routine(cpu, b, crtn, 0, chan as u16);
                    return Done::Moved;
                }
                Done::Ok(0)
            }
            Err(code) => {
                cpu.r[0] = 0;
                Done::Err(0, code)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn block_io(
        &mut self,
        b: &mut Board,
        chan: usize,
        vol: usize,
        blk: u16,
        buf: u16,
        words: u32,
        write: bool,
    ) -> Result<u16, u8> {
        let c = self.chans[chan].as_mut().expect("open channel");
        let Some(span) = c.file.span(blk as u32, words) else {
            return Err(0);
        };
        let (n, short) = (span.words, span.short);
        let bytes = 2 * n as usize;
        let off = blk as usize * BLOCK;
        if let Some((data, changed)) = c.host.as_mut() {
            if write && c.whole {
                // The snapshot of a folder's directory cannot be written.
                return Err(1);
            }
            if write {
                if data.len() < off + bytes {
                    data.resize((off + bytes).div_ceil(BLOCK) * BLOCK, 0);
                }
                for k in 0..bytes {
                    data[off + k] = Self::rb(b, buf.wrapping_add(k as u16));
                }
                *changed = true;
                c.file.used = c.file.used.max(blk as u32 + bytes.div_ceil(BLOCK) as u32);
            } else {
                for k in 0..bytes {
                    let v = data.get(off + k).copied().unwrap_or(0);
                    Self::wb(b, buf.wrapping_add(k as u16), v);
                }
            }
            return if short && write { Err(0) } else { Ok(n as u16) };
        }
        if write {
            self.changed[vol] = true;
        }
        let dev = self.vols[vol].image_file_mut().ok_or(1u8)?;
        if write {
            let data: Vec<u8> = (0..bytes)
                .map(|k| Self::rb(b, buf.wrapping_add(k as u16)))
                .collect();
            // A partial last block is zero-filled, as a block device writes whole blocks.
            c.file.write(dev, blk as u32, &data).map_err(|_| 1u8)?;
            if short {
                return Err(0);
            }
        } else {
            let (data, _) = c
                .file
                .read(dev, blk as u32, n)
                .map_err(|_| 1u8)?
                .ok_or(0u8)?;
            for (k, v) in data.into_iter().enumerate() {
                Self::wb(b, buf.wrapping_add(k as u16), v);
            }
        }
        Ok(n as u16)
    }

    /// `.CHAIN`: the program named at 500 replaces this one, 500-777 kept.
    fn chain(&mut self, cpu: &mut Cpu, b: &mut Board) -> Done {
        let (devw, name) = Self::dblk(b, syscom::CHAIN_NAME);
        let keep: Vec<u8> = (0o500..0o1000).map(|a| Self::rb(b, a)).collect();
        match self.load_from_volume(cpu, b, devw, name) {
            Ok(()) => {
                for (k, v) in keep.iter().enumerate() {
                    Self::wb(b, 0o500 + k as u16, *v);
                }
                let j = Self::jsw(b);
                Self::wr(b, syscom::JSW, j | jsw::CHAIN);
                Done::Moved
            }
            Err(msg) => {
                self.abort(cpu, b, &msg);
                Done::Moved
            }
        }
    }
}
