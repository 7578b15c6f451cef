//! The RAFOS-like monitor layer: RT-11 SJ programs run on the emulated DVK-3 without a
//! copy of the operating system.
//!
//! # How it is built
//!
//! RAFOS is the Soviet RT-11 SJ. This layer is its resident monitor split in two:
//!
//! - the guest part, `roms/rafos/rafos.mac`, at RMON = 156000 (the top kilobyte of user
//!   RAM): the RMON fixed-offset table programs read through @#54 (rt11.md 1.10), the
//!   code they call through it (.INTEN at +0, $MTPS/$MFPS at +360/+362), and the entries
//!   of the vectors the monitor owns: EMT (30), trap to 4 and 10, console receiver and
//!   transmitter (60, 64) and the 50 Hz EVNT clock (100);
//! - the services, here in Rust. Each guest entry writes a request code to the service
//!   port at 177700 (`dvk::service`), which exists only while this layer is attached: the
//!   board ends the CPU batch, and [`dvk::Machine`] calls [`Rafos`] with the CPU and the
//!   board. The service reads and writes registers, the stacked PC and PS (the C bit of
//!   a request), memory, byte 52, the console UART's registers and the volumes.
//!
//! A program sees a monitor made of PDP-11 code at fixed addresses: it cannot tell the
//! services are not PDP-11 code except by their timing (a request takes the few cycles
//! of the guest entry, whatever it does). Console output goes out through the UART, one
//! character per transmitter interrupt, so the terminal shows exactly what a program
//! wrote, at the line's speed.
//!
//! # Choices where the sources are silent (rt11.md "unconfirmed")
//!
//! - The EMT vector's PS is 000, so interrupts are taken while a request waits (a request
//!   that must wait moves the PC to `WAIT` in the guest and is issued again after the
//!   interrupt). `.TTINR`/`.TTOUTR` wait instead of returning C=1 unless JSW bit 6 is set.
//! - The USR is resident: `.SETTOP` grants at most 155776, `.LOCK/.UNLOCK` do nothing,
//!   `.FETCH` loads nothing and returns its address unchanged (every handler is resident).
//! - Successful requests clear byte 52 (rt11.md 1.5).
//! - KOI-7: SO (016) and SI (017) select the Cyrillic and Latin halves and are passed to
//!   the program; SI typed while already in Latin is ^O. Lowercase folding (JSW bit 14
//!   clear) leaves Cyrillic (after SO) alone, since KOI-7 uppercase Cyrillic lives at
//!   140-176 (rt11.md 6.1).
//! - Rubout echoes as BS SP BS (a screen terminal), ^U as `^U` CR LF.
//! - The date: host years after 1999 are shown 28 years earlier ([`calendar_year`]), at
//!   boot and in the `DATE` command, so `.DATE` and the RMON date word hold 20-Dec-98 on
//!   20-Dec-2026. The reference volume's DIR.SAV (`DIR B03.00`) cannot show a later
//!   year: it prints `-BAD-` for a word with the V5.5 age bits (bits 14-15, needed from
//!   2004) and the year as 72 + bits 0-4 in decimal (2003 is `103`), as the test
//!   `dir_heads_its_listing_with_the_monitor_date_and_shows_no_year_past_1999` shows.
//!   A program that sets a date with `.SDTTM` gets the word it gives.
//! - `.SPFUN`: an attached image has one special function, 373 (the size in blocks,
//!   one word into the buffer, as DEC's DY/DU/DL/DW handlers have it; what RAFOS's
//!   MX.SYS and MY.SYS take is not known), and `.DSTATUS` shows bit 10 (SPFUN$) for it.
//!   Another function, and any function on TT, LP, NL or a host folder, is error 0; a
//!   closed channel error 2 (the PRM's codes for `.READ`; RT-11's answer unconfirmed).
//! - `.CDFN` moves the channel table into the program's area (`.GTJB` word 3 points
//!   there, the table is kept there as well as at RMON+4); asking for no more channels
//!   than there are is error 0. `.SRESET` goes back to 16 channels at RMON+4.
//! - ^C: one ends a program waiting in a request (at the monitor's WAIT, for the
//!   terminal, the clock or output room), two in a row end it anywhere (rt11.md 1.8).
//!   One ^C that comes while the program is not at the WAIT ends it at its next request
//!   that waits, unless another key comes first or it returns to the monitor: so the
//!   instant a waiting request is issued again after an interrupt (the guest at the EMT
//!   entry, not yet told to wait) is no hole. RT-11 keeps the ^C in the input ring for
//!   the next read; which requests end the program on it here is this layer's choice.
//! - ^O ends at the next ^O, `.RCTRLO`, a program's start and any return to the
//!   keyboard monitor (`.EXIT`, ^C^C, a fatal error). ^S holds all output, echo included,
//!   until ^Q; a program writing meanwhile waits once 64 characters are queued.
//! - Device status codes: TT 4, LP 3, NL 25; MX 41 and MY 42 are this layer's (the
//!   RAFOS codes are not known); a host folder reports 42 as well.
//! - Volumes attached as MX0-MX3 and MY0-MY3 are in the board's MX and MY controllers'
//!   drives too, as mirrors of the layer's images: a program driving a controller itself
//!   sees the layer's disk, and the layer sees what it wrote there before its next
//!   service; the layer alone writes the files (a read-only volume's drive is
//!   write-protected). SY and DK given alone have no drive; an image of a size the
//!   controller does not take stays the layer's alone (a host message says so).
//! - Attached images live in memory; after every request the blocks it changed are
//!   written through to the file in place, the highest block first (file data before
//!   the directory that names it), and synced to the host's disk when a file is closed,
//!   a program exits and the run ends: a crash loses at most the block being written,
//!   and a tentative file the program never closed is not in the directory, as on RT-11.
//! - A program that overwrites the monitor's code gets
//!   `?MON-F-Monitor overwritten` at its next request or clock tick, or when the wrecked
//!   code drops the CPU into HALT mode; the resident part is reloaded and the keyboard
//!   monitor takes over (a one-shot run ends with exit 1).
//! - A host folder opened as a whole device (a `.LOOKUP` whose name's first word is 0)
//!   reads a snapshot: home block, directory, the files in name order, each padded to
//!   whole blocks and dated today ([`volume::Volume::folder_view`]); writing to it is a
//!   hard error (err 1). Files go into and out of the folder only by name.
//! - A HALT with the monitor intact leaves the CPU to the ROM's console monitor, as on
//!   the machine; in a one-shot run it is `?MON-F-Program halted at PC` and exit 1 (this
//!   layer's message: RT-11 has none, the machine just halts).

