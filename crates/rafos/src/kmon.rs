//! The keyboard monitor (KMON), the console receiver, and program start-up.
//!
//! Commands: `R` and `RUN` (from SY: and DK: by default, any device given), `DIR`, `COPY`,
//! `DELETE`, `RENAME`, `TYPE`, `PRINT` (translated to the CSI line of DIR.SAV or PIP.SAV
//! when SY: has them, as RT-11 does; done here when it has not), `DATE`, `TIME`, `SHOW`,
//! `HELP`, `ASSIGN`, `SET TT`, and `@FILE` (indirect command files: their lines feed
//! the keyboard monitor and the programs' command-line requests). Names may be shortened
//! as long as they stay unique among these.

use crate::layout::*;
use crate::term::Key;
use crate::{Channel, Dev, Rafos};
use dvk::Board;
use pdp11::Cpu;
use rt11::{FileName, rad50};
use std::path::Path;

const COMMANDS: &[&str] = &[
    "ASSIGN",
    "COPY",
    "DATE",
    "DELETE",
    "DIRECTORY",
    "HELP",
    "PRINT",
    "R",
    "RENAME",
    "RUN",
    "SET",
    "SHOW",
    "TIME",
    "TYPE",
];

const MONTHS: [&str; 12] = [
    "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
];

/// `dd-Mmm-yy` ([`rt11::Date`]'s form), `No date` for 0 and `-BAD-` for a word that is
/// no date, as DIR prints it.
pub fn date_text(w: u16) -> String {
    match rt11::Date::from_word(w) {
        Ok(Some(d)) => d.to_string(),
        Ok(None) => "No date".into(),
        Err(()) => "-BAD-".into(),
    }
}

/// The date word of the `DATE dd-mmm-yy` command: a two-digit year is 1972-2071, and a
/// year after 1999 moves back as the host's does at boot ([`crate::calendar_date`]), so
/// that the programs of the time see a date they can show.
fn parse_date(s: &str) -> Option<u16> {
    let mut p = s.split('-');
    let d: u8 = p.next()?.parse().ok()?;
    let m = p.next()?;
    let m = MONTHS.iter().position(|x| x.eq_ignore_ascii_case(m))? as u8 + 1;
    let y: u16 = p.next()?.parse().ok()?;
    let y = match y {
        72..=99 => 1900 + y,
        0..=71 => 2000 + y,
        y => y,
    };
    if p.next().is_some() {
        return None;
    }
    rt11::Date::new(y, m, d).map(|d| crate::calendar_date(d).to_word())
}

/// Commands whose shortest accepted form is longer than an unambiguous start: RT-11's
/// keyboard monitor has more commands (REENTER, RESET, DEASSIGN, DEPOSIT...), so `RE`
/// and `DE` are ambiguous there. UNCONFIRMED: the exact RAFOS minimums; these are the
/// RT-11 V5 forms `REN`, `DEL`, `DIR`.
const MINIMUM: &[(&str, usize)] = &[("RENAME", 3), ("DELETE", 3), ("DIRECTORY", 3)];

/// A command word: an exact name or an unambiguous start of one, at least as long as
/// its [`MINIMUM`].
fn command_name(w: &str) -> Result<&'static str, String> {
    let w = w.to_ascii_uppercase();
    if let Some(c) = COMMANDS.iter().find(|c| **c == w) {
        return Ok(c);
    }
    let long_enough = |c: &str| {
        MINIMUM
            .iter()
            .find(|(n, _)| *n == c)
            .is_none_or(|(_, min)| w.len() >= *min)
    };
    let hits: Vec<&&str> = COMMANDS
        .iter()
        .filter(|c| c.starts_with(&w) && long_enough(c))
        .collect();
    if hits.is_empty() && COMMANDS.iter().any(|c| c.starts_with(&w)) {
        return Err(format!("?KMON-F-Ambiguous command {w}"));
    }
    match hits.as_slice() {
        [one] => Ok(one),
        [] => Err(format!("?KMON-F-Invalid command {w}")),
        _ => Err(format!("?KMON-F-Ambiguous command {w}")),
    }
}