pub mod boot;
pub mod csi;
mod emt;
mod kmon;
pub mod layout;
pub mod sav;
pub mod term;
pub mod volume;

use dvk::Board;
use layout::*;
use pdp11::Cpu;
use rt11::rad50;
use rt11::{BlockDevice, FileName};
use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;
use volume::Volume;

/// The channel an overlaid program reads its overlays from (rt11.md 2.1: channel 17).
pub const OVERLAY_CHANNEL: usize = 0o17;

/// What a device name stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dev {
    /// An attached volume (index into the volumes).
    Vol(usize),
    /// The terminal.
    Tt,
    /// The line printer (a host file).
    Lp,
    /// The null device.
    Nl,
}

/// An open channel.
#[derive(Debug, Clone)]
pub struct Channel {
    /// The device.
    pub dev: Dev,
    /// The file.
    pub name: FileName,
    /// Its start block (on an image), length, highest block written + 1, and whether it
    /// is tentative (`.ENTER`).
    pub file: rt11::OpenFile,
    /// A host-folder file: its bytes, and whether they changed.
    pub host: Option<(Vec<u8>, bool)>,
    /// Opened on the whole device (no file name).
    pub whole: bool,
    /// The channel's `.SAVESTATUS` was taken: closing it does nothing.
    pub saved: bool,
}

impl Channel {
    /// The start block, length and highest block written + 1, as the channel status
    /// words hold them (`.SAVESTATUS`, the channel table at RMON+4).
    pub fn status(&self) -> [u16; 3] {
        let f = &self.file;
        [f.start as u16, f.length as u16, f.used as u16]
    }
}

/// A pending mark-time request.
#[derive(Debug, Clone)]
struct Timer {
    at: u64,
    crtn: u16,
    id: u16,
}

/// How the layer is set up.
#[derive(Debug, Clone, Default)]
pub struct Config {
    /// Volumes by device name (SY, DK, MX0-3, MY0-3), images or folders.
    pub volumes: Vec<(String, Volume)>,
    /// LP: output file.
    pub lp: Option<PathBuf>,
    /// One-shot: the program (a host file) and its command line.
    pub one_shot: Option<(PathBuf, String)>,
    /// Date (`.DATE` word) and ticks since midnight at boot; `None` takes the host's.
    pub clock: Option<(u16, u64)>,
    /// The volume SY (and DK, unless given) stands for when SY is not named; `None`: the
    /// first volume by name.
    pub system: Option<String>,
}

/// The monitor layer's state.
#[derive(Debug, Clone)]
pub struct Rafos {
    cfg_one_shot: Option<(PathBuf, String)>,
    vols: Vec<Volume>,
    names: BTreeMap<String, Dev>,
    /// Each volume's physical name and unit, as $PNAME and the channel table show it.
    phys: Vec<(String, u8)>,
    assigns: BTreeMap<String, String>,
    lp: Option<PathBuf>,
    /// The terminal.
    pub term: term::Term,
    chans: Vec<Option<Channel>>,
    /// Host-folder channels kept by `.SAVESTATUS`.
    saved_host: Vec<Channel>,
    /// Each volume's drive on the board's MX or MY controller, for a volume attached as
    /// MX0-MX3 or MY0-MY3 (the drive holds a mirror of the layer's image, see
    /// [`Rafos::attach_drives`]).
    drives: Vec<Option<(dvk::disk::Controller, usize)>>,
    /// Volumes the layer changed since their drives' mirrors were brought up to date.
    changed: Vec<bool>,
    /// The program's own channel area from `.CDFN` (5 words a channel), where the channel
    /// table is kept from then on and `.GTJB` points.
    cdfn_area: Option<u16>,
    /// A program is running (else the keyboard monitor).
    running: bool,
    /// The running program's file, for `.CHAIN` and messages.
    program: Option<String>,
    date: u16,
    ticks: u64,
    timers: Vec<Timer>,
    twait_until: Option<u64>,
    serr: bool,
    trpset: u16,
    scca: u16,
    sfpa: u16,
    /// Command lines the keyboard monitor takes before the terminal's (indirect files,
    /// lines passed on `.EXIT`).
    kmon_lines: VecDeque<String>,
    /// A command line for the program's first CSI or .GTLIN request (`RUN PROG LINE`),
    /// and whether the program exits at its next one.
    passed_line: Option<String>,
    exit_after_line: bool,
    prompt_pending: bool,
    csi_prompted: bool,
    exit: Option<i32>,
    exit_when_drained: Option<i32>,
    one_shot_started: bool,
    /// The CPU is in the ROM's HALT-mode monitor by the program's doing (checked once).
    in_rom: bool,
    /// Messages for the host (damaged .SAV files and the like), taken by the runner.
    pub host_messages: Vec<String>,
    image: &'static [u8],
    /// On standby ([`Rafos::standby`]): the configuration to boot with when a boot block
    /// asks.
    standby: Option<Box<Config>>,
}

/// A request's outcome.
pub(crate) enum Done {
    /// Success: pop this many argument words, C clear.
    Ok(usize),
    /// Error: pop, C set, byte 52 = code.
    Err(usize, u8),
    /// Fatal monitor error: under `.SERR` C set and the negative code in byte 52, else
    /// `?MON-F-` and an abort.
    Fatal(i8, &'static str),
    /// The request waits: WAIT in the guest, then it is issued again.
    Wait,
    /// The request moved the CPU itself (exit, chain, a completion routine).
    Moved,
}

impl Rafos {
    /// A layer for this configuration. Device names are checked here.
    pub fn new(cfg: Config) -> Result<Rafos, String> {
        let image = dvk_roms::get("rafos")
            .ok_or("the resident monitor (roms/rafos) is not built in")?
            .image;
        let mut names = BTreeMap::new();
        let mut vols = Vec::new();
        let mut phys = Vec::new();
        if cfg.volumes.len() > PNAME_LEN - 3 {
            return Err(format!("at most {} volumes can be attached", PNAME_LEN - 3));
        }
        for (name, vol) in cfg.volumes {
            let n = name.to_ascii_uppercase();
            let n = match n.as_str() {
                "SY" | "SY0" => "SY".to_string(),
                "DK" | "DK0" => "DK".to_string(),
                "MX" => "MX0".into(),
                "MY" => "MY0".into(),
                "MX0" | "MX1" | "MX2" | "MX3" | "MY0" | "MY1" | "MY2" | "MY3" => n,
                _ => {
                    return Err(format!(
                        "device {name}: volumes attach as SY, DK, MX0-MX3 or MY0-MY3"
                    ));
                }
            };
            if names.contains_key(&n) {
                return Err(format!("device {n} is given twice"));
            }
            let (pn, unit) = match n.as_bytes() {
                [a, b, u @ b'0'..=b'3'] => (format!("{}{}", *a as char, *b as char), u - b'0'),
                _ => (n.clone(), 0),
            };
            phys.push((pn, unit));
            names.insert(n, Dev::Vol(vols.len()));
            vols.push(vol);
        }
        if !names.contains_key("SY") {
            // SY is the system volume when one is named, else the first volume, if any.
            let system = cfg.system.as_ref().and_then(|s| names.get(s).copied());
            if let Some(d) = system.or_else(|| names.values().next().copied()) {
                names.insert("SY".into(), d);
            }
        }
        if !names.contains_key("DK")
            && let Some(&d) = names.get("SY")
        {
            names.insert("DK".into(), d);
        }
        names.insert("TT".into(), Dev::Tt);
        names.insert("NL".into(), Dev::Nl);
        if cfg.lp.is_some() {
            names.insert("LP".into(), Dev::Lp);
        }
        let (date, ticks) = cfg.clock.unwrap_or_else(host_clock);
        let drives: Vec<_> = phys
            .iter()
            .zip(&vols)
            .map(|((pn, unit), v)| match pn.as_str() {
                _ if v.is_folder() => None,
                "MX" => Some((dvk::disk::Controller::Mx, *unit as usize)),
                "MY" => Some((dvk::disk::Controller::My, *unit as usize)),
                _ => None,
            })
            .collect();
        let changed = vec![false; vols.len()];
        Ok(Rafos {
            cfg_one_shot: cfg.one_shot,
            vols,
            names,
            phys,
            assigns: BTreeMap::new(),
            lp: cfg.lp,
            term: term::Term::default(),
            chans: vec![None; 16],
            saved_host: Vec::new(),
            drives,
            changed,
            cdfn_area: None,
            running: false,
            program: None,
            date,
            ticks,
            timers: Vec::new(),
            twait_until: None,
            serr: false,
            trpset: 0,
            scca: 0,
            sfpa: 0,
            kmon_lines: VecDeque::new(),
            passed_line: None,
            exit_after_line: false,
            prompt_pending: false,
            csi_prompted: false,
            exit: None,
            exit_when_drained: None,
            in_rom: false,
            one_shot_started: false,
            host_messages: Vec::new(),
            image,
            standby: None,
        })
    }

    /// A layer on standby: attached to the board (the service port answers) but not
    /// booted; the power-up path and the monitor ROM run as without it until a boot block
    /// writes the boot request ([`boot`]). Then the images in the hardware drives become
    /// its volumes, next to those in `cfg`, the one booted as SY.
    pub fn standby(cfg: Config) -> Result<Rafos, String> {
        let mut r = Rafos::new(Config {
            volumes: Vec::new(),
            one_shot: None,
            ..cfg.clone()
        })?;
        r.standby = Some(Box::new(cfg));
        Ok(r)
    }

    /// True while on standby.
    pub fn on_standby(&self) -> bool {
        self.standby.is_some()
    }