impl Rafos {
    /// A character from the console receiver.
    pub(crate) fn rx(&mut self, cpu: &mut Cpu, b: &mut Board, c: u8) {
        let jsw = Self::jsw(b);
        let special = self.running && jsw & jsw::TTSPC != 0;
        let lower = if self.running {
            jsw & jsw::TTLC != 0
        } else {
            self.term.lc
        };
        if self.term.key(c, special, lower) != Key::CtrlC {
            return;
        }
        if !self.running {
            self.term.print_force("^C\r\n");
            self.term.flush_input();
            self.kmon_lines.clear();
            self.prompt_pending = true;
            return;
        }
        if self.scca != 0 {
            let w = Self::rd(b, self.scca);
            Self::wr(b, self.scca, w | 0o100000);
            self.term.push_ready(3);
            return;
        }
        self.term.print_force("^C");
        // The receiver's interrupt frame holds where the program was: at the monitor's
        // WAIT, it is waiting for the terminal (or the clock).
        let at = Self::rd(b, cpu.r[6]);
        let waiting = at == EMTWT || at == EMTWT + 2;

        if self.term.last_ctrl_c || waiting {
            self.ctrl_c_exit(cpu, b);
        } else {
            // Not (yet) waiting: the request it issues next ends it if that one waits
            // ([`Rafos::finish_request`]).
            self.term.last_ctrl_c = true;
        }
    }

    /// The program ended by ^C: typed-ahead input dropped, a new line, the keyboard
    /// monitor.
    pub(crate) fn ctrl_c_exit(&mut self, cpu: &mut Cpu, b: &mut Board) {
        self.term.flush_input();
        self.term.print_force("\r\n");
        self.kmon_lines.clear();
        self.program_exit(cpu, b, 1);
    }

    /// One keyboard-monitor command line.
    pub(crate) fn command(&mut self, cpu: &mut Cpu, b: &mut Board, line: &str) {
        let line = line.trim();
        if line.is_empty() {
            return;
        }
        if let Some(file) = line.strip_prefix('@') {
            self.indirect(file.trim());
            return;
        }
        let (word, rest) = match line.find([' ', '\t', '/']) {
            Some(i) => (&line[..i], line[i..].trim_start()),
            None => (line, ""),
        };
        let name = match command_name(word) {
            Ok(n) => n,
            Err(e) => {
                self.term.print_force(&format!("{e}\r\n"));
                return;
            }
        };
        let result = match name {
            "R" => self.run_command(cpu, b, rest, "SY"),
            "RUN" => self.run_command(cpu, b, rest, "DK"),
            "DIRECTORY" => {
                // RT-11's DIRECTORY lists DK: when no device or file is named; an empty
                // line would make DIR.SAV print only its version.
                let (spec, options) = rest.split_at(rest.find('/').unwrap_or(rest.len()));
                let spec = match spec.trim() {
                    "" => "DK:",
                    s => s,
                };
                self.utility(cpu, b, "DIR", format!("{spec}{options}"), |me| {
                    me.native_dir(spec)
                })
            }
            "COPY" => {
                let (a, c) = two_args(rest);
                self.utility(cpu, b, "PIP", format!("{c}={a}"), |me| {
                    me.native_copy(&a, &c)
                })
            }
            "DELETE" => self.utility(cpu, b, "PIP", format!("{rest}/D"), |me| {
                me.native_delete(rest)
            }),
            "RENAME" => {
                let (a, c) = two_args(rest);
                self.utility(cpu, b, "PIP", format!("{c}={a}/R"), |me| {
                    me.native_rename(&a, &c)
                })
            }
            "TYPE" => self.utility(cpu, b, "PIP", format!("TT:={rest}"), |me| {
                me.native_type(rest, false)
            }),
            "PRINT" => self.utility(cpu, b, "PIP", format!("LP:={rest}"), |me| {
                me.native_type(rest, true)
            }),
            "DATE" => self.date_command(rest),
            "TIME" => self.time_command(rest),
            "SHOW" => {
                self.show();
                Ok(())
            }
            "HELP" => {
                self.term.print_force(
                    "Commands: R prog, RUN dev:prog [line], DIRECTORY [spec], COPY in out,\r\n\
                     DELETE spec, RENAME old new, TYPE spec, PRINT spec, DATE [dd-mmm-yy],\r\n\
                     TIME [hh:mm:ss], SHOW, ASSIGN dev: name:, SET TT [NO]LC|[NO]PAGE, @file\r\n",
                );
                Ok(())
            }
            "ASSIGN" => self.assign(rest),
            "SET" => self.set(rest),
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.term.print_force(&format!("{e}\r\n"));
        }
    }