    /// The boot request of a boot block: R0 = the unit, R1 = the controller's CSR. The
    /// hardware drives' images become volumes MX0-MX3 and MY0-MY3 (the booted one SY),
    /// and the layer boots. When the booted image cannot be a volume, the reason goes to
    /// the host's messages, nothing changes, and the boot block's next instruction runs.
    fn boot_request(&mut self, cpu: &mut Cpu, b: &mut Board) {
        let Some(cfg) = self.standby.as_deref() else {
            return;
        };
        let unit = (cpu.r[0] & 3) as usize;
        let booted = match cpu.r[1] {
            boot::MX_CSR => format!("MX{unit}"),
            boot::MY_CSR => format!("MY{unit}"),
            csr => {
                self.host_messages.push(format!(
                    "boot request from a controller at {csr:06o}: only MX (177130) and MY (172140) boot the layer"
                ));
                return;
            }
        };
        // Open every image first, so that a refusal leaves the drives as they were.
        let mut opened = Vec::new();
        let mut messages = Vec::new();
        let drives = [
            ("MX", b.mx.as_ref().map(|c| &c.drives)),
            ("MY", b.my.as_ref().map(|c| &c.drives)),
        ];
        for (ctl, drives) in drives {
            for (u, img) in drives.into_iter().flatten().enumerate() {
                let Some(img) = img else { continue };
                let name = format!("{ctl}{u}");
                match Volume::open_image(&img.path, img.read_only()) {
                    Ok(v) => opened.push((name, v)),
                    Err(e) if name == booted => {
                        self.host_messages
                            .push(format!("{booted}: cannot boot: {e}"));
                        return;
                    }
                    Err(e) => messages.push(format!("{name}: stays a hardware drive: {e}")),
                }
            }
        }
        if !opened.iter().any(|(n, _)| *n == booted) {
            self.host_messages
                .push(format!("{booted}: cannot boot: no image in the drive"));
            return;
        }
        let mut cfg = cfg.clone();
        cfg.volumes
            .retain(|(n, _)| !opened.iter().any(|(o, _)| o.eq_ignore_ascii_case(n)));
        let names: Vec<String> = opened.iter().map(|(n, _)| n.clone()).collect();
        cfg.volumes.extend(opened);
        cfg.system = Some(booted);
        let layer = match Rafos::new(cfg) {
            Ok(l) => l,
            Err(e) => {
                self.host_messages.push(format!("cannot boot: {e}"));
                return;
            }
        };
        // The layer owns the images now: the hardware drives are emptied, and its boot
        // puts mirrors of the layer's images in them (attach_drives).
        for n in &names {
            let u = usize::from(n.as_bytes()[2] - b'0');
            let drive = match &n[..2] {
                "MX" => b.mx.as_mut().map(|c| &mut c.drives[u]),
                _ => b.my.as_mut().map(|c| &mut c.drives[u]),
            };
            if let Some(d) = drive {
                *d = None;
            }
        }
        messages.append(&mut self.host_messages);
        *self = layer;
        self.host_messages = messages;
        let _ = dvk::service::Service::boot(self, cpu, b);
    }

    /// A volume for writing; its drive's mirror is brought up to date after the request.
    pub(crate) fn vol_mut(&mut self, i: usize) -> &mut Volume {
        self.changed[i] = true;
        &mut self.vols[i]
    }

    /// Puts a mirror of each MX0-MX3 and MY0-MY3 image in its drive on the board's MX or
    /// MY controller, so that a program driving the controller itself sees the disk the
    /// layer sees (a boot block, a disk copier, a formatter's check). The layer stays the
    /// file's one writer: what the guest writes through the controller goes into the
    /// layer's image before the layer's next service ([`Rafos::pull_drives`]) and from
    /// there to the file, and what the layer writes goes into the mirror after each
    /// service ([`Rafos::push_drives`]). A read-only volume's drive is write-protected.
    /// An image of a size the controller does not take stays the layer's alone (a host
    /// message says so); SY and DK, when not named as a drive too, have none.
    fn attach_drives(&mut self, b: &mut Board) {
        use dvk::disk::{Controller, Image};
        for (i, d) in self.drives.clone().iter().enumerate() {
            let Some((ctl, unit)) = *d else { continue };
            let v = &self.vols[i];
            let (Some(data), volume::Backing::Image(file)) = (v.image(), &v.backing) else {
                continue;
            };
            match Image::mirror(file.path(), ctl, data.to_vec(), v.read_only()) {
                Ok(img) => {
                    let slot = match ctl {
                        Controller::Mx => &mut b.mx.get_or_insert_with(dvk::mx::Mx::new).drives,
                        Controller::My => &mut b.my.get_or_insert_with(dvk::my::My::new).drives,
                    };
                    slot[unit] = Some(img);
                }
                Err(e) => {
                    self.drives[i] = None;
                    self.host_messages.push(format!(
                        "{}{unit}: {e}; only the monitor layer reads and writes it",
                        ctl.name().to_ascii_uppercase()
                    ));
                }
            }
        }
    }

    /// The image in a controller's drive.
    fn drive_mut(
        b: &mut Board,
        d: (dvk::disk::Controller, usize),
    ) -> Option<&mut dvk::disk::Image> {
        let drives = match d.0 {
            dvk::disk::Controller::Mx => &mut b.mx.as_mut()?.drives,
            dvk::disk::Controller::My => &mut b.my.as_mut()?.drives,
        };
        drives[d.1].as_mut()
    }

    /// Sectors the guest wrote through a controller into the layer's images, and on to
    /// their files.
    fn pull_drives(&mut self, b: &mut Board) {
        let mut any = false;
        for (i, d) in self.drives.iter().enumerate() {
            let Some(img) = d.and_then(|d| Self::drive_mut(b, d)) else {
                continue;
            };
            let written = img.take_written();
            if written.is_empty() {
                continue;
            }
            let n = img.geometry.sector_bytes;
            let Some(dev) = self.vols[i].image_file_mut() else {
                continue;
            };
            // Each written sector goes into the block that holds it (sectors of 128 to
            // 512 bytes never straddle a block); the image file marks the changed blocks.
            for o in written {
                let Some(from) = img.bytes().get(o..o + n) else {
                    continue;
                };
                let block = (o / rt11::BLOCK) as u32;
                let mut buf = [0u8; rt11::BLOCK];
                if dev.read_block(block, &mut buf).is_ok() {
                    let at = o % rt11::BLOCK;
                    buf[at..at + n].copy_from_slice(from);
                    let _ = dev.write_block(block, &buf);
                }
            }
            any = true;
        }
        if any {
            self.write_through(false);
        }
    }

    /// The layer's changes into its images' drive mirrors.
    fn push_drives(&mut self, b: &mut Board) {
        for (i, d) in self.drives.iter().enumerate() {
            if !std::mem::take(&mut self.changed[i]) {
                continue;
            }
            let (Some(img), Some(data)) =
                (d.and_then(|d| Self::drive_mut(b, d)), self.vols[i].image())
            else {
                continue;
            };
            for (k, block) in data.chunks(rt11::BLOCK).enumerate() {
                let o = k * rt11::BLOCK;
                if img.bytes().get(o..o + block.len()) != Some(block) {
                    img.refresh(o, block);
                }
            }
        }
    }

    /// The volume attached under a device name, for tests and the host.
    pub fn volume(&self, dev: &str) -> Option<&Volume> {
        match self.names.get(dev) {
            Some(Dev::Vol(i)) => self.vols.get(*i),
            _ => None,
        }
    }

    /// Resolves a RAD50 device word (logical names first) to a device; 0 means DK.
    pub(crate) fn device(&self, word: u16) -> Option<Dev> {
        let name = if word == 0 {
            "DK".to_string()
        } else {
            rad50::decode(word)
        };
        self.device_named(&name)
    }

    pub(crate) fn device_named(&self, name: &str) -> Option<Dev> {
        let mut n = name.to_ascii_uppercase();
        for _ in 0..4 {
            match self.assigns.get(&n) {
                Some(p) => n = p.clone(),
                None => break,
            }
        }
        let n = match n.as_str() {
            "SY0" => "SY".to_string(),
            "DK0" => "DK".to_string(),
            "MX" => "MX0".into(),
            "MY" => "MY0".into(),
            "TT0" => "TT".into(),
            "LP0" => "LP".into(),
            _ => n,
        };
        self.names.get(&n).copied()
    }

    // ---- memory and the trap frame ----

    pub(crate) fn rd(b: &Board, a: u16) -> u16 {
        let a = (a & !1) as usize;
        u16::from_le_bytes([b.mem[a], b.mem[a + 1]])
    }

    pub(crate) fn wr(b: &mut Board, a: u16, v: u16) {
        let a = (a & !1) as usize;
        if a < dvk::board::IO_PAGE as usize {
            b.mem[a..a + 2].copy_from_slice(&v.to_le_bytes());
        }
    }

    pub(crate) fn rb(b: &Board, a: u16) -> u8 {
        b.mem[a as usize]
    }

    pub(crate) fn wb(b: &mut Board, a: u16, v: u8) {
        if a < dvk::board::IO_PAGE {
            b.mem[a as usize] = v;
        }
    }

    fn jsw(b: &Board) -> u16 {
        Self::rd(b, syscom::JSW)
    }

    /// Pops `n` argument words from under the trap frame at SP.
    fn pop_args(cpu: &mut Cpu, b: &mut Board, n: usize) {
        if n == 0 {
            return;
        }
        let sp = cpu.r[6];
        let pc = Self::rd(b, sp);
        let ps = Self::rd(b, sp.wrapping_add(2));
        let nsp = sp.wrapping_add(2 * n as u16);
        Self::wr(b, nsp, pc);
        Self::wr(b, nsp.wrapping_add(2), ps);
        cpu.r[6] = nsp;
    }

    fn set_carry(cpu: &Cpu, b: &mut Board, on: bool) {
        let a = cpu.r[6].wrapping_add(2);
        let ps = Self::rd(b, a);
        Self::wr(b, a, if on { ps | 1 } else { ps & !1 });
    }

    /// The monitor's console interrupts on: the receiver's always, the transmitter's while
    /// there is output (at boot and after .HRESET's bus RESET).
    pub(crate) fn console_on(&mut self, cpu: &Cpu, b: &mut Board) {
        b.uart.write(0o177560, 0o100, cpu.cycles);
        self.kick(cpu, b);
    }

    /// Output that goes on when the UART can take it.
    pub(crate) fn kick(&mut self, cpu: &Cpu, b: &mut Board) {
        if self.term.wants_tx() {
            let now = cpu.cycles;
            let x = b.uart.peek(0o177564);
            if x & 0o100 == 0 {
                b.uart.write(0o177564, x | 0o100, now);
            }
        }
    }

    /// Sends the CPU to the keyboard monitor with a fresh stack.
    fn enter_kmon(&mut self, cpu: &mut Cpu, b: &mut Board) {
        self.saved_host.clear();
        self.running = false;
        self.program = None;
        self.passed_line = None;
        self.exit_after_line = false;
        self.twait_until = None;
        // A return to the monitor ends ^O (as a program's start and `.RCTRLO` do), and
        // a single ^C's claim on the program's next wait.
        self.term.ctrl_o = false;
        self.term.last_ctrl_c = false;
        cpu.r[6] = KMON_SP;
        cpu.r[7] = KMON;
        cpu.set_ps(0);
        cpu.waiting = false;
        self.prompt_pending = true;
        self.csi_prompted = false;
        let _ = b;
    }