    fn indirect(&mut self, spec: &str) {
        let data = self
            .resolve(spec, "DK", "COM")
            .and_then(|(dev, name)| {
                self.open_file(dev, name)
                    .map_err(|_| format!("?KMON-F-File not found {spec}"))
            })
            .map(|c| self.file_bytes(&c));
        match data {
            Ok(bytes) => {
                let text: String = bytes
                    .iter()
                    .take_while(|&&c| c != 0o32)
                    .filter(|&&c| c != 0)
                    .map(|&c| c as char)
                    .collect();
                for l in text.lines().rev() {
                    let l = l.trim_end_matches('\r');
                    if !l.is_empty() {
                        self.kmon_lines.push_front(l.to_string());
                    }
                }
            }
            Err(e) => self.term.print_force(&format!("{e}\r\n")),
        }
    }

    /// A file spec `dev:name.ext` with defaults, to a device and a name.
    pub(crate) fn resolve(
        &self,
        spec: &str,
        defdev: &str,
        defext: &str,
    ) -> Result<(Dev, FileName), String> {
        let spec = spec.trim().to_ascii_uppercase();
        let (dev, file) = match spec.split_once(':') {
            Some((d, f)) => (d.to_string(), f.to_string()),
            None => (defdev.to_string(), spec.clone()),
        };
        let d = self
            .device_named(&dev)
            .ok_or_else(|| format!("?KMON-F-Invalid device {dev}:"))?;
        let file = if file.is_empty() || file.contains('.') {
            file
        } else {
            format!("{file}.{defext}")
        };
        let name = if file.is_empty() {
            FileName::default()
        } else {
            FileName::parse(&file).map_err(|_| format!("?KMON-F-Invalid file name {file}"))?
        };
        Ok((d, name))
    }

    /// All the bytes of an open file.
    pub(crate) fn file_bytes(&self, c: &Channel) -> Vec<u8> {
        if let Some((data, _)) = &c.host {
            return data.clone();
        }
        match c.dev {
            Dev::Vol(i) => match self.vols[i].image() {
                Some(img) => {
                    let from = c.file.start as usize * 512;
                    let to = (from + c.file.length as usize * 512).min(img.len());
                    img[from.min(to)..to].to_vec()
                }
                None => Vec::new(),
            },
            _ => Vec::new(),
        }
    }

    fn run_command(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        rest: &str,
        defdev: &str,
    ) -> Result<(), String> {
        let (prog, line) = match rest.split_once([' ', '\t']) {
            Some((p, l)) => (p, l.trim()),
            None => (rest, ""),
        };
        if prog.is_empty() {
            return Err("?KMON-F-Program name missing".into());
        }
        let (dev, name) = self.resolve(prog, defdev, "SAV")?;
        let c = self
            .open_file(dev, name)
            .map_err(|_| format!("?KMON-F-File not found {}", prog.to_ascii_uppercase()))?;
        let data = self.file_bytes(&c);
        self.start_program(cpu, b, &data, c, &name.to_string(), false)?;
        if !line.is_empty() {
            self.passed_line = Some(line.to_string());
        }
        Ok(())
    }

    /// Runs SY:NAME.SAV with a command line when it is there, else `native`.
    fn utility(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        prog: &str,
        line: String,
        native: impl FnOnce(&mut Rafos) -> Result<(), String>,
    ) -> Result<(), String> {
        let found = self
            .resolve(prog, "SY", "SAV")
            .ok()
            .and_then(|(dev, name)| self.open_file(dev, name).ok().map(|c| (c, name)));
        match found {
            Some((c, name)) => {
                let data = self.file_bytes(&c);
                self.start_program(cpu, b, &data, c, &name.to_string(), false)?;
                self.passed_line = Some(line);
                Ok(())
            }
            None => native(self),
        }
    }

    /// Loads and starts a .SAV image. `file` is the channel open on it (it becomes the
    /// overlay channel 17 of an overlaid program).
    pub(crate) fn start_program(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        data: &[u8],
        file: Channel,
        name: &str,
        chain: bool,
    ) -> Result<(), String> {
        let hdr = crate::sav::load(&mut b.mem[..RMON as usize], data).map_err(|e| {
            self.host_messages.push(format!("{name}: {e}"));
            format!("?MON-F-Invalid SAV file {name}: {e}")
        })?;
        if !chain {
            self.sreset(b);
        }
        self.serr = false;
        self.trpset = 0;
        self.scca = 0;
        self.sfpa = 0;
        self.twait_until = None;
        self.term.ctrl_o = false;
        let mut jsw = hdr.jsw & !crate::layout::jsw::CHAIN;
        if chain {
            jsw |= crate::layout::jsw::CHAIN;
        }
        Self::wr(b, syscom::JSW, jsw);
        Self::wb(b, syscom::ERRBYT, 0);
        Self::wb(b, syscom::USERRB, 0);
        if hdr.jsw & crate::layout::jsw::OVLY != 0 {
            self.chans[crate::OVERLAY_CHANNEL] = Some(file);
        }
        cpu.r = [
            0,
            0,
            0,
            0,
            0,
            0,
            if hdr.stack == 0 { 0o1000 } else { hdr.stack },
            hdr.start,
        ];
        cpu.set_ps(0);
        cpu.waiting = false;
        self.running = true;
        self.program = Some(name.to_string());
        self.prompt_pending = false;
        self.csi_prompted = false;
        self.exit_after_line = false;
        self.mirror_channels(b);
        Ok(())
    }