    /// A fatal error: the message, the channels purged, and the keyboard monitor (or the
    /// end of a one-shot run with exit code 1).
    pub(crate) fn abort(&mut self, cpu: &mut Cpu, b: &mut Board, msg: &str) {
        self.term.print_force(&format!("\r\n{msg}\r\n"));
        self.sreset(b);
        self.flush_all();
        if self.cfg_one_shot.is_some() {
            self.exit_when_drained = Some(1);
            self.host_messages.push(msg.to_string());
        }
        self.enter_kmon(cpu, b);
    }

    /// `.SRESET`: channels purged (tentative files dropped), back to 16, marks cancelled.
    pub(crate) fn sreset(&mut self, b: &mut Board) {
        for c in 0..self.chans.len() {
            self.purge(c);
        }
        self.chans.truncate(16);
        self.chans.resize(16, None);
        self.cdfn_area = None;
        self.timers.clear();
        self.mirror_channels(b);
    }

    /// `.SRESET` requested by a program: as [`Rafos::sreset`], but an overlaid program keeps
    /// its overlay channel 17 (MACRO.SAV issues `.SRESET` before reading its overlays).
    pub(crate) fn program_sreset(&mut self, b: &mut Board) {
        let keep = if Self::jsw(b) & jsw::OVLY != 0 {
            self.chans[OVERLAY_CHANNEL].take()
        } else {
            None
        };
        for c in 0..self.chans.len() {
            self.purge(c);
        }
        self.chans.truncate(16);
        self.chans.resize(16, None);
        self.chans[OVERLAY_CHANNEL] = keep;
        self.cdfn_area = None;
        self.timers.clear();
        self.mirror_channels(b);
    }

    /// Writes changed images back.
    /// Writes changed image blocks through to their files and has the host sync them
    /// (a file closed, a program's exit, the end of the run).
    pub(crate) fn flush_all(&mut self) {
        self.write_through(true);
    }

    /// Writes changed image blocks through to their files, after every request.
    pub(crate) fn write_through(&mut self, sync: bool) {
        for v in self.vols.iter_mut() {
            if let Err(e) = v.flush(sync)
                && !self.host_messages.contains(&e)
            {
                self.host_messages.push(e);
            }
        }
    }

    /// A device's index in $PNAME and its unit.
    pub(crate) fn dev_index(&self, d: Dev) -> (u16, u8) {
        match d {
            Dev::Tt => (0, 0),
            Dev::Lp => (1, 0),
            Dev::Nl => (2, 0),
            Dev::Vol(i) => (3 + i as u16, self.phys[i].1),
        }
    }

    /// The RAD50 physical name and unit of a device (`.CSTAT`).
    pub(crate) fn phys_name(&self, d: Dev) -> (u16, u8) {
        let (i, unit) = self.dev_index(d);
        let name = match d {
            Dev::Tt => "TT",
            Dev::Lp => "LP",
            Dev::Nl => "NL",
            Dev::Vol(v) => self.phys[v].0.as_str(),
        };
        let _ = i;
        (rad50::encode3(name.as_bytes()).unwrap_or(0), unit)
    }

    /// Copies the channel table into RMON+4 (CSW with the device index in bits 1-5,
    /// start, length, used, unit in the high byte), where programs look; after a `.CDFN`
    /// also into the program's channel area, all its channels (RT-11 keeps the table there
    /// from then on).
    pub(crate) fn mirror_channels(&self, b: &mut Board) {
        let words = |c: &Option<Channel>| match c {
            Some(c) => {
                let (idx, unit) = self.dev_index(c.dev);
                let [start, len, used] = c.status();
                [0o100000 | (idx << 1), start, len, used, (unit as u16) << 8]
            }
            None => [0; 5],
        };
        for i in 0..16 {
            let base = RMON + rmon::CHANNELS + i as u16 * 10;
            for (k, v) in words(&self.chans[i]).iter().enumerate() {
                Self::wr(b, base + 2 * k as u16, *v);
            }
        }
        if let Some(area) = self.cdfn_area {
            for (i, c) in self.chans.iter().enumerate() {
                let base = area as u32 + i as u32 * 10;
                if base + 10 > RMON as u32 {
                    break;
                }
                for (k, v) in words(c).iter().enumerate() {
                    Self::wr(b, base as u16 + 2 * k as u16, *v);
                }
            }
        }
    }

    /// Checks that the monitor's code is as installed; `Err` gives the first changed word.
    fn intact(&self, b: &Board) -> Result<(), u16> {
        for a in CODE.step_by(2) {
            let i = (a - RMON) as usize;
            let want = u16::from_le_bytes([self.image[i], self.image[i + 1]]);
            if Self::rd(b, a) != want {
                return Err(a);
            }
        }
        // The vectors are the program's to take over (RT-11 SJ lets it): only the code
        // is checked.
        Ok(())
    }

    /// Loads the resident part and the vectors.
    fn install(&self, b: &mut Board) {
        let base = RMON as usize;
        b.mem[base..base + self.image.len()].copy_from_slice(self.image);
        for (v, pc, ps) in [
            (0o4, TRP4, 0o340),
            (0o10, TRP10, 0o340),
            (0o30, EMTENT, 0),
            (0o60, TTIINT, 0o340),
            (0o64, TTOINT, 0o340),
            (0o100, CLKINT, 0o340),
        ] {
            Self::wr(b, v, pc);
            Self::wr(b, v + 2, ps);
        }
        Self::wr(b, syscom::SYSPTR, RMON);
        Self::wr(b, RMON + rmon::DATE, self.date);
        for i in 0..PNAME_LEN {
            let name = match i {
                0 => "TT",
                1 => "LP",
                2 => "NL",
                v => self.phys.get(v - 3).map_or("", |p| p.0.as_str()),
            };
            Self::wr(
                b,
                PNAME + 2 * i as u16,
                rad50::encode3(name.as_bytes()).unwrap_or(0),
            );
        }
        // LOWMAP: the words the loader keeps (1 bit per word of 0-477, bit 7 of the
        // first byte = words 0-2... as RT-11 marks them: one byte per 8 words).
        let mut map = [0u8; 20];
        for w in sav::PROTECTED {
            let word = (w / 2) as usize;
            map[word / 8] |= 0o200 >> (word % 8);
        }
        for (i, m) in map.iter().enumerate() {
            Self::wb(b, RMON + rmon::LOWMAP + i as u16, *m);
        }
        self.update_time(b);
    }

    fn update_time(&self, b: &mut Board) {
        Self::wr(b, RMON + rmon::TIME, (self.ticks >> 16) as u16);
        Self::wr(b, RMON + rmon::TIME + 2, self.ticks as u16);
        Self::wr(b, RMON + rmon::DATE, self.date);
    }

    fn clock_tick(&mut self, cpu: &mut Cpu, b: &mut Board) {
        self.ticks += 1;
        if self.ticks >= 50 * 86400 {
            self.ticks = 0;
            self.date = next_day(self.date);
        }
        self.update_time(b);
        if let Err(a) = self.intact(b) {
            self.overwritten(cpu, b, a);
            return;
        }
        // One expired mark-time routine per tick, called from monitor level.
        if let Some(i) = self.timers.iter().position(|t| t.at <= self.ticks) {
            let t = self.timers.remove(i);
            self.call_routine(cpu, b, t.crtn, t.id, 0);
        }
    }

    /// Calls a program routine (completion, mark time) with R0 and R1 as given; it
    /// returns with RTS PC to CALLR, which restores R0/R1 and returns from the trap or
    /// interrupt whose frame is at SP.
    pub(crate) fn call_routine(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        crtn: u16,
        r0: u16,
        r1: u16,
    ) {
        let mut sp = cpu.r[6];
        for v in [cpu.r[0], cpu.r[1], crtn] {
            sp = sp.wrapping_sub(2);
            Self::wr(b, sp, v);
        }
        cpu.r[6] = sp;
        cpu.r[0] = r0;
        cpu.r[1] = r1;
        cpu.r[7] = CALLR;
    }

    fn overwritten(&mut self, cpu: &mut Cpu, b: &mut Board, at: u16) {
        self.install(b);
        let msg = format!("?MON-F-Monitor overwritten at {at:06o}");
        if self.cfg_one_shot.is_none() {
            // (A one-shot run's abort reports it.)
            self.host_messages.push(msg.clone());
        }
        self.abort(cpu, b, &msg);
    }

    fn trap(&mut self, cpu: &mut Cpu, b: &mut Board, vector: u16) {
        if self.trpset != 0 && self.running {
            // The routine runs as the trap's handler, C telling which trap it was.
            let r = self.trpset;
            self.trpset = 0;
            cpu.r[7] = r;
            let ps = cpu.ps;
            cpu.set_ps(if vector == 0o10 { ps | 1 } else { ps & !1 });
            return;
        }
        let pc = Self::rd(b, cpu.r[6]);
        self.abort(cpu, b, &format!("?MON-F-Trap to {vector:o} {pc:06o}"));
    }

    fn kmon_service(&mut self, cpu: &mut Cpu, b: &mut Board) {
        if self.prompt_pending {
            self.prompt_pending = false;
            if let Some(code) = self.exit_when_drained {
                let _ = code;
                return;
            }
            if let Some((path, line)) = self.cfg_one_shot.clone()
                && self.exit.is_none()
                && self.program.is_none()
                && !self.one_shot_started
            {
                self.one_shot_started = true;
                self.run_host_program(cpu, b, &path, &line);
                return;
            }
            if self.kmon_lines.is_empty() {
                self.term.prompt(".");
            }
        }
        let line = match self.kmon_lines.pop_front() {
            Some(l) => {
                self.term.print_force(&format!(".{l}\r\n"));
                Some(l)
            }
            None => self.term.take_line(),
        };
        if let Some(line) = line {
            let line = line.trim_end_matches(['\r', '\n']).to_string();
            self.command(cpu, b, &line);
            if !self.running {
                self.prompt_pending = true;
            }
        }
    }
}

impl dvk::service::Service for Rafos {
    fn boot(&mut self, cpu: &mut Cpu, b: &mut Board) -> Result<(), String> {
        self.install(b);
        self.attach_drives(b);
        b.clock_enabled = true;
        self.console_on(cpu, b);
        if self.cfg_one_shot.is_none() {
            self.term.print_force(&format!(
                "\r\nRAFOS-like monitor V05.04 (DVK-3 emulator)\r\n{} memory, {} free words\r\n",
                "56K",
                USER_TOP / 2
            ));
        }
        self.enter_kmon(cpu, b);
        if self.cfg_one_shot.is_none() {
            // The first prompt goes out with the banner: a key typed during the boot,
            // waiting in the receiver, interrupts as soon as the CPU runs, and is echoed
            // after the prompt, as one typed at it.
            self.prompt_pending = false;
            self.term.prompt(".");
        }
        cpu.cycles = cpu.cycles.max(1);
        self.kick(cpu, b);
        Ok(())
    }