    /// `.CHAIN` and friends: a program from a volume.
    pub(crate) fn load_from_volume(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        devw: u16,
        name: FileName,
    ) -> Result<(), String> {
        let dev = self
            .device(devw)
            .ok_or_else(|| format!("?MON-F-Invalid device {}:", rad50::decode(devw)))?;
        let c = self
            .open_file(dev, name)
            .map_err(|_| format!("?MON-F-File not found {name}"))?;
        let data = self.file_bytes(&c);
        self.start_program(cpu, b, &data, c, &name.to_string(), true)
    }

    /// The one-shot program from a host file.
    pub(crate) fn run_host_program(
        &mut self,
        cpu: &mut Cpu,
        b: &mut Board,
        path: &Path,
        line: &str,
    ) {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_uppercase())
            .unwrap_or_default();
        let data = match std::fs::read(path) {
            Ok(d) => d,
            Err(e) => {
                self.host_messages.push(format!("{}: {e}", path.display()));
                self.abort(cpu, b, &format!("?MON-F-File not found {name}"));
                return;
            }
        };
        let blocks = data.len().div_ceil(512);
        let mut padded = data.clone();
        padded.resize(blocks * 512, 0);
        let mut c = Self::new_host_channel(padded.clone());
        c.file.length = blocks.min(0o177777) as u32;
        match self.start_program(cpu, b, &padded, c, &name, false) {
            Ok(()) => {
                if !line.is_empty() {
                    self.passed_line = Some(line.to_string());
                }
            }
            Err(msg) => {
                if let Some(last) = self.host_messages.last_mut() {
                    *last = format!(
                        "{}: {}",
                        path.display(),
                        last.split_once(": ").map_or("", |x| x.1)
                    );
                }
                self.abort(cpu, b, &msg);
            }
        }
    }

    fn new_host_channel(data: Vec<u8>) -> Channel {
        Channel {
            dev: Dev::Nl,
            name: FileName::default(),
            file: rt11::OpenFile::default(),
            host: Some((data, false)),
            whole: false,
            saved: false,
        }
    }

    fn native_dir(&mut self, rest: &str) -> Result<(), String> {
        let dev = rest.trim().trim_end_matches(':');
        let dev = if dev.is_empty() { "DK" } else { dev };
        let d = self
            .device_named(dev)
            .ok_or_else(|| format!("?KMON-F-Invalid device {dev}:"))?;
        let Dev::Vol(i) = d else {
            return Err(format!("?KMON-F-Not a file-structured device {dev}:"));
        };
        let mut out = format!(" {}\r\n", date_text(self.date));
        let v = &mut self.vols[i];
        let mut n = 0;
        let mut used = 0u32;
        let mut col = 0;
        let mut push = |out: &mut String, name: &FileName, len: u32, date: u16| {
            let full = name.to_string();
            let (f, t) = full.split_once('.').unwrap_or((&full, ""));
            out.push_str(&format!(
                "{f:<6}.{t:<3}{len:>6}  {:<9}",
                if date == 0 {
                    String::new()
                } else {
                    date_text(date)
                }
            ));
            col += 1;
            if col == 2 {
                out.push_str("\r\n");
                col = 0;
            } else {
                out.push_str("    ");
            }
        };
        let free = if v.is_folder() {
            for (name, _, size) in v.folder_files() {
                let len = size.div_ceil(512) as u32;
                push(&mut out, &name, len, 0);
                n += 1;
                used += len;
            }
            0
        } else {
            let fs = v.fs().map_err(|e| format!("?KMON-F-{e}"))?;
            for e in fs.files() {
                push(&mut out, &e.name, e.length as u32, e.date_word);
                n += 1;
                used += e.length as u32;
            }
            fs.free_blocks()
        };
        if col != 0 {
            out.push_str("\r\n");
        }
        out.push_str(&format!(
            " {n} Files, {used} Blocks\r\n {free} Free blocks\r\n"
        ));
        self.term.print_force(&out);
        Ok(())
    }

    fn native_copy(&mut self, from: &str, to: &str) -> Result<(), String> {
        let (d1, n1) = self.resolve(from, "DK", "")?;
        let (d2, mut n2) = self.resolve(to, "DK", "")?;
        if n2 == FileName::default() {
            n2 = n1;
        }
        let c = self
            .open_file(d1, n1)
            .map_err(|_| format!("?KMON-F-File not found {from}"))?;
        let data = self.file_bytes(&c);
        let blocks = data.len().div_ceil(512) as u16;
        let mut out = self
            .create_file(d2, n2, blocks.max(1), 0)
            .map_err(|e| format!("?KMON-F-{to}: {e}"))?;
        match (&mut out.host, out.dev) {
            (Some((buf, changed)), _) => {
                *buf = data.clone();
                *changed = true;
            }
            (None, Dev::Vol(i)) => {
                let dev = self
                    .vol_mut(i)
                    .image_file_mut()
                    .ok_or("?KMON-F-Not a block device")?;
                out.file
                    .write(dev, 0, &data)
                    .map_err(|e| format!("?KMON-F-{e}"))?;
            }
            _ => {}
        }
        out.file.used = blocks as u32;
        self.chans.push(Some(out));
        let k = self.chans.len() - 1;
        let r = self.close(k).map_err(|e| format!("?KMON-F-{e}"));
        self.chans.pop();
        r
    }

    fn native_delete(&mut self, spec: &str) -> Result<(), String> {
        let (d, n) = self.resolve(spec, "DK", "")?;
        self.delete_file(d, n)
            .map_err(|e| format!("?KMON-F-{spec}: {e}"))
    }

    fn native_rename(&mut self, from: &str, to: &str) -> Result<(), String> {
        let (d, n1) = self.resolve(from, "DK", "")?;
        let (_, n2) = self.resolve(to, "DK", "")?;
        self.rename_file(d, n1, n2)
            .map_err(|e| format!("?KMON-F-{from}: {e}"))
    }

    fn native_type(&mut self, spec: &str, lp: bool) -> Result<(), String> {
        let (d, n) = self.resolve(spec, "DK", "")?;
        let c = self
            .open_file(d, n)
            .map_err(|_| format!("?KMON-F-File not found {spec}"))?;
        let text: Vec<u8> = self
            .file_bytes(&c)
            .into_iter()
            .take_while(|&c| c != 0o32)
            .filter(|&c| c != 0)
            .collect();
        if lp {
            let p = self.lp.clone().ok_or("?KMON-F-Invalid device LP:")?;
            use std::io::Write;
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&p)
                .and_then(|mut f| f.write_all(&text))
                .map_err(|e| format!("?KMON-F-{}: {e}", p.display()))
        } else {
            self.term.print(&text);
            Ok(())
        }
    }

    fn date_command(&mut self, rest: &str) -> Result<(), String> {
        if rest.is_empty() {
            self.term
                .print_force(&format!("{}\r\n", date_text(self.date)));
            return Ok(());
        }
        self.date = parse_date(rest).ok_or_else(|| format!("?KMON-F-Invalid date {rest}"))?;
        Ok(())
    }

    fn time_command(&mut self, rest: &str) -> Result<(), String> {
        if rest.is_empty() {
            let s = self.ticks / 50;
            self.term.print_force(&format!(
                "{:02}:{:02}:{:02}\r\n",
                s / 3600,
                s / 60 % 60,
                s % 60
            ));
            return Ok(());
        }
        let p: Vec<u64> = rest
            .split(':')
            .map(|x| x.parse::<u64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("?KMON-F-Invalid time {rest}"))?;
        let (h, m, s) = (
            p.first().copied().unwrap_or(0),
            p.get(1).copied().unwrap_or(0),
            p.get(2).copied().unwrap_or(0),
        );
        if p.len() > 3 || h > 23 || m > 59 || s > 59 {
            return Err(format!("?KMON-F-Invalid time {rest}"));
        }
        self.ticks = (h * 3600 + m * 60 + s) * 50;
        Ok(())
    }

    fn show(&mut self) {
        let mut out = String::from("Devices:\r\n");
        for (name, d) in &self.names {
            let what = match d {
                Dev::Vol(i) => match &self.vols[*i].backing {
                    crate::volume::Backing::Image(f) => format!(
                        "{} blocks, {}{}",
                        self.vols[*i].blocks(),
                        f.path().display(),
                        if f.read_only() { " (read-only)" } else { "" }
                    ),
                    crate::volume::Backing::Folder { path } => {
                        format!("host folder {}", path.display())
                    }
                },
                Dev::Tt => "console terminal".into(),
                Dev::Lp => format!(
                    "line printer, {}",
                    self.lp
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default()
                ),
                Dev::Nl => "null device".into(),
            };
            out.push_str(&format!("  {name:<4} {what}\r\n"));
        }
        for (l, p) in &self.assigns {
            out.push_str(&format!("  {l}: = {p}:\r\n"));
        }
        out.push_str(&format!(
            "Memory: 28K words; programs 0-{:06o}, monitor {:06o}-157777\r\nJobs: 1 (single job)\r\n",
            USER_TOP + 1,
            RMON
        ));
        self.term.print_force(&out);
    }

    fn assign(&mut self, rest: &str) -> Result<(), String> {
        let parts: Vec<String> = rest
            .split([' ', '\t', ','])
            .filter(|s| !s.is_empty())
            .map(|s| s.trim_end_matches(':').to_ascii_uppercase())
            .collect();
        match parts.as_slice() {
            [] => {
                self.assigns.clear();
                Ok(())
            }
            [phys, log] => {
                if self.device_named(phys).is_none() {
                    return Err(format!("?KMON-F-Invalid device {phys}:"));
                }
                if log.len() > 3 || rad50::encode3(log.as_bytes()).is_none() {
                    return Err(format!("?KMON-F-Invalid logical name {log}"));
                }
                self.assigns.insert(log.clone(), phys.clone());
                Ok(())
            }
            _ => Err("?KMON-F-ASSIGN dev: logical:".into()),
        }
    }

    fn set(&mut self, rest: &str) -> Result<(), String> {
        let up = rest.to_ascii_uppercase();
        let mut it = up.split_whitespace();
        if it.next() != Some("TT") {
            return Err(format!("?KMON-F-Invalid SET {rest}"));
        }
        for opt in it.flat_map(|s| s.split(',')) {
            match opt {
                "PAGE" | "NOPAGE" | "SCOPE" | "NOSCOPE" | "LC" | "NOLC" => {
                    self.term.set_option(opt);
                }
                _ => return Err(format!("?KMON-F-Invalid SET TT option {opt}")),
            }
        }
        Ok(())
    }
}