    fn call(&mut self, code: u16, cpu: &mut Cpu, b: &mut Board) {
        self.in_rom = false;
        if self.standby.is_some() {
            // Only the boot request means anything before the layer is booted.
            if code == req::BOOT {
                self.boot_request(cpu, b);
            }
            return;
        }
        self.pull_drives(b);
        match code {
            req::EMT => {
                if let Err(a) = self.intact(b) {
                    self.overwritten(cpu, b, a);
                } else {
                    self.emt(cpu, b);
                }
            }
            req::TTI => {
                let c = b.uart.read(0o177562) as u8;
                self.rx(cpu, b, c);
            }
            req::TTO => {
                match self.term.next_tx() {
                    Some(c) => b.uart.write(0o177566, c as u16, cpu.cycles),
                    None => {
                        let x = b.uart.peek(0o177564);
                        b.uart.write(0o177564, x & !0o100, cpu.cycles);
                    }
                }
                if self.term.idle() && self.exit.is_none() {
                    self.exit = self.exit_when_drained;
                }
            }
            req::CLK => self.clock_tick(cpu, b),
            req::KMON => self.kmon_service(cpu, b),
            req::TRAP4 => self.trap(cpu, b, 0o4),
            req::TRAP10 => self.trap(cpu, b, 0o10),
            _ => {}
        }
        self.push_drives(b);
        self.kick(cpu, b);
        if self.term.idle() && self.exit.is_none() && self.exit_when_drained.is_some() {
            // Nothing left to send: the one-shot run is over.
            let x = b.uart.peek(0o177564);
            if x & 0o200 != 0 {
                self.exit = self.exit_when_drained;
            }
        }
    }

    fn halted(&mut self, cpu: &mut Cpu, b: &mut Board) {
        if self.in_rom || self.standby.is_some() {
            // Checked once per visit; on standby the ROM is the machine's.
            return;
        }
        // The ROM also runs for the program: it emulates FIS instructions in HALT mode.
        // Only a HALT instruction is the program stopping.
        let halt = Self::rd(b, cpu.cpc.wrapping_sub(2)) == 0;
        if let Err(a) = self.intact(b) {
            self.overwritten(cpu, b, a);
        } else if self.cfg_one_shot.is_some() && halt {
            let msg = format!("?MON-F-Program halted at {:06o}", cpu.cpc);
            self.abort(cpu, b, &msg);
        } else {
            // A HALT with the monitor intact, or a FIS instruction: the ROM takes over, as
            // on the machine (its P command goes on after a HALT).
            self.in_rom = true;
        }
    }

    fn clone_box(&self) -> Box<dyn dvk::service::Service> {
        Box::new(self.clone())
    }

    fn finish(&mut self, b: &mut Board) {
        self.pull_drives(b);
        for c in 0..self.chans.len() {
            self.purge(c);
        }
        self.flush_all();
    }

    fn exit_code(&self) -> Option<i32> {
        self.exit
    }

    fn as_any(&mut self) -> &mut dyn std::any::Any {
        self
    }
}

/// The host's date (`.DATE` word, rt11.md 1.3) and ticks since midnight (UTC).
fn host_clock() -> (u16, u64) {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let date =
        rt11::Date::from_unix_days((secs / 86400) as i64).map_or(0, |d| calendar_date(d).to_word());
    (date, (secs % 86400) * 50)
}

/// The year the monitor shows for a host year: years after 1999 move back by 28 years
/// (a whole cycle of weekdays and leap years within 1901-2099), because programs of RT-11
/// V5.4 and before decode the 5-bit year only (1972-2003): DIR B03.00 prints `-BAD-` for
/// a date that uses the V5.5 age bits and `103` for 2003 (see the crate docs).
pub fn calendar_year(y: i64) -> i64 {
    let mut y = y;
    while y > 1999 {
        y -= 28;
    }
    y
}

/// A date with its year moved by [`calendar_year`] (29 February stays a leap day: the
/// 28-year cycle keeps leap years).
pub fn calendar_date(d: rt11::Date) -> rt11::Date {
    let y = calendar_year(d.year as i64) as u16;
    rt11::Date::new(y, d.month, d.day).unwrap_or(d)
}

/// The `.DATE` word of a day (rt11.md 1.3); 0 (no date) outside 1972-2099.
pub fn date_word(y: i64, m: u32, d: u32) -> u16 {
    u16::try_from(y)
        .ok()
        .zip(u8::try_from(m).ok().zip(u8::try_from(d).ok()))
        .and_then(|(y, (m, d))| rt11::Date::new(y, m, d))
        .map_or(0, rt11::Date::to_word)
}

/// The word of the day after the date word `w` (a word that is no date stays as it is).
fn next_day(w: u16) -> u16 {
    match rt11::Date::from_word(w) {
        Ok(Some(d)) => d.next_day().map_or(w, rt11::Date::to_word),
        _ => w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        let w = date_word(2026, 12, 17);
        // 2026 - 1972 = 54 = 32 + 22: age 1.
        assert_eq!((w >> 14, w & 0o37), (1, 22));
        let next = |y, m, d| rt11::Date::from_word(next_day(date_word(y, m, d))).unwrap();
        assert_eq!(next(2024, 2, 28), rt11::Date::new(2024, 2, 29));
        assert_eq!(next(2026, 12, 31), rt11::Date::new(2027, 1, 1));
        assert_eq!(next_day(0o177777), 0o177777, "not a date: kept");
        assert_eq!(date_word(1971, 12, 31), 0);
        assert_eq!(calendar_year(2026), 1998);
        assert_eq!(calendar_year(1999), 1999);
        let leap = calendar_date(rt11::Date::new(2028, 2, 29).unwrap());
        assert_eq!(leap, rt11::Date::new(1972, 2, 29).unwrap());
    }
}