fn two_args(rest: &str) -> (String, String) {
    let parts: Vec<&str> = rest
        .split([' ', '\t', ','])
        .filter(|s| !s.is_empty())
        .collect();
    (
        parts.first().copied().unwrap_or("").to_string(),
        parts.get(1).copied().unwrap_or("").to_string(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_dates() {
        assert_eq!(command_name("dir"), Ok("DIRECTORY"));
        assert_eq!(command_name("R"), Ok("R"));
        assert_eq!(
            command_name("RE"),
            Err("?KMON-F-Ambiguous command RE".into())
        );
        assert_eq!(command_name("REN"), Ok("RENAME"));
        assert_eq!(command_name("RU"), Ok("RUN"));
        assert_eq!(
            command_name("DE"),
            Err("?KMON-F-Ambiguous command DE".into())
        );
        assert_eq!(command_name("DA"), Ok("DATE"));
        assert_eq!(command_name("DIR"), Ok("DIRECTORY"));
        assert!(command_name("XYZ").unwrap_err().contains("Invalid command"));
        let w = parse_date("17-DEC-91").unwrap();
        assert_eq!(date_text(w), "17-Dec-91");
        assert_eq!(parse_date("17-dec-1991"), Some(w));
        // 2026 is shown as 1998, as the host's date is at boot (see `calendar_year`).
        let w = parse_date("17-DEC-26").unwrap();
        assert_eq!(date_text(w), "17-Dec-98");
        assert_eq!(w >> 14, 0, "no age bits");
        assert_eq!(
            parse_date("29-Feb-28").map(date_text).as_deref(),
            Some("29-Feb-72")
        );
        assert!(parse_date("32-Dec-26").is_none());
        assert!(parse_date("29-Feb-27").is_none());
        assert!(parse_date("1-Foo-26").is_none());
        assert!(parse_date("1-Jan-1971").is_none());
        assert_eq!(date_text(0), "No date");
        assert_eq!(date_text(13 << 10 | 1 << 5), "-BAD-");
    }
}
